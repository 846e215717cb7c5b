//! Verlet neighbour lists for the proximity force of eq. 2: every pair within the force's range
//! plus a skin, rebuilt only when a bubble has moved far enough to change them.

use super::force::RANGE;
use super::tunables::{DELAUNAY_SKIN, PAR_MIN, SKIN};
use super::Bubbles;
use crate::geometry::kdtree::KdTree;
use rayon::prelude::*;

/// The two largest of two pairs (each largest first), largest first: an exact reduction, the
/// same in any order.
fn top_two(a: (f64, f64), c: (f64, f64)) -> (f64, f64) {
    if a.0 >= c.0 {
        (a.0, a.1.max(c.0))
    } else {
        (c.0, c.1.max(a.0))
    }
}

/// Neighbour lists in CSR form over pairs closer than `RANGE * (r_i + r_j) * (1 + skin)`,
/// rebuilt only when some bubble has moved far enough to change them (a Verlet list).
pub(super) struct Neighbours<const D: usize> {
    start: Vec<u32>,
    list: Vec<u32>,
    anchor: Vec<[f64; D]>,
    anchor_radius: Vec<f64>,
}

/// The caller's Delaunay triangulation of a point set, as flat simplices of `D + 1` indices
/// (packing comes before delaunay in the module chain, so the mesher passes it in), and how
/// the packer uses it: the force acts between its neighbours only, whose lists are rebuilt once
/// two bubbles' moves sum to `skin` radii, and population control inserts a bubble at the
/// centre of every empty circumsphere of radius over `empty_sphere` h.
#[derive(Clone, Copy)]
pub struct Triangulate<'a, const D: usize> {
    /// The triangulation: points in, flat simplices out.
    pub triangulate: &'a (dyn Fn(&[[f64; D]]) -> Vec<u32> + Sync),
    /// [`DELAUNAY_SKIN`] by default.
    pub skin: f64,
    /// [`EMPTY_SPHERE`](super::tunables::EMPTY_SPHERE) by default.
    pub empty_sphere: f64,
}

impl<'a, const D: usize> Triangulate<'a, D> {
    /// The triangulation `f` with the tuned skin and empty-sphere rule.
    pub fn new(f: &'a (dyn Fn(&[[f64; D]]) -> Vec<u32> + Sync)) -> Self {
        Triangulate {
            triangulate: f,
            skin: DELAUNAY_SKIN,
            empty_sphere: super::tunables::EMPTY_SPHERE,
        }
    }
}

impl<const D: usize> Neighbours<D> {
    /// The lists of the bubbles where they are now.
    pub(super) fn build(b: &Bubbles<D>) -> Self {
        let tree = KdTree::new(&b.pos);
        // each bubble finds the partners no larger than itself; the larger one of a pair always
        // reaches the smaller, since RANGE (r_i + r_j) <= 2 RANGE r_i when r_j <= r_i
        let half: Vec<Vec<u32>> = (0..b.len())
            .into_par_iter()
            .with_min_len(PAR_MIN)
            .map(|i| {
                let ri = b.radius[i];
                let mut out = Vec::new();
                tree.within(&b.pos[i], 2.0 * RANGE * ri * (1.0 + SKIN), |j, d2| {
                    let j = j as usize;
                    if j == i {
                        return;
                    }
                    let rj = b.radius[j];
                    let smaller = rj < ri || (rj == ri && j > i);
                    let reach = RANGE * (ri + rj) * (1.0 + SKIN);
                    if smaller && d2 < reach * reach {
                        out.push(j as u32);
                    }
                });
                out
            })
            .collect();
        let n = b.len();
        let mut count = vec![0u32; n + 1];
        for (i, l) in half.iter().enumerate() {
            count[i + 1] += l.len() as u32;
            for &j in l {
                count[j as usize + 1] += 1;
            }
        }
        for i in 0..n {
            count[i + 1] += count[i];
        }
        let mut fill = count.clone();
        let mut list = vec![0u32; count[n] as usize];
        for (i, l) in half.iter().enumerate() {
            for &j in l {
                list[fill[i] as usize] = j;
                fill[i] += 1;
                list[fill[j as usize] as usize] = i as u32;
                fill[j as usize] += 1;
            }
        }
        let mut rows: Vec<&mut [u32]> = Vec::with_capacity(n);
        let mut rest = list.as_mut_slice();
        for i in 0..n {
            let (a, r) = rest.split_at_mut((count[i + 1] - count[i]) as usize);
            rows.push(a);
            rest = r;
        }
        rows.par_iter_mut()
            .with_min_len(PAR_MIN)
            .for_each(|r| r.sort_unstable());
        Neighbours {
            start: count,
            list,
            anchor: b.pos.clone(),
            anchor_radius: b.radius.clone(),
        }
    }

    /// The lists of the edges of the caller's triangulation of the bubbles where they are now,
    /// or of the range rule without one.
    pub(super) fn build_with(b: &Bubbles<D>, tri: Option<&Triangulate<'_, D>>) -> Self {
        let Some(tri) = tri else {
            return Neighbours::build(b);
        };
        let simplices = (tri.triangulate)(&b.pos);
        let n = b.len();
        let mut rows: Vec<Vec<u32>> = vec![Vec::new(); n];
        for s in simplices.chunks_exact(D + 1) {
            for a in 0..=D {
                for c in a + 1..=D {
                    let (i, j) = (s[a] as usize, s[c] as usize);
                    if i < n && j < n && i != j {
                        rows[i].push(j as u32);
                        rows[j].push(i as u32);
                    }
                }
            }
        }
        let mut start = Vec::with_capacity(n + 1);
        let mut list = Vec::new();
        start.push(0u32);
        for mut r in rows {
            r.sort_unstable();
            r.dedup();
            list.extend_from_slice(&r);
            start.push(list.len() as u32);
        }
        Neighbours {
            start,
            list,
            anchor: b.pos.clone(),
            anchor_radius: b.radius.clone(),
        }
    }

    /// The neighbours of bubble `i`, in increasing order.
    pub(super) fn of(&self, i: usize) -> &[u32] {
        &self.list[self.start[i] as usize..self.start[i + 1] as usize]
    }

    /// Rebuilds the lists when some bubble has moved so far since the last build that a pair
    /// within the force's range might be missing; true when it did. Lists from the caller's
    /// triangulation are rebuilt once two bubbles' moves sum to more than [`DELAUNAY_SKIN`]
    /// times their radii (`tri.skin`), as a Delaunay neighbourhood changes with any move and
    /// the skin only bounds how stale it may be.
    pub(super) fn refresh_with(
        &mut self,
        b: &Bubbles<D>,
        tri: Option<&Triangulate<'_, D>>,
    ) -> bool {
        let s = match tri {
            None => self.stale(b),
            Some(t) => self.moved_beyond(b, t.skin),
        };
        if s {
            *self = Neighbours::build_with(b, tri);
        }
        s
    }

    /// True when the two largest moves since the build, less `skin` times each bubble's
    /// radius, sum to more than 0.
    fn moved_beyond(&self, b: &Bubbles<D>, skin: f64) -> bool {
        let (e1, e2) = (0..b.len())
            .into_par_iter()
            .with_min_len(PAR_MIN)
            .map(|i| {
                let moved = crate::geometry::dist2(b.pos[i], self.anchor[i]).sqrt();
                (moved - skin * self.anchor_radius[i], f64::NEG_INFINITY)
            })
            .reduce(|| (f64::NEG_INFINITY, f64::NEG_INFINITY), top_two);
        e1 + e2 > 0.0
    }

    /// A pair left out was farther than RANGE (r_i + r_j)(1 + SKIN) at the build; it can come
    /// within the force's range RANGE (r_i' + r_j') only when the two moves plus RANGE times
    /// the two radii's growth, a_i + a_j, use up the skin RANGE SKIN (r_i + r_j). With
    /// e_i = a_i - RANGE SKIN r_i that is e_i + e_j > 0, so the lists are complete while the
    /// two largest e sum to at most 0: one fast bubble may use more than its share while all
    /// others keep within theirs. Radii change as bubbles move through a graded field, and a
    /// test on the move alone would rely on the grading to keep the lists complete. The old
    /// rule (every a_i under half its share) rebuilt graded_1e5 18 times in 90 steps, a third
    /// of the relaxation's time; this one 7 times.
    fn stale(&self, b: &Bubbles<D>) -> bool {
        let (e1, e2) = (0..b.len())
            .into_par_iter()
            .with_min_len(PAR_MIN)
            .map(|i| {
                let moved = crate::geometry::dist2(b.pos[i], self.anchor[i]).sqrt();
                let r0 = self.anchor_radius[i];
                let grown = (b.radius[i] - r0).max(0.0);
                (moved + RANGE * grown - SKIN * RANGE * r0, f64::NEG_INFINITY)
            })
            .reduce(|| (f64::NEG_INFINITY, f64::NEG_INFINITY), top_two);
        e1 + e2 > 0.0
    }
}

#[cfg(test)]
mod tests {
    use super::top_two;

    #[test]
    fn top_two_is_the_two_largest_in_any_order() {
        let v = [0.5, -2.0, 3.0, 3.0, 1.0, -7.0];
        let none = (f64::NEG_INFINITY, f64::NEG_INFINITY);
        let fwd = v
            .iter()
            .fold(none, |a, &x| top_two(a, (x, f64::NEG_INFINITY)));
        let back = v
            .iter()
            .rev()
            .fold(none, |a, &x| top_two(a, (x, f64::NEG_INFINITY)));
        assert_eq!(fwd, (3.0, 3.0));
        assert_eq!(back, fwd);
        let split = top_two(top_two((1.0, 0.5), (3.0, -2.0)), (3.0, -7.0));
        assert_eq!(split, (3.0, 3.0));
    }
}
