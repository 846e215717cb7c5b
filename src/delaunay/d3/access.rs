//! What an insertion reads and writes of the tetrahedralization, behind one trait: all of it
//! for the serial Bowyer-Watson kernel ([`Whole`]), or the share of one region of a parallel
//! round (HXT's partitioned insertion, Marot, Pellerin and Remacle 2019; see `super::parallel`).

use super::tet_store::TetStore;
use std::sync::atomic::{AtomicU32, Ordering::Relaxed};

/// A point padded to 32 bytes, so that it never straddles two cache lines: the predicates read
/// these. `mark` is the scratch of the cavity's dense gluing (local vertex numbers, stamped by
/// the insertion), and `region` the owner of the vertex in a parallel round; both live in the
/// cache line that the in-sphere tests have just loaded, where a separate array would cost a
/// miss.
#[derive(Debug)]
#[repr(C, align(32))]
pub(crate) struct PadPoint {
    pub(crate) c: [f64; 3],
    pub(crate) mark: AtomicU32,
    pub(crate) region: AtomicU32,
}

impl PadPoint {
    pub(super) fn new(c: [f64; 3]) -> Self {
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
