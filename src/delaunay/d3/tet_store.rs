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

/// The vertex at infinity (larger than any point index).
pub const INF: u32 = 0x7FFF_FFFF;
/// First vertex slot of a deleted tet.
pub(crate) const DEAD: u32 = 0x7FFF_FFFE;
/// The vertex bits of a vertex slot; the top bit is a flag.
const VMASK: u32 = 0x7FFF_FFFF;
const FLAG: u32 = 0x8000_0000;

/// Vertex positions of face `f` (opposite vertex `f`), ordered so the normal points outwards.
pub const FACE: [[usize; 3]; 4] = [[1, 2, 3], [0, 3, 2], [0, 1, 3], [0, 2, 1]];

/// The flat tet array with its free list: eight `u32` per tet, the four vertices then the four
/// encoded neighbours, so that one cache line holds two whole tets (a cavity search touches
/// both the vertices and the neighbours of every tet it visits).
#[derive(Clone, Debug, Default)]
pub struct TetStore {
    d: Vec<[u32; 8]>,
    free: Vec<u32>,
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

    /// The four vertices of tet `t`.
    #[inline(always)]
    pub fn tet(&self, t: u32) -> [u32; 4] {
        let s = &self.d[t as usize];
        [s[0] & VMASK, s[1] & VMASK, s[2], s[3]]
    }

    /// The vertices of `t` and its search flags (bit 0: in, bit 1: out), from one load.
    #[inline(always)]
    pub(crate) fn tet_flags(&self, t: u32) -> ([u32; 4], u8) {
        let s = &self.d[t as usize];
        let f = ((s[0] >> 31) | ((s[1] >> 31) << 1)) as u8;
        ([s[0] & VMASK, s[1] & VMASK, s[2], s[3]], f)
    }

    /// Set the "in" flag of `t` (cleared by [`Self::set`] and [`Self::kill`]).
    #[inline(always)]
    pub(crate) fn flag_in(&mut self, t: u32) {
        self.d[t as usize][0] |= FLAG;
    }

    /// Set the "out" flag of `t`.
    #[inline(always)]
    pub(crate) fn flag_out(&mut self, t: u32) {
        self.d[t as usize][1] |= FLAG;
    }

    /// Clear both flags of `t`.
    #[inline(always)]
    pub(crate) fn unflag(&mut self, t: u32) {
        let s = &mut self.d[t as usize];
        s[0] &= VMASK;
        s[1] &= VMASK;
    }

    /// The four encoded neighbours of tet `t`.
    #[inline(always)]
    pub fn adjs(&self, t: u32) -> [u32; 4] {
        let s = &self.d[t as usize];
        [s[4], s[5], s[6], s[7]]
    }

    /// Has tet `t` been deleted?
    #[inline(always)]
    pub fn is_dead(&self, t: u32) -> bool {
        self.d[t as usize][0] & VMASK == DEAD
    }

    /// Position of the vertex at infinity in tet `t`, if it is a ghost tet.
    #[inline(always)]
    pub fn inf_pos(&self, t: u32) -> Option<usize> {
        self.tet(t).iter().position(|&v| v == INF)
    }

    /// Encoded neighbour across face `f` of `t`.
    #[inline(always)]
    pub fn adj(&self, t: u32, f: usize) -> u32 {
        self.d[t as usize][4 + (f & 3)]
    }

    /// The encoded face that encoded face `e` is glued to.
    #[inline(always)]
    pub fn mate(&self, e: u32) -> u32 {
        self.d[(e >> 2) as usize][4 + (e & 3) as usize]
    }

    /// Set the neighbour of encoded face `e` only (one side of a gluing).
    #[inline(always)]
    pub fn set_mate(&mut self, e: u32, to: u32) {
        self.d[(e >> 2) as usize][4 + (e & 3) as usize] = to;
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
            self.d.push([
                w[0],
                w[1],
                w[2],
                w[3],
                u32::MAX,
                u32::MAX,
                u32::MAX,
                u32::MAX,
            ]);
            t
        }
    }

    /// Overwrite the vertices of tet `t`.
    #[inline(always)]
    pub fn set(&mut self, t: u32, w: [u32; 4]) {
        self.d[t as usize][..4].copy_from_slice(&w);
    }

    /// Delete tet `t` (its slot goes to the free list).
    #[inline]
    pub fn kill(&mut self, t: u32) {
        self.d[t as usize][0] = DEAD;
        self.free.push(t);
    }

    /// Indices of the live tets, in slot order.
    pub fn live(&self) -> impl Iterator<Item = u32> + '_ {
        (0..self.slots() as u32).filter(move |&t| !self.is_dead(t))
    }
}
