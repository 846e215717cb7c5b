//! Assembly + sparse Cholesky solve of a cantilever plate on structured meshes of about 10^5 and
//! 10^6 unknowns, with the median time of each phase (setup, assembly, CSC build, AMD + symbolic,
//! numeric factorization, triangular solves, stresses) printed beside criterion's total.
//! `cargo bench --bench fem -- --quick` runs each size only a few times.

#[allow(dead_code)]
#[path = "../tests/support/exact.rs"]
mod exact;
#[allow(dead_code)]
#[path = "../tests/support/testmesh.rs"]
mod testmesh;

use bubblemesh::fem::{
    constant, solve, BcKind, BoundaryCondition, Material, PlaneModel, Problem2, Timings,
};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use std::hint::black_box;
use std::time::{Duration, Instant};
use testmesh::rectangle;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn report(label: &str, runs: &[Timings]) {
    let m = |f: &dyn Fn(&Timings) -> f64| median(runs.iter().map(f).collect());
    eprintln!(
        "{label}: median of {} runs: setup {:.3}s assembly {:.3}s csc {:.3}s amd+symbolic {:.3}s numeric {:.3}s \
         solve {:.3}s stress {:.3}s; factor nnz {}",
        runs.len(),
        m(&|t| t.setup),
        m(&|t| t.assembly),
        m(&|t| t.linear.matrix),
        m(&|t| t.linear.symbolic),
        m(&|t| t.linear.numeric),
        m(&|t| t.linear.solve),
        m(&|t| t.stress),
        runs[0].linear.factor_nnz,
    );
}

fn bench_solve(c: &mut Criterion) {
    let mut group = c.benchmark_group("fem_solve");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(5))
        .warm_up_time(Duration::from_millis(500));
    let problem = Problem2 {
        material: Material {
            young: 1.0e5,
            poisson: 0.3,
            model: PlaneModel::PlaneStress,
            thickness: 1.0,
        },
        bcs: vec![
            BoundaryCondition {
                marker: 4,
                kind: BcKind::Fixed,
            },
            BoundaryCondition {
                marker: 2,
                kind: BcKind::Traction([constant(0.0), constant(-1.0)]),
            },
        ],
        body_force: None,
    };
    // (n + 1)^2 nodes, two unknowns each, less the fixed edge: ~1e5 and ~1e6 unknowns.
    for (label, n) in [("1e5", 223usize), ("1e6", 706)] {
        let mesh = rectangle(n, n, [0.0, 0.0], [1.0, 1.0], 0.0, 0);
        let dofs = 2 * mesh.nodes.len();
        let mut runs = Vec::new();
        group.bench_with_input(
            BenchmarkId::new("assemble+solve", label),
            &mesh,
            |b, mesh| {
                b.iter_custom(|iters| {
                    let clock = Instant::now();
                    for _ in 0..iters {
                        let sol = solve(black_box(mesh), &problem).unwrap();
                        runs.push(sol.timings);
                        black_box(sol);
                    }
                    clock.elapsed()
                })
            },
        );
        report(
            &format!("{label} ({dofs} dofs, {} elements)", mesh.n_elements()),
            &runs,
        );
    }
    group.finish();
}

criterion_group!(benches, bench_solve);
criterion_main!(benches);
