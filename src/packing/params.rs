//! What the packer is asked (`PackingParams`, the problem file's `[packing]` keys) and what it
//! reports (`PackingReport`).

use super::tunables;

/// The packer's parameters; the defaults, and the measurements behind them, are in
/// [`tunables`](super::tunables) (the paper's damping ratio 0.7 and its schedule of 2
/// population controls of 30 iterations, as in its Fig. 8).
#[derive(Clone, Debug, PartialEq)]
pub struct PackingParams {
    /// c / (2 sqrt(m k0)).
    pub damping_ratio: f64,
    /// Population controls (add/delete passes): at most this many, fewer once a control finds
    /// the population stable.
    pub population_controls: usize,
    /// RK4 steps per relaxation pass (a pass stops earlier once the bubbles are at rest).
    pub iterations: usize,
    /// The last pass, after population control, runs at most this many times `iterations`
    /// steps (not a problem file's key: [`PackingParams::for_dimension`] sets it).
    pub final_pass: usize,
    /// Allowed neighbour counts [lower, upper] of a bubble in 2D (`packing.neighbors_2d`).
    pub neighbors: [usize; 2],
    /// Allowed neighbour counts [lower, upper] of a bubble in 3D (`packing.neighbors_3d`).
    pub neighbors_3d: [usize; 2],
    /// Seed of the one random generator (jitter of inserted bubbles).
    pub seed: u64,
    /// Time step in units of 1 / omega0, omega0 = sqrt(k0 / m).
    pub time_step: f64,
    /// A bubble is at rest when |v| and |f| are under tolerance * radius (per unit time), a pass
    /// when every bubble is.
    pub tolerance: f64,
    /// False: the baseline without dynamics (the initial bubbles are joined as they are).
    pub relax: bool,
    /// Refuse work beyond this many bubbles (absurd sizes).
    pub max_bubbles: usize,
    /// Cap h by the geometry's small features, graded (`size::features`; `packing.features`,
    /// on by default): a short edge, a narrow gap or a small hole gets elements of its size.
    pub features: bool,
    /// Seed bubbles along the boundary segments (true by default). False when every boundary
    /// point is already a polygon vertex, as on a 3D facet whose outline is subdivided at its
    /// curve bubbles: the corners are then the only boundary bubbles, all fixed (not a problem
    /// file's key).
    pub edge_bubbles: bool,
    /// The limit on |grad h| of the sizes that the geometry's small features impose
    /// (`size.grading`).
    pub grading: f64,
    /// Sweeps of density-weighted ODT smoothing after packing (0 = none); 2 by default, measured:
    /// on the graded L-shape they raise the worst q from 0.59 to 0.78 for two re-triangulations.
    pub smoothing: usize,
    /// Run the final quality stage (flips, node moves and splits at bad triangles, after the
    /// smoothing; `mesher::improve`); on by default. Off, the mesh is the packed and smoothed
    /// bubbles' Delaunay triangulation, with no node the packing did not place.
    pub improve: bool,
    /// The bubbles the caller has already estimated for this domain and size field, and
    /// checked against its own limit (the `mesh` command's estimate of the elements, halved):
    /// seeding then refuses by it instead of walking a quadtree for an estimate of its own, which
    /// had cost a steep blob 17 ms of its 82 ms seeding. None by default, and wherever the size
    /// field is not the one estimated (adapt steps, 3D facets). Not a problem file's key.
    pub estimated_bubbles: Option<f64>,
    /// Print a line per relaxation step and per population control on stderr (not a problem
    /// file's key: the binary sets it, once, from its environment).
    pub trace: bool,
}

impl PackingParams {
    /// The defaults for dimension `d`: [`Default`] (the paper's values) with, in 2D, the time
    /// step, pass length and final pass measured for the 2D packer ([`tunables::TIME_STEP_2D`],
    /// [`tunables::ITERATIONS_2D`], [`tunables::FINAL_PASS_2D`]).
    pub fn for_dimension(d: usize) -> Self {
        let mut p = PackingParams::default();
        if d == 2 {
            p.time_step = tunables::TIME_STEP_2D;
            p.iterations = tunables::ITERATIONS_2D;
            p.final_pass = tunables::FINAL_PASS_2D;
        }
        p
    }

    /// The allowed neighbour counts [lower, upper] of a bubble in dimension `d`.
    pub fn neighbour_bounds(&self, d: usize) -> [usize; 2] {
        if d == 3 {
            self.neighbors_3d
        } else {
            self.neighbors
        }
    }
}

impl Default for PackingParams {
    fn default() -> Self {
        PackingParams {
            damping_ratio: tunables::DAMPING_RATIO,
            population_controls: tunables::POPULATION_CONTROLS,
            iterations: tunables::ITERATIONS,
            final_pass: tunables::FINAL_PASS,
            neighbors: tunables::NEIGHBOURS_2D,
            neighbors_3d: tunables::NEIGHBOURS_3D,
            seed: tunables::SEED,
            time_step: tunables::TIME_STEP,
            tolerance: tunables::TOLERANCE,
            relax: true,
            max_bubbles: tunables::MAX_BUBBLES,
            features: true,
            edge_bubbles: true,
            grading: crate::size::DEFAULT_GRADING,
            smoothing: tunables::SMOOTHING,
            improve: true,
            estimated_bubbles: None,
            trace: false,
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
    /// Bubbles inserted by population control.
    pub inserted: usize,
    /// Bubbles deleted by population control.
    pub deleted: usize,
    /// RK4 steps taken in all passes.
    pub steps: usize,
    /// Relaxation passes run (one more than the controls that changed something).
    pub passes: usize,
    /// Population controls run (at most `population_controls`).
    pub controls: usize,
    /// True when the last control found the population stable (no insertion or deletion worth
    /// making), false when the cap stopped the loop first.
    pub stable: bool,
    /// Bubbles the last control inserted.
    pub last_inserted: usize,
    /// Bubbles the last control deleted.
    pub last_deleted: usize,
    /// Of the last control's insertions, those that refilled the place of one of its deletions
    /// ([`Control::swaps`](super::Control::swaps)).
    pub last_swaps: usize,
    /// Largest |v| / r at the end of the last pass.
    pub final_velocity: f64,
    /// True when the last pass came to rest (under the tolerance) within its iterations.
    pub converged: bool,
    /// Seconds spent seeding.
    pub seconds_seed: f64,
    /// Seconds spent relaxing (dynamics and population control).
    pub seconds_relax: f64,
}
