//! The `bubblemesh` command: a thin shell over the library (argument parsing, progress,
//! exit codes: 0 success, 2 bad input, 1 internal failure).

use bubblemesh::io::problem::Problem;
use bubblemesh::io::{self, AnyMesh, MeshData, MshVersion, WriteOptions};
use bubblemesh::mesh::quality::QualityReport;
use bubblemesh::size::Expr;
use bubblemesh::{estimate, fem, Error, Mesh, Result};
use clap::{Args, Parser, Subcommand};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;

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

fn recovery(s: &str) -> Result<estimate::Recovery> {
    match s {
        "spr" => Ok(estimate::Recovery::Spr),
        "l2" => Ok(estimate::Recovery::L2Projection),
        o => Err(Error::input(format!("--recovery {o}: must be spr or l2"))),
    }
}

fn read_problem(path: &Path, common: &Common) -> Result<Problem> {
    let mut p = Problem::read(path)?;
    if let Some(s) = common.seed {
        p.packing.seed = s;
    }
    Ok(p)
}

fn write_all<const D: usize>(
    outs: &[PathBuf],
    mesh: &Mesh<D>,
    data: &MeshData,
    opts: WriteOptions,
) -> Result<()> {
    for o in outs {
        io::write_mesh_with(o, mesh, data, opts)?;
    }
    Ok(())
}

fn run(cli: Cli) -> Result<()> {
    let common = cli.common.clone();
    if let Some(n) = common.threads {
        if n == 0 {
            return Err(Error::input("--threads 0: need at least 1"));
        }
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global()
            .map_err(|e| Error::internal(e.to_string()))?;
    }
    let progress = Progress::new(common.quiet);
    // a mistyped output name is found before the work, not after it
    if let Cmd::Mesh { output, .. } | Cmd::Delaunay { output, .. } | Cmd::Solve { output, .. } =
        &cli.cmd
    {
        for o in output {
            io::check_output_path(o)?;
        }
    }
    match cli.cmd {
        Cmd::Mesh {
            problem,
            output,
            no_relax,
            msh22,
            json,
        } => {
            let mut p = read_problem(&problem, &common)?;
            p.packing.relax = !no_relax;
            let out = bubblemesh::mesh_2d(p.domain2(), &p.size, &p.packing, |m| progress.say(m))
                .map_err(|e| e.context(problem.display()))?;
            progress.done();
            let opts = WriteOptions {
                msh_version: if msh22 {
                    MshVersion::V22
                } else {
                    MshVersion::V41
                },
            };
            write_all(&output, &out.mesh, &MeshData::none(), opts)?;
            let (n, e, s) = (out.mesh.nodes.len(), out.mesh.n_elements(), out.seconds());
            if json {
                outln!(
                    "{}",
                    serde_json::json!({"nodes": n, "elements": e, "seconds": s,
                        "seconds_seed": out.packing.seconds_seed, "seconds_relax": out.packing.seconds_relax,
                        "seconds_triangulate": out.seconds_triangulate, "bubbles_inserted": out.packing.inserted,
                        "bubbles_deleted": out.packing.deleted, "steps": out.packing.steps})
                );
            } else if !common.quiet {
                outln!("{n} nodes, {e} triangles in {s:.3} s (seed {:.3}, relax {:.3}, triangulate {:.3})",
                    out.packing.seconds_seed, out.packing.seconds_relax, out.seconds_triangulate);
            }
        }
        Cmd::Quality { mesh, size, json } => {
            let expr = match &size {
                Some(s) => Some(Expr::parse(s).map_err(|e| Error::input(format!("--size: {e}")))?),
                None => None,
            };
            let (m, _) = io::read_mesh_any(&mesh)?;
            let rep = match &m {
                AnyMesh::Two(m) => {
                    let f = expr
                        .as_ref()
                        .map(|e| move |p: &[f64; 2]| e.eval([p[0], p[1], 0.0]));
                    QualityReport::new(
                        m,
                        f.as_ref().map(|f| f as &(dyn Fn(&[f64; 2]) -> f64 + Sync)),
                    )
                }
                AnyMesh::Three(m) => {
                    let f = expr.as_ref().map(|e| move |p: &[f64; 3]| e.eval(*p));
                    QualityReport::new(
                        m,
                        f.as_ref().map(|f| f as &(dyn Fn(&[f64; 3]) -> f64 + Sync)),
                    )
                }
            };
            if json {
                outln!("{}", rep.to_json());
            } else {
                out!("{rep}");
            }
        }
        Cmd::Delaunay {
            points,
            output,
            json,
        } => {
            let pts = io::read_node(&points)?;
            let t = Instant::now();
            let (nn, ne, s) = if pts.dim == 2 {
                let p = pts.points::<2>().unwrap_or_default();
                let tris = bubblemesh::delaunay::d2::delaunay(&p)
                    .map_err(|e| e.context(points.display()))?;
                let mesh = bubblemesh::Mesh2 {
                    element_tags: vec![1; tris.len()],
                    elements: tris.iter().flatten().copied().collect(),
                    nodes: p,
                    ..Default::default()
                };
                let s = t.elapsed().as_secs_f64();
                write_all(&output, &mesh, &MeshData::none(), WriteOptions::default())?;
                (mesh.nodes.len(), mesh.n_elements(), s)
            } else {
                let p = pts.points::<3>().unwrap_or_default();
                let tet = bubblemesh::delaunay::d3::tetrahedralize(&p)
                    .map_err(|e| Error::input(format!("{}: {e}", points.display())))?;
                let mesh = bubblemesh::Mesh3 {
                    element_tags: vec![1; tet.tets.len()],
                    elements: tet.tets.iter().flatten().copied().collect(),
                    nodes: tet.points,
                    ..Default::default()
                };
                let s = t.elapsed().as_secs_f64();
                write_all(&output, &mesh, &MeshData::none(), WriteOptions::default())?;
                (mesh.nodes.len(), mesh.n_elements(), s)
            };
            if json {
                outln!(
                    "{}",
                    serde_json::json!({"nodes": nn, "elements": ne, "seconds": s})
                );
            } else if !common.quiet {
                outln!("{nn} nodes, {ne} elements in {s:.3} s");
            }
        }
        Cmd::Solve {
            problem,
            mesh,
            output,
            recovery: rec,
            json,
        } => {
            let rec = recovery(&rec)?;
            let p = read_problem(&problem, &common)?;
            let (m, _) = io::read_mesh::<2>(&mesh)?;
            let t = Instant::now();
            let sol = fem::solve(&m, &p.elasticity).map_err(|e| e.context(problem.display()))?;
            let est = estimate::estimate(&m, &p.elasticity.material, &sol, rec)?;
            let s = t.elapsed().as_secs_f64();
            let data = bubblemesh::solution_data(&p.elasticity, &sol, &est, None);
            write_all(&output, &m, &data, WriteOptions::default())?;
            if json {
                outln!(
                    "{}",
                    serde_json::json!({"nodes": m.nodes.len(), "elements": m.n_elements(), "seconds": s,
                        "eta": est.eta, "dofs": sol.dofs, "energy_norm": est.energy_norm, "error_norm": est.error_norm})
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
        }
        Cmd::Adapt {
            problem,
            out_dir,
            recovery: rec,
        } => {
            let p = read_problem(&problem, &common)?;
            adapt(&p, &out_dir, recovery(&rec)?, &progress, common.quiet)?;
        }
        Cmd::Demo {
            name,
            out_dir,
            list,
            print,
        } => {
            if list || name.is_none() {
                for (n, what, _) in bubblemesh::demos::DEMOS {
                    outln!("{n:10} {what}");
                }
                return Ok(());
            }
            let name = name.unwrap_or_default();
            let text = bubblemesh::demos::demo(&name).ok_or_else(|| {
                Error::input(format!(
                    "demo {name}: unknown; try `bubblemesh demo --list`"
                ))
            })?;
            if print {
                out!("{text}");
                return Ok(());
            }
            let mut p = Problem::parse(text, Path::new(&format!("demo {name}")))?;
            if let Some(s) = common.seed {
                p.packing.seed = s;
            }
            let dir = out_dir.unwrap_or_else(|| PathBuf::from(format!("demo-{name}")));
            adapt(&p, &dir, estimate::Recovery::Spr, &progress, common.quiet)?;
        }
    }
    Ok(())
}

fn adapt(
    p: &Problem,
    dir: &Path,
    rec: estimate::Recovery,
    progress: &Progress,
    quiet: bool,
) -> Result<()> {
    let report = bubblemesh::adapt_to_dir(p, dir, rec, |m| progress.say(m))
        .map_err(|e| e.context(p.path.display()))?;
    progress.done();
    if !quiet {
        outln!(
            "{:>4} {:>9} {:>9} {:>9} {:>9} {:>7} {:>8}",
            "step",
            "nodes",
            "elements",
            "dofs",
            "eta %",
            "q_mean",
            "seconds"
        );
        for s in &report.steps {
            let t = s.seconds.pack + s.seconds.triangulate + s.seconds.solve + s.seconds.estimate;
            outln!(
                "{:>4} {:>9} {:>9} {:>9} {:>9.3} {:>7.4} {:>8.3}",
                s.step,
                s.nodes,
                s.elements,
                s.dofs,
                100.0 * s.eta,
                s.quality.q_mean,
                t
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
    }
    Ok(())
}

fn main() {
    let cli = Cli::parse();
    match run(cli) {
        Ok(()) => {}
        Err(e) => {
            eprintln!("bubblemesh: {e}");
            std::process::exit(if e.is_input() { 2 } else { 1 });
        }
    }
}
