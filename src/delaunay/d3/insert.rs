//! The kernel: Bowyer-Watson insertion (Bowyer 1981, Watson 1981) on a [`TetStore`], laid out
//! after HXT (Marot, Pellerin and Remacle 2019) and geogram's `Delaunay3d`: locate by a
//! remembering stochastic walk from the last created tet, grow the cavity by a depth-first
//! search over neighbours with the perturbed in-sphere test, and star the cavity boundary from
//! the new point, gluing the new tets to each other through a small hash table on edges.

use super::predicates::{
    insphere_perturbed, insphere_s, insphere_sos, insphere_sos_reference, orient, orient_det,
    orient_s, StaticFilter,
};
use super::sort::SplitMix;
use super::tet_store::{TetStore, FACE, INF};
use std::sync::atomic::{AtomicU32, Ordering::Relaxed};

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

/// A point padded to 32 bytes, so that it never straddles two cache lines: the predicates read
/// these. `mark` is the scratch of [`Scratch::glue_dense`] (local vertex numbers, stamped by the
/// insertion), and `region` the owner of the vertex in a parallel round; both live in the cache
/// line that the in-sphere tests have just loaded, where a separate array would cost a miss.
#[derive(Debug)]
#[repr(C, align(32))]
pub(crate) struct PadPoint {
    pub(crate) c: [f64; 3],
    pub(crate) mark: AtomicU32,
    pub(crate) region: AtomicU32,
}

impl PadPoint {
    fn new(c: [f64; 3]) -> Self {
        PadPoint {
            c,
            mark: AtomicU32::new(0),
            region: AtomicU32::new(0),
        }
    }
}

/// What an insertion reads and writes of the tetrahedralization: all of it ([`Whole`], the
/// serial kernel), or the share of one region of a parallel round (`super::parallel`).
pub(crate) trait Access {
    /// Are all finite vertices of `w` this inserter's? Always, in the serial kernel; the walk
    /// and the cavity of a region stay in the tets this holds for.
    fn mine(&self, w: &[u32; 4]) -> bool;
    /// What the walk may do with a tet whose vertex words read `w`. The serial kernel owns
    /// them all; a region's walk also crosses the tets it shares with others, but stops at the
    /// tets of another region (see `super::parallel`).
    fn walk_class(&self, w: &[u32; 4]) -> Walk;
    /// Room for `extra` more tets.
    fn room(&self, extra: usize) -> bool;
    /// The tets and the points, to read.
    fn store(&self) -> &TetStore;
    fn pads(&self) -> &[PadPoint];
    /// Set the scratch word of finite vertex `v`.
    fn set_mark(&mut self, v: u32, m: u32);
    fn flag_in(&mut self, t: u32);
    fn flag_out(&mut self, t: u32);
    fn unflag(&mut self, t: u32);
    fn set(&mut self, t: u32, w: [u32; 4]);
    fn set_mate(&mut self, e: u32, to: u32);
    fn alloc(&mut self, w: [u32; 4]) -> u32;
    fn kill(&mut self, t: u32);

    #[inline(always)]
    fn p(&self, v: u32) -> &[f64; 3] {
        &self.pads()[v as usize].c
    }
    /// The scratch word of finite vertex `v`.
    #[inline(always)]
    fn mark(&self, v: u32) -> u32 {
        self.pads()[v as usize].mark.load(Relaxed)
    }
    #[inline(always)]
    fn tet_flags(&self, t: u32) -> ([u32; 4], u8) {
        self.store().tet_flags(t)
    }
    #[inline(always)]
    fn adjs(&self, t: u32) -> [u32; 4] {
        self.store().adjs(t)
    }
    #[inline(always)]
    fn mate(&self, e: u32) -> u32 {
        self.store().mate(e)
    }
    #[inline(always)]
    fn tet(&self, t: u32) -> [u32; 4] {
        self.tet_flags(t).0
    }

    #[inline(always)]
    fn link(&mut self, a: u32, b: u32) {
        self.set_mate(a, b);
        self.set_mate(b, a);
    }
}

/// The whole tetrahedralization, for the serial kernel.
pub(crate) struct Whole<'a> {
    pub(crate) st: &'a mut TetStore,
    pub(crate) pad: &'a mut [PadPoint],
}

impl Access for Whole<'_> {
    #[inline(always)]
    fn mine(&self, _: &[u32; 4]) -> bool {
        true
    }
    #[inline(always)]
    fn walk_class(&self, _: &[u32; 4]) -> Walk {
        Walk::Mine
    }
    #[inline(always)]
    fn room(&self, _: usize) -> bool {
        true
    }
    #[inline(always)]
    fn store(&self) -> &TetStore {
        self.st
    }
    #[inline(always)]
    fn pads(&self) -> &[PadPoint] {
        self.pad
    }
    #[inline(always)]
    fn set_mark(&mut self, v: u32, m: u32) {
        *self.pad[v as usize].mark.get_mut() = m;
    }
    #[inline(always)]
    fn flag_in(&mut self, t: u32) {
        self.st.flag_in(t)
    }
    #[inline(always)]
    fn flag_out(&mut self, t: u32) {
        self.st.flag_out(t)
    }
    #[inline(always)]
    fn unflag(&mut self, t: u32) {
        self.st.unflag(t)
    }
    #[inline(always)]
    fn set(&mut self, t: u32, w: [u32; 4]) {
        self.st.set(t, w)
    }
    #[inline(always)]
    fn set_mate(&mut self, e: u32, to: u32) {
        self.st.set_mate(e, to)
    }
    #[inline(always)]
    fn alloc(&mut self, w: [u32; 4]) -> u32 {
        self.st.alloc(w)
    }
    #[inline(always)]
    fn kill(&mut self, t: u32) {
        self.st.kill(t)
    }
}

/// A tet as the walk sees it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Walk {
    /// The inserter's own tet.
    Mine,
    /// A tet that no insertion can change now: pass through.
    Shared,
    /// Another inserter's tet: stop.
    Stop,
}

/// An insertion that a region of a parallel round leaves to the serial pass: its walk or its
/// cavity reached a tet that is not the region's, or the region ran out of tet slots.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Postponed;

/// Insertions below this point index may glue through [`Scratch::glue_dense`], whose stamp is
/// the index plus one in 27 bits above the 5 bits of a local vertex number.
const DENSE_STAMPS: u32 = (1 << 27) - 1;

#[inline(always)]
fn is_ghost(w: &[u32; 4]) -> bool {
    w[0].max(w[1]).max(w[2]).max(w[3]) == INF
}

/// The working state of one inserter (the serial kernel, or one region of a parallel round):
/// where its walks start, and the buffers of a cavity.
pub(crate) struct Scratch {
    pub(crate) last: u32,
    cavity: Vec<u32>,
    bnd: Vec<BoundaryFace>,
    table: EdgeTable,
    /// The dense map of directed boundary edges `32 * a + b` (local numbers) to the new face
    /// across them.
    emap: Box<[u32; 1024]>,
    rng: SplitMix,
    /// Work counters: cavity tets, boundary faces, walk steps, insertions postponed.
    pub(crate) stats: [u64; 4],
}

impl Scratch {
    pub(crate) fn new(last: u32, seed: u64) -> Self {
        Scratch {
            last,
            cavity: Vec::new(),
            bnd: Vec::new(),
            table: EdgeTable::default(),
            emap: Box::new([0; 1024]),
            rng: SplitMix(seed),
            stats: [0; 4],
        }
    }

    /// Insert point `qi`, walking from `self.last` (a live tet).
    pub(crate) fn insert<S: Access>(
        &mut self,
        s: &mut S,
        sf: &StaticFilter,
        qi: u32,
    ) -> Result<Inserted, Postponed> {
        let q = *s.p(qi);
        let t0 = self.locate(s, sf, &q).ok_or(Postponed)?;
        let w = s.tet(t0);
        if !s.mine(&w) {
            return Err(Postponed);
        }
        if !is_ghost(&w) {
            for v in w {
                if *s.p(v) == q {
                    return Ok(Inserted::Duplicate(v));
                }
            }
        }
        if !self.grow(s, sf, t0, qi, &q)
            || !s.room(self.bnd.len().saturating_sub(self.cavity.len()))
        {
            self.abort(s);
            return Err(Postponed);
        }
        self.fill(s, qi);
        Ok(Inserted::New)
    }

    /// Walk from the last tet towards `q`: a finite tet containing it (possibly on its
    /// boundary), or a ghost tet whose hull face `q` sees strictly. `None` if the walk meets a
    /// tet of [`Walk::Stop`]; the next walk then starts from the last own tet of this one.
    ///
    /// Each step computes the four face orientations at once and leaves through the face `q`
    /// is farthest beyond (the most negative volume), as HXT's walk prefers: fewer steps than
    /// a random separating face, and no branch per face. The sign of every step is certain
    /// (static filter, else exact). Any separating face ends the walk in a Delaunay
    /// tetrahedralization (Edelsbrunner's acyclicity); after many steps the walk still turns
    /// stochastic, a guard for non-Delaunay states.
    pub(crate) fn locate<S: Access>(
        &mut self,
        s: &S,
        sf: &StaticFilter,
        q: &[f64; 3],
    ) -> Option<u32> {
        let mut t = self.last;
        let mut w = s.tet(t);
        if let Some(k) = w.iter().position(|&v| v == INF) {
            if !s.mine(&w) {
                return None;
            }
            t = s.adjs(t)[k] >> 2;
            w = s.tet(t);
        }
        let mut prev = u32::MAX;
        let bound = sf.orient;
        let mut own = self.last;
        for _ in 0..WALK_STEPS {
            // Before any coordinate is read: another region's tet may read as garbage.
            if !self.may_enter(s, &w, t, &mut own) {
                return None;
            }
            let adjs = s.adjs(t);
            let p = [s.p(w[0]), s.p(w[1]), s.p(w[2]), s.p(w[3])];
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
                    return Some(t);
                }
                best = (0..4)
                    .find(|&f| {
                        let mut c = p;
                        c[f] = q;
                        adjs[f] >> 2 != prev && orient(c[0], c[1], c[2], c[3]) < 0
                    })
                    .unwrap_or(4);
                if best == 4 {
                    return Some(t);
                }
            }
            prev = t;
            t = adjs[best] >> 2;
            self.stats[2] += 1;
            w = s.tet(t);
            if is_ghost(&w) {
                return self.may_enter(s, &w, t, &mut own).then_some(t);
            }
        }
        self.walk_stochastic(s, sf, t, prev, q, own)
    }

    /// May the walk enter tet `t` (vertex words `w`)? If not, the next walk starts from `own`,
    /// the last own tet of this one, which entering an own tet updates.
    #[inline(always)]
    fn may_enter<S: Access>(&mut self, s: &S, w: &[u32; 4], t: u32, own: &mut u32) -> bool {
        match s.walk_class(w) {
            Walk::Mine => *own = t,
            Walk::Shared => {}
            Walk::Stop => {
                self.last = *own;
                return false;
            }
        }
        true
    }

    /// The remembering stochastic walk (random order of the faces, first separating face).
    #[cold]
    #[inline(never)]
    fn walk_stochastic<S: Access>(
        &mut self,
        s: &S,
        sf: &StaticFilter,
        mut t: u32,
        mut prev: u32,
        q: &[f64; 3],
        mut own: u32,
    ) -> Option<u32> {
        'walk: loop {
            let w = s.tet(t);
            if !self.may_enter(s, &w, t, &mut own) {
                return None;
            }
            let adjs = s.adjs(t);
            let r = (self.rng.next_u64() >> 40) as usize;
            for k in 0..4 {
                let f = (r + k) & 3;
                let nb = adjs[f] >> 2;
                if nb == prev {
                    continue;
                }
                let mut c = [s.p(w[0]), s.p(w[1]), s.p(w[2]), s.p(w[3])];
                c[f] = q;
                if orient_s(c[0], c[1], c[2], c[3], sf) < 0 {
                    prev = t;
                    t = nb;
                    self.stats[2] += 1;
                    let wn = s.tet(t);
                    if is_ghost(&wn) {
                        return self.may_enter(s, &wn, t, &mut own).then_some(t);
                    }
                    continue 'walk;
                }
            }
            return Some(t);
        }
    }

    /// Grow the cavity of `q` from `t0`, listing its tets and its boundary faces. False if the
    /// cavity reaches a tet that is not [`Access::mine`].
    fn grow<S: Access>(
        &mut self,
        s: &mut S,
        sf: &StaticFilter,
        t0: u32,
        qi: u32,
        q: &[f64; 3],
    ) -> bool {
        self.cavity.clear();
        self.bnd.clear();
        s.flag_in(t0);
        self.cavity.push(t0);
        // The cavity list is its own queue: a breadth-first search over neighbours.
        let mut head = 0;
        while head < self.cavity.len() {
            let t = self.cavity[head];
            head += 1;
            let wt = s.tet(t);
            let adjs = s.adjs(t);
            // Load the four neighbours together: their cache misses then overlap.
            let ws = [
                s.tet_flags(adjs[0] >> 2),
                s.tet_flags(adjs[1] >> 2),
                s.tet_flags(adjs[2] >> 2),
                s.tet_flags(adjs[3] >> 2),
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
                    // Only a region's own tets carry its flags: a shared one is tested each
                    // time it is met, and must not be in the cavity.
                    let mine = s.mine(&ws[f].0);
                    match conflict(s, sf, &ws[f].0, nt, qi, q, mine) {
                        Some(true) if mine => {
                            s.flag_in(nt);
                            self.cavity.push(nt);
                            continue;
                        }
                        Some(false) => {
                            if mine {
                                s.flag_out(nt);
                            }
                        }
                        _ => return false,
                    }
                }
                let mut w = wt;
                w[f] = qi;
                self.bnd.push(BoundaryFace { w, f: f as u8, adj });
            }
        }
        true
    }

    /// Undo the flags of a cavity that is not filled.
    fn abort<S: Access>(&mut self, s: &mut S) {
        for &t in &self.cavity {
            s.unflag(t);
        }
        for b in &self.bnd {
            s.unflag(b.adj >> 2);
        }
    }

    /// Star the cavity boundary from the new point `qi`: new tets in the old slots first.
    fn fill<S: Access>(&mut self, s: &mut S, qi: u32) {
        let nb = self.bnd.len();
        self.stats[0] += self.cavity.len() as u64;
        self.stats[1] += nb as u64;
        let mut first_finite = u32::MAX;
        // A boundary of nb triangles has nb / 2 + 2 vertices; up to 31 of them (INF is number
        // 0) fit the 32 x 32 dense map, the common case by far.
        let dense = nb <= 58 && qi < DENSE_STAMPS;
        if !dense {
            self.table.reset(3 * nb / 2);
        }
        for i in 0..nb {
            let BoundaryFace { w, f, adj } = self.bnd[i];
            let t = if i < self.cavity.len() {
                let t = self.cavity[i];
                s.set(t, w);
                t
            } else {
                s.alloc(w)
            };
            if first_finite == u32::MAX && !is_ghost(&w) {
                first_finite = t;
            }
            let f = f as usize;
            s.link(4 * t + f as u32, adj);
            // The boundary entry now names the new tet (its face f is the outer one).
            self.bnd[i].adj = 4 * t + f as u32;
            if !dense {
                for &(k, a, b) in &INNER[f] {
                    // The face opposite slot k holds q and the edge of slots a and b.
                    let (x, y) = (w[a as usize], w[b as usize]);
                    let key = (u64::from(x.min(y)) << 32) | u64::from(x.max(y));
                    let e = 4 * t + u32::from(k);
                    if let Some(m) = self.table.mate(key, e) {
                        s.link(e, m);
                    }
                }
            }
        }
        if dense {
            self.glue_dense(s, qi);
        }
        // A cavity may hold more tets than it has boundary faces (3D tet counts are not fixed
        // by the vertex count): the slots left over go to the free list.
        for i in nb..self.cavity.len() {
            s.kill(self.cavity[i]);
        }
        // Reused and killed cavity slots lost their flags when rewritten; the outside tets keep
        // theirs until here.
        for i in 0..nb {
            let e = self.bnd[i].adj;
            s.unflag(s.mate(e) >> 2);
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
    fn glue_dense<S: Access>(&mut self, s: &mut S, qi: u32) {
        // The local numbers carry the insertion's stamp above the low 5 bits, so stale ones
        // need no clearing; every point is inserted (filled) once, so stamps never repeat.
        let stamp = (qi + 1) << 5;
        let map = &mut *self.emap;
        {
            // Local number 0 is INF; a boundary sphere of nb <= 58 triangles has at most 31
            // other vertices.
            let mut next = stamp | 1;
            let mut local = |v: u32| -> usize {
                if v == INF {
                    return 0;
                }
                let m = s.mark(v);
                if m & !31 == stamp {
                    (m & 31) as usize
                } else {
                    s.set_mark(v, next);
                    next += 1;
                    (next - 1 - stamp) as usize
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
        }
        for b in &self.bnd {
            let f = (b.adj & 3) as usize;
            let t4 = b.adj & !3;
            let d = &DIRECTED[f];
            let c = b.w[f] as usize;
            let l = [c & 0xFF, (c >> 8) & 0xFF, (c >> 16) & 0xFF, c >> 24];
            for &(k, x, y) in d {
                let (lx, ly) = (l[x as usize], l[y as usize]);
                s.set_mate(t4 | u32::from(k), map[(ly * 32 + lx) & 1023]);
            }
        }
    }
}

/// Is vertex `qi` in conflict with tet `t` (inside its perturbed circumsphere)? `w` are the
/// vertices of `t`, loaded by the caller; `None` when deciding would read a neighbour of a
/// tet that is not `mine`.
///
/// A ghost tet conflicts when `q` sees its hull face strictly; when `q` is on the plane of
/// that face, exactly when the finite tet behind the face conflicts (geogram's rule: the
/// limit of the circumsphere as its centre goes to infinity).
#[inline(always)]
fn conflict<S: Access>(
    s: &S,
    sf: &StaticFilter,
    w: &[u32; 4],
    t: u32,
    qi: u32,
    q: &[f64; 3],
    mine: bool,
) -> Option<bool> {
    let w = *w;
    if !is_ghost(&w) {
        let p = [s.p(w[0]), s.p(w[1]), s.p(w[2]), s.p(w[3])];
        let r = insphere_s(p[0], p[1], p[2], p[3], q, sf);
        if r != 0 {
            return Some(r > 0);
        }
        return Some(insphere_perturbed(
            [p[0], p[1], p[2], p[3], q],
            [w[0], w[1], w[2], w[3], qi],
        ));
    }
    conflict_ghost(s, w, t, qi, q, mine)
}

#[cold]
#[inline(never)]
fn conflict_ghost<S: Access>(
    s: &S,
    w: [u32; 4],
    t: u32,
    qi: u32,
    q: &[f64; 3],
    mine: bool,
) -> Option<bool> {
    let k = w.iter().position(|&v| v == INF).unwrap_or(3);
    let mut c = [q; 4];
    for i in 0..4 {
        if i != k {
            c[i] = s.p(w[i]);
        }
    }
    match orient(c[0], c[1], c[2], c[3]) {
        1 => Some(true),
        -1 => Some(false),
        _ if !mine => None,
        _ => {
            let u = s.tet(s.adjs(t)[k] >> 2);
            Some(insphere_sos(
                [s.p(u[0]), s.p(u[1]), s.p(u[2]), s.p(u[3]), q],
                [u[0], u[1], u[2], u[3], qi],
            ))
        }
    }
}

/// An incremental Delaunay tetrahedralization of points given once, inserted in any order.
///
/// Vertex indices are indices into [`Delaunay3::points`]; the symbolic perturbation ranks
/// points by these indices, so the result is a function of the point list alone.
pub struct Delaunay3 {
    pts: Vec<[f64; 3]>,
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
    fn p(&self, i: u32) -> &[f64; 3] {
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

    /// The exact, perturbed empty-sphere check, with `robust`'s predicates alone (not the
    /// kernel's filters, so that it referees them): for every finite tet and every finite neighbour,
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
                if insphere_sos_reference(p, [w[0], w[1], w[2], w[3], d]) {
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
                    d.sc.cavity.len(),
                    d.sc.bnd.len()
                );
            }
        }
    }
}
