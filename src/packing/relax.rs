//! The relaxation of the paper's section 2.2: RK4 steps of the damped system of eq. 1 until the
//! bubbles are at rest (eq. 3, f_i = 0) or the step budget is spent, integrating only the
//! bubbles that are still restless and their neighbours.

use super::force::RANGE;
use super::integrate::{force_on, norm, EachBubble, PairForces, Rk4, State};
use super::neighbours::{Neighbours, PairMap, Refresh, Triangulate};
use super::tunables::{H_REFRESH, PAIRWISE, PAIRWISE_MAX, PAR_MIN, SKIN};
use super::{Bubbles, Constraint, PackingDomain, PackingParams};
use crate::size::SizeField;
use crate::Result;
use rayon::prelude::*;

/// The clearance kept is this fraction of the boundary distance, a margin for the rounding of
/// the two tests (distance and ray parity) against each other.
const CLEAR_SHRINK: f64 = 0.999;

/// The boundary distance is looked for up to this many radii (farther counts as that far).
const CLEAR_REACH: f64 = 8.0;

/// A bubble after a step: position, velocity, radius, whether it is still restless, whether
/// its radius was looked up afresh, and its new boundary clearance when one was measured.
type Moved<const D: usize> = ([f64; D], [f64; D], f64, bool, bool, Option<f64>);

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
    relax_with(b, dom, size, params, iterations, None)
}

/// [`relax`] with the force acting between the neighbours of the caller's triangulation `tri`
/// (3D: between every pair in range a packing collapses, see
/// [`DELAUNAY_SKIN`](super::tunables::DELAUNAY_SKIN)), or in range without one.
pub fn relax_with<const D: usize, G: PackingDomain<D>>(
    b: &mut Bubbles<D>,
    dom: &G,
    size: &SizeField,
    params: &PackingParams,
    iterations: usize,
    tri: Option<&Triangulate<'_, D>>,
) -> Result<(usize, f64)> {
    let n = b.len();
    let rk4 = Rk4::new(params.damping_ratio, params.time_step);
    let tol = params.tolerance;
    let mut nb = Neighbours::build_with(b, tri);
    let mut awake = vec![true; n];
    // every bubble's position, for the stages' forces; equal to `b.pos` between steps
    let mut xs = b.pos.clone();
    // where each radius was last looked up: h is looked up again only when a bubble has moved
    // H_REFRESH radii from there, as the size field costs more than the dynamics
    let mut h_at = b.pos.clone();
    // a point known inside and its distance to the boundary: an interior bubble that stays
    // closer to it than that is inside without the domain's test (negative: not known)
    let mut clear_at = b.pos.clone();
    let mut clear = vec![-1.0f64; n];
    // the lists' pairs (None inside: the rows are not symmetric), made again after a refresh,
    // and each pair's force of a stage
    let mut pair_map: Option<Option<PairMap>> = None;
    let mut pair_f: Vec<[f64; D]> = Vec::new();
    let mut vmax = f64::INFINITY;
    let mut steps = 0;
    let (mut rebuilds, mut repairs) = (0, 0);
    let mut rebuild_secs = 0.0;
    for _ in 0..iterations {
        let tr = std::time::Instant::now();
        let refreshed = match nb.refresh_with(b, tri) {
            Refresh::None => false,
            Refresh::Local => {
                repairs += 1;
                true
            }
            Refresh::Full => {
                rebuilds += 1;
                true
            }
        };
        rebuild_secs += tr.elapsed().as_secs_f64();
        let idx = integrated(b, &nb, &awake);
        if idx.is_empty() {
            vmax = 0.0;
            break;
        }
        if refreshed {
            pair_map = None;
        }
        let (bb, nbr) = (&*b, &nb);
        let each = |i: usize, x: &[[f64; D]]| force_on(i, x, bb, nbr, dom);
        let (moved, f0) = if n <= PAIRWISE_MAX && idx.len() as f64 >= PAIRWISE * n as f64 {
            if pair_map.is_none() {
                pair_map = Some(nb.pair_map());
            }
            match pair_map.as_ref().and_then(|m| m.as_ref()) {
                Some(map) => {
                    let mut forces = PairForces {
                        b: bb,
                        nb: nbr,
                        map,
                        dom,
                        f: &mut pair_f,
                    };
                    rk4.step(&bb.pos, &bb.vel, &idx, &mut xs, &mut forces)
                }
                None => rk4.step(&bb.pos, &bb.vel, &idx, &mut xs, &mut EachBubble(each)),
            }
        } else {
            rk4.step(&bb.pos, &bb.vel, &idx, &mut xs, &mut EachBubble(each))
        };
        let settled = settle(
            b,
            dom,
            size,
            tol,
            (&h_at, H_REFRESH),
            (&clear_at, &clear),
            &idx,
            &moved,
            &f0,
        );
        vmax = commit(
            b,
            &mut xs,
            &mut h_at,
            (&mut clear_at, &mut clear),
            &mut awake,
            &idx,
            settled,
        )?;
        steps += 1;
        if params.trace {
            eprintln!(
                "step {steps}: integrated {} of {n}, awake {}, vmax {vmax:.2e}",
                idx.len(),
                awake.iter().filter(|a| **a).count()
            );
        }
        if at_rest(vmax, tol, &awake) {
            break;
        }
    }
    if params.trace {
        eprintln!(
            "relaxation pass: {steps} steps, {rebuilds} neighbour list rebuilds and {repairs} \
             repairs in {rebuild_secs:.3}s"
        );
    }
    Ok((steps, vmax))
}

/// The stopping rule of a relaxation: no bubble moves faster than the tolerance, in radii per
/// unit time, and none is restless.
fn at_rest(vmax: f64, tol: f64, awake: &[bool]) -> bool {
    vmax < tol && !awake.iter().any(|a| *a)
}

/// The bubbles to integrate: the awake ones and their neighbours within the Verlet lists'
/// reach, RANGE (1 + SKIN) r0, at their present positions, less those that never move. The
/// distance test, not list membership, decides, so that the laxer rebuild rule (a list may be
/// older, and hold pairs that have since parted) does not integrate more bubbles. Waking only the neighbours within the force's range (RANGE r0) integrated
/// 12 % fewer bubble-steps on graded_1e5 but made the slit of tests/mesh2d.rs chaotic: its
/// worst q 0.62, 0.27, 0.24 at 1, 1.1, 1.25 times the force's range against 0.71 at the
/// lists' reach (0.70 before).
fn integrated<const D: usize>(b: &Bubbles<D>, nb: &Neighbours<D>, awake: &[bool]) -> Vec<u32> {
    let compute: Vec<bool> = (0..b.len())
        .into_par_iter()
        .with_min_len(PAR_MIN)
        .map(|i| {
            !b.constraint[i].is_held()
                && (awake[i]
                    || nb.of(i).iter().any(|&j| {
                        let j = j as usize;
                        let reach = RANGE * (1.0 + SKIN) * (b.radius[i] + b.radius[j]);
                        awake[j] && crate::geometry::dist2(b.pos[i], b.pos[j]) < reach * reach
                    }))
        })
        .collect();
    (0..b.len() as u32)
        .filter(|&i| compute[i as usize])
        .collect()
}

/// The integrated bubbles after their step: where their constraints admit them (a bubble
/// stopped by the boundary loses the velocity that pushed it out), their radius h/2 there, and
/// whether they are still restless (|v| or the step's initial |f| at least the tolerance, in
/// radii). A radius is looked up again only for a bubble `refresh` radii or more from where it
/// last was (`h_at`). An interior bubble that stays closer to `clear_at` than its clearance
/// (a boundary distance measured there) is inside without the domain's ray-parity test, which
/// had taken 9 % of graded_1e5's time; the result is the same.
#[allow(clippy::too_many_arguments)]
fn settle<const D: usize, G: PackingDomain<D>>(
    b: &Bubbles<D>,
    dom: &G,
    size: &SizeField,
    tol: f64,
    (h_at, refresh): (&[[f64; D]], f64),
    (clear_at, clear): (&[[f64; D]], &[f64]),
    idx: &[u32],
    moved: &[State<D>],
    f0: &[f64],
) -> Vec<Result<Moved<D>>> {
    (0..idx.len())
        .into_par_iter()
        .with_min_len(PAR_MIN)
        .map(|t| {
            let i = idx[t] as usize;
            let (nx, mut v) = moved[t];
            let interior = matches!(b.constraint[i], Constraint::Interior);
            let inside = interior
                && clear[i] > 0.0
                && crate::geometry::dist2(nx, clear_at[i]) < clear[i] * clear[i];
            let admitted = if inside {
                nx
            } else {
                dom.admit(b.constraint[i], nx, b.pos[i], b.radius[i])
            };
            if admitted != nx {
                v = [0.0; D];
            }
            // a new clearance where the bubble is now, when it is inside and has left half the
            // old one (or had none)
            let clearance = (interior
                && !inside
                && admitted == nx
                && (clear[i] < 0.0
                    || crate::geometry::dist2(nx, clear_at[i])
                        >= (0.5 * clear[i]).max(b.radius[i]).powi(2)))
            .then(|| CLEAR_SHRINK * dom.boundary_distance(nx, CLEAR_REACH * b.radius[i]));
            let lim = refresh * b.radius[i];
            let fresh = crate::geometry::dist2(admitted, h_at[i]) >= lim * lim;
            let r = if fresh {
                0.5 * size.h_checked_near(&admitted, 2.0 * b.radius[i])?
            } else {
                b.radius[i]
            };
            let restless = norm(v) / r >= tol || f0[t] / r >= tol;
            Ok((admitted, v, r, restless, fresh, clearance))
        })
        .collect()
}

/// Moves the integrated bubbles to their settled states, in order, and leaves awake only the
/// restless ones. Returns the largest |v| / r.
fn commit<const D: usize>(
    b: &mut Bubbles<D>,
    xs: &mut [[f64; D]],
    h_at: &mut [[f64; D]],
    (clear_at, clear): (&mut [[f64; D]], &mut [f64]),
    awake: &mut [bool],
    idx: &[u32],
    settled: Vec<Result<Moved<D>>>,
) -> Result<f64> {
    let mut worst: f64 = 0.0;
    awake.fill(false);
    for (t, res) in settled.into_iter().enumerate() {
        let (x, v, r, restless, fresh, clearance) = res?;
        let i = idx[t] as usize;
        if let Some(c) = clearance {
            clear_at[i] = x;
            clear[i] = c;
        }
        if fresh {
            h_at[i] = x;
        }
        b.pos[i] = x;
        xs[i] = x;
        b.vel[i] = v;
        b.radius[i] = r;
        awake[i] = restless;
        worst = worst.max(norm(v) / r);
    }
    Ok(worst)
}
