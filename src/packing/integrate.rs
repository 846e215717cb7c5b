//! The integrator of the bubbles' motion: eq. 1 with m = k0 = 1 as the first-order system
//! x' = v, v' = f(x) - c v, c = 2 zeta (the damping), advanced by the classical RK4 step that
//! the paper names (section 2.2), with f the resultant proximity force of eq. 2.

use super::force::{proximity_force, RANGE};
use super::neighbours::{Neighbours, PairMap};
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

/// The force of eq. 2 on a bubble at `xi` from one at `xj`, their stable distance `r0`; None
/// beyond the force's range (and for coincident bubbles, which have no direction).
#[inline]
fn pair_term<const D: usize>(xi: [f64; D], xj: [f64; D], r0: f64) -> Option<[f64; D]> {
    let mut d = [0.0; D];
    let mut r2 = 0.0;
    for k in 0..D {
        d[k] = xi[k] - xj[k];
        r2 += d[k] * d[k];
    }
    if r2 >= (RANGE * r0) * (RANGE * r0) || r2 == 0.0 {
        return None;
    }
    let r = r2.sqrt();
    let m = proximity_force(r, r0) / r;
    Some(d.map(|c| m * c))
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
        let r0 = b.radius[i] + b.radius[j as usize];
        if let Some(f) = pair_term(xi, x[j as usize], r0) {
            for k in 0..D {
                acc[k] += f[k];
            }
        }
    }
    dom.tangent(b.constraint[i], acc)
}

/// How an RK4 stage finds its forces: `prepare` sees every bubble's positions first, then
/// `force(i, x)` gives bubble i's.
pub(super) trait StageForces<const D: usize>: Sync {
    /// Work on all the positions before the stage's forces are asked for.
    fn prepare(&mut self, _x: &[[f64; D]]) {}
    /// The force on bubble `i` at positions `x`.
    fn force(&self, i: usize, x: &[[f64; D]]) -> [f64; D];
}

/// Forces found bubble by bubble, by a function of (i, positions).
pub(super) struct EachBubble<F>(pub F);

impl<const D: usize, F: Fn(usize, &[[f64; D]]) -> [f64; D] + Sync> StageForces<D>
    for EachBubble<F>
{
    fn force(&self, i: usize, x: &[[f64; D]]) -> [f64; D] {
        (self.0)(i, x)
    }
}

/// [`force_on`] with each pair's force found once, for i and (negated) for j, where
/// `force_on` finds it from both ends: a third fewer operations when most bubbles are
/// integrated. The sums run over each row in the same order with the same terms (x_j - x_i is
/// exactly -(x_i - x_j), r_j + r_i is r_i + r_j, and a term out of range adds zero to a sum
/// that is never -0), so every force is the same to the bit.
pub(super) struct PairForces<'a, const D: usize, G> {
    pub b: &'a Bubbles<D>,
    pub nb: &'a Neighbours<D>,
    pub map: &'a PairMap,
    pub dom: &'a G,
    /// Each pair's force on its first bubble (zero out of range).
    pub f: &'a mut Vec<[f64; D]>,
}

impl<const D: usize, G: PackingDomain<D>> StageForces<D> for PairForces<'_, D, G> {
    fn prepare(&mut self, x: &[[f64; D]]) {
        let b = self.b;
        self.f.resize(self.map.pairs.len(), [0.0; D]);
        self.f
            .par_iter_mut()
            .zip(self.map.pairs.par_iter())
            .with_min_len(4 * PAR_MIN)
            .for_each(|(f, &(i, j))| {
                let (i, j) = (i as usize, j as usize);
                *f = pair_term(x[i], x[j], b.radius[i] + b.radius[j]).unwrap_or([0.0; D]);
            });
    }

    fn force(&self, i: usize, _x: &[[f64; D]]) -> [f64; D] {
        let mut acc = [0.0; D];
        if self.b.constraint[i].is_held() {
            return acc;
        }
        let row = self.nb.row(i);
        for (&j, &p) in self.nb.of(i).iter().zip(&self.map.id[row]) {
            let f = self.f[p as usize];
            if j as usize > i {
                for k in 0..D {
                    acc[k] += f[k];
                }
            } else {
                for k in 0..D {
                    acc[k] -= f[k];
                }
            }
        }
        self.dom.tangent(self.b.constraint[i], acc)
    }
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
    /// where they are; `forces` gives each stage's forces. `xs` holds every bubble's position on
    /// entry (equal to `x`) and the last stage's positions of `idx` on return. Returns the new
    /// states of `idx`, before their constraints admit them, and |f| at the start of the step.
    pub(super) fn step<const D: usize>(
        &self,
        x: &[[f64; D]],
        v: &[[f64; D]],
        idx: &[u32],
        xs: &mut [[f64; D]],
        forces: &mut impl StageForces<D>,
    ) -> (Vec<State<D>>, Vec<f64>) {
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
            forces.prepare(xs);
            let forces = &*forces;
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
                    let f = forces.force(i, xs_ref);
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

    /// Forces found once a pair are force_on's to the bit, for interior, edge and held bubbles
    /// of a graded random packing with coincident and out-of-range pairs among them.
    #[test]
    fn pair_forces_are_force_on_to_the_bit() {
        use crate::packing::{Constraint, SplitMix64};
        let d = crate::geometry::Domain2::from_loops(
            vec![vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]],
            vec![vec![1; 4]],
        )
        .unwrap();
        let mut rng = SplitMix64::new(5);
        let mut b = Bubbles::<2>::default();
        for k in 0..2000 {
            let p = [rng.next_f64(), rng.next_f64()];
            let r = 0.005 * (1.0 + 5.0 * rng.next_f64() * p[0]);
            let c = match k % 50 {
                0 => Constraint::Fixed,
                1 => Constraint::Edge(0),
                _ => Constraint::Interior,
            };
            b.push(p, r, c);
        }
        let twin = b.pos[7];
        b.push(twin, 0.01, Constraint::Interior);
        let nb = Neighbours::build(&b);
        let map = nb.pair_map().expect("range lists are symmetric");
        let mut f = Vec::new();
        let mut pf = PairForces {
            b: &b,
            nb: &nb,
            map: &map,
            dom: &d,
            f: &mut f,
        };
        pf.prepare(&b.pos);
        let mut in_range = 0;
        for i in 0..b.len() {
            let (want, got) = (force_on(i, &b.pos, &b, &nb, &d), pf.force(i, &b.pos));
            assert_eq!(want.map(f64::to_bits), got.map(f64::to_bits), "bubble {i}");
            in_range += usize::from(want != [0.0; 2]);
        }
        assert!(in_range > 1800, "{in_range} bubbles pushed");
    }

    /// Free bubbles (no force) obey v' = -c v: one RK4 step multiplies v by the degree-4
    /// Taylor polynomial of exp(-c dt), and moves x by the integral of v to the same order.
    #[test]
    fn rk4_step_of_the_damping_alone() {
        let rk4 = Rk4::new(0.7, 0.5);
        let (x, v) = (vec![[0.0, 1.0], [2.0, 0.0]], vec![[1.0, -2.0], [0.0, 0.0]]);
        let mut xs = x.clone();
        let (moved, f0) = rk4.step(
            &x,
            &v,
            &[0],
            &mut xs,
            &mut EachBubble(|_: usize, _: &[[f64; 2]]| [0.0; 2]),
        );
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
