//! The integrator of the bubbles' motion: eq. 1 with m = k0 = 1 as the first-order system
//! x' = v, v' = f(x) - c v, c = 2 zeta (the damping), advanced by the classical RK4 step that
//! the paper names (section 2.2), with f the resultant proximity force of eq. 2.

use super::force::{proximity_force, RANGE};
use super::neighbours::Neighbours;
use super::tunables::PAR_MIN;
use super::{Bubbles, PackingDomain};
use rayon::prelude::*;

/// A bubble's state in the first-order system: position and velocity.
pub(super) type State<const D: usize> = ([f64; D], [f64; D]);

/// |a|.
#[inline]
pub(super) fn norm<const D: usize>(a: [f64; D]) -> f64 {
    a.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// The resultant proximity force on bubble `i` at positions `x` (eq. 1's f_i), projected on
/// what its constraint allows.
#[inline]
pub(super) fn force_on<const D: usize, G: PackingDomain<D>>(
    i: usize,
    x: &[[f64; D]],
    b: &Bubbles<D>,
    nb: &Neighbours<D>,
    dom: &G,
) -> [f64; D] {
    let mut acc = [0.0; D];
    if b.constraint[i].is_held() {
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

/// y + a k.
#[inline]
fn axpy<const D: usize>(mut y: [f64; D], a: f64, k: [f64; D]) -> [f64; D] {
    for d in 0..D {
        y[d] += a * k[d];
    }
    y
}

/// RK4's update y + w (k1 + 2 k2 + 2 k3 + k4), w = dt / 6.
#[inline]
fn rk4_update<const D: usize>(mut y: [f64; D], w: f64, k: [[f64; D]; 4]) -> [f64; D] {
    for d in 0..D {
        y[d] += w * (k[0][d] + 2.0 * k[1][d] + 2.0 * k[2][d] + k[3][d]);
    }
    y
}

/// The RK4 step of the damped system of eq. 1.
pub(super) struct Rk4 {
    /// c = 2 zeta sqrt(m k0), with m = k0 = 1.
    damping: f64,
    /// In units of 1 / omega0.
    dt: f64,
}

impl Rk4 {
    /// The step for damping ratio zeta and time step dt.
    pub(super) fn new(damping_ratio: f64, time_step: f64) -> Self {
        Rk4 {
            damping: 2.0 * damping_ratio,
            dt: time_step,
        }
    }

    /// The slope of a state of velocity `v` under force `f`: (x', v') = (v, f - c v).
    #[inline]
    fn slope<const D: usize>(&self, v: [f64; D], f: [f64; D]) -> State<D> {
        let mut dv = [0.0; D];
        for k in 0..D {
            dv[k] = f[k] - self.damping * v[k];
        }
        (v, dv)
    }

    /// One step of the bubbles `idx` from positions `x` and velocities `v`, the others held
    /// where they are; `force(i, positions)` is the force on bubble i. `xs` holds every bubble's
    /// position on entry (equal to `x`) and the last stage's positions of `idx` on return.
    /// Returns the new states of `idx`, before their constraints admit them, and |f| at the
    /// start of the step.
    pub(super) fn step<const D: usize, F>(
        &self,
        x: &[[f64; D]],
        v: &[[f64; D]],
        idx: &[u32],
        xs: &mut [[f64; D]],
        force: F,
    ) -> (Vec<State<D>>, Vec<f64>)
    where
        F: Fn(usize, &[[f64; D]]) -> [f64; D] + Sync,
    {
        let m = idx.len();
        let dt = self.dt;
        let w = dt / 6.0;
        // stage s starts from the state plus nodes[s] times stage s-1's slope
        let nodes = [0.0, 0.5 * dt, 0.5 * dt, dt];
        let zero = ([0.0; D], [0.0; D]);
        let mut k: [Vec<State<D>>; 4] = std::array::from_fn(|_| vec![zero; m]);
        let mut f0 = vec![0.0f64; m];
        let mut stage: Vec<State<D>> = idx
            .iter()
            .map(|&i| (x[i as usize], v[i as usize]))
            .collect();
        for t in 0..m {
            xs[idx[t] as usize] = stage[t].0;
        }
        // each bubble's next stage (or, after the last, its new state) is made in the loop that
        // finds its slope: one parallel loop a stage, where a second had built the stage's
        // states (9 loops a step -> 4)
        let mut next: Vec<State<D>> = vec![zero; m];
        for s in 0..4 {
            let (done, rest) = k.split_at_mut(s);
            let done = &*done;
            let xs_ref = &*xs;
            let here = &stage;
            rest[0]
                .par_iter_mut()
                .zip(f0.par_iter_mut())
                .zip(next.par_iter_mut())
                .enumerate()
                .with_min_len(PAR_MIN)
                .for_each(|(t, ((slope, fmag), after))| {
                    let i = idx[t] as usize;
                    let f = force(i, xs_ref);
                    *slope = self.slope(here[t].1, f);
                    if s == 0 {
                        *fmag = norm(f);
                    }
                    *after = if s < 3 {
                        let a = nodes[s + 1];
                        (axpy(x[i], a, slope.0), axpy(v[i], a, slope.1))
                    } else {
                        let ks = [done[0][t], done[1][t], done[2][t], *slope];
                        (
                            rk4_update(x[i], w, ks.map(|s| s.0)),
                            rk4_update(v[i], w, ks.map(|s| s.1)),
                        )
                    };
                });
            std::mem::swap(&mut stage, &mut next);
            if s < 3 {
                for t in 0..m {
                    xs[idx[t] as usize] = stage[t].0;
                }
            }
        }
        let moved = stage;
        (moved, f0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Free bubbles (no force) obey v' = -c v: one RK4 step multiplies v by the degree-4
    /// Taylor polynomial of exp(-c dt), and moves x by the integral of v to the same order.
    #[test]
    fn rk4_step_of_the_damping_alone() {
        let rk4 = Rk4::new(0.7, 0.5);
        let (x, v) = (vec![[0.0, 1.0], [2.0, 0.0]], vec![[1.0, -2.0], [0.0, 0.0]]);
        let mut xs = x.clone();
        let (moved, f0) = rk4.step(&x, &v, &[0], &mut xs, |_, _| [0.0; 2]);
        let z = -1.4 * 0.5;
        let g = 1.0 + z + z * z / 2.0 + z * z * z / 6.0 + z * z * z * z / 24.0;
        let (nx, nv) = moved[0];
        assert!((nv[0] - g).abs() < 1e-15 && (nv[1] + 2.0 * g).abs() < 1e-15);
        let travel = (1.0 - g) / 1.4;
        assert!((nx[0] - travel).abs() < 1e-3 && (nx[1] - (1.0 - 2.0 * travel)).abs() < 2e-3);
        assert_eq!(f0, vec![0.0]);
        assert_eq!(
            xs[1],
            [2.0, 0.0],
            "a bubble outside the step stays where it is"
        );
    }
}
