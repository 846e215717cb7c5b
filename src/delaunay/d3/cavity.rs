//! One Bowyer-Watson insertion (Bowyer 1981, Watson 1981) as HXT and geogram do it: grow the
//! cavity of the new point by a breadth-first search with the perturbed in-sphere test, then star
//! its boundary from the point and glue the new tets to each other (HXT's dense edge map).

use super::access::{Access, Postponed};
use super::insert::Inserted;
use super::predicates::{insphere_perturbed, insphere_s, insphere_sos, orient, StaticFilter};
use super::sort::SplitMix;
use super::tet_store::{is_ghost, FACE, INF};

/// Search flags of a tet: in the cavity, or tested and kept (see [`super::tet_store::TetStore`]).
const IN: u8 = 1;
const OUT: u8 = 2;

#[derive(Clone, Copy)]
pub(super) struct BoundaryFace {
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

/// Insertions below this point index may glue through [`Scratch::glue_dense`], whose stamp is
/// the index plus one in 27 bits above the 5 bits of a local vertex number.
const DENSE_STAMPS: u32 = (1 << 27) - 1;

/// The working state of one inserter (the serial kernel, or one region of a parallel round):
/// where its walks start, and the buffers of a cavity.
pub(crate) struct Scratch {
    pub(crate) last: u32,
    pub(super) cavity: Vec<u32>,
    pub(super) bnd: Vec<BoundaryFace>,
    table: EdgeTable,
    /// The dense map of directed boundary edges `32 * a + b` (local numbers) to the new face
    /// across them.
    emap: Box<[u32; 1024]>,
    pub(super) rng: SplitMix,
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
