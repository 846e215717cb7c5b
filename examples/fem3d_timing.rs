//! The 3D solver's phases on a structured cube (Kuhn tetrahedra, `n` cells a side): the smooth
//! manufactured problem of tests/fem3d.rs, with the seconds of setup, assembly, the sparse
//! Cholesky's phases, stresses and the estimate, and the factor's size. Run under
//! `/usr/bin/time -v` for the peak memory: `cargo run --release --example fem3d_timing -- 31`.

#[allow(dead_code)]
#[path = "../tests/support/exact.rs"]
mod exact;
#[allow(dead_code)]
#[path = "../tests/support/testmesh.rs"]
mod testmesh;

use bubblemesh::estimate::{estimate, Recovery};
use bubblemesh::fem::{solve, Material};
use std::time::Instant;

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(16);
    let mesh = testmesh::cuboid([n; 3], [0.0; 3], [1.0; 3], 0.0, 0);
    let m = Material {
        young: 1.0e3,
        poisson: 0.3,
        ..Default::default()
    };
    let ex = exact::Manufactured3::new(&m);
    let p = exact::problem3(
        ex,
        m,
        &[1, 3, 5],
        &[
            (2, [1.0, 0.0, 0.0]),
            (4, [0.0, 1.0, 0.0]),
            (6, [0.0, 0.0, 1.0]),
        ],
    );
    let t = Instant::now();
    let sol = solve(&mesh, &p).expect("solve");
    let total = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let est = estimate(&mesh, &m, &sol, Recovery::Spr).expect("estimate");
    let estimate_s = t.elapsed().as_secs_f64();
    let (s, l) = (&sol.timings, &sol.timings.linear);
    println!(
        "n {n}: {} nodes, {} tets, {} unknowns, factor nnz {} | setup {:.3} assembly {:.3} \
         matrix {:.3} symbolic {:.3} numeric {:.3} solve {:.3} stress {:.3} (total {total:.3}) \
         estimate {estimate_s:.3} | eta {:.5}",
        mesh.nodes.len(),
        mesh.n_elements(),
        sol.dofs,
        l.factor_nnz,
        s.setup,
        s.assembly,
        l.matrix,
        l.symbolic,
        l.numeric,
        l.solve,
        s.stress,
        est.eta
    );
}
