//! Point location: the steepest visibility walk from the last created tet, as HXT walks, then
//! the remembering stochastic walk (Devillers, Pion and Teillaud 2002) as a guard; a walk ends in
//! a Delaunay tetrahedralization by Edelsbrunner's (1989) acyclicity of the in-front relation.

use super::access::{Access, Walk};
use super::cavity::Scratch;
use super::predicates::{orient, orient_det, orient_s, StaticFilter};
use super::tet_store::{is_ghost, INF};

/// Steps of the steepest walk before it turns stochastic (see [`Scratch::locate`]).
const WALK_STEPS: u32 = 1 << 16;

impl Scratch {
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
}
