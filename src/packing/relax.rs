//! The relaxation of the paper's section 2.2: RK4 steps of the damped system of eq. 1 until the
//! bubbles are at rest (eq. 3, f_i = 0) or the step budget is spent, integrating only the
//! bubbles that are still restless and their neighbours.

use super::integrate::{force_on, norm, Rk4, State};
use super::neighbours::Neighbours;
use super::tunables::{H_REFRESH, PAR_MIN};
use super::{Bubbles, PackingDomain, PackingParams};
use crate::size::SizeField;
use crate::Result;
use rayon::prelude::*;

/// A bubble after a step: position, velocity, radius, whether it is still restless, and
/// whether its radius was looked up afresh.
type Moved<const D: usize> = ([f64; D], [f64; D], f64, bool, bool);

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
    let rk4 = Rk4::new(params.damping_ratio, params.time_step);
    let tol = params.tolerance;
    let mut nb = Neighbours::build(b);
    let mut awake = vec![true; n];
    // every bubble's position, for the stages' forces; equal to `b.pos` between steps
    let mut xs = b.pos.clone();
    // where each radius was last looked up: h is looked up again only when a bubble has moved
    // H_REFRESH radii from there, as the size field costs more than the dynamics
    let mut h_at = b.pos.clone();
    let mut vmax = f64::INFINITY;
    let mut steps = 0;
    for _ in 0..iterations {
        nb.refresh(b);
        let idx = integrated(b, &nb, &awake);
        if idx.is_empty() {
            vmax = 0.0;
            break;
        }
        let (moved, f0) = rk4.step(&b.pos, &b.vel, &idx, &mut xs, |i, x| {
            force_on(i, x, b, &nb, dom)
        });
        let settled = settle(b, dom, size, tol, (&h_at, H_REFRESH), &idx, &moved, &f0);
        vmax = commit(b, &mut xs, &mut h_at, &mut awake, &idx, settled)?;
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
    Ok((steps, vmax))
}

/// The stopping rule of a relaxation: no bubble moves faster than the tolerance, in radii per
/// unit time, and none is restless.
fn at_rest(vmax: f64, tol: f64, awake: &[bool]) -> bool {
    vmax < tol && !awake.iter().any(|a| *a)
}

/// The bubbles to integrate: the awake ones and their neighbours, less those that never move.
fn integrated<const D: usize>(b: &Bubbles<D>, nb: &Neighbours<D>, awake: &[bool]) -> Vec<u32> {
    let n = b.len();
    let mut compute = vec![false; n];
    for i in 0..n {
        if awake[i] {
            compute[i] = true;
            for &j in nb.of(i) {
                compute[j as usize] = true;
            }
        }
    }
    (0..n as u32)
        .filter(|&i| compute[i as usize] && !b.constraint[i as usize].is_held())
        .collect()
}

/// The integrated bubbles after their step: where their constraints admit them (a bubble
/// stopped by the boundary loses the velocity that pushed it out), their radius h/2 there, and
/// whether they are still restless (|v| or the step's initial |f| at least the tolerance, in
/// radii). A radius is looked up again only for a bubble `refresh` radii or more from where it
/// last was (`h_at`).
#[allow(clippy::too_many_arguments)]
fn settle<const D: usize, G: PackingDomain<D>>(
    b: &Bubbles<D>,
    dom: &G,
    size: &SizeField,
    tol: f64,
    (h_at, refresh): (&[[f64; D]], f64),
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
            let admitted = dom.admit(b.constraint[i], nx, b.pos[i], b.radius[i]);
            if admitted != nx {
                v = [0.0; D];
            }
            let lim = refresh * b.radius[i];
            let fresh = crate::geometry::dist2(admitted, h_at[i]) >= lim * lim;
            let r = if fresh {
                0.5 * size.h_checked_near(&admitted, 2.0 * b.radius[i])?
            } else {
                b.radius[i]
            };
            let restless = norm(v) / r >= tol || f0[t] / r >= tol;
            Ok((admitted, v, r, restless, fresh))
        })
        .collect()
}

/// Moves the integrated bubbles to their settled states, in order, and leaves awake only the
/// restless ones. Returns the largest |v| / r.
fn commit<const D: usize>(
    b: &mut Bubbles<D>,
    xs: &mut [[f64; D]],
    h_at: &mut [[f64; D]],
    awake: &mut [bool],
    idx: &[u32],
    settled: Vec<Result<Moved<D>>>,
) -> Result<f64> {
    let mut worst: f64 = 0.0;
    awake.fill(false);
    for (t, res) in settled.into_iter().enumerate() {
        let (x, v, r, restless, fresh) = res?;
        let i = idx[t] as usize;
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
