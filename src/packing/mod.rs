//! Bubble packing (the paper's section 2 and Fig. 2): bubbles of diameter h(x) are seeded
//! (corners, edges, interior), relaxed as the damped dynamic system m x'' + c x' = f (eq. 1)
//! under the proximity force of eq. 2, integrated by RK4, with population control adding and
//! deleting bubbles at the moments the system is stable. Written once over `[f64; D]`.
//!
//! The files follow the data: [`Bubbles`] and their [`Constraint`]s (bubbles.rs), the Verlet
//! lists (neighbours.rs), the force and the RK4 step (force.rs, integrate.rs), the relaxation
//! (relax.rs), population control (population.rs), the 2D seeding (seed2d.rs), the 3D interior
//! seeding and packing with the surface held (seed3d.rs), and every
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
pub mod seed3d;
pub mod tunables;

pub use bubbles::{remove_coincident, Bubbles, Constraint, PackingDomain};
pub use neighbours::Triangulate;
pub use params::{PackingParams, PackingReport};
pub use population::{population_control, population_control_with, Control};
pub use relax::{relax, relax_with};
pub use rng::SplitMix64;
pub use seed2d::{seed, segment_chains};
pub use seed3d::{
    pack_interior, pack_interior_with, seed_interior, seed_interior_with, Seed3Options,
};

use crate::size::SizeField;
use crate::Result;

/// The paper's Fig. 2 after seeding (the caller seeds, with [`seed`] in 2D): relax, then
/// control the population and relax again until a control finds no change worth making (at
/// most [`STABLE_FRACTION`](tunables::STABLE_FRACTION) of the bubbles inserted or deleted:
/// the population is stable) or `population_controls` controls have run. A fixed number of
/// controls had stopped long before a graded population settled; the report says how many ran,
/// whether the population became stable, and what the last control did. A last pass of
/// `final_pass` times `iterations` steps ([`FINAL_PASS`](tunables::FINAL_PASS), in 2D
/// [`FINAL_PASS_2D`](tunables::FINAL_PASS_2D)) then relaxes the stable
/// control's few changes and settles the bubbles that are still restless, unless the last pass
/// came to rest and nothing changed since.
pub fn pack<const D: usize, G: PackingDomain<D>>(
    b: &mut Bubbles<D>,
    dom: &G,
    size: &SizeField,
    params: &PackingParams,
    report: &mut PackingReport,
    progress: &mut dyn FnMut(&str),
) -> Result<()> {
    pack_with(b, dom, size, params, None, report, progress)
}

/// [`pack`] with the force acting between the neighbours of the caller's triangulation `tri`
/// and population control inserting at its empty circumspheres (3D), or the range rule of
/// eq. 2 without one (2D).
pub fn pack_with<const D: usize, G: PackingDomain<D>>(
    b: &mut Bubbles<D>,
    dom: &G,
    size: &SizeField,
    params: &PackingParams,
    tri: Option<&Triangulate<'_, D>>,
    report: &mut PackingReport,
    progress: &mut dyn FnMut(&str),
) -> Result<()> {
    let t = std::time::Instant::now();
    report.seeded = b.len();
    if params.relax {
        let mut rng = SplitMix64::new(params.seed);
        let cap = params.population_controls;
        progress("relaxation pass 1");
        relax_pass(b, dom, size, params, params.iterations, tri, report)?;
        for c in 1..=cap {
            let tp = std::time::Instant::now();
            let ctl = population_control_with(b, dom, size, params, &mut rng, tri)?;
            let (ins, del) = (ctl.inserted, ctl.deleted);
            if params.trace {
                eprintln!(
                    "population control {c}: +{ins} -{del} ({} swaps) in {:.3}s",
                    ctl.swaps,
                    tp.elapsed().as_secs_f64()
                );
            }
            report.controls = c;
            report.inserted += ins;
            report.deleted += del;
            report.last_inserted = ins;
            report.last_deleted = del;
            report.last_swaps = ctl.swaps;
            report.stable = ctl.changes() as f64 <= tunables::STABLE_FRACTION * b.len() as f64;
            if report.stable {
                // the final pass relaxes the last few changes
                report.converged &= ins + del == 0;
                break;
            }
            if ins + del > 0 {
                progress(&format!(
                    "relaxation pass {} (population control {c} of at most {cap}: +{ins} -{del})",
                    c + 1
                ));
                relax_pass(b, dom, size, params, params.iterations, tri, report)?;
            }
        }
        // the population is settled: let its shape settle too, where it is still restless
        if !report.converged {
            progress("final relaxation pass");
            let steps = params.final_pass * params.iterations;
            relax_pass(b, dom, size, params, steps, tri, report)?;
        }
    }
    report.bubbles = b.len();
    report.seconds_relax = t.elapsed().as_secs_f64();
    Ok(())
}

/// One relaxation of at most `iterations` steps, counted in the report.
fn relax_pass<const D: usize, G: PackingDomain<D>>(
    b: &mut Bubbles<D>,
    dom: &G,
    size: &SizeField,
    params: &PackingParams,
    iterations: usize,
    tri: Option<&Triangulate<'_, D>>,
    report: &mut PackingReport,
) -> Result<()> {
    let (steps, v) = relax_with(b, dom, size, params, iterations, tri)?;
    report.steps += steps;
    report.passes += 1;
    report.final_velocity = v;
    report.converged = v < params.tolerance;
    Ok(())
}
