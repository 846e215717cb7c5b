//! Sliver removal by vertex perturbation: the vertices of tets with a small dihedral angle are
//! moved by a fraction of the local size, each move kept only when the smallest dihedral angle
//! of the vertex's star rises and no tet of it turns over (the exact `orient`). Boundary points
//! slide in their facet's plane, edge points along their edge, corners never move; the topology
//! is kept, so the boundary triangles stay faces of the mesh and every facet stays covered.
//! Each vertex first tries the smoothing move (toward its neighbours' centroid), then random
//! moves; the better of all is kept.

use super::predicates::orient;
use super::sliver::min_dihedral;
use crate::packing::SplitMix64;

/// Where a vertex may move.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Mobility {
    /// Never moves (a corner, a Steiner point).
    Fixed,
    /// Along a line of unit direction `d` (a point on a feature edge).
    Line([f64; 3]),
    /// In the plane spanned by the orthonormal `u`, `v` (a point on a facet).
    Plane([f64; 3], [f64; 3]),
    /// Anywhere, as long as no tet turns over (an interior point).
    Free,
}

impl Mobility {
    /// The displacement `d` projected onto where the vertex may move.
    pub fn project(self, d: [f64; 3]) -> [f64; 3] {
        let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
        match self {
            Mobility::Fixed => [0.0; 3],
            Mobility::Line(e) => e.map(|x| x * dot(d, e)),
            Mobility::Plane(u, w) => {
                let (a, b) = (dot(d, u), dot(d, w));
                std::array::from_fn(|i| a * u[i] + b * w[i])
            }
            Mobility::Free => d,
        }
    }
}

/// Options of [`perturb_slivers`].
#[derive(Clone, Debug, PartialEq)]
pub struct PerturbOptions {
    /// Tets whose smallest dihedral angle is below this many degrees have their vertices moved.
    pub threshold: f64,
    /// The largest trial move, as a fraction of the vertex's size h.
    pub step: f64,
    /// Random trial moves per vertex and step length.
    pub tries: usize,
    /// At most this many sweeps over the tets below the threshold.
    pub rounds: usize,
    /// Seed of the trial moves.
    pub seed: u64,
    /// Also try the smoothing move: toward the centroid of the vertex's neighbours (projected
    /// onto where the vertex may move), whole, half and a quarter of the way.
    pub smooth: bool,
}

impl Default for PerturbOptions {
    fn default() -> Self {
        PerturbOptions {
            threshold: tunables::THRESHOLD,
            step: tunables::STEP,
            tries: tunables::TRIES,
            rounds: tunables::ROUNDS,
            seed: 0x5EED_7E75,
            smooth: tunables::SMOOTH,
        }
    }
}

/// The tuned constants of the perturbation, with the measurement that chose them.
pub mod tunables {
    /// Threshold of the tets whose vertices move, degrees. Measured after the kernel's flips on
    /// the jittered-BCC unit cube (tests/common3d), h = 0.05, 96 000 tets: the smallest dihedral
    /// angle reaches the threshold up to 38 (30: mean q 0.870, 0.44 s; 35: 0.874, 1.0 s;
    /// 38: 0.880, 2.3 s; 42: 40.05 degrees, 0.890, 6.8 s). 38 is the knee.
    pub const THRESHOLD: f64 = 38.0;
    /// Largest trial move over h: 0.05 as the calibration; the step is then halved twice.
    pub const STEP: f64 = 0.05;
    /// Random trial moves per vertex and step: with the smoothing candidates, 4 reach the same
    /// smallest angle as 12 (h = 0.05 cube: 38.00 both; h = 0.04: 35.3 against 35.6), faster.
    pub const TRIES: usize = 4;
    /// Sweeps.
    pub const ROUNDS: usize = 8;
    /// The smoothing candidates first. On the jittered-BCC cube after the flips, h = 0.05
    /// (96 000 tets): random moves alone mean q 0.880, smallest 38.0 degrees, 0.51 s; smoothing
    /// alone 0.897 but 20.0 (it only spreads, never lifts the worst tet); both 0.895 and 38.0 in
    /// 0.36 s. h = 0.04 (188 000 tets): 0.881 / 36.4 degrees / 1.7 s against 0.897 / 35.3 / 1.2 s.
    pub const SMOOTH: bool = true;
}

/// What the perturbation did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PerturbReport {
    /// Moves kept.
    pub moves: usize,
    /// Sweeps run.
    pub rounds: usize,
}

/// The tets around each vertex, as a compressed list.
pub(super) struct Stars {
    offsets: Vec<usize>,
    tets: Vec<u32>,
}

impl Stars {
    pub(super) fn new(n: usize, tets: &[[u32; 4]]) -> Self {
        let mut offsets = vec![0usize; n + 1];
        for t in tets {
            for &v in t {
                offsets[v as usize + 1] += 1;
            }
        }
        for i in 0..n {
            offsets[i + 1] += offsets[i];
        }
        let mut fill = offsets.clone();
        let mut list = vec![0u32; offsets[n]];
        for (k, t) in tets.iter().enumerate() {
            for &v in t {
                list[fill[v as usize]] = k as u32;
                fill[v as usize] += 1;
            }
        }
        Stars {
            offsets,
            tets: list,
        }
    }

    pub(super) fn of(&self, v: u32) -> &[u32] {
        &self.tets[self.offsets[v as usize]..self.offsets[v as usize + 1]]
    }
}

/// The cosine of the smallest dihedral angle of tet `p` (the largest cosine of its six): one
/// `acos` per star instead of six per tet.
fn max_cos_dihedral(p: [&[f64; 3]; 4]) -> f64 {
    let sub = |a: &[f64; 3], b: &[f64; 3]| [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    let cross = |u: [f64; 3], v: [f64; 3]| {
        [
            u[1] * v[2] - u[2] * v[1],
            u[2] * v[0] - u[0] * v[2],
            u[0] * v[1] - u[1] * v[0],
        ]
    };
    let dot = |u: &[f64; 3], v: &[f64; 3]| u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
    // Outward normals of the faces opposite each vertex, unit length.
    let n: [[f64; 3]; 4] = std::array::from_fn(|k| {
        let f = super::tet_store::FACE[k];
        let m = cross(sub(p[f[1]], p[f[0]]), sub(p[f[2]], p[f[0]]));
        let l = dot(&m, &m).sqrt();
        if l > 0.0 {
            m.map(|x| x / l)
        } else {
            m
        }
    });
    let mut worst = -1.0f64;
    for k in 0..4 {
        for l in k + 1..4 {
            worst = worst.max(-dot(&n[k], &n[l]));
        }
    }
    worst
}

/// The cosine of the smallest dihedral angle of the tets `star` with vertex `v` at `at`, or
/// None when one of them is not positive or the cosine reaches `give_up` (no better than the
/// best so far).
fn star_quality(
    points: &[[f64; 3]],
    tets: &[[u32; 4]],
    star: &[u32],
    v: u32,
    at: &[f64; 3],
    give_up: f64,
) -> Option<f64> {
    let mut worst = -1.0f64;
    for &t in star {
        let w = tets[t as usize];
        let p = w.map(|u| if u == v { at } else { &points[u as usize] });
        worst = worst.max(max_cos_dihedral(p));
        if worst >= give_up || orient(p[0], p[1], p[2], p[3]) <= 0 {
            return None;
        }
    }
    Some(worst)
}

/// A random unit direction in the space `m` allows (None for a fixed point).
fn direction(m: Mobility, rng: &mut SplitMix64) -> Option<[f64; 3]> {
    let mut g = || 2.0 * rng.next_f64() - 1.0;
    match m {
        Mobility::Fixed => None,
        Mobility::Line(d) => {
            let s = if g() < 0.0 { -1.0 } else { 1.0 };
            Some(d.map(|x| s * x))
        }
        Mobility::Plane(u, v) => loop {
            let (a, b) = (g(), g());
            let l = (a * a + b * b).sqrt();
            if l > 1e-3 && l <= 1.0 {
                return Some(std::array::from_fn(|k| (a * u[k] + b * v[k]) / l));
            }
        },
        Mobility::Free => loop {
            let d = [g(), g(), g()];
            let l = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
            if l > 1e-3 && l <= 1.0 {
                return Some(d.map(|x| x / l));
            }
        },
    }
}

/// The move of `v` to the centroid of its star's other vertices, projected onto its mobility.
fn smooth_move(
    points: &[[f64; 3]],
    tets: &[[u32; 4]],
    star: &[u32],
    v: u32,
    m: Mobility,
) -> [f64; 3] {
    let mut c = [0.0; 3];
    let mut n = 0.0f64;
    for &t in star {
        for u in tets[t as usize] {
            if u != v {
                let p = points[u as usize];
                c = [c[0] + p[0], c[1] + p[1], c[2] + p[2]];
                n += 1.0;
            }
        }
    }
    let here = points[v as usize];
    m.project(std::array::from_fn(|i| c[i] / n.max(1.0) - here[i]))
}

/// Moves the vertices of the tets whose smallest dihedral angle is below `opts.threshold` (the
/// worst tets first), keeping a trial move of a vertex when it raises the smallest dihedral
/// angle of its star and leaves every tet of it positive. `h[v]` scales the moves of vertex `v`.
/// The tets are unchanged (same vertices, same order); sequential, so the result does not
/// depend on the thread count.
///
/// # Runtime
/// O(slivers x tries x star size) per sweep.
pub fn perturb_slivers(
    points: &mut [[f64; 3]],
    tets: &[[u32; 4]],
    mobility: &[Mobility],
    h: &[f64],
    opts: &PerturbOptions,
) -> PerturbReport {
    let stars = Stars::new(points.len(), tets);
    let mut rng = SplitMix64::new(opts.seed);
    let mut report = PerturbReport::default();
    let angle = |points: &[[f64; 3]], t: &[u32; 4]| min_dihedral(t.map(|v| &points[v as usize]));
    for _ in 0..opts.rounds {
        report.rounds += 1;
        let mut cands: Vec<(f64, u32)> = tets
            .iter()
            .enumerate()
            .map(|(k, t)| (angle(points, t), k as u32))
            .filter(|&(a, _)| a < opts.threshold)
            .collect();
        cands.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let mut moved = 0;
        for (_, k) in cands {
            let t = tets[k as usize];
            if angle(points, &t) >= opts.threshold {
                continue;
            }
            for v in t {
                if mobility[v as usize] == Mobility::Fixed {
                    continue;
                }
                let star = stars.of(v);
                let here = points[v as usize];
                let Some(mut best) = star_quality(points, tets, star, v, &here, 2.0) else {
                    continue;
                };
                let mut best_at = None;
                if opts.smooth {
                    let to = smooth_move(points, tets, star, v, mobility[v as usize]);
                    for f in [1.0, 0.5, 0.25] {
                        let at = std::array::from_fn(|i| here[i] + f * to[i]);
                        if let Some(c) = star_quality(points, tets, star, v, &at, best - 1e-9) {
                            best = c;
                            best_at = Some(at);
                        }
                    }
                }
                let mut step = opts.step * h[v as usize];
                for _ in 0..3 {
                    for _ in 0..opts.tries {
                        let Some(d) = direction(mobility[v as usize], &mut rng) else {
                            break;
                        };
                        let s = step * (0.25 + 0.75 * rng.next_f64());
                        let at = std::array::from_fn(|i| here[i] + s * d[i]);
                        // Kept only when the worst cosine drops by a margin (1e-9 in angle).
                        if let Some(c) = star_quality(points, tets, star, v, &at, best - 1e-9) {
                            best = c;
                            best_at = Some(at);
                        }
                    }
                    step *= 0.5;
                }
                if let Some(at) = best_at {
                    points[v as usize] = at;
                    moved += 1;
                }
            }
        }
        report.moves += moved;
        if moved == 0 {
            break;
        }
    }
    report
}
