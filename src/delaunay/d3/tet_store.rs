//! Topology only, no coordinates (spade's rule): a flat array with slots per tet, as in
//! geogram's `cell_to_v_store_` and HXT's `hxt_mesh.h`.
//!
//! - `tet(t)[i]` is vertex `i` of tet `t`; [`INF`] is the vertex at infinity, so the hull is
//!   covered by "ghost" tets and needs no special case.
//! - the neighbour across face `f` (the face opposite vertex `f`) is encoded as `4 * t' + f'`,
//!   where `f'` is the same face seen from `t'`; so `mate(mate(4t + f)) == 4t + f`.
//! - Face `f` of a positive tet, with its vertices in the order of [`FACE`], has its normal
//!   pointing out of the tet.
//! - Deleted tets are marked with a reserved vertex value in their first slot and kept on a
//!   free list; a tet index is valid until the tet is deleted by an insertion or a flip.
//! - The top bits of the first two vertex slots are the two flags of a cavity search (in, out),
//!   so that testing a tet costs one cache line, not two; vertex indices are 31-bit.
//! - The words are relaxed atomics, so that the regions of a parallel round (`super::parallel`)
//!   can share the array in safe code: on x86 and ARM a relaxed load or store is a plain one,
//!   and a `&mut` store reads and writes them as plain words.

/// The vertex at infinity (larger than any point index).
pub const INF: u32 = 0x7FFF_FFFF;
/// First vertex slot of a deleted tet.
pub(crate) const DEAD: u32 = 0x7FFF_FFFE;
/// The vertex bits of a vertex slot; the top bit is a flag.
const VMASK: u32 = 0x7FFF_FFFF;
const FLAG: u32 = 0x8000_0000;

/// Vertex positions of face `f` (opposite vertex `f`), ordered so the normal points outwards.
pub const FACE: [[usize; 3]; 4] = [[1, 2, 3], [0, 3, 2], [0, 1, 3], [0, 2, 1]];

use rayon::prelude::*;
use std::sync::atomic::{AtomicU32, Ordering::Relaxed};

/// The flat tet array with its free list: eight `u32` per tet, the four vertices then the four
/// encoded neighbours, so that one cache line holds two whole tets (a cavity search touches
/// both the vertices and the neighbours of every tet it visits).
#[derive(Debug, Default)]
pub struct TetStore {
    d: Vec<[AtomicU32; 8]>,
    free: Vec<u32>,
}

impl Clone for TetStore {
    fn clone(&self) -> Self {
        TetStore {
            d: self
                .d
                .iter()
                .map(|s| slot(s.each_ref().map(|w| w.load(Relaxed))))
                .collect(),
            free: self.free.clone(),
        }
    }
}

#[inline(always)]
fn slot(w: [u32; 8]) -> [AtomicU32; 8] {
    w.map(AtomicU32::new)
}

impl TetStore {
    /// An empty store with room for `tets` tets (a Delaunay tetrahedralization of n random
    /// points has about 6.7 n).
    pub fn with_capacity(tets: usize) -> Self {
        TetStore {
            d: Vec::with_capacity(tets),
            free: Vec::new(),
        }
    }

    /// Number of tet slots, deleted ones included.
    #[inline]
    pub fn slots(&self) -> usize {
        self.d.len()
    }

    #[inline(always)]
    fn load(&self, t: u32, i: usize) -> u32 {
        self.d[t as usize][i].load(Relaxed)
    }

    #[inline(always)]
    fn word(&mut self, t: u32, i: usize) -> &mut u32 {
        self.d[t as usize][i].get_mut()
    }

    /// The four vertices of tet `t`.
    #[inline(always)]
    pub fn tet(&self, t: u32) -> [u32; 4] {
        self.tet_flags(t).0
    }

    /// The vertices of `t` and its search flags (bit 0: in, bit 1: out), from one load.
    #[inline(always)]
    pub(crate) fn tet_flags(&self, t: u32) -> ([u32; 4], u8) {
        let s = &self.d[t as usize];
        let s = [
            s[0].load(Relaxed),
            s[1].load(Relaxed),
            s[2].load(Relaxed),
            s[3].load(Relaxed),
        ];
        let f = ((s[0] >> 31) | ((s[1] >> 31) << 1)) as u8;
        ([s[0] & VMASK, s[1] & VMASK, s[2], s[3]], f)
    }

    /// Set the "in" flag of `t` (cleared by [`Self::set`] and [`Self::kill`]).
    #[inline(always)]
    pub(crate) fn flag_in(&mut self, t: u32) {
        *self.word(t, 0) |= FLAG;
    }

    /// Set the "out" flag of `t`.
    #[inline(always)]
    pub(crate) fn flag_out(&mut self, t: u32) {
        *self.word(t, 1) |= FLAG;
    }

    /// Clear both flags of `t`.
    #[inline(always)]
    pub(crate) fn unflag(&mut self, t: u32) {
        *self.word(t, 0) &= VMASK;
        *self.word(t, 1) &= VMASK;
    }

    /// The four encoded neighbours of tet `t`.
    #[inline(always)]
    pub fn adjs(&self, t: u32) -> [u32; 4] {
        let s = &self.d[t as usize];
        [
            s[4].load(Relaxed),
            s[5].load(Relaxed),
            s[6].load(Relaxed),
            s[7].load(Relaxed),
        ]
    }

    /// Has tet `t` been deleted?
    #[inline(always)]
    pub fn is_dead(&self, t: u32) -> bool {
        self.load(t, 0) & VMASK == DEAD
    }

    /// Position of the vertex at infinity in tet `t`, if it is a ghost tet.
    #[inline(always)]
    pub fn inf_pos(&self, t: u32) -> Option<usize> {
        self.tet(t).iter().position(|&v| v == INF)
    }

    /// Encoded neighbour across face `f` of `t`.
    #[inline(always)]
    pub fn adj(&self, t: u32, f: usize) -> u32 {
        self.load(t, 4 + (f & 3))
    }

    /// The encoded face that encoded face `e` is glued to.
    #[inline(always)]
    pub fn mate(&self, e: u32) -> u32 {
        self.load(e >> 2, 4 + (e & 3) as usize)
    }

    /// Set the neighbour of encoded face `e` only (one side of a gluing).
    #[inline(always)]
    pub fn set_mate(&mut self, e: u32, to: u32) {
        *self.word(e >> 2, 4 + (e & 3) as usize) = to;
    }

    /// Make `a` and `b` (encoded faces) neighbours of each other.
    #[inline(always)]
    pub fn link(&mut self, a: u32, b: u32) {
        self.set_mate(a, b);
        self.set_mate(b, a);
    }

    /// A tet slot with vertices `w`, taken from the free list if possible. Neighbours unset.
    #[inline]
    pub fn alloc(&mut self, w: [u32; 4]) -> u32 {
        if let Some(t) = self.free.pop() {
            self.set(t, w);
            t
        } else {
            let t = self.slots() as u32;
            self.d.push(slot([
                w[0],
                w[1],
                w[2],
                w[3],
                u32::MAX,
                u32::MAX,
                u32::MAX,
                u32::MAX,
            ]));
            t
        }
    }

    /// Overwrite the vertices of tet `t`.
    #[inline(always)]
    pub fn set(&mut self, t: u32, w: [u32; 4]) {
        for (d, v) in self.d[t as usize][..4].iter_mut().zip(w) {
            *d.get_mut() = v;
        }
    }

    /// Delete tet `t` (its slot goes to the free list).
    #[inline]
    pub fn kill(&mut self, t: u32) {
        *self.word(t, 0) = DEAD;
        self.free.push(t);
    }

    /// Indices of the live tets, in slot order.
    pub fn live(&self) -> impl Iterator<Item = u32> + '_ {
        (0..self.slots() as u32).filter(move |&t| !self.is_dead(t))
    }

    /// Append `n` deleted slots, on no free list, and return the first: the pool that one region
    /// of a parallel round allocates from.
    pub(crate) fn append_dead(&mut self, n: usize) -> u32 {
        let t = self.slots() as u32;
        let dead = [DEAD, 0, 0, 0, u32::MAX, u32::MAX, u32::MAX, u32::MAX];
        // In parallel: the first touch of these pages is most of the cost.
        self.d
            .par_extend((0..n).into_par_iter().map(|_| slot(dead)));
        t
    }

    /// Put deleted slots on the free list (the last one is reused first).
    pub(crate) fn free_extend(&mut self, slots: impl IntoIterator<Item = u32>) {
        self.free.extend(slots);
    }

    // The shared writes of a parallel round: each region writes only the words of the tets it
    // owns and, on a tet shared with other regions, only the neighbour word of the face it
    // glues (`super::parallel` says why no two regions meet on a word).

    #[inline(always)]
    fn store(&self, t: u32, i: usize, v: u32) {
        self.d[t as usize][i].store(v, Relaxed);
    }

    #[inline(always)]
    pub(crate) fn shared_flag_in(&self, t: u32) {
        self.store(t, 0, self.load(t, 0) | FLAG);
    }

    #[inline(always)]
    pub(crate) fn shared_flag_out(&self, t: u32) {
        self.store(t, 1, self.load(t, 1) | FLAG);
    }

    /// Clears the flags of `t`, writing only if one is set: a tet that no region may flag (one
    /// shared between regions) is then only read.
    #[inline(always)]
    pub(crate) fn shared_unflag(&self, t: u32) {
        let (a, b) = (self.load(t, 0), self.load(t, 1));
        if (a | b) & FLAG != 0 {
            self.store(t, 0, a & VMASK);
            self.store(t, 1, b & VMASK);
        }
    }

    #[inline(always)]
    pub(crate) fn shared_set(&self, t: u32, w: [u32; 4]) {
        for (i, v) in w.into_iter().enumerate() {
            self.store(t, i, v);
        }
    }

    #[inline(always)]
    pub(crate) fn shared_set_mate(&self, e: u32, to: u32) {
        self.store(e >> 2, 4 + (e & 3) as usize, to);
    }

    /// Mark `t` deleted; the caller keeps the slot on its own free list.
    #[inline(always)]
    pub(crate) fn shared_kill(&self, t: u32) {
        self.store(t, 0, DEAD);
    }
}

/// Is `w` a ghost tet (one vertex at infinity)? INF is the largest vertex word a live tet holds.
#[inline(always)]
pub(crate) fn is_ghost(w: &[u32; 4]) -> bool {
    w[0].max(w[1]).max(w[2]).max(w[3]) == INF
}

/// The sorted vertex triple of face `f` of `w`.
#[inline]
pub(crate) fn face_key(w: &[u32; 4], f: usize) -> [u32; 3] {
    let mut k = [w[FACE[f][0]], w[FACE[f][1]], w[FACE[f][2]]];
    k.sort_unstable();
    k
}
