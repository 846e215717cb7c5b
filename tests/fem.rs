//! The solver against exact solutions: the patch test (linear fields to round-off on irregular
//! meshes, displacement, traction and skew-roller supports), convergence rates on a smooth
//! manufactured field and on the Szabo–Babuska L-shape, determinism, and bad-input messages.

#[allow(dead_code)]
#[path = "support/exact.rs"]
mod exact;
#[allow(dead_code)]
#[path = "support/testmesh.rs"]
mod testmesh;

use bubblemesh::fem::{
    constant, solve, BcKind, BoundaryCondition, Field, Material, PlaneModel, Problem2,
};
use bubblemesh::Mesh;
use exact::{ExactSolution, LShapeMode1, Manufactured};
use std::sync::Arc;
use testmesh::{lshape, lshape_problem, rectangle};

fn material(model: PlaneModel) -> Material {
    Material {
        young: 200.0,
        poisson: 0.3,
        model,
        thickness: 0.5,
    }
}

/// u = (a0 + a1 x + a2 y, b0 + b1 x + b2 y): uniform strain and stress.
struct Linear {
    a: [f64; 3],
    b: [f64; 3],
    d: [[f64; 3]; 3],
}

impl ExactSolution for Linear {
    fn displacement(&self, x: [f64; 2]) -> [f64; 2] {
        [
            self.a[0] + self.a[1] * x[0] + self.a[2] * x[1],
            self.b[0] + self.b[1] * x[0] + self.b[2] * x[1],
        ]
    }
    fn stress(&self, _: [f64; 2]) -> [f64; 3] {
        let e = [self.a[1], self.b[2], self.a[2] + self.b[1]];
        bubblemesh::fem::element::apply(&self.d, &e)
    }
}

fn max_nodal_error(mesh: &Mesh<2>, u: &[[f64; 2]], ex: &dyn ExactSolution) -> f64 {
    mesh.nodes
        .iter()
        .zip(u)
        .map(|(&x, uh)| {
            let ue = ex.displacement(x);
            (uh[0] - ue[0]).abs().max((uh[1] - ue[1]).abs())
        })
        .fold(0.0, f64::max)
}

#[test]
fn patch_test_displacement_and_traction() {
    let mesh = rectangle(7, 5, [0.0, 0.0], [1.5, 1.0], 0.35, 3);
    for model in [PlaneModel::PlaneStress, PlaneModel::PlaneStrain] {
        let m = material(model);
        let ex: Arc<dyn ExactSolution> = Arc::new(Linear {
            a: [0.01, 0.002, -0.003],
            b: [-0.02, 0.004, 0.001],
            d: bubblemesh::fem::element::elasticity_matrix(&m),
        });
        // All edges prescribed, then one edge prescribed and tractions on the rest.
        let all = exact::problem(ex.clone(), m, &[1, 2, 3, 4], &[]);
        let mixed = exact::problem(
            ex.clone(),
            m,
            &[4],
            &[(1, [0.0, -1.0]), (2, [1.0, 0.0]), (3, [0.0, 1.0])],
        );
        for p in [all, mixed] {
            let p = Problem2 {
                body_force: None,
                ..p
            };
            let sol = solve(&mesh, &p).unwrap();
            let err = max_nodal_error(&mesh, &sol.displacement, ex.as_ref());
            assert!(err < 1e-13, "{model:?}: nodal error {err:e}");
            let s = ex.stress([0.0, 0.0]);
            for se in &sol.stress {
                for k in 0..3 {
                    assert!(
                        (se[k] - s[k]).abs() < 1e-10 * 200.0 * 0.005,
                        "{se:?} vs {s:?}"
                    );
                }
            }
        }
    }
}

#[test]
fn patch_test_skew_rollers_and_pressure() {
    // A rotated, perturbed rectangle in uniaxial tension along its own axis x': rollers on the
    // edges x' = 0 and y' = 0 (neither along a global axis), pressure on x' = L pulling (p < 0).
    let (s, c) = 0.5f64.sin_cos();
    let mut mesh = rectangle(6, 4, [0.0, 0.0], [2.0, 1.0], 0.3, 11);
    for p in &mut mesh.nodes {
        *p = [c * p[0] - s * p[1] + 0.3, s * p[0] + c * p[1] - 0.2];
    }
    let m = material(PlaneModel::PlaneStress);
    let sigma = 1.5;
    let bcs = vec![
        BoundaryCondition {
            marker: 1,
            kind: BcKind::Roller,
        },
        BoundaryCondition {
            marker: 4,
            kind: BcKind::Roller,
        },
        BoundaryCondition {
            marker: 2,
            kind: BcKind::Pressure(constant(-sigma)),
        },
    ];
    let sol = solve(
        &mesh,
        &Problem2 {
            material: m,
            bcs: bcs.clone(),
            body_force: None,
        },
    )
    .unwrap();
    for (x, u) in mesh.nodes.iter().zip(&sol.displacement) {
        let (xl, yl) = (
            c * (x[0] - 0.3) + s * (x[1] + 0.2),
            -s * (x[0] - 0.3) + c * (x[1] + 0.2),
        );
        let ul = [sigma / m.young * xl, -m.poisson * sigma / m.young * yl];
        let ue = [c * ul[0] - s * ul[1], s * ul[0] + c * ul[1]];
        assert!(
            (u[0] - ue[0]).abs() < 1e-13 && (u[1] - ue[1]).abs() < 1e-13,
            "{u:?} vs {ue:?}"
        );
    }
    // The orientation of the boundary edges does not matter: the outward normal comes from
    // the element behind each edge.
    let mut flipped = mesh.clone();
    for e in flipped.boundary.chunks_exact_mut(2) {
        e.swap(0, 1);
    }
    let again = solve(
        &flipped,
        &Problem2 {
            material: m,
            bcs: bcs.clone(),
            body_force: None,
        },
    )
    .unwrap();
    assert_eq!(again.displacement, sol.displacement);
    // Thickness scales stiffness and load alike: the energy is that of the plate.
    let area = mesh.measure();
    let want = (m.thickness * area * sigma * sigma / m.young).sqrt();
    assert!((sol.energy_norm - want).abs() < 1e-12 * want);
}

#[test]
fn roller_corner_is_fixed_and_body_force_balances() {
    // Rollers on all four sides hold the corners; gravity then gives a downward response.
    let mesh = rectangle(6, 6, [0.0, 0.0], [1.0, 1.0], 0.2, 5);
    let bcs = (1..=4)
        .map(|marker| BoundaryCondition {
            marker,
            kind: BcKind::Roller,
        })
        .collect();
    let g: [Field; 2] = [constant(0.0), constant(-1.0)];
    let sol = solve(
        &mesh,
        &Problem2 {
            material: material(PlaneModel::PlaneStrain),
            bcs,
            body_force: Some(g),
        },
    )
    .unwrap();
    assert_eq!(sol.displacement[0], [0.0, 0.0]);
    assert!(sol.displacement.iter().any(|u| u[1] < 0.0));
    assert_eq!(sol.dofs, 2 * 5 * 5 + 4 * 5);
}

fn manufactured_problem(m: Material) -> (Arc<dyn ExactSolution>, Problem2) {
    let ex: Arc<dyn ExactSolution> = Arc::new(Manufactured::new(&m));
    let p = exact::problem(ex.clone(), m, &[1, 4], &[(2, [1.0, 0.0]), (3, [0.0, 1.0])]);
    (ex, p)
}

/// Slope of log(error) against log(dofs) over the last two meshes.
fn rate(points: &[(usize, f64)]) -> f64 {
    let (n1, e1) = points[points.len() - 2];
    let (n2, e2) = points[points.len() - 1];
    (e2 / e1).ln() / (n2 as f64 / n1 as f64).ln()
}

#[test]
fn smooth_solution_converges_like_n_to_minus_half() {
    for model in [PlaneModel::PlaneStress, PlaneModel::PlaneStrain] {
        let m = material(model);
        let (ex, p) = manufactured_problem(m);
        let mut points = Vec::new();
        for n in [8, 16, 32, 64] {
            let mesh = rectangle(n, n, [0.0, 0.0], [1.0, 1.0], 0.25, 7);
            let sol = solve(&mesh, &p).unwrap();
            let err = exact::energy_error(&mesh, &m, &sol, ex.as_ref());
            println!(
                "{model:?} n={n} dofs={} rel.error={:.5e}",
                sol.dofs,
                err.relative()
            );
            points.push((sol.dofs, err.error_norm));
        }
        let r = rate(&points);
        println!("{model:?}: rate {r:.4}");
        assert!((r + 0.5).abs() < 0.1, "rate {r}");
    }
}

#[test]
fn lshape_converges_like_n_to_minus_lambda_over_two() {
    let (m, ex, p) = lshape_problem();
    let mut points = Vec::new();
    for n in [4, 8, 16, 32, 64] {
        let mesh = lshape(n);
        let sol = solve(&mesh, &p).unwrap();
        let err = exact::energy_error(&mesh, &m, &sol, ex.as_ref());
        println!(
            "L-shape n={n} dofs={} rel.error={:.5e}",
            sol.dofs,
            err.relative()
        );
        points.push((sol.dofs, err.error_norm));
    }
    let r = rate(&points);
    println!(
        "L-shape: rate {r:.4} (theory {:.4})",
        -LShapeMode1::LAMBDA / 2.0
    );
    assert!((r + LShapeMode1::LAMBDA / 2.0).abs() < 0.03, "rate {r}");
}

#[test]
fn thread_count_never_changes_a_bit() {
    let m = material(PlaneModel::PlaneStress);
    let (_, p) = manufactured_problem(m);
    let mesh = rectangle(120, 120, [0.0, 0.0], [1.0, 1.0], 0.25, 9);
    let run = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| solve(&mesh, &p).unwrap())
    };
    let (a, b) = (run(1), run(2));
    for r in [
        bubblemesh::estimate::Recovery::Spr,
        bubblemesh::estimate::Recovery::L2Projection,
    ] {
        let est = |threads, sol| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| bubblemesh::estimate::estimate(&mesh, &m, sol, r).unwrap())
        };
        let (ea, eb) = (est(1, &a), est(2, &a));
        assert_eq!(ea.recovered, eb.recovered);
        assert_eq!(ea.element_errors, eb.element_errors);
    }
    assert_eq!(a.displacement, b.displacement);
    assert_eq!(a.stress, b.stress);
    assert_eq!(a.energy_norm.to_bits(), b.energy_norm.to_bits());
}

#[test]
fn free_rigid_body_motion_is_a_user_error() {
    let mesh = rectangle(4, 4, [0.0, 0.0], [1.0, 1.0], 0.0, 0);
    let m = material(PlaneModel::PlaneStress);
    let load = BoundaryCondition {
        marker: 3,
        kind: BcKind::Traction([constant(0.0), constant(1.0)]),
    };
    let roller = BoundaryCondition {
        marker: 1,
        kind: BcKind::Roller,
    };
    let err = solve(
        &mesh,
        &Problem2 {
            material: m,
            bcs: vec![roller, load.clone()],
            body_force: None,
        },
    )
    .unwrap_err();
    assert!(err.is_input());
    assert_eq!(
        err.to_string(),
        "rigid-body motion is free: the supports on markers 1 leave a translation along (1.000000, 0.000000) \
         unconstrained; add supports"
    );
    let err = solve(
        &mesh,
        &Problem2 {
            material: m,
            bcs: vec![load.clone()],
            body_force: None,
        },
    )
    .unwrap_err();
    assert!(
        err.to_string()
            .starts_with("rigid-body motion is free: no supports leave"),
        "{err}"
    );
    // Only the x component held on the left edge: u_y translation remains.
    let half = BoundaryCondition {
        marker: 4,
        kind: BcKind::Displacement([Some(constant(0.0)), None]),
    };
    let err = solve(
        &mesh,
        &Problem2 {
            material: m,
            bcs: vec![half, load],
            body_force: None,
        },
    )
    .unwrap_err();
    assert!(
        err.to_string()
            .contains("a translation along (0.000000, 1.000000)"),
        "{err}"
    );
}

#[test]
fn a_hinge_is_a_mechanism() {
    // Two unit squares touching at one corner: the upper one may rotate about (1, 1).
    let mut mesh = rectangle(2, 2, [0.0, 0.0], [1.0, 1.0], 0.0, 0);
    let off = mesh.nodes.len() as u32;
    let upper = rectangle(2, 2, [1.0, 1.0], [2.0, 2.0], 0.0, 0);
    mesh.nodes.extend(&upper.nodes);
    mesh.elements.extend(
        upper
            .elements
            .iter()
            .map(|&v| if v == 0 { 8 } else { v + off }),
    );
    mesh.boundary.extend(
        upper
            .boundary
            .iter()
            .map(|&v| if v == 0 { 8 } else { v + off }),
    );
    mesh.boundary_markers
        .extend(upper.boundary_markers.iter().map(|m| m + 10));
    let p = Problem2 {
        material: material(PlaneModel::PlaneStress),
        bcs: vec![BoundaryCondition {
            marker: 1,
            kind: BcKind::Fixed,
        }],
        body_force: None,
    };
    let err = solve(&mesh, &p).unwrap_err();
    assert!(
        err.to_string().starts_with("rigid-body motion is free"),
        "{err}"
    );
    let both = Problem2 {
        bcs: vec![
            BoundaryCondition {
                marker: 1,
                kind: BcKind::Fixed,
            },
            BoundaryCondition {
                marker: 13,
                kind: BcKind::Fixed,
            },
        ],
        ..p
    };
    solve(&mesh, &both).unwrap();
}

#[test]
fn unknown_marker_and_bad_material_are_user_errors() {
    let mesh = rectangle(2, 2, [0.0, 0.0], [1.0, 1.0], 0.0, 0);
    let bcs = vec![
        BoundaryCondition {
            marker: 1,
            kind: BcKind::Fixed,
        },
        BoundaryCondition {
            marker: 7,
            kind: BcKind::Pressure(constant(1.0)),
        },
    ];
    let p = Problem2 {
        material: material(PlaneModel::PlaneStress),
        bcs,
        body_force: None,
    };
    let err = solve(&mesh, &p).unwrap_err();
    assert!(err.is_input());
    assert_eq!(
        err.to_string(),
        "[[bc]] marker 7: no boundary edge carries this marker"
    );
    let bad = Problem2 {
        material: Material {
            poisson: 0.5,
            ..material(PlaneModel::PlaneStrain)
        },
        bcs: vec![BoundaryCondition {
            marker: 1,
            kind: BcKind::Fixed,
        }],
        body_force: None,
    };
    assert_eq!(
        solve(&mesh, &bad).unwrap_err().to_string(),
        "[material] poisson = 0.5: must lie strictly between -1 and 0.5"
    );
}

#[test]
fn von_mises_of_uniaxial_and_shear() {
    let m = material(PlaneModel::PlaneStress);
    assert!((bubblemesh::fem::von_mises([2.0, 0.0, 0.0], &m) - 2.0).abs() < 1e-15);
    assert!((bubblemesh::fem::von_mises([0.0, 0.0, 1.0], &m) - 3f64.sqrt()).abs() < 1e-15);
}

/// The closed-form solutions of tests/support/exact.rs are what they claim to be.
mod exact_solutions {
    use crate::exact::{integrate, ExactSolution, LShapeMode1, Manufactured};
    use bubblemesh::fem::{element, Material, PlaneModel};
    use std::f64::consts::PI;

    fn check_consistency(exact: &dyn ExactSolution, m: &Material, points: &[[f64; 2]], tol: f64) {
        let d = element::elasticity_matrix(m);
        let h = 1e-5;
        for &p in points {
            let du = |k: usize, j: usize| {
                let (mut a, mut b) = (p, p);
                a[j] += h;
                b[j] -= h;
                (exact.displacement(a)[k] - exact.displacement(b)[k]) / (2.0 * h)
            };
            let s = element::apply(&d, &[du(0, 0), du(1, 1), du(0, 1) + du(1, 0)]);
            let se = exact.stress(p);
            let scale = se.iter().map(|v| v.abs()).fold(1e-12, f64::max);
            for k in 0..3 {
                assert!(
                    (s[k] - se[k]).abs() < tol * scale,
                    "σ = Dε fails at {p:?}: {s:?} vs {se:?}"
                );
            }
            // div σ + b = 0 by central differences of the exact stress.
            let ds = |k: usize, j: usize| {
                let (mut a, mut b) = (p, p);
                a[j] += h;
                b[j] -= h;
                (exact.stress(a)[k] - exact.stress(b)[k]) / (2.0 * h)
            };
            let b = exact.body_force(p);
            let r = [ds(0, 0) + ds(2, 1) + b[0], ds(2, 0) + ds(1, 1) + b[1]];
            let rs = scale / p[0].hypot(p[1]).max(0.1);
            assert!(
                r[0].abs() < tol * rs && r[1].abs() < tol * rs,
                "equilibrium fails at {p:?}: {r:?}"
            );
        }
    }

    #[test]
    fn manufactured_is_consistent() {
        for model in [PlaneModel::PlaneStress, PlaneModel::PlaneStrain] {
            let m = Material {
                young: 3.0,
                poisson: 0.3,
                model,
                thickness: 1.0,
            };
            let ex = Manufactured::new(&m);
            check_consistency(&ex, &m, &[[0.1, 0.2], [0.7, 0.4], [0.5, 0.9]], 1e-6);
        }
    }

    #[test]
    fn lshape_mode1_satisfies_equilibrium_and_free_faces() {
        let l = LShapeMode1::LAMBDA;
        let a = 0.75 * PI;
        assert!(((2.0 * l * a).sin() + l * (2.0 * a).sin()).abs() < 1e-12);
        assert!((LShapeMode1::q() - 0.543_075_579).abs() < 1e-8);
        for model in [PlaneModel::PlaneStress, PlaneModel::PlaneStrain] {
            let m = Material {
                young: 1.0,
                poisson: 0.3,
                model,
                thickness: 1.0,
            };
            let ex = LShapeMode1::new(&m);
            let pts = [
                [-0.5, 0.3],
                [0.4, 0.6],
                [-0.2, -0.7],
                [0.9, 0.05],
                [0.05, -0.9],
                [-0.8, -0.8],
            ];
            check_consistency(&ex, &m, &pts, 1e-6);
            // Free faces: y = 0, x > 0 (normal (0, −1)) and x = 0, y < 0 (normal (1, 0)).
            for r in [0.01, 0.3, 1.0] {
                let s = ex.stress([r, 0.0]);
                assert!(
                    s[2].abs() < 1e-12 * s[0].abs().max(1.0)
                        && s[1].abs() < 1e-12 * s[0].abs().max(1.0),
                    "{s:?}"
                );
                let s = ex.stress([0.0, -r]);
                assert!(
                    s[0].abs() < 1e-12 * s[1].abs().max(1.0)
                        && s[2].abs() < 1e-12 * s[1].abs().max(1.0),
                    "{s:?}"
                );
            }
            // Mode I is symmetric about the bisector: mirrored points have mirrored displacements.
            let b = [-(0.5f64.sqrt()), 0.5f64.sqrt()];
            let p = [-0.3, -0.1];
            let dot = p[0] * b[0] + p[1] * b[1];
            let pm = [2.0 * dot * b[0] - p[0], 2.0 * dot * b[1] - p[1]];
            let (u, um) = (ex.displacement(p), ex.displacement(pm));
            let ud = u[0] * b[0] + u[1] * b[1];
            let ur = [2.0 * ud * b[0] - u[0], 2.0 * ud * b[1] - u[1]];
            assert!((ur[0] - um[0]).abs() < 1e-12 && (ur[1] - um[1]).abs() < 1e-12);
        }
    }

    #[test]
    fn lshape_mode1_at_the_interface_example_corner() {
        // The L of the lshape2d demo: (0,0)-(80,0)-(80,40)-(40,40)-(40,80)-(0,80), corner (40, 40).
        let m = Material {
            young: 1.0e5,
            poisson: 0.3,
            model: PlaneModel::PlaneStrain,
            thickness: 1.0,
        };
        let ex = LShapeMode1::at(&m, [40.0, 40.0], 1.25 * PI);
        for d in [0.5, 10.0, 40.0] {
            let s = ex.stress([40.0 + d, 40.0]); // face y = 40, normal (0, 1)
            assert!(
                s[1].abs() < 1e-12 * s[0].abs() && s[2].abs() < 1e-12 * s[0].abs(),
                "{s:?}"
            );
            let s = ex.stress([40.0, 40.0 + d]); // face x = 40, normal (1, 0)
            assert!(
                s[0].abs() < 1e-12 * s[1].abs() && s[2].abs() < 1e-12 * s[1].abs(),
                "{s:?}"
            );
        }
        check_consistency(&ex, &m, &[[10.0, 20.0], [70.0, 10.0], [20.0, 70.0]], 1e-6);
    }

    #[test]
    fn singular_quadrature_converges() {
        // ∫ r^(2λ−2) over the triangle (0,0), (1,0), (0,1) is finite; refinement must find it.
        let l = LShapeMode1::LAMBDA;
        let f = |p: [f64; 2]| p[0].hypot(p[1]).powf(2.0 * l - 2.0);
        let x = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]];
        let a = integrate(x, &f, Some([0.0, 0.0]), 20);
        let b = integrate(x, &f, Some([0.0, 0.0]), 28);
        assert!((a - b).abs() < 1e-5 * b, "{a} {b}");
    }
}
