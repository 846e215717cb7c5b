//! Bubble packing (the paper's section 2 and Fig. 2): bubbles of diameter h(x) are seeded
//! (corners, edges, interior), relaxed as the damped dynamic system m x'' + c x' = f (eq. 1)
//! under the proximity force of eq. 2, integrated by RK4, with population control adding and
//! deleting bubbles at the moments the system is stable. Written once over `[f64; D]`.

pub mod force;
pub use crate::geometry::kdtree;

pub mod seed2d;

pub use seed2d::{seed, segment_chains};

use crate::size::SizeField;
use crate::{Error, Result};
use force::{proximity_force, RANGE};
use kdtree::KdTree;
use rayon::prelude::*;

/// How a bubble may move.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Constraint {
    /// A corner: never moves, never deleted.
    Fixed,
    /// Slides along boundary segment (2D) or edge (3D) `k`.
    Edge(u32),
    /// On boundary segment `k` but never moves: the first bubble beside an acute corner, at
    /// the same distance from it on both edges, so that the wedge's tip triangle is isosceles
    /// (across a sharp wedge the first edge bubbles overlap, and sliding pushed one away).
    Pinned(u32),
    /// Moves in the plane of facet `k` (3D surface packing).
    Face(u32),
    /// Free, but kept inside the domain.
    Interior,
}

/// The bubbles, as a structure of arrays.
#[derive(Clone, Debug, Default)]
pub struct Bubbles<const D: usize> {
    /// Centres.
    pub pos: Vec<[f64; D]>,
    /// Velocities.
    pub vel: Vec<[f64; D]>,
    /// Radii, h/2 at the centre.
    pub radius: Vec<f64>,
    /// What each bubble may do.
    pub constraint: Vec<Constraint>,
}

impl<const D: usize> Bubbles<D> {
    /// Number of bubbles.
    pub fn len(&self) -> usize {
        self.pos.len()
    }

    /// True when there is no bubble.
    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }

    /// Adds a bubble at rest.
    pub fn push(&mut self, p: [f64; D], radius: f64, c: Constraint) {
        self.pos.push(p);
        self.vel.push([0.0; D]);
        self.radius.push(radius);
        self.constraint.push(c);
    }

    /// Keeps the bubbles for which `keep[i]` is true, in order.
    pub fn retain(&mut self, keep: &[bool]) {
        let mut k = 0;
        for i in 0..self.len() {
            if keep[i] {
                self.pos[k] = self.pos[i];
                self.vel[k] = self.vel[i];
                self.radius[k] = self.radius[i];
                self.constraint[k] = self.constraint[i];
                k += 1;
            }
        }
        self.pos.truncate(k);
        self.vel.truncate(k);
        self.radius.truncate(k);
        self.constraint.truncate(k);
    }
}

/// The constraints of a domain, as the packer needs them.
pub trait PackingDomain<const D: usize>: Sync {
    /// The part of a motion `v` that constraint `c` allows.
    fn tangent(&self, c: Constraint, v: [f64; D]) -> [f64; D];
    /// Where a bubble of `radius` that moved from `old` to `new` may stay: on its edge or
    /// face, inside.
    fn admit(&self, c: Constraint, new: [f64; D], old: [f64; D], radius: f64) -> [f64; D];
    /// True when `p` is strictly inside the domain.
    fn contains(&self, p: [f64; D]) -> bool;
    /// Distance from `p` to the boundary, or `limit` when it is farther than that.
    fn boundary_distance(&self, p: [f64; D], limit: f64) -> f64;
}

/// The packer's parameters; the defaults are the paper's (section 4: damping ratio 0.7; 2
/// population controls of 30 iterations each, as in its Fig. 8).
#[derive(Clone, Debug, PartialEq)]
pub struct PackingParams {
    /// c / (2 sqrt(m k0)).
    pub damping_ratio: f64,
    /// Add/delete passes.
    pub population_controls: usize,
    /// RK4 steps per relaxation pass (a pass stops earlier once the bubbles are at rest).
    pub iterations: usize,
    /// Allowed neighbour counts [lower, upper] of a bubble.
    pub neighbors: [usize; 2],
    /// Seed of the one random generator (jitter of inserted bubbles).
    pub seed: u64,
    /// Time step in units of 1 / omega0, omega0 = sqrt(k0 / m).
    pub time_step: f64,
    /// A pass is at rest when every |v| < tolerance * radius (per unit time).
    pub tolerance: f64,
    /// False: the baseline without dynamics (the initial bubbles are joined as they are).
    pub relax: bool,
    /// Refuse work beyond this many bubbles (absurd sizes).
    pub max_bubbles: usize,
    /// Cap h by the geometry's small features, graded (`size::features`; `packing.features`,
    /// on by default): a short edge, a narrow gap or a small hole gets elements of its size.
    pub features: bool,
    /// The limit on |grad h| of the sizes that the geometry's small features impose
    /// (`size.grading`).
    pub grading: f64,
    /// Sweeps of density-weighted ODT smoothing after packing (0 = none); 2 by default, measured:
    /// on the graded L-shape they raise the worst q from 0.59 to 0.78 for two re-triangulations.
    pub smoothing: usize,
}

impl Default for PackingParams {
    fn default() -> Self {
        PackingParams {
            damping_ratio: 0.7,
            population_controls: 2,
            iterations: 30,
            neighbors: [5, 8],
            seed: 1,
            time_step: 0.5,
            tolerance: 1e-3,
            relax: true,
            max_bubbles: 50_000_000,
            features: true,
            grading: crate::size::DEFAULT_GRADING,
            smoothing: 2,
        }
    }
}

/// What a packing did, for reports and progress.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PackingReport {
    /// Bubbles after seeding.
    pub seeded: usize,
    /// Bubbles at the end.
    pub bubbles: usize,
    /// Bubbles inserted and deleted by population control.
    pub inserted: usize,
    /// Bubbles deleted by population control.
    pub deleted: usize,
    /// RK4 steps taken in all passes.
    pub steps: usize,
    /// Largest |v| / r at the end of the last pass.
    pub final_velocity: f64,
    /// True when the last pass came to rest (under the tolerance) within its iterations.
    pub converged: bool,
    /// Seconds spent seeding.
    pub seconds_seed: f64,
    /// Seconds spent relaxing (dynamics and population control).
    pub seconds_relax: f64,
}

/// Neighbour lists in CSR form over pairs closer than `RANGE * (r_i + r_j) * (1 + skin)`,
/// rebuilt only when some bubble has moved far enough to change them (a Verlet list).
struct Neighbours<const D: usize> {
    start: Vec<u32>,
    list: Vec<u32>,
    anchor: Vec<[f64; D]>,
}

const SKIN: f64 = 0.5;

/// Fewest bubbles per parallel task: below this, waking threads costs more than it saves.
const PAR_MIN: usize = 2048;

impl<const D: usize> Neighbours<D> {
    fn build(b: &Bubbles<D>) -> Self {
        let tree = KdTree::new(&b.pos);
        // each bubble finds the partners no larger than itself; the larger one of a pair always
        // reaches the smaller, since RANGE (r_i + r_j) <= 2 RANGE r_i when r_j <= r_i
        let half: Vec<Vec<u32>> = (0..b.len())
            .into_par_iter()
            .with_min_len(PAR_MIN)
            .map(|i| {
                let ri = b.radius[i];
                let mut out = Vec::new();
                tree.within(&b.pos[i], 2.0 * RANGE * ri * (1.0 + SKIN), |j, d2| {
                    let j = j as usize;
                    if j == i {
                        return;
                    }
                    let rj = b.radius[j];
                    let smaller = rj < ri || (rj == ri && j > i);
                    let reach = RANGE * (ri + rj) * (1.0 + SKIN);
                    if smaller && d2 < reach * reach {
                        out.push(j as u32);
                    }
                });
                out
            })
            .collect();
        let n = b.len();
        let mut count = vec![0u32; n + 1];
        for (i, l) in half.iter().enumerate() {
            count[i + 1] += l.len() as u32;
            for &j in l {
                count[j as usize + 1] += 1;
            }
        }
        for i in 0..n {
            count[i + 1] += count[i];
        }
        let mut fill = count.clone();
        let mut list = vec![0u32; count[n] as usize];
        for (i, l) in half.iter().enumerate() {
            for &j in l {
                list[fill[i] as usize] = j;
                fill[i] += 1;
                list[fill[j as usize] as usize] = i as u32;
                fill[j as usize] += 1;
            }
        }
        let mut rows: Vec<&mut [u32]> = Vec::with_capacity(n);
        let mut rest = list.as_mut_slice();
        for i in 0..n {
            let (a, r) = rest.split_at_mut((count[i + 1] - count[i]) as usize);
            rows.push(a);
            rest = r;
        }
        rows.par_iter_mut()
            .with_min_len(PAR_MIN)
            .for_each(|r| r.sort_unstable());
        Neighbours {
            start: count,
            list,
            anchor: b.pos.clone(),
        }
    }

    fn of(&self, i: usize) -> &[u32] {
        &self.list[self.start[i] as usize..self.start[i + 1] as usize]
    }

    fn stale(&self, b: &Bubbles<D>) -> bool {
        (0..b.len()).into_par_iter().with_min_len(PAR_MIN).any(|i| {
            let d2 = crate::geometry::dist2(b.pos[i], self.anchor[i]);
            let lim = 0.5 * SKIN * RANGE * b.radius[i];
            d2 > lim * lim
        })
    }
}

/// The resultant proximity force on bubble `i` at positions `x` (eq. 1's f_i), projected on
/// what its constraint allows.
#[inline]
fn force_on<const D: usize, G: PackingDomain<D>>(
    i: usize,
    x: &[[f64; D]],
    b: &Bubbles<D>,
    nb: &Neighbours<D>,
    dom: &G,
) -> [f64; D] {
    let mut acc = [0.0; D];
    if matches!(b.constraint[i], Constraint::Fixed | Constraint::Pinned(_)) {
        return acc;
    }
    let xi = x[i];
    for &j in nb.of(i) {
        let xj = x[j as usize];
        let mut d = [0.0; D];
        let mut r2 = 0.0;
        for k in 0..D {
            d[k] = xi[k] - xj[k];
            r2 += d[k] * d[k];
        }
        let r0 = b.radius[i] + b.radius[j as usize];
        if r2 >= (RANGE * r0) * (RANGE * r0) || r2 == 0.0 {
            continue;
        }
        let r = r2.sqrt();
        let m = proximity_force(r, r0) / r;
        for k in 0..D {
            acc[k] += m * d[k];
        }
    }
    dom.tangent(b.constraint[i], acc)
}

/// A bubble after a step: position, velocity, radius, and whether it is still restless.
type Moved<const D: usize> = ([f64; D], [f64; D], f64, bool);

/// Relaxes the bubbles for at most `iterations` RK4 steps of eq. 1 (m = k0 = 1), stopping when
/// every bubble is at rest. Returns (steps, final max |v| / r).
///
/// Bubbles at rest whose neighbours are all at rest sleep: their forces cannot change, so
/// only the awake bubbles and their neighbours are integrated. A sleeper wakes as soon as a
/// moving neighbour pushes it harder than the tolerance. In a region already packed (most of a
/// uniform field) this skips nearly all the work.
pub fn relax<const D: usize, G: PackingDomain<D>>(
    b: &mut Bubbles<D>,
    dom: &G,
    size: &SizeField,
    params: &PackingParams,
    iterations: usize,
) -> Result<(usize, f64)> {
    let n = b.len();
    let c = 2.0 * params.damping_ratio; // c = 2 zeta sqrt(m k0)
    let dt = params.time_step;
    let tol = params.tolerance;
    let mut nb = Neighbours::build(b);
    let mut awake = vec![true; n];
    let mut xs = b.pos.clone();
    let mut vmax = f64::INFINITY;
    let mut steps = 0;
    for _ in 0..iterations {
        if nb.stale(b) {
            nb = Neighbours::build(b);
        }
        // the bubbles to integrate: the awake ones and their neighbours
        let mut compute = vec![false; n];
        for i in 0..n {
            if awake[i] {
                compute[i] = true;
                for &j in nb.of(i) {
                    compute[j as usize] = true;
                }
            }
        }
        let idx: Vec<u32> = (0..n as u32)
            .filter(|&i| {
                compute[i as usize]
                    && !matches!(
                        b.constraint[i as usize],
                        Constraint::Fixed | Constraint::Pinned(_)
                    )
            })
            .collect();
        let m = idx.len();
        if m == 0 {
            vmax = 0.0;
            break;
        }
        // RK4 on x' = v, v' = f(x) - c v, over the compact set `idx`
        let mut kx = [
            vec![[0.0; D]; m],
            vec![[0.0; D]; m],
            vec![[0.0; D]; m],
            vec![[0.0; D]; m],
        ];
        let mut kv = [
            vec![[0.0; D]; m],
            vec![[0.0; D]; m],
            vec![[0.0; D]; m],
            vec![[0.0; D]; m],
        ];
        let mut f0 = vec![0.0f64; m];
        for s in 0..4 {
            let a = [0.0, 0.5 * dt, 0.5 * dt, dt][s];
            let (done, rest) = kx.split_at_mut(s);
            let (donev, restv) = kv.split_at_mut(s);
            let prev = if s == 0 {
                None
            } else {
                Some((&done[s - 1], &donev[s - 1]))
            };
            // stage positions and velocities of the integrated bubbles
            let stage: Vec<([f64; D], [f64; D])> = (0..m)
                .into_par_iter()
                .with_min_len(PAR_MIN)
                .map(|t| {
                    let i = idx[t] as usize;
                    let (mut x, mut v) = (b.pos[i], b.vel[i]);
                    if let Some((px, pv)) = prev {
                        for k in 0..D {
                            x[k] += a * px[t][k];
                            v[k] += a * pv[t][k];
                        }
                    }
                    (x, v)
                })
                .collect();
            for t in 0..m {
                xs[idx[t] as usize] = stage[t].0;
            }
            let (ox, ov) = (&mut rest[0], &mut restv[0]);
            let xs_ref = &xs;
            ox.par_iter_mut()
                .zip(ov.par_iter_mut())
                .zip(f0.par_iter_mut())
                .enumerate()
                .with_min_len(PAR_MIN)
                .for_each(|(t, ((dx, dv), fmag))| {
                    let i = idx[t] as usize;
                    let f = force_on(i, xs_ref, b, &nb, dom);
                    let v = stage[t].1;
                    *dx = v;
                    for k in 0..D {
                        dv[k] = f[k] - c * v[k];
                    }
                    if s == 0 {
                        *fmag = f.iter().map(|a| a * a).sum::<f64>().sqrt();
                    }
                });
        }
        let w = dt / 6.0;
        let results: Vec<Result<Moved<D>>> = (0..m)
            .into_par_iter()
            .with_min_len(PAR_MIN)
            .map(|t| {
                let i = idx[t] as usize;
                let old = b.pos[i];
                let mut nx = old;
                let mut v = b.vel[i];
                for k in 0..D {
                    nx[k] +=
                        w * (kx[0][t][k] + 2.0 * kx[1][t][k] + 2.0 * kx[2][t][k] + kx[3][t][k]);
                    v[k] += w * (kv[0][t][k] + 2.0 * kv[1][t][k] + 2.0 * kv[2][t][k] + kv[3][t][k]);
                }
                let admitted = dom.admit(b.constraint[i], nx, old, b.radius[i]);
                if admitted != nx {
                    // stopped by the boundary: drop the velocity that pushed it out
                    v = [0.0; D];
                }
                let r = 0.5 * size.h_checked_near(&admitted, 2.0 * b.radius[i])?;
                let speed = v.iter().map(|a| a * a).sum::<f64>().sqrt() / r;
                let restless = speed >= tol || f0[t] / r >= tol;
                Ok((admitted, v, r, restless))
            })
            .collect();
        let mut worst: f64 = 0.0;
        awake.iter_mut().for_each(|a| *a = false);
        for (t, res) in results.into_iter().enumerate() {
            let (x, v, r, restless) = res?;
            let i = idx[t] as usize;
            b.pos[i] = x;
            xs[i] = x;
            b.vel[i] = v;
            b.radius[i] = r;
            awake[i] = restless;
            worst = worst.max(v.iter().map(|a| a * a).sum::<f64>().sqrt() / r);
        }
        steps += 1;
        vmax = worst;
        if std::env::var_os("BUBBLEMESH_TRACE").is_some() {
            eprintln!(
                "step {steps}: integrated {m} of {n}, awake {}, vmax {vmax:.2e}",
                awake.iter().filter(|a| **a).count()
            );
        }
        if vmax < tol && !awake.iter().any(|a| *a) {
            break;
        }
    }
    Ok((steps, vmax))
}

/// Population control (the paper's section 2.3): deletes a bubble that has more neighbours than
/// the upper bound or overlaps another heavily, and inserts bubbles where one has fewer than the
/// lower bound or (2D) an angular gap between neighbours wider than a lattice can leave, which
/// catches the single vacancies the count cannot see. Only interior bubbles are deleted or added.
/// Returns (inserted, deleted).
pub fn population_control<const D: usize, G: PackingDomain<D>>(
    b: &mut Bubbles<D>,
    dom: &G,
    size: &SizeField,
    params: &PackingParams,
    rng: &mut SplitMix64,
) -> Result<(usize, usize)> {
    let n = b.len();
    let tree = KdTree::new(&b.pos);
    let [lower, upper] = params.neighbors;
    // neighbours within the proximity range: RANGE r0 counts the six of a hexagonal lattice
    // (at r0) but not the next ring (at sqrt(3) r0)
    let near: Vec<Vec<(u32, f64)>> = (0..n)
        .into_par_iter()
        .with_min_len(PAR_MIN)
        .map(|i| {
            let mut out = Vec::new();
            let ri = b.radius[i];
            tree.within(&b.pos[i], 4.0 * RANGE * ri, |j, d2| {
                let j = j as usize;
                let r0 = ri + b.radius[j];
                if j != i && d2 < (RANGE * r0) * (RANGE * r0) * 0.99 {
                    out.push((j as u32, d2.sqrt() / r0));
                }
            });
            out.sort_by_key(|a| a.0);
            out
        })
        .collect();
    // deletion: crowded bubbles first, never two neighbours in one pass
    let mut keep = vec![true; n];
    let mut touched = vec![false; n];
    let mut order: Vec<usize> = (0..n)
        .filter(|&i| b.constraint[i] == Constraint::Interior)
        .collect();
    order.sort_by_key(|&i| (std::cmp::Reverse(near[i].len()), i));
    for &i in &order {
        if touched[i] {
            continue;
        }
        let crowded = near[i].len() > upper;
        let overlap = near[i].iter().any(|&(j, w)| w < 0.6 && keep[j as usize]);
        let off = dom.boundary_distance(b.pos[i], b.radius[i]) < 0.6 * b.radius[i];
        if crowded || overlap || off {
            keep[i] = false;
            for &(j, _) in &near[i] {
                touched[j as usize] = true;
            }
        }
    }
    let deleted = keep.iter().filter(|k| !**k).count();
    // insertion candidates, from the bubbles that stay
    let mut cand: Vec<[f64; D]> = Vec::new();
    for i in 0..n {
        if !keep[i] {
            continue;
        }
        let nbrs: Vec<u32> = near[i]
            .iter()
            .filter(|a| keep[a.0 as usize])
            .map(|a| a.0)
            .collect();
        let h = 2.0 * b.radius[i];
        if b.constraint[i] == Constraint::Interior && nbrs.len() < lower {
            // fewer than the lower bound: fill the widest gap, or anywhere if alone
            if let Some(p) = widest_gap(&b.pos, i, &nbrs, h, 0.0, rng) {
                cand.push(p);
            }
        } else if D == 2 {
            if let Some(p) = widest_gap(&b.pos, i, &nbrs, h, 110f64.to_radians(), rng) {
                cand.push(p);
            }
        }
    }
    b.retain(&keep);
    // accept candidates inside, far enough from every bubble and from each other
    let tree = KdTree::new(&b.pos);
    let mut added: Vec<([f64; D], f64)> = Vec::new();
    for p in cand {
        if !dom.contains(p) {
            continue;
        }
        let r = 0.5 * size.h_checked(&p)?;
        if dom.boundary_distance(p, 2.0 * r) < 1.2 * r {
            continue;
        }
        let mut ok = true;
        tree.within(&p, 2.0 * RANGE * r, |j, d2| {
            let r0 = r + b.radius[j as usize];
            if d2 < (0.75 * r0) * (0.75 * r0) {
                ok = false;
            }
        });
        if ok {
            ok = added.iter().all(|(q, rq)| {
                let r0 = r + rq;
                crate::geometry::dist2(*q, p) >= (0.75 * r0) * (0.75 * r0)
            });
        }
        if ok {
            added.push((p, r));
        }
    }
    let inserted = added.len();
    for (p, r) in added {
        b.push(p, r, Constraint::Interior);
    }
    if b.len() > params.max_bubbles {
        return Err(Error::input(format!(
            "the size field asks for more than {} bubbles (packing.max_bubbles)",
            params.max_bubbles
        )));
    }
    Ok((inserted, deleted))
}

/// In 2D: the point at distance h from bubble i along the bisector of the widest angular gap
/// between its neighbours, when that gap is wider than `min_gap`. In 3D: a point at distance h
/// in a random direction (only used for bubbles short of neighbours).
fn widest_gap<const D: usize>(
    pos: &[[f64; D]],
    i: usize,
    nbrs: &[u32],
    h: f64,
    min_gap: f64,
    rng: &mut SplitMix64,
) -> Option<[f64; D]> {
    let xi = pos[i];
    let mut out = xi;
    if D != 2 {
        if min_gap > 0.0 {
            return None;
        }
        let mut d = [0.0; D];
        let mut l = 0.0;
        for v in d.iter_mut() {
            *v = rng.next_f64() - 0.5;
            l += *v * *v;
        }
        let l = l.sqrt().max(1e-12);
        for k in 0..D {
            out[k] += h * d[k] / l;
        }
        return Some(out);
    }
    let mut ang: Vec<f64> = nbrs
        .iter()
        .map(|&j| (pos[j as usize][1] - xi[1]).atan2(pos[j as usize][0] - xi[0]))
        .collect();
    let bis = if ang.is_empty() {
        rng.next_f64() * std::f64::consts::TAU
    } else {
        ang.sort_by(f64::total_cmp);
        let mut best = (f64::NEG_INFINITY, 0.0);
        for k in 0..ang.len() {
            let a = ang[k];
            let b = if k + 1 < ang.len() {
                ang[k + 1]
            } else {
                ang[0] + std::f64::consts::TAU
            };
            if b - a > best.0 {
                best = (b - a, 0.5 * (a + b));
            }
        }
        if best.0 <= min_gap {
            return None;
        }
        best.1
    };
    out[0] += h * bis.cos();
    out[1] += h * bis.sin();
    Some(out)
}

/// Drops every bubble that sits exactly where another one does (a corner's or an edge
/// bubble's place wins over an interior one's), so that the Delaunay step sees distinct points.
/// Returns how many were dropped.
pub fn remove_coincident<const D: usize>(b: &mut Bubbles<D>) -> usize {
    let rank = |c: Constraint| match c {
        Constraint::Fixed | Constraint::Pinned(_) => 0,
        Constraint::Edge(_) => 1,
        Constraint::Face(_) => 2,
        Constraint::Interior => 3,
    };
    let mut order: Vec<usize> = (0..b.len()).collect();
    order.sort_by(|&i, &j| {
        b.pos[i]
            .iter()
            .zip(&b.pos[j])
            .map(|(x, y)| x.total_cmp(y))
            .find(|o| o.is_ne())
            .unwrap_or(std::cmp::Ordering::Equal)
            .then(rank(b.constraint[i]).cmp(&rank(b.constraint[j])))
            .then(i.cmp(&j))
    });
    let mut keep = vec![true; b.len()];
    for w in order.windows(2) {
        if b.pos[w[0]] == b.pos[w[1]] {
            keep[w[1]] = false;
        }
    }
    let dropped = keep.iter().filter(|k| !**k).count();
    if dropped > 0 {
        b.retain(&keep);
    }
    dropped
}

/// The one random generator (SplitMix64): small, fast, and the same on every platform.
#[derive(Clone, Debug)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// A generator from a seed.
    pub fn new(seed: u64) -> Self {
        SplitMix64(seed)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E3779B97F4A7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58476D1CE4E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D049BB133111EB);
        z ^ (z >> 31)
    }

    /// A uniform number in [0, 1).
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// The paper's Fig. 2 after seeding: relax, control the population, relax again, as many times
/// as `population_controls`, then a last relaxation.
pub fn pack<const D: usize, G: PackingDomain<D>>(
    b: &mut Bubbles<D>,
    dom: &G,
    size: &SizeField,
    params: &PackingParams,
    report: &mut PackingReport,
    progress: &mut dyn FnMut(&str),
) -> Result<()> {
    let t = std::time::Instant::now();
    report.seeded = b.len();
    if params.relax {
        let mut rng = SplitMix64::new(params.seed);
        for pass in 0..=params.population_controls {
            progress(&format!(
                "relaxation pass {} of {}",
                pass + 1,
                params.population_controls + 1
            ));
            let (steps, v) = relax(b, dom, size, params, params.iterations)?;
            report.steps += steps;
            report.final_velocity = v;
            report.converged = v < params.tolerance;
            if pass < params.population_controls {
                let tp = std::time::Instant::now();
                let (ins, del) = population_control(b, dom, size, params, &mut rng)?;
                if std::env::var_os("BUBBLEMESH_TRACE").is_some() {
                    eprintln!(
                        "population control: +{ins} -{del} in {:.3}s",
                        tp.elapsed().as_secs_f64()
                    );
                }
                report.inserted += ins;
                report.deleted += del;
            }
        }
    }
    report.bubbles = b.len();
    report.seconds_relax = t.elapsed().as_secs_f64();
    Ok(())
}
