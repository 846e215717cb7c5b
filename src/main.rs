//! The `bubblemesh` command: a thin shell over the library (argument parsing, progress,
//! exit codes: 0 success, 2 bad input, 1 internal failure).

use bubblemesh::app::problem::Problem;
use bubblemesh::app::{self, write_meshes};
use bubblemesh::estimate::Recovery;
use bubblemesh::fem::linsolve::SolverKind;
use bubblemesh::io::{self, AnyMesh, MeshData, MshVersion, WriteOptions};
use bubblemesh::mesh::dim::Space;
use bubblemesh::mesher::MeshOutput;
use bubblemesh::{demos, Error, Result};
use clap::{Args, Parser, Subcommand};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};

#[derive(Parser)]
#[command(
    name = "bubblemesh",
    version,
    about = "Adaptive finite-element meshes by bubble packing"
)]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
    #[command(flatten)]
    common: Common,
}

#[derive(Args, Clone)]
struct Common {
    /// Worker threads (default: all cores); the output is the same for any count.
    #[arg(long, global = true)]
    threads: Option<usize>,
    /// Seed of the random generator (overrides packing.seed).
    #[arg(long, global = true)]
    seed: Option<u64>,
    /// No progress bar and no summary line.
    #[arg(long, global = true)]
    quiet: bool,
    /// Refuse a problem whose size field asks for more elements than this, estimated before
    /// meshing (default 5e7: what fits in 24 GiB).
    #[arg(long, global = true, value_name = "N", value_parser = max_elements)]
    max_elements: Option<f64>,
    /// Refuse a solve whose estimated memory is above this many GiB (default 16), before the
    /// assembly; under `--solver auto` a Cholesky factor that would not fit falls back to AMG.
    #[arg(long, global = true, value_name = "GIB", value_parser = max_memory)]
    max_memory: Option<f64>,
}

/// `--max-memory`: a positive number of GiB.
fn max_memory(s: &str) -> std::result::Result<f64, String> {
    match s.parse::<f64>() {
        Ok(g) if g > 0.0 && g.is_finite() => Ok(g),
        _ => Err(format!("'{s}' is not a positive size in GiB")),
    }
}

/// `--max-elements`: a positive count (`1e7` or `10000000`).
fn max_elements(s: &str) -> std::result::Result<f64, String> {
    match s.parse::<f64>() {
        Ok(n) if n >= 1.0 && n.is_finite() => Ok(n),
        _ => Err(format!("'{s}' is not a positive element count")),
    }
}

#[derive(Subcommand)]
enum Cmd {
    /// Mesh the domain of a problem file with its size field.
    Mesh {
        /// The problem file (TOML).
        problem: PathBuf,
        /// Output mesh; the extension picks the format (.msh .vtu .mesh .node .svg); repeatable.
        #[arg(short, long, required = true)]
        output: Vec<PathBuf>,
        /// The baseline: join the initial bubbles without relaxation.
        #[arg(long)]
        no_relax: bool,
        /// Write .msh files in the legacy 2.2 format.
        #[arg(long)]
        msh22: bool,
        /// Print the summary as one JSON object.
        #[arg(long)]
        json: bool,
        /// Also mesh without relaxation and draw the tau and q histograms of both meshes
        /// (the paper's Fig. 8) to this .svg file.
        #[arg(long, value_name = "SVG")]
        relax_histograms: Option<PathBuf>,
    },
    /// Quality report of a mesh (tau, q, angles; edge length / h with --size).
    Quality {
        /// A mesh file (.msh .vtu .mesh .node).
        mesh: PathBuf,
        /// A size expression in x, y (and z) for the edge-length ratios.
        #[arg(long)]
        size: Option<String>,
        /// Print one JSON object.
        #[arg(long)]
        json: bool,
    },
    /// Delaunay triangulation (2D) or tetrahedralization (3D) of a .node point set.
    Delaunay {
        /// The points (Triangle/TetGen .node).
        points: PathBuf,
        /// Output mesh; repeatable.
        #[arg(short, long, required = true)]
        output: Vec<PathBuf>,
        /// Print the summary as one JSON object.
        #[arg(long)]
        json: bool,
    },
    /// Linear elasticity on a mesh, with the Zienkiewicz-Zhu error estimate.
    Solve {
        /// The problem file (material, boundary conditions, loads).
        problem: PathBuf,
        /// The mesh to solve on.
        #[arg(long)]
        mesh: PathBuf,
        /// Output (.vtu, or any mesh format).
        #[arg(short, long, required = true)]
        output: Vec<PathBuf>,
        /// Stress recovery: spr (default) or l2.
        #[arg(long, default_value = "spr")]
        recovery: String,
        /// The linear solver: auto, cholesky or amg (over [solver] kind).
        #[arg(long, value_name = "KIND")]
        solver: Option<String>,
        /// Print the summary as one JSON object.
        #[arg(long)]
        json: bool,
    },
    /// The adaptive loop until eta <= target_error or max_steps.
    Adapt {
        /// The problem file.
        problem: PathBuf,
        /// Where the steps, report.json and pictures go.
        #[arg(long, default_value = "adapt-out")]
        out_dir: PathBuf,
        /// Stress recovery: spr (default) or l2.
        #[arg(long, default_value = "spr")]
        recovery: String,
        /// At most this many meshes (overrides [adapt] max_steps).
        #[arg(long)]
        max_steps: Option<usize>,
        /// The linear solver: auto, cholesky or amg (over [solver] kind).
        #[arg(long, value_name = "KIND")]
        solver: Option<String>,
    },
    /// The paper's examples, embedded: runs adapt on them.
    Demo {
        /// square2d, lshape2d, cube3d, lshape3d.
        name: Option<String>,
        /// Where the results go (default: demo-NAME).
        #[arg(long)]
        out_dir: Option<PathBuf>,
        /// List the demos.
        #[arg(long)]
        list: bool,
        /// Print the demo's problem file instead of running it.
        #[arg(long)]
        print: bool,
        /// At most this many meshes (overrides the demo's max_steps).
        #[arg(long)]
        max_steps: Option<usize>,
    },
}

/// Writes to stdout; a closed pipe (`bubblemesh quality m.msh | head`) ends the program quietly
/// instead of panicking.
fn emit(text: std::fmt::Arguments<'_>, newline: bool) {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    let r = out.write_fmt(text).and_then(|_| {
        if newline {
            out.write_all(b"\n")
        } else {
            Ok(())
        }
    });
    if let Err(e) = r.and_then(|_| out.flush()) {
        if e.kind() == std::io::ErrorKind::BrokenPipe {
            std::process::exit(0);
        }
        eprintln!("bubblemesh: writing to stdout: {e}");
        std::process::exit(1);
    }
}

macro_rules! outln {
    ($($t:tt)*) => { emit(format_args!($($t)*), true) };
}

macro_rules! out {
    ($($t:tt)*) => { emit(format_args!($($t)*), false) };
}

struct Progress(Option<indicatif::ProgressBar>);

impl Progress {
    fn new(quiet: bool) -> Self {
        if quiet || !std::io::stderr().is_terminal() {
            return Progress(None);
        }
        let pb = indicatif::ProgressBar::new_spinner();
        pb.enable_steady_tick(std::time::Duration::from_millis(120));
        Progress(Some(pb))
    }
    fn say(&self, msg: &str) {
        if let Some(pb) = &self.0 {
            pb.set_message(msg.to_string());
        }
    }
    fn done(&self) {
        if let Some(pb) = &self.0 {
            pb.finish_and_clear();
        }
    }
}

fn recovery(s: &str) -> Result<Recovery> {
    match s {
        "spr" => Ok(Recovery::Spr),
        "l2" => Ok(Recovery::L2Projection),
        o => Err(Error::input(format!("--recovery {o}: must be spr or l2"))),
    }
}

fn read_problem(path: &Path, common: &Common) -> Result<Problem> {
    let mut p = Problem::read_limited(path, common.max_elements)?;
    apply_common(&mut p, common);
    Ok(p)
}

/// What the command line and the environment say over the problem file: `--seed`, and
/// `--max-memory`, and `BUBBLEMESH_TRACE` (a line per relaxation pass on stderr), read once here.
fn apply_common(p: &mut Problem, common: &Common) {
    if let Some(s) = common.seed {
        p.packing.seed = s;
    }
    p.packing.trace = std::env::var_os("BUBBLEMESH_TRACE").is_some();
    if let Some(g) = common.max_memory {
        p.solver.max_memory = g * (1u64 << 30) as f64;
    }
}

/// The thread pool, once, before any work: the output does not depend on the count. Its
/// threads get the main thread's usual 8 MiB of stack, as the whole command runs on them.
fn set_threads(threads: Option<usize>) -> Result<()> {
    let mut pool = rayon::ThreadPoolBuilder::new().stack_size(8 << 20);
    if let Some(n) = threads {
        if n == 0 {
            return Err(Error::input("--threads 0: need at least 1"));
        }
        pool = pool.num_threads(n);
    }
    pool.build_global()
        .map_err(|e| Error::internal(e.to_string()))
}

fn run(cli: Cli) -> Result<()> {
    set_threads(cli.common.threads)?;
    // on one of the pool's threads, each parallel loop starts as a job for a warm worker,
    // not as a job sent in from outside the pool that wakes a sleeping one
    rayon::scope(|_| work(cli))
}

fn work(cli: Cli) -> Result<()> {
    let common = cli.common.clone();
    let progress = Progress::new(common.quiet);
    // a mistyped output name is found before the work, not after it
    if let Cmd::Mesh { output, .. } | Cmd::Delaunay { output, .. } | Cmd::Solve { output, .. } =
        &cli.cmd
    {
        for o in output {
            app::check_output_path(o)?;
        }
    }
    match cli.cmd {
        Cmd::Mesh {
            problem,
            output,
            no_relax,
            msh22,
            json,
            relax_histograms,
        } => {
            if let Some(svg) = relax_histograms
                .as_ref()
                .filter(|s| io::extension(s) != "svg")
            {
                return Err(Error::input(format!(
                    "--relax-histograms {}: must be an .svg file",
                    svg.display()
                )));
            }
            let p = read_problem(&problem, &common)?;
            if let Some(svg) = relax_histograms {
                let fig = app::relax_histograms(&p, |m| progress.say(m))?;
                app::write_svg(&svg, &fig)?;
            }
            mesh(p, &output, no_relax, msh22, json, &common, &progress)
        }
        Cmd::Quality { mesh, size, json } => {
            let rep = app::quality_of_file(&mesh, size.as_deref())?;
            if json {
                outln!("{}", rep.to_json());
            } else {
                out!("{rep}");
            }
            Ok(())
        }
        Cmd::Delaunay {
            points,
            output,
            json,
        } => delaunay(&points, &output, json, &common),
        Cmd::Solve {
            problem,
            mesh,
            output,
            recovery: rec,
            solver,
            json,
        } => solve(
            &problem,
            &mesh,
            &output,
            &rec,
            solver.as_deref(),
            json,
            &common,
        ),
        Cmd::Adapt {
            problem,
            out_dir,
            recovery: rec,
            max_steps,
            solver,
        } => {
            let mut p = read_problem(&problem, &common)?;
            set_max_steps(&mut p, max_steps)?;
            set_solver(&mut p, solver.as_deref())?;
            adapt(&p, &out_dir, recovery(&rec)?, &progress, common.quiet)
        }
        Cmd::Demo {
            name,
            out_dir,
            list,
            print,
            max_steps,
        } => demo(name, out_dir, list, print, max_steps, &common, &progress),
    }
}

fn mesh(
    mut p: Problem,
    output: &[PathBuf],
    no_relax: bool,
    msh22: bool,
    json: bool,
    common: &Common,
    progress: &Progress,
) -> Result<()> {
    p.packing.relax = !no_relax;
    let out = app::mesh_problem_any(&p, |m| progress.say(m))?;
    progress.done();
    let opts = WriteOptions {
        msh_version: if msh22 {
            MshVersion::V22
        } else {
            MshVersion::V41
        },
    };
    match out {
        app::AnyOutput::Two(out) => {
            write_meshes(output, &out.mesh, &MeshData::none(), opts)?;
            summary_2d(&out, no_relax, json, common);
        }
        app::AnyOutput::Three(out) => {
            write_meshes(output, &out.mesh, &MeshData::none(), opts)?;
            summary_3d(&out, json, common);
        }
    }
    Ok(())
}

fn summary_2d(out: &MeshOutput<2>, no_relax: bool, json: bool, common: &Common) {
    let (n, e, s) = (out.mesh.nodes.len(), out.mesh.n_elements(), out.seconds());
    if json {
        outln!(
            "{}",
            serde_json::json!({"nodes": n, "elements": e, "seconds": s,
                "seconds_size": out.seconds_size, "seconds_seed": out.packing.seconds_seed, "seconds_relax": out.packing.seconds_relax,
                "seconds_triangulate": out.seconds_triangulate, "bubbles_inserted": out.packing.inserted,
                "bubbles_deleted": out.packing.deleted, "steps": out.packing.steps,
                "bubbles_seeded": out.packing.seeded, "relaxation_passes": out.packing.passes,
                "population_controls": out.packing.controls,
                "population_stable": out.packing.stable,
                "last_inserted": out.packing.last_inserted,
                "last_deleted": out.packing.last_deleted,
                "last_swaps": out.packing.last_swaps})
        );
    } else if !common.quiet {
        outln!(
            "{n} nodes, {e} triangles in {s:.3} s (size {:.3}, seed {:.3}, relax {:.3}, \
             triangulate {:.3})",
            out.seconds_size,
            out.packing.seconds_seed,
            out.packing.seconds_relax,
            out.seconds_triangulate
        );
        if !no_relax {
            outln!("{}", population_summary(&out.packing));
        }
    }
}

/// The 3D summary: counts, seconds by phase, the Steiner points and the slivers before and
/// after their removal.
fn summary_3d(out: &MeshOutput<3>, json: bool, common: &Common) {
    let (n, e, s) = (out.mesh.nodes.len(), out.mesh.n_elements(), out.seconds());
    let r = out.report3.unwrap_or_default();
    let (t, b, a) = (&r.tet, &r.tet.slivers_before, &r.tet.slivers_after);
    if json {
        outln!(
            "{}",
            serde_json::json!({"nodes": n, "elements": e, "seconds": s,
                "seconds_size": out.seconds_size, "seconds_surface": r.seconds_surface, "seconds_interior": r.seconds_interior,
                "seconds_tetrahedralize": t.seconds_tetrahedralize,
                "seconds_cleanup": t.seconds_cleanup, "surface_bubbles": r.surface_bubbles,
                "surface_triangles": r.surface_triangles, "steiner_points": t.steiner_points,
                "slivers_below_10": a.below_10, "slivers_below_20": a.below_20,
                "min_dihedral": a.min_angle, "slivers_below_10_before": b.below_10,
                "slivers_below_20_before": b.below_20, "min_dihedral_before": b.min_angle,
                "flips": t.flips, "vertex_moves": t.moves,
                "bubbles_inserted": out.packing.inserted, "bubbles_deleted": out.packing.deleted,
                "steps": out.packing.steps, "population_stable": out.packing.stable})
        );
    } else if !common.quiet {
        outln!(
            "{n} nodes, {e} tetrahedra in {s:.3} s (size {:.3}, surface {:.3}, interior {:.3}, \
             tetrahedralize {:.3}, clean-up {:.3})",
            out.seconds_size,
            r.seconds_surface,
            r.seconds_interior,
            t.seconds_tetrahedralize,
            t.seconds_cleanup
        );
        outln!(
            "{} Steiner points; smallest dihedral {:.1} degrees, {} under 10 and {} under 20 \
             (before: {:.1}, {}, {}; {} flips, {} moves)",
            t.steiner_points,
            a.min_angle,
            a.below_10,
            a.below_20,
            b.min_angle,
            b.below_10,
            b.below_20,
            t.flips,
            t.moves
        );
    }
}

/// One line on what population control did: how many controls ran, and whether the
/// population became stable or the cap (packing.population_controls) stopped it.
fn population_summary(p: &bubblemesh::packing::PackingReport) -> String {
    let state = if p.stable {
        "stable"
    } else {
        "not stable (packing.population_controls reached)"
    };
    format!(
        "packing: {} seeded, +{} -{} in {} population controls, {state}; last control +{} -{} \
         ({} swaps); {} steps",
        p.seeded,
        p.inserted,
        p.deleted,
        p.controls,
        p.last_inserted,
        p.last_deleted,
        p.last_swaps,
        p.steps
    )
}

fn delaunay(points: &Path, output: &[PathBuf], json: bool, common: &Common) -> Result<()> {
    let (mesh, s) = app::delaunay_of_file(points)?;
    let (nn, ne) = match &mesh {
        AnyMesh::Two(m) => {
            write_meshes(output, m, &MeshData::none(), WriteOptions::default())?;
            (m.nodes.len(), m.n_elements())
        }
        AnyMesh::Three(m) => {
            write_meshes(output, m, &MeshData::none(), WriteOptions::default())?;
            (m.nodes.len(), m.n_elements())
        }
    };
    if json {
        outln!(
            "{}",
            serde_json::json!({"nodes": nn, "elements": ne, "seconds": s})
        );
    } else if !common.quiet {
        outln!("{nn} nodes, {ne} elements in {s:.3} s");
    }
    Ok(())
}

fn solve(
    problem: &Path,
    mesh: &Path,
    output: &[PathBuf],
    rec: &str,
    solver: Option<&str>,
    json: bool,
    common: &Common,
) -> Result<()> {
    let rec = recovery(rec)?;
    let mut p = read_problem(problem, common)?;
    set_solver(&mut p, solver)?;
    if p.dimension == 3 {
        let (m, _) = io::read_mesh::<3>(mesh)?;
        solve_on(&p, &m, output, rec, json, common)
    } else {
        let (m, _) = io::read_mesh::<2>(mesh)?;
        solve_on(&p, &m, output, rec, json, common)
    }
}

/// The `solve` command's work on a mesh of the problem's dimension.
fn solve_on<const D: usize>(
    p: &Problem,
    m: &bubblemesh::Mesh<D>,
    output: &[PathBuf],
    rec: Recovery,
    json: bool,
    common: &Common,
) -> Result<()>
where
    Space<D>: app::ProblemDim<D>,
{
    let solved = app::solve_problem(p, m, rec)?;
    let (sol, est, s) = (&solved.solution, &solved.estimate, solved.seconds);
    let elasticity = <Space<D> as app::ProblemDim<D>>::elasticity(p);
    let data = app::solution_data(elasticity, sol, est, None);
    write_meshes(output, m, &data, WriteOptions::default())?;
    if json {
        outln!(
            "{}",
            serde_json::json!({"nodes": m.nodes.len(), "elements": m.n_elements(), "seconds": s,
                "eta": est.eta, "dofs": sol.dofs, "energy_norm": est.energy_norm, "error_norm": est.error_norm,
                "solver": sol.timings.linear.kind.name(), "iterations": sol.timings.linear.iterations,
                "residual": sol.timings.linear.residual})
        );
    } else if !common.quiet {
        outln!(
            "eta = {:.3} % ({} nodes, {} elements, {} dofs, {s:.3} s)",
            100.0 * est.eta,
            m.nodes.len(),
            m.n_elements(),
            sol.dofs
        );
    }
    Ok(())
}

/// `--max-steps N`: at most N meshes instead of the problem's [adapt] max_steps.
fn set_max_steps(p: &mut Problem, max_steps: Option<usize>) -> Result<()> {
    match max_steps {
        Some(0) => Err(Error::input("--max-steps 0: need at least 1")),
        Some(n) => {
            p.adapt.max_steps = n;
            Ok(())
        }
        None => Ok(()),
    }
}

fn demo(
    name: Option<String>,
    out_dir: Option<PathBuf>,
    list: bool,
    print: bool,
    max_steps: Option<usize>,
    common: &Common,
    progress: &Progress,
) -> Result<()> {
    let Some(name) = name.filter(|_| !list) else {
        for (n, what, _) in demos::DEMOS {
            outln!("{n:10} {what}");
        }
        return Ok(());
    };
    let text = demos::demo(&name).ok_or_else(|| {
        Error::input(format!(
            "demo {name}: unknown; try `bubblemesh demo --list`"
        ))
    })?;
    if print {
        out!("{text}");
        return Ok(());
    }
    let mut p = Problem::parse_limited(
        text,
        Path::new(&format!("demo {name}")),
        common.max_elements,
    )?;
    apply_common(&mut p, common);
    set_max_steps(&mut p, max_steps)?;
    let dir = out_dir.unwrap_or_else(|| PathBuf::from(format!("demo-{name}")));
    adapt(&p, &dir, Recovery::Spr, progress, common.quiet)
}

/// `--solver KIND` over the problem's `[solver] kind`.
fn set_solver(p: &mut Problem, solver: Option<&str>) -> Result<()> {
    if let Some(k) = solver {
        p.solver.kind = SolverKind::from_name(k)
            .ok_or_else(|| Error::input(format!("--solver {k}: must be auto, cholesky or amg")))?;
    }
    Ok(())
}

/// Runs the adaptive loop into `dir` and prints the table of its steps.
fn adapt(p: &Problem, dir: &Path, rec: Recovery, progress: &Progress, quiet: bool) -> Result<()> {
    let report = app::adapt_to_dir(p, dir, rec, |m| progress.say(m))?;
    progress.done();
    if quiet {
        return Ok(());
    }
    outln!(
        "{:>4} {:>9} {:>9} {:>9} {:>9} {:>7} {:>8} {:>8} {:>8} {:>8}",
        "step",
        "nodes",
        "elements",
        "dofs",
        "eta %",
        "q_mean",
        "pack s",
        "join s",
        "solve s",
        "est. s"
    );
    for s in &report.steps {
        let t = &s.seconds;
        outln!(
            "{:>4} {:>9} {:>9} {:>9} {:>9.3} {:>7.4} {:>8.2} {:>8.2} {:>8.2} {:>8.2}",
            s.step,
            s.nodes,
            s.elements,
            s.dofs,
            100.0 * s.eta,
            s.quality.q_mean,
            t.pack,
            t.triangulate,
            t.solve,
            t.estimate
        );
    }
    outln!(
        "{} (target {:.2} %); wrote {}/report.json, step_K.msh/.vtu, pictures",
        if report.converged {
            "converged"
        } else {
            "not converged within max_steps"
        },
        100.0 * report.target_error,
        dir.display()
    );
    Ok(())
}

/// Makes SIGINT (Ctrl-C) and SIGTERM stop the program cleanly ([`io::exit_interrupted`]: no
/// temporary file left, exit code 128 + the signal). Called first, before any thread starts:
/// the signals are blocked in every thread and taken by one thread waiting in `sigwait`, which
/// then runs ordinary code, free of async-signal-safety limits.
#[cfg(unix)]
fn stop_cleanly_on_interrupt() {
    // SAFETY: the set is a local initialised by sigemptyset before use; sigwait gets valid
    // pointers to a set and an int owned by its thread.
    unsafe {
        let mut set: libc::sigset_t = std::mem::zeroed();
        libc::sigemptyset(&mut set);
        libc::sigaddset(&mut set, libc::SIGINT);
        libc::sigaddset(&mut set, libc::SIGTERM);
        if libc::pthread_sigmask(libc::SIG_BLOCK, &set, std::ptr::null_mut()) != 0 {
            return;
        }
        std::thread::spawn(move || {
            let mut sig: libc::c_int = 0;
            if libc::sigwait(&set, &mut sig) == 0 {
                let name = if sig == libc::SIGINT {
                    "SIGINT"
                } else {
                    "SIGTERM"
                };
                io::exit_interrupted(name, 128 + sig);
            }
        });
    }
}

#[cfg(not(unix))]
fn stop_cleanly_on_interrupt() {}

/// A bad command line is bad input like any other: one line and exit code 2 (clap's own
/// report adds a usage block and a tip). Help, the version, and a bare `bubblemesh` print as
/// clap makes them.
fn command_line_error(e: clap::Error) -> ! {
    use clap::error::ErrorKind;
    if matches!(
        e.kind(),
        ErrorKind::DisplayHelp
            | ErrorKind::DisplayVersion
            | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
    ) {
        e.exit();
    }
    let text = e.render().to_string();
    let first = text.lines().next().unwrap_or("bad command line");
    let first = first.strip_prefix("error: ").unwrap_or(first);
    eprintln!("bubblemesh: {first} (see bubblemesh --help)");
    std::process::exit(2);
}

fn main() {
    stop_cleanly_on_interrupt();
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => command_line_error(e),
    };
    match run(cli) {
        Ok(()) => {}
        Err(e) => {
            eprintln!("bubblemesh: {e}");
            std::process::exit(if e.is_input() { 2 } else { 1 });
        }
    }
}
