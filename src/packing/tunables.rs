//! Every number that steers packing and seeding, in one place: what it does and the measurement
//! that chose it ("not measured yet" where none is recorded). The force law's range, 1.5 r0, is
//! the paper's eq. 2 and lives with the force ([`super::force::RANGE`]); it is not tuned.
//!
//! Distances are in units of a bubble's radius r, of a pair's stable distance r0 = r_i + r_j,
//! or of the local size h = 2 r, as each line says. The first block are the defaults of
//! [`super::PackingParams`], which a problem file may override; the rest are fixed.

// ---- the defaults of `PackingParams` (the problem file's `[packing]` keys) -----------------

/// c / (2 sqrt(m k0)) of eq. 1: the paper's value for all its examples (its section 4); not
/// measured here.
pub const DAMPING_RATIO: f64 = 0.7;

/// The most population controls (add/delete passes) between relaxations; the loop stops
/// earlier once a control finds the population stable ([`STABLE_FRACTION`]). Was the paper's
/// fixed schedule of its Fig. 8, 2 controls of 30 steps, which stopped long before a graded
/// population settled (the plate at s = 0.2: 70 % of edges in [0.7, 1.4] h, mean q 0.894).
/// Measured with the graded seeding: stable after 4-5 controls on the plate (s = 0.2, 0.3),
/// 2 on graded_1e4, 1 on the uniform square, 2-4 on the referee L-shape; from the old seeding
/// the plate took 8. 10 leaves room for harder fields without letting an oscillating
/// population run long.
pub const POPULATION_CONTROLS: usize = 10;

/// A population control that inserts and deletes at most this fraction of the bubbles finds
/// the population stable, and ends the loop: 0.1 %, so that a population of 1000 may still
/// trade one bubble. On graded_1e4 (4.8k bubbles) the last controls insert 4-20 each and a
/// stricter rule only spends controls. A laxer one spends fewer steps, and the steps are what
/// buys the mean q: at 0.4 % and 1 % graded_1e4 stops after one control (20 steps, 0.090 /
/// 0.077 s against 0.110 s) at a mean q of 0.97630 against 0.97781 (Gmsh 0.97747), and the
/// plate (s = 0.2) at 0.96516 against 0.96598. Swaps (population::Control::swaps) are not
/// counted: at sharp notch tips and a toothed outline of the hold-out set (benches/unseen2d.py)
/// nearly every insertion refilled the place of a deletion of the same control, and the loop
/// ran to its cap (the toothed outline's fourth control: +44 -42, 41 of them swaps; it now
/// stops there, stable, where it had run all 10).
pub const STABLE_FRACTION: f64 = 0.001;

/// After the loop, one more pass of this many times `iterations` steps settles the bubbles
/// still restless (skipped when the last pass came to rest). The uniform square's worst q
/// grows with the steps of its boundary rows (0.733 after 10, 0.795 after 45, 0.803 after 60,
/// 0.824 after 90); it is stable after its first pass of 30, so 2 gives it the old 90 steps.
/// Measured 0 / 1 / 2: square worst q 0.801 / 0.803 / 0.824, referee L-shape 0.712 / 0.706 /
/// 0.772, graded_1e4 0.578 / 0.589 / 0.590 (mean q 0.9788 / 0.9794 / 0.9798), the plate the
/// same; it costs graded_1e4 60 more of its 150 steps, the square only its restless rows.
pub const FINAL_PASS: usize = 2;
/// The 2D final pass, in `iterations`: one. With the quality stage after packing (which the
/// measurements of [`FINAL_PASS`] predate) the second pass buys little: graded_1e4 60 -> 45
/// steps, mean q 0.97866 -> 0.97801 (Gmsh 0.97747), worst q 0.788 both; on 19 cases of
/// `benches/families2d.py` (the referee's square and L-shape, a blob, 16 random polygons) the
/// median worst q 0.8257 -> 0.8252, the average mean q 0.98362 -> 0.98343, the referee square
/// 0.828 both. 0 (no final pass): graded_1e4 mean q 0.97670. 3D keeps [`FINAL_PASS`].
pub const FINAL_PASS_2D: usize = 1;

/// RK4 steps per relaxation pass (a pass stops earlier once the bubbles are at rest): the
/// paper's 30 (its Fig. 8). With the stability loop, 10 gave the same population and mean q
/// within 0.002 on the plate and graded_1e4 but the square's worst q 0.733 against 0.801; 30
/// kept.
pub const ITERATIONS: usize = 30;

/// The 2D default of `iterations`: 10 steps of [`TIME_STEP_2D`] = 1.2, a pass 0.8 times as
/// long in time as the paper's 30 at 0.5 in a third of the steps (each step is four force
/// evaluations). Measured (30 at 0.5 / 15 at 1.0 / 10 at 1.0) on graded_1e4: 120 / 60 / 40
/// steps, mean q 0.9785 / 0.9787 / 0.9780, worst q 0.788 / 0.788 / 0.788, 9296 / 9292 / 9300
/// triangles; the square at h = 0.02 90 / 45 steps, worst q 0.828 / 0.828; the referee L-shape
/// 120 / 88 steps, 0.828 / 0.827. Then (15 at 1.0 / 12 at 1.2 / 10 at 1.2) on the 131 cases
/// of `benches/families2d.py`: 7058 / 5761 / - steps in all; worst q at least Gmsh's in 119 /
/// 121 / 121; average mean q 0.97914 / 0.97928 / 0.97905 (Gmsh 0.97096); the referee square
/// 0.828 / 0.902 / -; graded_1e4 mean q 0.97801 / 0.9789 / 0.97791. With the quality stage's
/// coarser compass search (mesher::improve) the 131 cases at 12 / 10: worst q at least Gmsh's in
/// 123 / 123, median worst q 0.8254 / 0.8253, average mean q 0.97945 / 0.97913, mean q above
/// Gmsh's in 87 / 77 cases; graded_1e4 36 / 30 steps, 0.262 / 0.238 s on one thread. 10 is
/// kept for the time: the polygon graded to 10^4 triangles had been slower than Gmsh.
pub const ITERATIONS_2D: usize = 10;

/// Allowed neighbour counts [lower, upper] of a bubble in 2D: the paper's 5-8 (its section
/// 2.3, around the hexagonal lattice's 6).
pub const NEIGHBOURS_2D: [usize; 2] = [5, 8];

/// Allowed neighbour counts [lower, upper] of a bubble in 3D: the paper's 10-18 (its section
/// 2.3, around the 12 of a close packing).
pub const NEIGHBOURS_3D: [usize; 2] = [10, 18];

/// Time step in units of 1 / omega0, omega0 = sqrt(k0 / m): on the prototype, steps from 0.2
/// to 0.8 gave the same quality; 0.5 is in the middle.
pub const TIME_STEP: f64 = 0.5;

/// The 2D default of `time_step`. RK4 on the damped oscillator is stable while |lambda| dt stays
/// under about 2.8; a hexagonal packing's stiffest mode has omega about 2.1 at k0 (up to 2.6
/// where the force's slope reaches its steepest, 1.5 k0, at w = 0.63, which only a crushed
/// transient reaches), so 1.2 keeps the settled packing inside the region and 1.5 does not:
/// on graded_1e4 1.5 (10 steps a pass) lost 1000 triangles in 130 steps, 2.0 fell to a mean q
/// of 0.93, and 1.3 deleted 40 bubbles over 7 population controls (the mean q rose to 0.983 in
/// its 120 steps). At 1.2 (12 steps a pass) the 131 family cases took more population controls
/// in 7 (2 more in 1) and fewer in 13 (see [`ITERATIONS_2D`] for the rest). 3D packings (about 14 neighbours, a
/// stiffer lattice) keep [`TIME_STEP`]. On a graded packing 1.2 is past the edge for the
/// stiffest pairs: on graded_1e4 the bubbles faster than 0.1 r per unit time fall from 3325
/// to 429 in five steps and grow again to 1907 by step 30, so nearly all stay restless (4400
/// of 4480 integrated at every step) and sleeping saves nothing, where at 1.0 their count
/// falls to 0-6. Yet 1.0 (12 steps a pass) gave the same mean q (0.97778 against 0.97781) in
/// 36 steps against 30, and 0.8 (15) 0.97746 in 45: the jitter is taken out by the ODT
/// smoothing and the quality stage, and the long modes settle in fewer steps at 1.2.
pub const TIME_STEP_2D: f64 = 1.2;

/// The restless tolerance: a bubble is at rest when |v| / r and |f| / r are both under it, and
/// a pass is converged when every bubble is. A graded packing never comes to rest at 1e-3
/// (its fastest bubble keeps 0.1 r per unit time), so the tolerance decides how many bubbles
/// sleep. Measured 1e-3 / 3e-3 / 1e-2, bubble-steps integrated (the relaxation's work) and
/// worst q: plate s = 0.2 285k / 242k / 151k, 0.682 / 0.679 / 0.669; graded_1e4 670k / 652k
/// / 495k, 0.590 / 0.590 / 0.585; square 198k / 175k / 111k, 0.824 / 0.824 / 0.825; referee
/// L-shape 61k / 58k / 46k, 0.772 / 0.704 / 0.779; mean q the same within 0.0003 and the
/// same populations. 1e-2 does a half to three quarters of the work.
pub const TOLERANCE: f64 = 1e-2;

/// Seed of the one random generator: any value; the same one gives the same bytes.
pub const SEED: u64 = 1;

/// Refuse work beyond this many bubbles (an absurd size field): a guard, not measured.
pub const MAX_BUBBLES: usize = 50_000_000;

/// Sweeps of density-weighted ODT smoothing after packing: 2 raised the worst q on the graded
/// L-shape from 0.59 to 0.78, for two more triangulations.
pub const SMOOTHING: usize = 2;

// ---- relaxation ----------------------------------------------------------------------------

/// Verlet skin: the neighbour lists hold the pairs closer than RANGE r0 (1 + SKIN). Raised
/// from 0.1, where rebuilding the lists dominated: 369k triangles 6.0 s -> 3.9 s. With the
/// two-largest rebuild rule (neighbours.rs; waking by the force's range, an experiment),
/// graded_1e5 relax, medians of 3 (2 threads, a loaded machine): 0.5 1.96 s, 0.4 2.27 s, 0.3
/// 2.06 s (0.3: 14 rebuilds against 7, shorter lists); kept.
pub const SKIN: f64 = 0.5;

/// A bubble's radius h/2 is looked up again once it has moved this many radii from where it
/// was last looked up (0: at every step); with |grad h| <= 0.3 the radius is then within
/// 0.15 H_REFRESH of h/2. Measured 0 / 0.05 / 0.1: the same populations and mean q within
/// 0.001 on the plate and graded_1e4 (whose featured size field is a tenth of its profile);
/// the times were within the machine's noise. 0.05 keeps radii within 1 %.
pub const H_REFRESH: f64 = 0.05;

/// Fewest bubbles per parallel task: below this, waking threads costs more than it saves.
/// At 2048 a relaxation step of fewer than 4096 integrated bubbles ran on one thread, which
/// late passes of a 10^4-triangle mesh do. graded_1e4 on 2 threads, medians of 15 (a quiet
/// machine): 2048 0.294 s (relaxation 0.183), 1024 0.261 (0.164), 512 0.272 (0.169), 256
/// 0.270 (0.163); the bytes are the same for every value.
pub const PAR_MIN: usize = 512;

/// A relaxation step finds its forces once a pair (`integrate::PairForces`) when at least this
/// share of the bubbles is integrated, and bubble by bubble (`integrate::force_on`) when fewer
/// are, where the pairs of sleeping bubbles would be work wasted. Both give the same bits, so
/// this and [`PAIRWISE_MAX`] decide only time; the share where the two cost the same is not
/// measured.
pub const PAIRWISE: f64 = 0.5;

/// Forces are found once a pair only in packings of at most this many bubbles, where the pairs'
/// forces (16 bytes a pair, about 9 pairs a bubble, written and read back each stage) stay in
/// the caches. Relaxation, pairwise against bubble by bubble (medians of 5-7 alternating, two
/// threads): graded_1e4 (4.8k bubbles) 0.048 / 0.052 s, its field made finer, 7.2k bubbles 0.074
/// / 0.080 and 10.7k 0.112 / 0.117; graded_1e5 (37k) 0.275 / 0.256, the square at h = 0.004
/// (72k) 0.189 / 0.141, graded_1e6 (217k) 2.48 / 1.93 (speed2d.py). The gain falls to zero near
/// 20k bubbles, between the two measured sides.
pub const PAIRWISE_MAX: usize = 20_000;

// ---- population control (the paper's section 2.3) ------------------------------------------

/// A neighbour is counted when closer than RANGE r0 by this factor on the squared distance
/// (0.995 on the distance), so that a pair at the very end of the force's range, which no
/// longer pushes, is not counted; RANGE r0 counts the six of a hexagonal lattice (at r0) but
/// not the next ring (at sqrt(3) r0). Not measured yet.
pub const COUNT_MARGIN: f64 = 0.99;

/// An interior bubble closer than this to a kept neighbour, in r0, is deleted. On the
/// prototype, this deletion with the angular-gap rule ([`ANGULAR_GAP_DEGREES`]) raised the
/// worst q on the L-shape from 0.52 to 0.67 (a pair closer than about 0.6 r0).
pub const OVERLAP: f64 = 0.6;

/// An interior bubble closer than this to the boundary, in its radius, is deleted; not
/// measured yet.
pub const OFF_BOUNDARY: f64 = 0.6;

/// In 2D, a bubble whose widest angular gap between neighbours exceeds this gets a bubble in
/// the gap: a single vacancy leaves every neighbour with 5, which the 5-8 count cannot see. On
/// the prototype, gaps of about 100 to 110 degrees with the [`OVERLAP`] deletion raised the
/// worst q on the L-shape from 0.52 to 0.67.
pub const ANGULAR_GAP_DEGREES: f64 = 110.0;

/// An inserted bubble keeps at least this far from the boundary, in its radius; not measured
/// yet.
pub const INSERT_CLEARANCE: f64 = 1.2;

/// An inserted bubble keeps at least this far from every bubble and every other insertion, in
/// r0; not measured yet.
pub const INSERT_SPACING: f64 = 0.75;

// ---- seeding in 2D (the paper's section 2.1) -----------------------------------------------

/// Corners sharper than this (interior angle, radians) get pinned neighbours: 30 degrees.
/// Measured on 40 random star polygons: below about 31 degrees pinning raised the worst q
/// (0.18 to 0.46 at 16 degrees, 0.43 to 0.60 at 26), above about 32 it lowered it (0.70 to
/// 0.59 at 38), where sliding edge bubbles find better places.
pub const ACUTE: f64 = std::f64::consts::FRAC_PI_6;

/// An edge gets a pin beside an acute corner only when longer than this many h(corner); not
/// measured yet.
pub const PIN_EDGE: f64 = 2.5;

/// When the pins at both ends of an edge would take more than this fraction of it, the edge
/// gets none and its bubbles slide; not measured yet.
pub const PIN_PAIR: f64 = 0.6;

/// Along an edge, 1/h is integrated in steps of this fraction of the local h; not measured
/// yet.
pub const EDGE_STEP: f64 = 0.25;

/// A quadtree leaf is split while h varies over it by more than this factor (10 %) and it is
/// larger than h, so that one lattice spacing fits each leaf; not measured yet.
pub const LEAF_VARIATION: f64 = 1.1;

/// A quadtree leaf is split while wider than this many h (its smallest), so that its grid of
/// samples can see an interior dip of h (the boundary bubbles' sizes are seen directly). The
/// plate's whole box had been one leaf: its 9 samples all at h = 0.08 missed the hole's
/// 0.008, and 523 bubbles were seeded of the 1400 it needs. 4 is not varied; it costs the
/// uniform square 3.9k leaves of one lattice.
pub const LEAF_MAX_SIDE: f64 = 4.0;

/// A leaf with no sample inside the domain is kept when the boundary passes within this many
/// sides of its centre (a little over the half diagonal, 0.707); not measured yet.
pub const LEAF_REACH: f64 = 0.75;

/// The area of a hexagonal lattice's cell per h^2 (sqrt(3)/2 to three digits), for the
/// estimate of the bubble count before any lattice is laid.
pub const LATTICE_CELL: f64 = 0.866;

/// Seeding refuses when the estimate exceeds this many times `max_bubbles` (the estimate
/// counts the leaves' whole squares, partly outside); not measured yet.
pub const ESTIMATE_SLACK: f64 = 2.0;

/// The estimate's quadtree splits a leaf only while h varies over it by more than this factor:
/// it counts each leaf at its smallest h, so it errs high by at most this squared (2.25, about
/// the slack), and a guard against absurd fields needs no finer count. At [`LEAF_VARIATION`]
/// it had cost as much as the seeding's own quadtree (14 ms of graded_1e4's 50 ms seeding).
pub const ESTIMATE_VARIATION: f64 = 1.5;

/// A quadtree leaf is uniform, and seeded with a lattice of h at rest, when h varies over it
/// by at most this fraction; otherwise it is graded (fine candidates, thinned). 1 %: a
/// lattice is at rest only where h is constant; a plateau (min(0.08, ...)) stays one lattice.
/// Not varied.
pub const UNIFORM_LEAF: f64 = 0.01;

/// A graded leaf's candidates lie on a lattice of spacing h / this, which the thinning
/// reduces to the local h. Measured with [`THINNING`] (bubbles seeded -> final, and mean
/// edge length / h): at 0.85, 2 gave plate 1292 -> 1383 (1.073 h), graded_1e4 4305 -> 4488;
/// 3 gave plate 1438 -> 1463 (1.041 h), graded_1e4 4819 -> 4839 (0.986 h), stable after 2
/// controls: the finer candidates let the sweep nestle each bubble where it belongs.
pub const GRADED_OVERSAMPLE: f64 = 3.0;

/// Half the diagonal of a unit square, rounded up: a leaf's square lies within this many sides
/// of its centre.
pub const HALF_DIAGONAL: f64 = 0.7072;

/// Lattice points closer than this to a corner or edge bubble, in their mean h, are dropped;
/// not measured yet.
pub const EDGE_CLEARANCE: f64 = 0.8;

/// Lattice points closer than this to the boundary, in their h, are dropped; not measured
/// yet.
pub const BOUNDARY_CLEARANCE: f64 = 0.5;

/// Greedy thinning of the candidates from the smallest h: a kept point drops the others
/// closer than this, in their mean h, so that the start is near the target density (a uniform
/// lattice of spacing h loses nothing). Measured with [`GRADED_OVERSAMPLE`] = 3, seeded ->
/// final bubbles, mean edge / h, mean q: 0.8: plate 1558 -> 1566, 1.003 h, 0.970; graded_1e4
/// 5505 -> 5505, 0.926 h, 0.967. 0.85: plate 1438 -> 1463, 1.041 h, 0.968; graded_1e4 4819 ->
/// 4839, 0.986 h, 0.974, stable after 2 controls. 0.9: plate 1351 -> 1411, 1.061 h, 0.967;
/// graded_1e4 4112 -> 4335, 1.040 h, 0.980, 10 controls (the cap). 0.85 starts nearest to
/// edges of h and to a settled population.
pub const THINNING: f64 = 0.85;

// ---- guards against an absurd size field ---------------------------------------------------

/// Deepest quadtree leaf.
pub const MAX_DEPTH: u32 = 40;

/// Most quadtree leaves.
pub const MAX_LEAVES: usize = 20_000_000;

/// Shortest step along an edge, as a fraction of the edge.
pub const MIN_EDGE_STEP: f64 = 1e-9;

// ---- 3D interior packing -------------------------------------------------------------------
//
// Measured on the unit cube around a held surface (corners, edges by 1/h, faces packed by the
// 2D packer; tests/packing3d.rs, `measure`), every bubble tetrahedralized by delaunay::d3:
// mean q (3 r_in / r_circ), of the interior tets, smallest dihedral, edges in [0.7, 1.4] h, RK4
// steps. The neighbour rule, with the defaults below, h = 0.1 / 0.07 / graded 0.04 + 0.1 x:
//   no relaxation (`--no-relax`): q 0.875 / 0.891 / 0.861, band 0.95 / 0.94 / 0.90;
//   force on every pair within 1.5 r0 (eq. 2 as written): q 0.885 / 0.902 / 0.586, tets under
//     10 degrees 27 / 56 / 1445 (the graded packing collapses: nearest pair 0.03 r0);
//   force between Delaunay neighbours only: q 0.900 / 0.917 / 0.901, interior 0.929 / 0.932 /
//     0.919, band 0.986 / 0.993 / 0.988, tets under 10 degrees 1 / 10 / 8, 80 / 145 / 365
//     steps, 0.4 / 1.1 / 3.9 s; every interior bubble but 0.2 % has 10-18 Delaunay
//     neighbours (mode 14, mean 14.0) and 10-18 within 1.5 r0 (mode 14-16, mean 14.8-15.8).
// The Delaunay rule is the default of the mesher (it passes `packing::Triangulate`).

/// With the caller's triangulation giving the neighbours, the lists are rebuilt once two
/// bubbles' moves since the last build sum to more than this many radii; the rebuilds (a
/// tetrahedralization each) are most of the relaxation's time. Measured 0.2 / 0.5 / 0.7 (empty
/// spheres at 0.8 h): h = 0.1 q 0.9000 / 0.9001 / 0.9018 in 0.31 / 0.23 / 0.19 s; h = 0.07
/// 0.9164 / 0.9168 / 0.9164 in 1.28 / 0.81 / 0.96 s; h = 0.05 0.9223 / 0.9219 / 0.9214 in
/// 4.9 / 2.5 / 2.5 s (43 rebuilds in 175 steps at 0.2); graded 0.9019 / 0.9013 / 0.8998 in
/// 6.6 / 3.8 / 3.0 s. (Before, with spheres at 0.85 h, 0.1 / 0.2 / 0.5 had given the same q
/// within 0.001.) 0.5: the same q as 0.2 in about half the time.
pub const DELAUNAY_SKIN: f64 = 0.5;

/// A renewal of the Delaunay lists (see [`DELAUNAY_SKIN`]) re-triangulates only the bubbles
/// that moved over half the skin, their neighbours and two more rings of neighbours, unless
/// that region holds more than this fraction of the bubbles, when all are re-triangulated.
/// The cube's time in its lists, one thread, before (rebuilds of all) and after: h = 0.04
/// 1.67 s -> 0.5 s (14 rebuilds -> 2 and 76 repairs in 135-150 steps), h = 0.02 (190k
/// bubbles) 22.5 s -> 6.9 s (19 -> 1 and 106 repairs); the graded cube (4.8k bubbles, where
/// a few movers' rings pass a quarter) 1.17 s -> 1.04 s. Whole `bubblemesh mesh` on the cube,
/// one thread: h = 0.04 (135k tets) 5.4 s -> 3.7 s (medians of 3), h = 0.02 (1.09M tets)
/// 49.2 s -> 35.2 s, 306 -> 280 MB; two threads 38.9 s -> 22.6 s. Referee at h = 0.04: mean q
/// 0.9273 -> 0.9270, edges in band 0.9963 -> 0.9962, smallest dihedral after clean-up 31.0
/// -> 34.0 degrees (before clean-up the unrelaxed slivers are chaotic: 7 -> 25 under 10
/// degrees, all removed). Not varied.
pub const LOCAL_REPAIR: f64 = 0.25;

/// With the caller's triangulation, population control inserts a bubble at the centre of every
/// empty circumsphere of radius over this many h (the prototype's 0.85). Measured 0.75 / 0.8 /
/// 0.85 / 1.0: h = 0.1 q 0.9008 / 0.9000 / 0.8998 / 0.8992 in 120 / 76 / 84 / 55 steps; h =
/// 0.07 0.9166 / 0.9164 / 0.9144 / 0.9108 in 144 / 111 / 94 / 49 steps, tets under 5 degrees
/// 4 / 4 / 7 / 17; graded 0.8 / 0.85: 0.9019 / 0.9012. With [`OCTREE_SPACING`] 1.05 and 0.75
/// the cube reaches 0.909 / 0.918 / 0.924 at h = 0.1 / 0.07 / 0.05, against 0.900 / 0.916 /
/// 0.922 here, but never stable (10 controls) in 3-4 times the steps and seconds (25.5 s
/// against 7.1 s at h = 0.05).
pub const EMPTY_SPHERE: f64 = 0.8;

/// The octree's target leaf side per local h. With [`OCTREE_CENTRES`] (BCC, nearest pair
/// sqrt(3)/2 of the side): 1.0 / 1.05 / 1.1 / 1.155 / 1.25 gave h = 0.1 q 0.905 / 0.907 /
/// 0.900 / 0.895 / 0.898 in 185 / 171 / 84 / 120 / 119 steps, h = 0.07 0.913 / 0.917 / 0.914 /
/// 0.909 / -, in 261 / 322 / 94 / 140 steps (1.0 and 1.05 seed too many and spend controls
/// deleting them, 1026 and 316 at h = 0.07). Vertices only, 0.8 / 0.85 / 0.9 / 0.95 / 1.0: h =
/// 0.1 q 0.905 / 0.904 / 0.899 / 0.901 / 0.902 (262 / 204 / 120 / 210 / 210 steps), h = 0.07
/// at 0.8 / 0.9: 0.913 / 0.908 (284 / 158 steps). BCC at 1.1 settles fastest at the best q.
pub const OCTREE_SPACING: f64 = 1.1;

/// An octree leaf is split while wider than this many target sides (h at its centre): leaves
/// end between 1/OCTREE_SPLIT and 2/OCTREE_SPLIT of the target where h is graded, exactly at
/// it where h is uniform. Graded cube 1.414 / 1.7 / 1.9: seeded 6297 / 4395 / 3153, final
/// 4889 / 4718 / 4567, q 0.901 / 0.897 / 0.896. (The smallest h over the leaf instead of the
/// centre's had seeded 6860, twice too many before thinning.)
pub const OCTREE_SPLIT: f64 = 1.414;

/// Seed the octree leaves' centres too: with the vertices a BCC lattice, whose Delaunay tets
/// are Sommerville's (q 0.949): unrelaxed, the interior tets are at 0.933, against 0.694 for
/// the vertices alone (a cubic lattice, cospherical). See [`OCTREE_SPACING`].
pub const OCTREE_CENTRES: bool = true;

/// Interior candidates closer than this many h to the boundary are dropped. On the cube
/// 0.3 and 0.5 drop the same (the surface bubbles' clearance binds first); 0.7 gave q 0.900 /
/// 0.903 at h = 0.1 / 0.07 against 0.900 / 0.914.
pub const INTERIOR_CLEARANCE: f64 = 0.5;

/// Interior candidates closer than this many times (their h / 2 plus a surface bubble's
/// radius) to the surface bubble are dropped. 0.5 / 0.7 / 0.9: h = 0.1 q 0.899 / 0.900 /
/// 0.900, h = 0.07 0.914 / 0.914 / 0.903 (0.5 seeds 12 % more and takes the 10 controls).
pub const SURFACE_CLEARANCE: f64 = 0.7;

/// Greedy thinning of the octree's candidates from the smallest h: a kept one drops the others
/// closer than this many mean h (the crowded points of leaves smaller than their h, where h is
/// graded; a uniform BCC lattice at 0.95 h loses none). Graded cube 0 / 0.6 / 0.75 / 0.8 /
/// 0.85: seeded 6988 / 6297 / 5260 / 4458 / 4159, q 0.901 / 0.901 / 0.898 / 0.895 / 0.894 in
/// 9.3 / 4.6 / 3.6 / 2.6 / 2.9 s.
pub const OCTREE_THINNING: f64 = 0.6;

/// The volume per bubble of a relaxed 3D packing, in h^3, surface bubbles included (for an
/// estimate of the count before packing): the unit cube's packings have 1713 bubbles at
/// h = 0.1 (0.584 h^3 each, the surface layer counting for more at coarse h) and 4745 at
/// h = 0.07 (0.614); 0.61 is within 5 % of both. Denser than FCC's 0.707 or BCC's 0.770 at a
/// nearest pair of h: relaxed pairs sit a little closer than r0.
pub const PACKING_CELL_3D: f64 = 0.61;
