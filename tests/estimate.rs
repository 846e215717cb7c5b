//! The Zienkiewicz–Zhu estimator against exact errors: effectivity θ = ‖e‖_est / ‖e‖_exact of
//! both recoveries under uniform refinement (smooth field on regular and perturbed meshes, and
//! the L-shape), the default's θ near 1 on the finest mesh, and the adapt sizes it leads to; in
//! 3D, both recoveries on a bubble mesh of the cube.

use bubblemesh::adapt::{new_element_sizes, refinement_indices, SizeParams};
use bubblemesh::estimate::{estimate, Recovery};
#[allow(dead_code)]
#[path = "support/exact.rs"]
mod exact;
#[allow(dead_code)]
#[path = "support/testmesh.rs"]
mod testmesh;

use bubblemesh::fem::{solve, Material, PlaneModel};
use bubblemesh::Mesh;
use exact::{ExactSolution, Manufactured};
use std::sync::Arc;
use testmesh::{lshape, lshape_problem, rectangle};

fn effectivities(
    meshes: &[Mesh<2>],
    m: &Material,
    ex: Arc<dyn ExactSolution>,
    p: &bubblemesh::fem::Problem2,
    recovery: Recovery,
    label: &str,
) -> Vec<f64> {
    meshes
        .iter()
        .map(|mesh| {
            let sol = solve(mesh, p).unwrap();
            let exact = exact::energy_error(mesh, m, &sol, ex.as_ref());
            let est = estimate(mesh, m, &sol, recovery).unwrap();
            let theta = est.error_norm / exact.error_norm;
            println!(
                "{label} {recovery:?}: dofs={} eta={:.4} exact rel={:.4} theta={theta:.4}",
                sol.dofs,
                est.eta,
                exact.relative()
            );
            theta
        })
        .collect()
}

fn smooth_case(
    perturb: f64,
) -> (
    Material,
    Arc<dyn ExactSolution>,
    bubblemesh::fem::Problem2,
    Vec<Mesh<2>>,
) {
    let m = Material {
        young: 200.0,
        poisson: 0.3,
        model: PlaneModel::PlaneStrain,
        thickness: 1.0,
    };
    let ex: Arc<dyn ExactSolution> = Arc::new(Manufactured::new(&m));
    let p = exact::problem(ex.clone(), m, &[1, 4], &[(2, [1.0, 0.0]), (3, [0.0, 1.0])]);
    let meshes = [8, 16, 32, 64, 128]
        .iter()
        .map(|&n| rectangle(n, n, [0.0, 0.0], [1.0, 1.0], perturb, 7))
        .collect();
    (m, ex, p, meshes)
}

#[test]
fn default_recovery_effectivity_tends_to_one() {
    assert_eq!(Recovery::default(), Recovery::Spr);
    for perturb in [0.0, 0.25] {
        let (m, ex, p, meshes) = smooth_case(perturb);
        let th = effectivities(
            &meshes,
            &m,
            ex,
            &p,
            Recovery::default(),
            &format!("smooth perturb={perturb}"),
        );
        let last = *th.last().unwrap();
        assert!((0.9..=1.15).contains(&last), "theta {th:?}");
        assert!((last - 1.0).abs() < (th[0] - 1.0).abs(), "theta {th:?}");
    }
}

#[test]
fn compare_recoveries() {
    for perturb in [0.0, 0.25] {
        let (m, ex, p, meshes) = smooth_case(perturb);
        let spr = effectivities(
            &meshes,
            &m,
            ex.clone(),
            &p,
            Recovery::Spr,
            &format!("smooth perturb={perturb}"),
        );
        let l2 = effectivities(
            &meshes,
            &m,
            ex,
            &p,
            Recovery::L2Projection,
            &format!("smooth perturb={perturb}"),
        );
        // The measurement behind the default: SPR is nearer 1 on the finest mesh.
        assert!(
            (spr[4] - 1.0).abs() <= (l2[4] - 1.0).abs(),
            "spr {spr:?} l2 {l2:?}"
        );
    }
    let (m, ex, p) = lshape_problem();
    let meshes: Vec<Mesh<2>> = [4, 8, 16, 32, 64].iter().map(|&n| lshape(n)).collect();
    for r in [Recovery::Spr, Recovery::L2Projection] {
        let th = effectivities(&meshes, &m, ex.clone(), &p, r, "L-shape");
        assert!(th.iter().all(|t| (0.5..2.0).contains(t)), "{th:?}");
    }
}

#[test]
fn lshape_sizes_refine_at_the_corner_and_coarsen_away() {
    let (m, _, p) = lshape_problem();
    let mesh = lshape(8);
    let sol = solve(&mesh, &p).unwrap();
    let est = estimate(&mesh, &m, &sol, Recovery::default()).unwrap();
    let xi = refinement_indices(&est, 0.05);
    let h = new_element_sizes(&mesh, &est, 0.05, &SizeParams::default());
    let h0 = bubblemesh::adapt::element_size(&mesh, 0);
    let at_corner = (0..mesh.n_elements())
        .filter(|&e| {
            mesh.element(e)
                .iter()
                .any(|&v| mesh.nodes[v as usize] == [0.0, 0.0])
        })
        .collect::<Vec<_>>();
    for &e in &at_corner {
        assert!(
            xi[e] > 1.0 && (h[e] / h0 - 0.25).abs() < 1e-12,
            "corner element {e}: xi {}",
            xi[e]
        );
    }
    assert!(h.iter().any(|&x| x > h0), "no coarsening anywhere");
}

/// The L-shape mesh with nodes pulled towards the corner: ρ → ρ^γ along rays, ρ the max-norm
/// distance, so the straight edges stay straight. γ > 1/λ gives the optimal rate of an adapted mesh.
fn graded_lshape(n: usize, gamma: f64) -> Mesh<2> {
    let mut mesh = lshape(n);
    for p in &mut mesh.nodes {
        let rho = p[0].abs().max(p[1].abs());
        if rho > 0.0 {
            let s = rho.powf(gamma - 1.0);
            *p = [p[0] * s, p[1] * s];
        }
    }
    mesh
}

#[test]
fn graded_lshape_recovers_the_optimal_rate() {
    let (m, ex, p) = lshape_problem();
    let mut points = Vec::new();
    for n in [8, 16, 32, 64] {
        let mesh = graded_lshape(n, 2.5);
        let sol = solve(&mesh, &p).unwrap();
        let exact = exact::energy_error(&mesh, &m, &sol, ex.as_ref());
        let spr = estimate(&mesh, &m, &sol, Recovery::Spr).unwrap();
        let l2 = estimate(&mesh, &m, &sol, Recovery::L2Projection).unwrap();
        println!(
            "graded L-shape n={n} dofs={} exact rel={:.4} theta spr={:.4} l2={:.4}",
            sol.dofs,
            exact.relative(),
            spr.error_norm / exact.error_norm,
            l2.error_norm / exact.error_norm
        );
        points.push((
            sol.dofs as f64,
            exact.error_norm,
            spr.error_norm / exact.error_norm,
        ));
    }
    let [(n1, e1, _), (n2, e2, t2)] = [points[2], points[3]];
    let rate = (e2 / e1).ln() / (n2 / n1).ln();
    println!("graded L-shape: rate {rate:.4}");
    assert!((rate + 0.5).abs() < 0.1, "rate {rate}");
    assert!((0.85..1.15).contains(&t2), "theta {t2}");
}

/// The smooth 3D field on a bubble mesh of the unit cube (the box markers): both recoveries'
/// effectivity, SPR's within 3 % of 1; the refinement index of eq. 14 averages η/η̄ in the
/// mean square, and the new sizes of a mesh twice as accurate as needed are larger.
#[test]
fn three_d_effectivity_on_a_bubble_mesh_of_the_cube() {
    let domain = bubblemesh::geometry::Domain3::cuboid([0.0; 3], [1.0; 3]).unwrap();
    let size = bubblemesh::size::SizeField::uniform(0.1).unwrap();
    let params = bubblemesh::packing::PackingParams::default();
    let mesh = bubblemesh::mesher::mesh_3d(&domain, &size, &params, |_| {})
        .unwrap()
        .mesh;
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
    let sol = solve(&mesh, &p).unwrap();
    let exact = exact::energy_error3(&mesh, &m, &sol, &ex);
    let mut thetas = Vec::new();
    for recovery in [Recovery::Spr, Recovery::L2Projection] {
        let est = estimate(&mesh, &m, &sol, recovery).unwrap();
        let theta = est.error_norm / exact.error_norm;
        println!(
            "3D cube {recovery:?}: dofs={} eta={:.4} exact rel={:.4} theta={theta:.4}",
            sol.dofs,
            est.eta,
            exact.relative()
        );
        thetas.push(theta);
    }
    assert!((0.97..=1.03).contains(&thetas[0]), "SPR {}", thetas[0]);
    assert!((0.9..=1.1).contains(&thetas[1]), "L2 {}", thetas[1]);
    let est = estimate(&mesh, &m, &sol, Recovery::Spr).unwrap();
    let target = 2.0 * est.eta;
    let xi = refinement_indices(&est, target);
    let ms = xi.iter().map(|x| x * x).sum::<f64>() / xi.len() as f64;
    // Σ ξ² / M = ‖e‖² / (η̄² (‖u‖² + ‖e‖²)) = (η / η̄)².
    let want = (est.eta / target).powi(2);
    assert!((ms - want).abs() < 1e-12 * want.max(1.0), "{ms} {want}");
    let h = new_element_sizes(&mesh, &est, target, &SizeParams::default());
    let h0: f64 = (0..mesh.n_elements())
        .map(|e| bubblemesh::adapt::element_size(&mesh, e))
        .sum::<f64>()
        / mesh.n_elements() as f64;
    let h1 = h.iter().sum::<f64>() / h.len() as f64;
    assert!(h1 > h0, "mean size {h1} not above {h0}");
}
