//! The node moves of the 2D quality stage (mesher::improve): a compass search that places a
//! node, free or sliding on its segment, where the smallest radius ratio q of its star is
//! largest, keeping every triangle of the star positively oriented (exact predicate).

use super::improve::{tri_q, Kind, Triangulation};
use crate::geometry::predicates::orient2d;
use crate::geometry::Domain2;

/// A node's compass search ends once its step is under this fraction of the node's shortest
/// edge (free nodes; a sliding node's search ends at half of it). Measured 2e-3 / 5e-3 / 1e-2
/// / 2e-2 on the polygon graded to 10^4 triangles (benches/speed2d.py): 378k / 294k / 251k /
/// 183k trial points, quality stage 0.028 / 0.024 / 0.021 / 0.018 s, worst q 0.786 in all,
/// mean q 0.9787 / 0.9786 / 0.9786 / 0.9787: near its best a node's worst q changes little
/// within a fiftieth of an edge. On the 131 cases of `benches/families2d.py` (12 steps a pass)
/// 2e-3 / 2e-2: worst q at least Gmsh's in 123 / 123, median worst q 0.8269 / 0.8254, average
/// mean q 0.97946 / 0.97945; single cases move both ways (the referee L-shape 0.901 -> 0.827,
/// random-52 0.827 -> 0.894), as a corner's trials succeed or fail by small differences.
const COMPASS_STOP: f64 = 2e-2;

impl Triangulation {
    /// The smallest q of the triangles of `star` with node `i` at `x`.
    fn star_q(&self, star: &[u32], i: u32, x: [f64; 2]) -> f64 {
        let mut worst = f64::INFINITY;
        for &e in star {
            let [a, b, c] = self.tri[e as usize].map(|v| if v == i { x } else { self.p(v) });
            worst = worst.min(tri_q(a, b, c));
        }
        worst
    }

    /// [`Triangulation::star_q`] when it is above `bar`, else None, decided at the first
    /// triangle at or under it. `first` is tried first (the triangle that failed last time, as
    /// a compass search's rejections mostly fail on the same one); the minimum does not depend
    /// on the order, so the search gives the same result (graded_1e4's quality stage 0.030 ->
    /// 0.028 s).
    fn star_q_above(
        &self,
        star: &[u32],
        i: u32,
        x: [f64; 2],
        bar: f64,
        first: &mut usize,
    ) -> Option<f64> {
        let q_of = |e: u32| {
            let [a, b, c] = self.tri[e as usize].map(|v| if v == i { x } else { self.p(v) });
            tri_q(a, b, c)
        };
        let Some(&e0) = star.get(*first) else {
            // no triangle: star_q's infinity, which is never above a bar
            return None;
        };
        let mut worst = q_of(e0);
        if worst <= bar {
            return None;
        }
        for (k, &e) in star.iter().enumerate() {
            if k == *first {
                continue;
            }
            let q = q_of(e);
            if q <= bar {
                *first = k;
                return None;
            }
            worst = worst.min(q);
        }
        Some(worst)
    }

    /// True when every triangle of `star` stays positive with node `i` at `x` (exactly).
    pub(super) fn star_valid(&self, star: &[u32], i: u32, x: [f64; 2]) -> bool {
        star.iter().all(|&e| {
            let [a, b, c] = self.tri[e as usize].map(|v| if v == i { x } else { self.p(v) });
            orient2d(a, b, c) > 0.0
        })
    }

    /// Moves node i (free, or sliding on its segment) to raise the smallest q of its star: a
    /// compass search from the current place (and from the star's centroid), accepting only
    /// strict gains with the star valid. Returns whether it moved.
    pub(super) fn optimise_node(
        &mut self,
        star: &[u32],
        i: usize,
        kind: Kind,
        domain: &Domain2,
    ) -> bool {
        self.optimise_node_for(star, star, i, kind, domain)
    }

    /// [`Triangulation::optimise_node`] raising the smallest q of the triangles `goal` (a part
    /// of the star) while the whole `star` stays valid.
    pub(super) fn optimise_node_for(
        &mut self,
        star: &[u32],
        goal: &[u32],
        i: usize,
        kind: Kind,
        domain: &Domain2,
    ) -> bool {
        let iu = i as u32;
        let x0 = self.pos[i];
        if star.is_empty() {
            return false;
        }
        let mut x = x0;
        let mut best = self.star_q(goal, iu, x);
        // the shortest edge from i sets the first step
        let mut shortest = f64::INFINITY;
        let (mut cx, mut cy, mut cn) = (0.0, 0.0, 0.0);
        for &e in star {
            for v in self.tri[e as usize] {
                if v != iu {
                    let p = self.p(v);
                    shortest = shortest.min(((p[0] - x[0]).powi(2) + (p[1] - x[1]).powi(2)).sqrt());
                    cx += p[0];
                    cy += p[1];
                    cn += 1.0;
                }
            }
        }
        if !shortest.is_finite() || shortest <= 0.0 {
            return false;
        }
        let seg = match kind {
            Kind::Slide(k) => Some(&domain.segments[k as usize]),
            Kind::Free => None,
            Kind::Held => return false,
        };
        let first = std::cell::Cell::new(0usize);
        let try_at = |this: &Self, y: [f64; 2], best: &mut f64, x: &mut [f64; 2]| {
            let mut k = first.get();
            let above = this.star_q_above(goal, iu, y, *best + 1e-12, &mut k);
            first.set(k);
            if let Some(f) = above {
                if this.star_valid(star, iu, y) {
                    *best = f;
                    *x = y;
                }
            }
        };
        match seg {
            None => {
                try_at(self, [cx / cn, cy / cn], &mut best, &mut x);
                let mut step = 0.25 * shortest;
                const S: f64 = std::f64::consts::FRAC_1_SQRT_2;
                const DIRS: [[f64; 2]; 8] = [
                    [1.0, 0.0],
                    [-1.0, 0.0],
                    [0.0, 1.0],
                    [0.0, -1.0],
                    [S, S],
                    [-S, S],
                    [S, -S],
                    [-S, -S],
                ];
                // the step grows after a gain and halves after a miss: on the plate at s = 0.3
                // this took half the evaluations of a fixed schedule for the same worst q
                for _ in 0..40 {
                    let here = x;
                    for d in DIRS {
                        try_at(
                            self,
                            [here[0] + step * d[0], here[1] + step * d[1]],
                            &mut best,
                            &mut x,
                        );
                    }
                    if x != here {
                        step = (1.5 * step).min(0.5 * shortest);
                    } else {
                        step *= 0.5;
                        if step < COMPASS_STOP * shortest {
                            break;
                        }
                    }
                }
            }
            Some(s) => {
                let t = [s.b[0] - s.a[0], s.b[1] - s.a[1]];
                let len = (t[0] * t[0] + t[1] * t[1]).sqrt();
                let mut u = ((x[0] - s.a[0]) * t[0] + (x[1] - s.a[1]) * t[1]) / (len * len);
                let mut step = 0.25 * shortest / len;
                for _ in 0..40 {
                    let here = x;
                    let mut next = u;
                    for v in [u + step, u - step] {
                        if v > 0.0 && v < 1.0 {
                            let before = x;
                            try_at(self, s.point_at(v), &mut best, &mut x);
                            if x != before {
                                next = v;
                            }
                        }
                    }
                    u = next;
                    if x == here {
                        step *= 0.5;
                        if step * len < 0.5 * COMPASS_STOP * shortest {
                            break;
                        }
                    }
                }
            }
        }
        if x != x0 {
            self.set_pos(i, x);
        }
        x != x0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `star_q_above` is `star_q` where that is above the bar and None elsewhere, whichever
    /// triangle it starts from.
    #[test]
    fn star_q_above_agrees_with_star_q() {
        let mut pos: Vec<[f64; 2]> = (0..7)
            .map(|k| {
                let a = k as f64 * std::f64::consts::TAU / 7.0;
                [a.cos() * (1.0 + 0.1 * k as f64), a.sin()]
            })
            .collect();
        pos.push([0.05, -0.02]);
        let ring: Vec<[u32; 2]> = (0..7).map(|k| [k, (k + 1) % 7]).collect();
        let adj = crate::delaunay::d2::constrained_delaunay_inside_adjacent(&pos, &ring).unwrap();
        let t = Triangulation::new(pos, adj);
        let star = t.star(7);
        assert!(star.len() >= 5);
        let mut seen = [0, 0];
        for k in 0..200 {
            let x = [
                0.4 * ((k * 37 % 101) as f64 / 101.0 - 0.5),
                0.4 * ((k * 53 % 97) as f64 / 97.0 - 0.5),
            ];
            let q = t.star_q(&star, 7, x);
            for bar in [q - 1e-9, q, q + 1e-9, 0.2, 0.5, 0.8] {
                let mut first = k % star.len();
                let got = t.star_q_above(&star, 7, x, bar, &mut first);
                assert_eq!(got, (q > bar).then_some(q), "x {x:?}, bar {bar}");
                assert!(first < star.len());
                seen[got.is_some() as usize] += 1;
            }
        }
        assert!(seen[0] > 0 && seen[1] > 0);
        assert_eq!(t.star_q_above(&[], 7, [0.0, 0.0], 0.0, &mut 0), None);
    }
}
