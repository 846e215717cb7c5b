//! Quality smoothing of a tetrahedral mesh: each movable vertex tries the centroid of its
//! neighbours and the volume-weighted mean of its star's circumcentres (the optimal Delaunay
//! triangulation's update, Chen and Xu 2004), whole and half way, projected onto where it may
//! move, and keeps the best that raises the sum of q = 3 r_in / r_circ over its star without
//! lowering the star's worst q or turning a tet over (exact `orient`). The weak layer it lifts is
//! the tets touching the held surface bubbles, which relaxation cannot move.

use super::perturb::{Mobility, Stars};
use super::predicates::orient;

/// Options of [`smooth_quality`].
#[derive(Clone, Debug, PartialEq)]
pub struct SmoothOptions {
    /// Sweeps over the vertices (0: none).
    pub sweeps: usize,
    /// Only vertices within this many edges of a vertex that is not free (the surface layer);
    /// `usize::MAX`: every vertex.
    pub layers: usize,
    /// A move is kept when no tet of the star falls under this q or the star's worst, the
    /// smaller.
    pub floor: f64,
}

impl Default for SmoothOptions {
    fn default() -> Self {
        SmoothOptions {
            sweeps: tunables::SWEEPS,
            layers: tunables::LAYERS,
            floor: tunables::FLOOR,
        }
    }
}

/// The tuned constants of the smoothing, with the measurement that chose them (referee mean
/// q, the cube at h = 0.1, after the kernel's flips at 40 degrees; without smoothing 0.904).
pub mod tunables {
    /// Sweeps over the vertices: 3 / 8 / 20 gave 0.9036 / 0.9038 / 0.9036 (flips at 20).
    pub const SWEEPS: usize = 3;
    /// Vertices within this many edges of the surface move (the surface's own included): 1 / 2 /
    /// all gave 0.9144 / 0.9151 / 0.9151 at h = 0.1, 2 / all 0.9262 / 0.9263 at h = 0.07, in
    /// 0.12 s against 0.16 s: the interior is relaxed already, the surface layer is the weak one.
    pub const LAYERS: usize = 2;
    /// The q a move may lower a star's worst tet to: 1 (never lower it) / 0.7 / 0.5 gave 0.9135
    /// / - / 0.9151 (flips at 40), and 0.9036 / 0.9048 / 0.9050 with flips at 20; the smallest
    /// dihedral stays 38 degrees (the perturbation follows).
    pub const FLOOR: f64 = 0.5;
}

/// q = 3 r_in / r_circ of a tet (0 when flat): r_in = 3V / S, r_circ from the products of
/// opposite edges, as the referee computes it.
pub fn tet_q(p: [&[f64; 3]; 4]) -> f64 {
    let sub = |a: &[f64; 3], b: &[f64; 3]| [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    let cross = |u: [f64; 3], v: [f64; 3]| {
        [
            u[1] * v[2] - u[2] * v[1],
            u[2] * v[0] - u[0] * v[2],
            u[0] * v[1] - u[1] * v[0],
        ]
    };
    let dot = |u: [f64; 3], v: [f64; 3]| u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
    let norm = |u: [f64; 3]| dot(u, u).sqrt();
    let (u, v, w) = (sub(p[1], p[0]), sub(p[2], p[0]), sub(p[3], p[0]));
    let vol = dot(cross(u, v), w).abs() / 6.0;
    if !(vol > 0.0) {
        return 0.0;
    }
    let s = 0.5
        * (norm(cross(u, v))
            + norm(cross(u, w))
            + norm(cross(v, w))
            + norm(cross(sub(p[2], p[1]), sub(p[3], p[1]))));
    let l = |i: usize, j: usize| norm(sub(p[j], p[i]));
    let (pa, pb, pc) = (l(0, 1) * l(2, 3), l(0, 2) * l(1, 3), l(0, 3) * l(1, 2));
    let prod = (pa + pb + pc) * (pa + pb - pc) * (pa - pb + pc) * (-pa + pb + pc);
    let r_circ = prod.max(0.0).sqrt() / (24.0 * vol);
    let q = 9.0 * vol / (s * r_circ);
    if q.is_finite() {
        q
    } else {
        0.0
    }
}

/// The circumcentre of a tet and its volume times 6 (signed), or None when flat.
fn circumcentre(p: [&[f64; 3]; 4]) -> Option<([f64; 3], f64)> {
    let d: [[f64; 3]; 3] = std::array::from_fn(|k| std::array::from_fn(|i| p[k + 1][i] - p[0][i]));
    let cross = |u: [f64; 3], v: [f64; 3]| {
        [
            u[1] * v[2] - u[2] * v[1],
            u[2] * v[0] - u[0] * v[2],
            u[0] * v[1] - u[1] * v[0],
        ]
    };
    let dot = |u: [f64; 3], v: [f64; 3]| u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
    let (c12, c20, c01) = (cross(d[1], d[2]), cross(d[2], d[0]), cross(d[0], d[1]));
    let vol6 = dot(d[0], c12);
    if vol6 == 0.0 {
        return None;
    }
    let (l0, l1, l2) = (dot(d[0], d[0]), dot(d[1], d[1]), dot(d[2], d[2]));
    let c =
        std::array::from_fn(|i| p[0][i] + (l0 * c12[i] + l1 * c20[i] + l2 * c01[i]) / (2.0 * vol6));
    Some((c, vol6))
}

/// The star's worst q and summed q with `v` at `at`, or None when a tet is not positive.
/// None too when a tet's q is under `give_up`.
fn star_q(
    points: &[[f64; 3]],
    tets: &[[u32; 4]],
    star: &[u32],
    v: u32,
    at: &[f64; 3],
    give_up: f64,
) -> Option<(f64, f64)> {
    let (mut worst, mut sum) = (f64::INFINITY, 0.0);
    for &t in star {
        let w = tets[t as usize];
        let p = w.map(|u| if u == v { at } else { &points[u as usize] });
        let q = tet_q(p);
        if q < give_up {
            return None;
        }
        worst = worst.min(q);
        sum += q;
    }
    // the exact sign last: a move that survives the q test is rarely rejected here
    for &t in star {
        let w = tets[t as usize];
        let p = w.map(|u| if u == v { at } else { &points[u as usize] });
        if orient(p[0], p[1], p[2], p[3]) <= 0 {
            return None;
        }
    }
    Some((worst, sum))
}

/// Smooths the mesh `points`/`tets` (positive tets) in place; returns the moves kept. The tets
/// are unchanged; sequential in vertex order, so the result does not depend on the thread
/// count.
///
/// # Runtime
/// O(sweeps x vertices x star size).
pub fn smooth_quality(
    points: &mut [[f64; 3]],
    tets: &[[u32; 4]],
    mobility: &[Mobility],
    opts: &SmoothOptions,
) -> usize {
    let n = points.len();
    let stars = Stars::new(n, tets);
    // distance in edges from the nearest vertex that is not free
    let mut layer = vec![usize::MAX; n];
    if opts.layers != usize::MAX {
        let mut front: Vec<u32> = (0..n as u32)
            .filter(|&v| mobility[v as usize] != Mobility::Free)
            .collect();
        for &v in &front {
            layer[v as usize] = 0;
        }
        for l in 1..=opts.layers {
            let mut next = Vec::new();
            for &v in &front {
                for &t in stars.of(v) {
                    for u in tets[t as usize] {
                        if layer[u as usize] == usize::MAX {
                            layer[u as usize] = l;
                            next.push(u);
                        }
                    }
                }
            }
            front = next;
        }
    }
    let floor = opts.floor;
    let mut moves = 0;
    // a vertex is looked at again only when a neighbour moved since its last look
    let mut active: Vec<bool> = (0..n)
        .map(|v| mobility[v] != Mobility::Fixed && layer[v] <= opts.layers)
        .collect();
    for _ in 0..opts.sweeps {
        let mut moved = 0;
        let mut next = vec![false; n];
        for v in 0..n as u32 {
            let m = mobility[v as usize];
            if !active[v as usize] {
                continue;
            }
            let star = stars.of(v);
            if star.is_empty() {
                continue;
            }
            let here = points[v as usize];
            let Some((worst0, sum0)) = star_q(points, tets, star, v, &here, 0.0) else {
                continue;
            };
            let (mut c, mut k) = ([0.0; 3], 0.0);
            let (mut o, mut wsum) = ([0.0; 3], 0.0);
            for &t in star {
                let w = tets[t as usize];
                for u in w {
                    if u != v {
                        let p = points[u as usize];
                        c = [c[0] + p[0], c[1] + p[1], c[2] + p[2]];
                        k += 1.0;
                    }
                }
                if let Some((cc, vol6)) = circumcentre(w.map(|u| &points[u as usize])) {
                    let a = vol6.abs();
                    o = [o[0] + a * cc[0], o[1] + a * cc[1], o[2] + a * cc[2]];
                    wsum += a;
                }
            }
            let lap = m.project(std::array::from_fn(|i| c[i] / k - here[i]));
            let odt = match wsum > 0.0 {
                true => m.project(std::array::from_fn(|i| o[i] / wsum - here[i])),
                false => [0.0; 3],
            };
            let (mut best, mut best_at) = (sum0 + 1e-9 * star.len() as f64, None);
            for d in [odt, lap] {
                for f in [1.0, 0.5] {
                    let at = std::array::from_fn(|i| here[i] + f * d[i]);
                    if let Some((_, sum)) = star_q(points, tets, star, v, &at, worst0.min(floor)) {
                        if sum > best {
                            best = sum;
                            best_at = Some(at);
                        }
                    }
                }
            }
            if let Some(at) = best_at {
                points[v as usize] = at;
                moved += 1;
                for &t in star {
                    for u in tets[t as usize] {
                        let u = u as usize;
                        next[u] = mobility[u] != Mobility::Fixed && layer[u] <= opts.layers;
                    }
                }
            }
        }
        active = next;
        moves += moved;
        if moved == 0 {
            break;
        }
    }
    moves
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn regular_tet_has_q_one_and_a_pulled_vertex_returns() {
        let s = 1.0 / 2f64.sqrt();
        let reg = [
            [1.0, 0.0, -s],
            [-1.0, 0.0, -s],
            [0.0, 1.0, s],
            [0.0, -1.0, s],
        ];
        let q = tet_q([&reg[0], &reg[1], &reg[2], &reg[3]]);
        assert!((q - 1.0).abs() < 1e-12, "{q}");
        // an octahedron's centre, pulled aside, goes back towards the middle
        let mut p = vec![
            [1.0, 0.0, 0.0],
            [-1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, -1.0, 0.0],
            [0.0, 0.0, 1.0],
            [0.0, 0.0, -1.0],
            [0.3, 0.2, 0.1],
        ];
        let mut tets = Vec::new();
        for (a, b) in [(0, 2), (2, 1), (1, 3), (3, 0)] {
            for c in [4u32, 5] {
                let mut t = [a, b, c, 6];
                let pt = t.map(|v| &p[v as usize]);
                if orient(pt[0], pt[1], pt[2], pt[3]) < 0 {
                    t.swap(0, 1);
                }
                tets.push(t);
            }
        }
        let mob = [vec![Mobility::Fixed; 6], vec![Mobility::Free]].concat();
        let before: f64 = tets.iter().map(|t| tet_q(t.map(|v| &p[v as usize]))).sum();
        let moves = smooth_quality(&mut p, &tets, &mob, &SmoothOptions::default());
        let after: f64 = tets.iter().map(|t| tet_q(t.map(|v| &p[v as usize]))).sum();
        assert!(moves > 0 && after > before, "{before} -> {after}");
        assert!(p[..6]
            .iter()
            .all(|x| x.iter().map(|c| c.abs()).sum::<f64>() == 1.0));
    }
}
