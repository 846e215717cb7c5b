//! The AMG-preconditioned conjugate gradient against the sparse Cholesky on 2D and 3D
//! elasticity (the same displacements to the tolerance), its iteration counts under refinement,
//! the non-convergence error, the bytes on one and two threads, and the `[solver]` settings.

#[allow(dead_code)]
#[path = "support/exact.rs"]
mod exact;
#[allow(dead_code)]
#[path = "support/testmesh.rs"]
mod testmesh;

use bubblemesh::app::problem::Problem;
use bubblemesh::fem::element::HasElement;
use bubblemesh::fem::linsolve::{SolverKind, SolverOptions};
use bubblemesh::fem::{
    constant, solve_with_options, BcKind, BoundaryCondition, Material, PlaneModel,
    Problem as FemProblem, Solution,
};
use bubblemesh::mesh::dim::Space;
use bubblemesh::Mesh;
use std::path::Path;
use testmesh::{cuboid, rectangle};

fn options(kind: SolverKind, tolerance: f64) -> SolverOptions {
    SolverOptions {
        kind,
        tolerance,
        ..Default::default()
    }
}

/// A plate fixed at the bottom, on rollers on the left (one unknown per node there), pulled
/// and sheared at the top.
fn plate(n: usize) -> (Mesh<2>, FemProblem<2>) {
    let mesh = rectangle(n, n, [0.0, 0.0], [2.0, 1.0], 0.3, 11);
    let problem = FemProblem {
        material: Material {
            young: 1e5,
            poisson: 0.3,
            model: PlaneModel::PlaneStrain,
            thickness: 1.0,
        },
        bcs: vec![
            BoundaryCondition {
                marker: 1,
                kind: BcKind::Fixed,
            },
            BoundaryCondition {
                marker: 4,
                kind: BcKind::Roller,
            },
            BoundaryCondition {
                marker: 3,
                kind: BcKind::Traction([constant(3.0), constant(-1.0)]),
            },
        ],
        body_force: None,
    };
    (mesh, problem)
}

/// A block fixed at z = 0, on rollers at x = 0, pushed and sheared on top, under gravity.
fn block(n: usize) -> (Mesh<3>, FemProblem<3>) {
    let mesh = cuboid([n, n, n], [0.0; 3], [1.0, 1.0, 2.0], 0.25, 5);
    let problem = FemProblem {
        material: Material {
            young: 1e5,
            poisson: 0.3,
            model: PlaneModel::PlaneStrain,
            thickness: 1.0,
        },
        bcs: vec![
            BoundaryCondition {
                marker: 5,
                kind: BcKind::Fixed,
            },
            BoundaryCondition {
                marker: 1,
                kind: BcKind::Roller,
            },
            BoundaryCondition {
                marker: 6,
                kind: BcKind::Traction([constant(1.0), constant(0.5), constant(-2.0)]),
            },
        ],
        body_force: Some([constant(0.0), constant(0.0), constant(-1.0)]),
    };
    (mesh, problem)
}

fn solve<const D: usize>(mesh: &Mesh<D>, p: &FemProblem<D>, o: SolverOptions) -> Solution<D>
where
    Space<D>: HasElement<D>,
{
    solve_with_options(mesh, p, &o).expect("a solution")
}

/// max |u_amg − u_chol| / max |u_chol|.
fn difference<const D: usize>(a: &Solution<D>, b: &Solution<D>) -> f64
where
    Space<D>: HasElement<D>,
{
    let (mut diff, mut size) = (0.0f64, 0.0f64);
    for (u, v) in a.displacement.iter().zip(&b.displacement) {
        for k in 0..D {
            diff = diff.max((u[k] - v[k]).abs());
            size = size.max(v[k].abs());
        }
    }
    diff / size
}

#[test]
fn amg_agrees_with_cholesky_in_2d_and_3d() {
    let (m2, p2) = plate(64);
    let c2 = solve(&m2, &p2, options(SolverKind::Cholesky, 1e-8));
    let a2 = solve(&m2, &p2, options(SolverKind::Amg, 1e-10));
    assert_eq!(c2.timings.linear.kind, SolverKind::Cholesky);
    assert_eq!(a2.timings.linear.kind, SolverKind::Amg);
    assert!(a2.timings.linear.levels >= 2, "{:?}", a2.timings.linear);
    assert!(a2.timings.linear.residual <= 1e-10);
    assert!(c2.timings.linear.residual < 1e-12);
    let d2 = difference(&a2, &c2);
    assert!(d2 < 1e-7, "2D: {d2:e}");
    assert!((a2.energy_norm / c2.energy_norm - 1.0).abs() < 1e-12);

    let (m3, p3) = block(12);
    let c3 = solve(&m3, &p3, options(SolverKind::Cholesky, 1e-8));
    let a3 = solve(&m3, &p3, options(SolverKind::Amg, 1e-10));
    assert!(a3.timings.linear.levels >= 2, "{:?}", a3.timings.linear);
    let d3 = difference(&a3, &c3);
    assert!(d3 < 1e-7, "3D: {d3:e}");
    assert!((a3.energy_norm / c3.energy_norm - 1.0).abs() < 1e-12);
    // At the default tolerance the energy norm is still far below any discretisation error.
    let a3d = solve(
        &m3,
        &p3,
        SolverOptions {
            kind: SolverKind::Amg,
            ..Default::default()
        },
    );
    assert!((a3d.energy_norm / c3.energy_norm - 1.0).abs() < 1e-9);
}

#[test]
fn iterations_stay_bounded_under_refinement() {
    let mut counts = Vec::new();
    for n in [48, 96] {
        let (m, p) = plate(n);
        counts.push(
            solve(&m, &p, options(SolverKind::Amg, 1e-8))
                .timings
                .linear
                .iterations,
        );
    }
    for n in [10, 20] {
        let (m, p) = block(n);
        counts.push(
            solve(&m, &p, options(SolverKind::Amg, 1e-8))
                .timings
                .linear
                .iterations,
        );
    }
    // 2D then 3D, coarse then fine: under 40 each, and the finer mesh at most 10 more.
    assert!(counts.iter().all(|&c| (1..40).contains(&c)), "{counts:?}");
    assert!(
        counts[1] <= counts[0] + 10 && counts[3] <= counts[2] + 10,
        "{counts:?}"
    );
}

#[test]
fn a_solve_that_does_not_converge_says_so() {
    let (m, p) = block(10);
    let o = SolverOptions {
        kind: SolverKind::Amg,
        tolerance: 1e-12,
        max_iterations: 3,
        ..Default::default()
    };
    let err = solve_with_options(&m, &p, &o).unwrap_err();
    let text = err.to_string();
    assert!(
        text.starts_with(
            "the AMG-preconditioned conjugate gradient did not converge: relative residual "
        ),
        "{text}"
    );
    assert!(
        text.ends_with(" after 3 iterations, tolerance 1e-12; raise [solver] max_iterations or tolerance, or set kind = \"cholesky\""),
        "{text}"
    );
    assert!(err.is_input());
}

#[test]
fn the_solution_has_the_same_bytes_on_one_and_two_threads() {
    let (m, p) = block(14);
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| solve(&m, &p, options(SolverKind::Amg, 1e-8)))
    };
    let (one, two) = (run(1), run(2));
    assert_eq!(one.timings.linear.iterations, two.timings.linear.iterations);
    let bits = |s: &Solution<3>| -> Vec<u64> {
        s.displacement
            .iter()
            .flatten()
            .map(|v| v.to_bits())
            .collect()
    };
    assert_eq!(bits(&one), bits(&two));
}

#[test]
fn auto_picks_cholesky_for_small_systems() {
    let (m, p) = plate(16);
    let s = solve(&m, &p, SolverOptions::default());
    assert_eq!(s.timings.linear.kind, SolverKind::Cholesky);
    assert_eq!(s.timings.linear.iterations, 0);
}

const BASE: &str =
    "dimension = 2\n[geometry]\nouter = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]]\n[size]\nh = 0.5\n";

fn parse(extra: &str) -> bubblemesh::Result<Problem> {
    Problem::parse(&format!("{BASE}{extra}"), Path::new("p.toml"))
}

#[test]
fn the_solver_section_is_read_and_checked() {
    let p = parse("[solver]\nkind = \"amg\"\ntolerance = 1e-6\nmax_iterations = 80\n").unwrap();
    assert_eq!(
        p.solver,
        SolverOptions {
            kind: SolverKind::Amg,
            tolerance: 1e-6,
            max_iterations: 80,
            ..Default::default()
        }
    );
    assert_eq!(parse("").unwrap().solver, SolverOptions::default());
    let cases = [
        (
            "[solver]\nkind = \"lu\"\n",
            "p.toml: solver.kind = \"lu\": must be auto, cholesky or amg",
        ),
        (
            "[solver]\ntolerance = 0.0\n",
            "p.toml: solver.tolerance = 0: must lie strictly between 0 and 1",
        ),
        (
            "[solver]\ntolerance = 2\n",
            "p.toml: solver.tolerance = 2: must lie strictly between 0 and 1",
        ),
        (
            "[solver]\nmax_iterations = 0\n",
            "p.toml: solver.max_iterations = 0: must be at least 1",
        ),
    ];
    for (text, message) in cases {
        let err = parse(text).unwrap_err();
        assert!(err.is_input());
        assert_eq!(err.to_string(), message);
    }
    for text in [
        "[solver]\nsmoother = \"gs\"\n",
        "[solver]\nmax_iterations = -3\n",
    ] {
        let err = parse(text).unwrap_err();
        let line = err.to_string();
        assert!(err.is_input() && !line.contains('\n'), "{line}");
        assert!(line.starts_with("p.toml:7: "), "{line}");
    }
}

#[test]
fn a_bad_solver_flag_exits_2_with_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let problem = dir.path().join("p.toml");
    std::fs::write(&problem, BASE).unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_bubblemesh"))
        .args([
            "solve",
            problem.to_str().unwrap(),
            "--mesh",
            "m.msh",
            "-o",
            "o.vtu",
        ])
        .args(["--solver", "lu"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(
        err.contains("--solver lu: must be auto, cholesky or amg"),
        "{err}"
    );
}
