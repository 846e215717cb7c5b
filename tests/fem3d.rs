//! The 3D solver (linear tetrahedra) against exact solutions: the patch test (a linear field to
//! round-off on an irregular tet mesh, under prescribed displacements and under tractions).

#[allow(dead_code)]
#[path = "support/exact.rs"]
mod exact;
#[allow(dead_code)]
#[path = "support/testmesh.rs"]
mod testmesh;

use bubblemesh::fem::tet4::{apply_3d, elasticity_matrix_3d};
use bubblemesh::fem::{solve, BcKind, BoundaryCondition, Field, Material, Problem};
use bubblemesh::Mesh;
use std::sync::Arc;
use testmesh::cuboid;

fn material() -> Material {
    Material {
        young: 200.0,
        poisson: 0.3,
        ..Default::default()
    }
}

/// u = c + G x: uniform strain and stress.
#[derive(Clone, Copy)]
struct Linear3 {
    c: [f64; 3],
    g: [[f64; 3]; 3],
}

impl Linear3 {
    fn sample() -> Self {
        Linear3 {
            c: [0.01, -0.02, 0.015],
            g: [
                [1.0e-3, -2.0e-3, 0.5e-3],
                [0.7e-3, 1.5e-3, -1.2e-3],
                [-0.4e-3, 0.9e-3, 2.0e-3],
            ],
        }
    }
    fn displacement(&self, x: [f64; 3]) -> [f64; 3] {
        std::array::from_fn(|i| self.c[i] + (0..3).map(|j| self.g[i][j] * x[j]).sum::<f64>())
    }
    fn stress(&self, m: &Material) -> [f64; 6] {
        let g = self.g;
        let e = [
            g[0][0],
            g[1][1],
            g[2][2],
            g[1][2] + g[2][1],
            g[0][2] + g[2][0],
            g[0][1] + g[1][0],
        ];
        apply_3d(&elasticity_matrix_3d(m), &e)
    }
    fn fields(self) -> [Option<Field<3>>; 3] {
        std::array::from_fn(|i| {
            let f: Field<3> = Arc::new(move |x| self.displacement(x)[i]);
            Some(f)
        })
    }
}

/// σ n on the box face of `marker` (outward normals ±e_a).
fn box_traction(s: [f64; 6], marker: i32) -> [Field<3>; 3] {
    let a = ((marker - 1) / 2) as usize;
    let sign = if marker % 2 == 0 { 1.0 } else { -1.0 };
    // Row a of the symmetric stress tensor from Voigt (xx, yy, zz, yz, zx, xy).
    let t = [[s[0], s[5], s[4]], [s[5], s[1], s[3]], [s[4], s[3], s[2]]][a];
    t.map(|c| -> Field<3> { Arc::new(move |_| sign * c) })
}

fn max_nodal_error(mesh: &Mesh<3>, u: &[[f64; 3]], ex: &Linear3) -> f64 {
    mesh.nodes
        .iter()
        .zip(u)
        .map(|(&x, uh)| {
            let ue = ex.displacement(x);
            (0..3).map(|k| (uh[k] - ue[k]).abs()).fold(0.0, f64::max)
        })
        .fold(0.0, f64::max)
}

#[test]
fn patch_test_displacement_and_traction() {
    let mesh = cuboid([3, 4, 3], [0.0, -1.0, 0.5], [2.0, 1.0, 1.5], 0.25, 7);
    let m = material();
    let ex = Linear3::sample();
    let s = ex.stress(&m);
    let scale = s.iter().fold(0.0f64, |a, c| a.max(c.abs()));
    // All faces prescribed: the interior nodes must take the linear field.
    let all: Vec<BoundaryCondition<3>> = (1..=6)
        .map(|marker| BoundaryCondition {
            marker,
            kind: BcKind::Displacement(ex.fields()),
        })
        .collect();
    // One face prescribed, the five others loaded by σ n.
    let mut loaded = vec![BoundaryCondition {
        marker: 1,
        kind: BcKind::Displacement(ex.fields()),
    }];
    loaded.extend((2..=6).map(|marker| BoundaryCondition {
        marker,
        kind: BcKind::Traction(box_traction(s, marker)),
    }));
    for bcs in [all, loaded] {
        let p = Problem {
            material: m,
            bcs,
            body_force: None,
        };
        let sol = solve(&mesh, &p).unwrap();
        let err = max_nodal_error(&mesh, &sol.displacement, &ex);
        assert!(err < 1e-13, "nodal error {err:e}");
        for se in &sol.stress {
            for k in 0..6 {
                assert!((se[k] - s[k]).abs() < 1e-11 * scale, "{se:?} vs {s:?}");
            }
        }
    }
}
