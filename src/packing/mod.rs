//! Bubble packing (the paper's section 2 and Fig. 2): bubbles of diameter h(x) are seeded
//! (corners, edges, interior), relaxed as the damped dynamic system m x'' + c x' = f (eq. 1)
//! under the proximity force of eq. 2, integrated by RK4, with population control adding and
//! deleting bubbles at the moments the system is stable. Written once over `[f64; D]`.
//!
//! The files follow the data: [`Bubbles`] and their [`Constraint`]s (bubbles.rs), the Verlet
//! lists (neighbours.rs), the force and the RK4 step (force.rs, integrate.rs), the relaxation
//! (relax.rs), population control (population.rs), the 2D seeding (seed2d.rs), and every
//! tuned number with the measurement behind it ([`tunables`]).

mod bubbles;
pub mod force;
mod integrate;
mod neighbours;
mod params;
mod population;
mod relax;
mod rng;
pub mod seed2d;
pub mod tunables;

pub use bubbles::{remove_coincident, Bubbles, Constraint, PackingDomain};
pub use params::{PackingParams, PackingReport};
pub use population::population_control;
pub use relax::relax;
pub use rng::SplitMix64;
pub use seed2d::{seed, segment_chains};

use crate::size::SizeField;
use crate::Result;

/// The paper's Fig. 2 after seeding (the caller seeds, with [`seed`] in 2D): relax, and while
/// population controls remain, control the population and relax again; the packing stops after
/// the relaxation that follows the last of `population_controls` controls.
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
        let passes = params.population_controls + 1;
        for pass in 1..=passes {
            progress(&format!("relaxation pass {pass} of {passes}"));
            let (steps, v) = relax(b, dom, size, params, params.iterations)?;
            report.steps += steps;
            report.final_velocity = v;
            report.converged = v < params.tolerance;
            if pass == passes {
                break;
            }
            let tp = std::time::Instant::now();
            let (ins, del) = population_control(b, dom, size, params, &mut rng)?;
            if params.trace {
                eprintln!(
                    "population control: +{ins} -{del} in {:.3}s",
                    tp.elapsed().as_secs_f64()
                );
            }
            report.inserted += ins;
            report.deleted += del;
        }
    }
    report.bubbles = b.len();
    report.seconds_relax = t.elapsed().as_secs_f64();
    Ok(())
}
