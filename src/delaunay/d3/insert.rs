//! The kernel: Bowyer-Watson insertion (Bowyer 1981, Watson 1981) on a [`TetStore`], laid out
//! after HXT (Marot, Pellerin and Remacle 2019) and geogram's `Delaunay3d`: locate by a
//! remembering stochastic walk from the last created tet, grow the cavity by a depth-first
//! search over neighbours with the perturbed in-sphere test, and star the cavity boundary from
//! the new point, gluing the new tets to each other through a small hash table on edges.

use super::predicates::{
    insphere_perturbed, insphere_s, insphere_sos, orient, orient_det, orient_s, StaticFilter,
};
use super::sort::SplitMix;
use super::tet_store::{TetStore, FACE, INF};

/// Steps of the steepest walk before it turns stochastic (see [`Delaunay3::locate`]).
const WALK_STEPS: u32 = 1 << 16;

/// Search flags of a tet: in the cavity, or tested and kept (see [`TetStore`]).
const IN: u8 = 1;
const OUT: u8 = 2;

/// What an insertion did.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Inserted {
    /// The point became a vertex.
    New,
    /// The point equals vertex `.0` exactly and was not inserted.
    Duplicate(u32),
}

#[derive(Clone, Copy)]
struct BoundaryFace {
    w: [u32; 4],
    f: u8,
    adj: u32,
}

/// Open-addressing table from an (unordered) edge to the encoded face that waits for its mate.
/// Entries carry the insertion's stamp, so the table is never cleared.
#[derive(Default)]
struct EdgeTable {
    slots: Vec<EdgeSlot>,
    stamp: u32,
}

#[derive(Clone, Copy, Default)]
struct EdgeSlot {
    key: u64,
    val: u32,
    stamp: u32,
}

impl EdgeTable {
    fn reset(&mut self, entries: usize) {
        let cap = (4 * entries).next_power_of_two().max(64);
        if self.slots.len() < cap {
            self.slots = vec![EdgeSlot::default(); cap];
            self.stamp = 0;
        }
        self.stamp = self.stamp.wrapping_add(1);
        if self.stamp == 0 {
            self.slots.iter_mut().for_each(|s| s.stamp = 0);
            self.stamp = 1;
        }
    }

    /// Returns the waiting face of `key`, or stores `val` as waiting.
    #[inline(always)]
    fn mate(&mut self, key: u64, val: u32) -> Option<u32> {
        let mask = self.slots.len() - 1;
        let mut h = (key.wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 40) as usize & mask;
        loop {
            let s = &mut self.slots[h];
            if s.stamp != self.stamp {
                *s = EdgeSlot {
                    key,
                    val,
                    stamp: self.stamp,
                };
                return None;
            }
            if s.key == key {
                // Each edge of a cavity boundary is shared by exactly two faces: spend the slot.
                s.key = u64::MAX;
                return Some(s.val);
            }
            h = (h + 1) & mask;
        }
    }
}

/// An incremental Delaunay tetrahedralization of points given once, inserted in any order.
///
/// Vertex indices are indices into [`Delaunay3::points`]; the symbolic perturbation ranks
/// points by these indices, so the result is a function of the point list alone.
pub struct Delaunay3 {
    pts: Vec<[f64; 3]>,
    /// The same points padded to 32 bytes, so that a point never straddles two cache lines:
    /// the predicates read these. The fourth lane is scratch (the local vertex numbers of
    /// [`Self::glue_dense`], as bits), never read by a predicate.
    pad: Vec<[f64; 4]>,
    /// The tets, ghost tets included.
    pub(crate) st: TetStore,
    last: u32,
    cavity: Vec<u32>,
    bnd: Vec<BoundaryFace>,
    table: EdgeTable,
    /// The dense map of directed boundary edges `32 * a + b` (local numbers) to the new face
    /// across them.
    emap: Box<[u32; 1024]>,
    rng: SplitMix,
    inserted: usize,
    /// Bounding box of the points and the static filter it gives.
    bbox: ([f64; 3], [f64; 3]),
    sf: StaticFilter,
    /// Work counters: cavity tets, boundary faces, walk steps (for profiling and reports).
    pub stats: [u64; 3],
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
        let mut st = TetStore::with_capacity(7 * points.len() + 64);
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
            pad: points.iter().map(|p| [p[0], p[1], p[2], 0.0]).collect(),
            pts: points,
            st,
            last: t0,
            cavity: Vec::new(),
            bnd: Vec::new(),
            table: EdgeTable::default(),
            emap: Box::new([0; 1024]),
            rng: SplitMix(0x5EED ^ n as u64),
            inserted: 4,
            bbox,
            sf: StaticFilter::new(bbox.0, bbox.1),
            stats: [0; 3],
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

    /// Append a point (not yet inserted) and return its index.
    pub fn push_point(&mut self, p: [f64; 3]) -> u32 {
        self.pts.push(p);
        self.pad.push([p[0], p[1], p[2], 0.0]);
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
            if w[0].max(w[1]).max(w[2]).max(w[3]) != INF {
                out.push(w.map(&map));
            }
        }
        out
    }

    #[inline(always)]
    fn p(&self, i: u32) -> &[f64; 3] {
        self.pad[i as usize].first_chunk::<3>().unwrap()
    }

    /// Walk from the last tet towards `q`: a finite tet containing it (possibly on its
    /// boundary), or a ghost tet whose hull face `q` sees strictly.
    ///
    /// Each step computes the four face orientations at once and leaves through the face `q`
    /// is farthest beyond (the most negative volume), as HXT's walk prefers: fewer steps than
    /// a random separating face, and no branch per face. The sign of every step is certain
    /// (static filter, else exact). Any separating face ends the walk in a Delaunay
    /// tetrahedralization (Edelsbrunner's acyclicity); after many steps the walk still turns
    /// stochastic, a guard for non-Delaunay states.
    fn locate(&mut self, q: &[f64; 3]) -> u32 {
        let mut t = self.last;
        if self.st.is_dead(t) {
            t = self.st.live().next().expect("empty store");
        }
        if let Some(k) = self.st.inf_pos(t) {
            t = self.st.adj(t, k) >> 2;
        }
        let mut prev = u32::MAX;
        let bound = self.sf.orient;
        for _ in 0..WALK_STEPS {
            let w = self.st.tet(t);
            let adjs = self.st.adjs(t);
            let p = [self.p(w[0]), self.p(w[1]), self.p(w[2]), self.p(w[3])];
            let mut best = 4usize;
            let mut best_d = -bound;
            let mut unsure = false;
            for f in 0..4 {
                let mut c = p;
                c[f] = q;
                let d = orient_det(c[0], c[1], c[2], c[3]);
                let d = if adjs[f] >> 2 == prev {
                    f64::INFINITY
                } else {
                    d
                };
                if d < best_d {
                    best_d = d;
                    best = f;
                }
                unsure |= d.abs() <= bound;
            }
            if best == 4 {
                if !unsure {
                    return t;
                }
                best = (0..4)
                    .find(|&f| {
                        let mut c = p;
                        c[f] = q;
                        adjs[f] >> 2 != prev && orient(c[0], c[1], c[2], c[3]) < 0
                    })
                    .unwrap_or(4);
                if best == 4 {
                    return t;
                }
            }
            prev = t;
            t = adjs[best] >> 2;
            self.stats[2] += 1;
            if self.st.inf_pos(t).is_some() {
                return t;
            }
        }
        self.walk_stochastic(t, prev, q)
    }

    /// The remembering stochastic walk (random order of the faces, first separating face).
    #[cold]
    #[inline(never)]
    fn walk_stochastic(&mut self, mut t: u32, mut prev: u32, q: &[f64; 3]) -> u32 {
        'walk: loop {
            let w = self.st.tet(t);
            let r = (self.rng.next_u64() >> 40) as usize;
            for k in 0..4 {
                let f = (r + k) & 3;
                let nb = self.st.adj(t, f) >> 2;
                if nb == prev {
                    continue;
                }
                let mut c = [self.p(w[0]), self.p(w[1]), self.p(w[2]), self.p(w[3])];
                c[f] = q;
                if orient_s(c[0], c[1], c[2], c[3], &self.sf) < 0 {
                    prev = t;
                    t = nb;
                    self.stats[2] += 1;
                    if self.st.inf_pos(t).is_some() {
                        return t;
                    }
                    continue 'walk;
                }
            }
            return t;
        }
    }

    /// Is vertex `qi` in conflict with tet `t` (inside its perturbed circumsphere)?
    ///
    /// A ghost tet conflicts when `q` sees its hull face strictly; when `q` is on the plane of
    /// that face, exactly when the finite tet behind the face conflicts (geogram's rule: the
    /// limit of the circumsphere as its centre goes to infinity).
    /// `w` are the vertices of `t`, loaded by the caller.
    #[inline(always)]
    fn conflict_w(&self, w: &[u32; 4], t: u32, qi: u32, q: &[f64; 3]) -> bool {
        let w = *w;
        if w[0].max(w[1]).max(w[2]).max(w[3]) != INF {
            let p = [self.p(w[0]), self.p(w[1]), self.p(w[2]), self.p(w[3])];
            let s = insphere_s(p[0], p[1], p[2], p[3], q, &self.sf);
            if s != 0 {
                return s > 0;
            }
            return insphere_perturbed([p[0], p[1], p[2], p[3], q], [w[0], w[1], w[2], w[3], qi]);
        }
        self.conflict_ghost(w, t, qi, q)
    }

    #[cold]
    #[inline(never)]
    fn conflict_ghost(&self, w: [u32; 4], t: u32, qi: u32, q: &[f64; 3]) -> bool {
        let k = w.iter().position(|&v| v == INF).unwrap_or(3);
        let mut c = [q; 4];
        for i in 0..4 {
            if i != k {
                c[i] = self.p(w[i]);
            }
        }
        match orient(c[0], c[1], c[2], c[3]) {
            1 => true,
            -1 => false,
            _ => {
                let t2 = self.st.adj(t, k) >> 2;
                let u = self.st.tet(t2);
                insphere_sos(
                    [self.p(u[0]), self.p(u[1]), self.p(u[2]), self.p(u[3]), q],
                    [u[0], u[1], u[2], u[3], qi],
                )
            }
        }
    }

    /// Insert point `qi` (an index into [`Delaunay3::points`]).
    pub fn insert(&mut self, qi: u32) -> Inserted {
        // Read the padded copies only: their cache lines are the ones the walk warms.
        let q = *self.p(qi);
        let t0 = self.locate(&q);
        if self.st.inf_pos(t0).is_none() {
            for &v in &self.st.tet(t0) {
                if *self.p(v) == q {
                    return Inserted::Duplicate(v);
                }
            }
        }
        self.grow(t0, qi, &q);
        self.fill();
        self.inserted += 1;
        Inserted::New
    }

    /// Grow the cavity of `q` from `t0`, listing its tets and its boundary faces.
    fn grow(&mut self, t0: u32, qi: u32, q: &[f64; 3]) {
        self.cavity.clear();
        self.bnd.clear();
        self.st.flag_in(t0);
        self.cavity.push(t0);
        // The cavity list is its own queue: a breadth-first search over neighbours.
        let mut head = 0;
        while head < self.cavity.len() {
            let t = self.cavity[head];
            head += 1;
            let wt = self.st.tet(t);
            let adjs = self.st.adjs(t);
            // Load the four neighbours together: their cache misses then overlap.
            let ws = [
                self.st.tet_flags(adjs[0] >> 2),
                self.st.tet_flags(adjs[1] >> 2),
                self.st.tet_flags(adjs[2] >> 2),
                self.st.tet_flags(adjs[3] >> 2),
            ];
            for f in 0..4 {
                let adj = adjs[f];
                let nt = adj >> 2;
                // The four neighbours are distinct tets, so the flags loaded above are current.
                let m = ws[f].1;
                if m & IN != 0 {
                    continue;
                }
                if m & OUT == 0 {
                    if self.conflict_w(&ws[f].0, nt, qi, q) {
                        self.st.flag_in(nt);
                        self.cavity.push(nt);
                        continue;
                    }
                    self.st.flag_out(nt);
                }
                let mut w = wt;
                w[f] = qi;
                self.bnd.push(BoundaryFace { w, f: f as u8, adj });
            }
        }
    }

    /// Star the cavity boundary from the new point: new tets in the old slots first.
    fn fill(&mut self) {
        let nb = self.bnd.len();
        self.stats[0] += self.cavity.len() as u64;
        self.stats[1] += nb as u64;
        let mut first_finite = u32::MAX;
        // A boundary of nb triangles has nb / 2 + 2 vertices; up to 31 of them (INF is number
        // 0) fit the 32 x 32 dense map, the common case by far.
        let dense = nb <= 58;
        if !dense {
            self.table.reset(3 * nb / 2);
        }
        for i in 0..nb {
            let BoundaryFace { w, f, adj } = self.bnd[i];
            let t = if i < self.cavity.len() {
                let t = self.cavity[i];
                self.st.set(t, w);
                t
            } else {
                self.st.alloc(w)
            };
            if first_finite == u32::MAX && w[0].max(w[1]).max(w[2]).max(w[3]) != INF {
                first_finite = t;
            }
            let f = f as usize;
            self.st.link(4 * t + f as u32, adj);
            // The boundary entry now names the new tet (its face f is the outer one).
            self.bnd[i].adj = 4 * t + f as u32;
            if !dense {
                for &(k, a, b) in &INNER[f] {
                    // The face opposite slot k holds q and the edge of slots a and b.
                    let (x, y) = (w[a as usize], w[b as usize]);
                    let key = (u64::from(x.min(y)) << 32) | u64::from(x.max(y));
                    let e = 4 * t + u32::from(k);
                    if let Some(m) = self.table.mate(key, e) {
                        self.st.link(e, m);
                    }
                }
            }
        }
        if dense {
            self.glue_dense();
        }
        // A cavity may hold more tets than it has boundary faces (3D tet counts are not fixed
        // by the vertex count): the slots left over go to the free list.
        for i in nb..self.cavity.len() {
            self.st.kill(self.cavity[i]);
        }
        // Reused and killed cavity slots lost their flags when rewritten; the outside tets keep
        // theirs until here.
        for i in 0..nb {
            let e = self.bnd[i].adj;
            self.st.unflag(self.st.mate(e) >> 2);
        }
        self.last = if first_finite != u32::MAX {
            first_finite
        } else {
            self.cavity[0]
        };
    }

    /// Glue the new tets of a small cavity to each other (HXT's `computeAdjacenciesFast`): the
    /// boundary vertices get local numbers, and every inner face, seen from its tet as the
    /// directed edge that follows the new point in the face's outward order, finds its mate
    /// under the reversed edge. Orientation is consistent over all tets, ghosts included, so
    /// each face is found exactly once; no hashing, no probing.
    fn glue_dense(&mut self) {
        // The local numbers live in the padding lane of each point, whose cache line the
        // in-sphere tests have just loaded (a separate array costs a miss per vertex); they
        // carry the insertion count above the low byte, so stale ones need no clearing.
        let pad = &mut self.pad;
        let stamp = (self.inserted as u64 + 1) << 8;
        let map = &mut *self.emap;
        // Local number 0 is INF; a boundary sphere of nb <= 58 triangles has at most 31 other
        // vertices.
        let mut next = stamp | 1;
        let mut local = |v: u32| -> usize {
            match pad.get_mut(v as usize) {
                None => 0,
                Some(p) => {
                    let b = p[3].to_bits();
                    if b & !0xFF == stamp {
                        (b & 0xFF) as usize
                    } else {
                        p[3] = f64::from_bits(next);
                        next += 1;
                        (next - 1 - stamp) as usize
                    }
                }
            }
        };
        for b in &mut self.bnd {
            let f = (b.adj & 3) as usize;
            let t4 = b.adj & !3;
            let d = &DIRECTED[f];
            let mut l = [0usize; 4];
            for &(_, x, _) in d {
                l[x as usize] = local(b.w[x as usize]);
            }
            for &(k, x, y) in d {
                let (lx, ly) = (l[x as usize], l[y as usize]);
                map[(lx * 32 + ly) & 1023] = t4 | u32::from(k);
            }
            // Keep the local numbers for the second pass in the (now unused) vertex slot f.
            b.w[f] = (l[0] | l[1] << 8 | l[2] << 16 | l[3] << 24) as u32;
        }
        for b in &self.bnd {
            let f = (b.adj & 3) as usize;
            let t4 = b.adj & !3;
            let d = &DIRECTED[f];
            let c = b.w[f] as usize;
            let l = [c & 0xFF, (c >> 8) & 0xFF, (c >> 16) & 0xFF, c >> 24];
            for &(k, x, y) in d {
                let (lx, ly) = (l[x as usize], l[y as usize]);
                self.st
                    .set_mate(t4 | u32::from(k), map[(ly * 32 + lx) & 1023]);
            }
        }
    }

    /// Checks every topological identity: neighbour symmetry and shared vertex sets, positive
    /// orientation of finite tets, one vertex at infinity per ghost, a convex hull, and Euler's
    /// formula V - E + F - T = 1 for the finite complex (a ball).
    pub fn sanity_check(&self) -> Result<(), String> {
        let st = &self.st;
        let mut used = vec![false; self.pts.len()];
        let mut edges = Vec::new();
        let mut faces = Vec::new();
        let mut nt = 0usize;
        for t in st.live() {
            let w = st.tet(t);
            for f in 0..4 {
                let a = st.adj(t, f);
                if (a >> 2) as usize >= st.slots() || st.is_dead(a >> 2) {
                    return Err(format!("tet {t} face {f}: neighbour {a} invalid"));
                }
                if st.mate(a) != 4 * t + f as u32 {
                    return Err(format!("tet {t} face {f}: neighbour not symmetric"));
                }
                if face_key(&w, f) != face_key(&st.tet(a >> 2), (a & 3) as usize) {
                    return Err(format!("tet {t} face {f}: shared face differs"));
                }
            }
            let infs = w.iter().filter(|&&v| v == INF).count();
            match infs {
                0 => {
                    if orient(self.p(w[0]), self.p(w[1]), self.p(w[2]), self.p(w[3])) <= 0 {
                        return Err(format!("tet {t} {w:?} not positive"));
                    }
                    nt += 1;
                    for &v in &w {
                        used[v as usize] = true;
                    }
                    for i in 0..4 {
                        for j in i + 1..4 {
                            edges.push((w[i].min(w[j]), w[i].max(w[j])));
                        }
                        faces.push(face_key(&w, i));
                    }
                }
                1 => {
                    // Hull convexity: across each hull edge, the other ghost's finite vertex
                    // must not see this ghost's hull face.
                    let k = st.inf_pos(t).unwrap();
                    for f in 0..4 {
                        if f == k {
                            continue;
                        }
                        let a = st.adj(t, f);
                        let u = st.tet(a >> 2);
                        let d = u[(a & 3) as usize];
                        let mut c = [self.p(d); 4];
                        for i in 0..4 {
                            if i != k {
                                c[i] = self.p(w[i]);
                            }
                        }
                        if orient(c[0], c[1], c[2], c[3]) > 0 {
                            return Err(format!("hull not convex at ghost {t}"));
                        }
                    }
                }
                _ => return Err(format!("tet {t} has {infs} infinite vertices")),
            }
        }
        edges.sort_unstable();
        edges.dedup();
        faces.sort_unstable();
        faces.dedup();
        let nv = used.iter().filter(|&&u| u).count();
        let euler = nv as i64 - edges.len() as i64 + faces.len() as i64 - nt as i64;
        if euler != 1 {
            return Err(format!(
                "Euler V-E+F-T = {nv}-{}+{}-{nt} = {euler}, not 1",
                edges.len(),
                faces.len()
            ));
        }
        if nv != self.inserted {
            return Err(format!("{nv} vertices used, {} inserted", self.inserted));
        }
        Ok(())
    }

    /// The exact, perturbed empty-sphere check: for every finite tet and every finite neighbour,
    /// the opposite vertex is not inside the perturbed circumsphere. This local condition is
    /// equivalent to the Delaunay property (Delaunay's lemma). Returns the first failure.
    pub fn check_delaunay(&self) -> Result<(), String> {
        for t in self.st.live() {
            let w = self.st.tet(t);
            if w.contains(&INF) {
                continue;
            }
            for f in 0..4 {
                let a = self.st.adj(t, f);
                let u = self.st.tet(a >> 2);
                let d = u[(a & 3) as usize];
                if d == INF {
                    continue;
                }
                let p = [
                    self.p(w[0]),
                    self.p(w[1]),
                    self.p(w[2]),
                    self.p(w[3]),
                    self.p(d),
                ];
                if insphere_sos(p, [w[0], w[1], w[2], w[3], d]) {
                    return Err(format!("vertex {d} inside the sphere of tet {t} {w:?}"));
                }
            }
        }
        Ok(())
    }
}

fn bounding_box(points: &[[f64; 3]]) -> ([f64; 3], [f64; 3]) {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in points {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    (lo, hi)
}

/// For a new tet whose slot `f` holds the new point: its three other faces, as (slot k of the
/// face, the two slots other than f and k), the edge that identifies the face on the cavity
/// boundary.
const INNER: [[(u8, u8, u8); 3]; 4] = [
    [(1, 2, 3), (2, 1, 3), (3, 1, 2)],
    [(0, 2, 3), (2, 0, 3), (3, 0, 2)],
    [(0, 1, 3), (1, 0, 3), (3, 0, 1)],
    [(0, 1, 2), (1, 0, 2), (2, 0, 1)],
];

/// For a new tet whose slot `f` holds the new point: its three other faces, as (slot k of the
/// face, slots x and y) where (new point, x, y) is face k in its outward order of [`FACE`]. The
/// tet across that face sees the same edge as (y, x).
const DIRECTED: [[(u8, u8, u8); 3]; 4] = directed();

const fn directed() -> [[(u8, u8, u8); 3]; 4] {
    let mut out = [[(0u8, 0u8, 0u8); 3]; 4];
    let mut f = 0;
    while f < 4 {
        let mut n = 0;
        let mut k = 0;
        while k < 4 {
            if k != f {
                let face = FACE[k];
                let mut i = 0;
                while face[i] != f {
                    i += 1;
                }
                out[f][n] = (k as u8, face[(i + 1) % 3] as u8, face[(i + 2) % 3] as u8);
                n += 1;
            }
            k += 1;
        }
        f += 1;
    }
    out
}

/// The sorted vertex triple of face `f` of `w`.
#[inline]
pub(crate) fn face_key(w: &[u32; 4], f: usize) -> [u32; 3] {
    let mut k = [w[FACE[f][0]], w[FACE[f][1]], w[FACE[f][2]]];
    k.sort_unstable();
    k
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
                    d.cavity.len(),
                    d.bnd.len()
                );
            }
        }
    }
}
