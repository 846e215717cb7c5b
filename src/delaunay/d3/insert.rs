//! The kernel: an incremental Delaunay tetrahedralization by Bowyer-Watson insertion (Bowyer
//! 1981, Watson 1981) on a [`TetStore`], laid out after HXT (Marot, Pellerin and Remacle 2019)
//! and geogram's `Delaunay3d`. The point location is in `walk`, one insertion's cavity in
//! `cavity`, and the checks in `check`.

use super::access::{PadPoint, Whole};
use super::cavity::Scratch;
use super::predicates::{orient, StaticFilter};
use super::sort::bounding_box;
use super::tet_store::{face_key, is_ghost, TetStore, INF};

/// What an insertion did.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Inserted {
    /// The point became a vertex.
    New,
    /// The point equals vertex `.0` exactly and was not inserted.
    Duplicate(u32),
}

/// An incremental Delaunay tetrahedralization of points given once, inserted in any order.
///
/// Vertex indices are indices into [`Delaunay3::points`]; the symbolic perturbation ranks
/// points by these indices, so the result is a function of the point list alone.
pub struct Delaunay3 {
    pub(super) pts: Vec<[f64; 3]>,
    pub(super) pad: Vec<PadPoint>,
    /// The tets, ghost tets included.
    pub(crate) st: TetStore,
    pub(super) sc: Scratch,
    pub(super) inserted: usize,
    /// Bounding box of the points and the static filter it gives.
    bbox: ([f64; 3], [f64; 3]),
    pub(super) sf: StaticFilter,
}

impl Delaunay3 {
    /// A kernel over `points`, with the first tet `(a, b, c, d)` (any orientation, not flat).
    ///
    /// # Panics
    /// If `a, b, c, d` are coplanar.
    pub fn new(points: Vec<[f64; 3]>, first: [u32; 4]) -> Self {
        let mut w = first;
        let p = |i: u32| &points[i as usize];
        let o = orient(p(w[0]), p(w[1]), p(w[2]), p(w[3]));
        assert!(o != 0, "Delaunay3::new: first tet is flat");
        if o < 0 {
            w.swap(0, 1);
        }
        // About 6.75 tets per point, and the slack of the parallel rounds' slot pools: room
        // reserved, not touched, so the array never moves.
        let mut st = TetStore::with_capacity(8 * points.len() + 8192);
        let t0 = st.alloc(w);
        for f in 0..4 {
            // The ghost on face f: its finite face seen from outside, with INF in slot f.
            let mut g = w;
            g[f] = INF;
            let (i, j) = if f == 0 {
                (1, 2)
            } else {
                (0, if f == 1 { 2 } else { 1 })
            };
            g.swap(i, j);
            let tg = st.alloc(g);
            st.link(4 * t0 + f as u32, 4 * tg + f as u32);
        }
        // Ghosts meet along the hull edges: match their faces through INF by vertex sets.
        let ghosts: Vec<u32> = (1..5).collect();
        for &a in &ghosts {
            for fa in 0..4 {
                if st.tet(a)[fa] == INF {
                    continue;
                }
                let ka = face_key(&st.tet(a), fa);
                for &b in &ghosts {
                    if b == a {
                        continue;
                    }
                    for fb in 0..4 {
                        if st.tet(b)[fb] != INF && face_key(&st.tet(b), fb) == ka {
                            st.set_mate(4 * a + fa as u32, 4 * b + fb as u32);
                        }
                    }
                }
            }
        }
        let n = points.len();
        let bbox = bounding_box(&points);
        Delaunay3 {
            pad: points.iter().map(|&c| PadPoint::new(c)).collect(),
            pts: points,
            st,
            sc: Scratch::new(t0, 0x5EED ^ n as u64),
            inserted: 4,
            bbox,
            sf: StaticFilter::new(bbox.0, bbox.1),
        }
    }

    /// The points, inserted or not.
    pub fn points(&self) -> &[[f64; 3]] {
        &self.pts
    }

    /// Number of vertices inserted so far.
    pub fn num_vertices(&self) -> usize {
        self.inserted
    }

    /// Work counters: tets removed by cavities, tets created, walk steps, and insertions that a
    /// parallel pass postponed (each point counted once per pass that postponed it).
    pub fn stats(&self) -> [u64; 4] {
        self.sc.stats
    }

    /// Append a point (not yet inserted) and return its index.
    pub fn push_point(&mut self, p: [f64; 3]) -> u32 {
        self.pts.push(p);
        self.pad.push(PadPoint::new(p));
        let (mut lo, mut hi) = self.bbox;
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
        if (lo, hi) != self.bbox {
            self.bbox = (lo, hi);
            self.sf = StaticFilter::new(lo, hi);
        }
        (self.pts.len() - 1) as u32
    }

    /// The live tets, ghosts included, as `(index, vertices)`.
    pub fn tets(&self) -> impl Iterator<Item = (u32, [u32; 4])> + '_ {
        self.st.live().map(move |t| (t, self.st.tet(t)))
    }

    /// The finite tets, positively oriented, in slot order.
    pub fn finite_tets(&self) -> Vec<[u32; 4]> {
        self.finite_tets_with(|v| v)
    }

    /// The finite tets with each vertex renumbered by `map`, in slot order, in one pass.
    pub fn finite_tets_with(&self, map: impl Fn(u32) -> u32) -> Vec<[u32; 4]> {
        // A Delaunay tetrahedralization has about 6.7 tets per vertex; ghosts are few.
        let mut out = Vec::with_capacity(self.st.slots());
        for t in self.st.live() {
            let w = self.st.tet(t);
            if !is_ghost(&w) {
                out.push(w.map(&map));
            }
        }
        out
    }

    #[inline(always)]
    pub(super) fn p(&self, i: u32) -> &[f64; 3] {
        &self.pad[i as usize].c
    }

    /// The serial kernel's view of the whole tetrahedralization and its scratch.
    pub(super) fn whole(&mut self) -> (Whole<'_>, &mut Scratch, &StaticFilter) {
        if self.st.is_dead(self.sc.last) {
            // Flips of the boundary recovery may have deleted it.
            self.sc.last = self.st.live().next().expect("empty store");
        }
        (
            Whole {
                st: &mut self.st,
                pad: &mut self.pad,
            },
            &mut self.sc,
            &self.sf,
        )
    }

    /// Insert point `qi` (an index into [`Delaunay3::points`]).
    pub fn insert(&mut self, qi: u32) -> Inserted {
        let (mut s, sc, sf) = self.whole();
        // The whole tetrahedralization is the serial kernel's: nothing is ever postponed.
        let r = sc
            .insert(&mut s, sf, qi)
            .expect("the serial kernel owns every tet");
        if r == Inserted::New {
            self.inserted += 1;
        }
        r
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The topology stays valid after every single insertion, not only at the end.
    #[test]
    fn sane_after_every_insertion() {
        let mut s = 0u64;
        let mut r = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        let pts: Vec<[f64; 3]> = (0..300).map(|_| [r(), r(), r()]).collect();
        let mut d = Delaunay3::new(pts, [0, 1, 2, 3]);
        for i in 4..300 {
            d.insert(i);
            if let Err(e) = d.sanity_check() {
                panic!(
                    "after {i}: {e}, cavity {} bnd {}",
                    d.sc.cavity.len(),
                    d.sc.bnd.len()
                );
            }
        }
    }
}
