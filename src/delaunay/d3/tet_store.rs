//! Topology only, no coordinates (spade's rule): flat arrays with four slots per tet, as in
//! geogram's `cell_to_v_store_` and HXT's `hxt_mesh.h`.
//!
//! - `v[4t + i]` is the i-th vertex of tet `t`; [`INF`] is the vertex at infinity, so the hull is
//!   covered by "ghost" tets and needs no special case.
//! - `n[4t + f]` is the neighbour across face `f` (the face opposite vertex `f`), encoded as
//!   `4 * t' + f'` where `f'` is the same face seen from `t'`; so `n[n[4t + f]] == 4t + f`.
//! - Face `f` of a positive tet, with its vertices in the order of [`FACE`], has its normal
//!   pointing out of the tet.
//! - Deleted tets are marked with [`DEAD`] in their first slot and kept on a free list; a tet
//!   index is valid until the tet is deleted by an insertion or a flip.

/// The vertex at infinity.
pub const INF: u32 = u32::MAX;
/// First vertex slot of a deleted tet.
pub(crate) const DEAD: u32 = u32::MAX - 1;

/// Vertex positions of face `f` (opposite vertex `f`), ordered so the normal points outwards.
pub const FACE: [[usize; 3]; 4] = [[1, 2, 3], [0, 3, 2], [0, 1, 3], [0, 2, 1]];

/// The flat tet arrays with their free list.
#[derive(Clone, Debug, Default)]
pub struct TetStore {
    /// Four vertex indices per tet.
    pub v: Vec<u32>,
    /// Four encoded neighbours per tet.
    pub n: Vec<u32>,
    free: Vec<u32>,
}

impl TetStore {
    /// Number of tet slots, deleted ones included.
    #[inline]
    pub fn slots(&self) -> usize {
        self.v.len() / 4
    }

    /// The four vertices of tet `t`.
    #[inline(always)]
    pub fn tet(&self, t: u32) -> [u32; 4] {
        let i = 4 * t as usize;
        [self.v[i], self.v[i + 1], self.v[i + 2], self.v[i + 3]]
    }

    /// Has tet `t` been deleted?
    #[inline(always)]
    pub fn is_dead(&self, t: u32) -> bool {
        self.v[4 * t as usize] == DEAD
    }

    /// Position of the vertex at infinity in tet `t`, if it is a ghost tet.
    #[inline(always)]
    pub fn inf_pos(&self, t: u32) -> Option<usize> {
        let i = 4 * t as usize;
        (0..4).find(|&k| self.v[i + k] == INF)
    }

    /// Encoded neighbour across face `f` of `t`.
    #[inline(always)]
    pub fn adj(&self, t: u32, f: usize) -> u32 {
        self.n[4 * t as usize + f]
    }

    /// Make `a` and `b` (encoded faces) neighbours of each other.
    #[inline(always)]
    pub fn link(&mut self, a: u32, b: u32) {
        self.n[a as usize] = b;
        self.n[b as usize] = a;
    }

    /// A tet slot with vertices `w`, taken from the free list if possible. Neighbours unset.
    #[inline]
    pub fn alloc(&mut self, w: [u32; 4]) -> u32 {
        if let Some(t) = self.free.pop() {
            self.set(t, w);
            t
        } else {
            let t = self.slots() as u32;
            self.v.extend_from_slice(&w);
            self.n.extend_from_slice(&[u32::MAX; 4]);
            t
        }
    }

    /// Overwrite the vertices of tet `t`.
    #[inline(always)]
    pub fn set(&mut self, t: u32, w: [u32; 4]) {
        let i = 4 * t as usize;
        self.v[i..i + 4].copy_from_slice(&w);
    }

    /// Delete tet `t` (its slot goes to the free list).
    #[inline]
    pub fn kill(&mut self, t: u32) {
        self.v[4 * t as usize] = DEAD;
        self.free.push(t);
    }

    /// Indices of the live tets, in slot order.
    pub fn live(&self) -> impl Iterator<Item = u32> + '_ {
        (0..self.slots() as u32).filter(move |&t| !self.is_dead(t))
    }
}
