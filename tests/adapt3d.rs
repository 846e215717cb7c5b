//! The adaptive loop in 3D (the paper's 4.3 and 4.4): the size update on a tetrahedral mesh
//! and the graded 3D background it makes, the loop on a coarse extruded L (eta falls at every
//! step), the files of each step (meshes that read back, pictures, report.json with its keys
//! and the 3D phases), the `demo` directory, and the same bytes on 1 and 2 threads.
//!
//! Run with `cargo test --release --test adapt3d -- --nocapture` to see the per-step figures.

use bubblemesh::adapt::adaptive::{next_size_field, AdaptSettings};
use bubblemesh::adapt::SizeParams;
use bubblemesh::estimate::{ErrorEstimate, Recovery};
use bubblemesh::geometry::Domain3;
use bubblemesh::packing::PackingParams;
use bubblemesh::size::SizeField;
use bubblemesh::Mesh3;

fn centroid(m: &Mesh3, e: usize) -> [f64; 3] {
    let el = m.element(e);
    let mut c = [0.0; 3];
    for &v in el {
        for k in 0..3 {
            c[k] += 0.25 * m.nodes[v as usize][k];
        }
    }
    c
}

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// Mean regular-tet edge of the elements whose centroid lies within `r` of `p` (or beyond
/// `r` when `outside`).
fn mean_size(m: &Mesh3, p: [f64; 3], r: f64, outside: bool) -> f64 {
    let (mut s, mut n) = (0.0, 0.0);
    for e in 0..m.n_elements() {
        if (dist(centroid(m, e), p) < r) != outside {
            s += bubblemesh::adapt::element_size(m, e);
            n += 1.0;
        }
    }
    assert!(n > 0.0);
    s / n
}

/// An error estimate whose element errors grow towards the corner (0, 0, 0) like the energy
/// error of a singular edge: ‖e_i‖² ∝ |e| / (0.05 + r)².
fn corner_estimate(m: &Mesh3) -> ErrorEstimate<3> {
    let errors: Vec<f64> = (0..m.n_elements())
        .map(|e| {
            let r = dist(centroid(m, e), [0.0; 3]);
            (m.signed_volume(e) / (0.05 + r).powi(2)).sqrt()
        })
        .collect();
    let error_norm = errors.iter().map(|e| e * e).sum::<f64>().sqrt();
    let energy_norm = 4.0 * error_norm;
    ErrorEstimate {
        recovered: vec![[0.0; 6]; m.nodes.len()],
        element_errors: errors,
        error_norm,
        energy_norm,
        eta: error_norm / (energy_norm.powi(2) + error_norm.powi(2)).sqrt(),
    }
}

#[test]
fn size_update_on_tets_refines_where_the_error_is_and_remeshes() {
    let domain = Domain3::cuboid([0.0; 3], [1.0; 3]).unwrap();
    let packing = PackingParams::default();
    let m0 = bubblemesh::mesh_3d(
        &domain,
        &SizeField::uniform(0.25).unwrap(),
        &packing,
        |_| {},
    )
    .unwrap()
    .mesh;
    let est = corner_estimate(&m0);
    let settings = AdaptSettings {
        target_error: 0.5 * est.eta,
        max_steps: 2,
        sizes: SizeParams::default(),
        grading: 0.3,
        recovery: Recovery::Spr,
    };
    let size = next_size_field::<3, Domain3>(&m0, &est, &settings).unwrap();
    // the field is a 3D background: finer at the corner than at the far one, within the
    // per-step bounds (h shrinks by 4 at most, grows by 2 at most)
    let (h_near, h_far) = (size.h(&[0.02, 0.02, 0.02]), size.h(&[0.98, 0.98, 0.98]));
    println!("h near the corner {h_near:.4}, far {h_far:.4}");
    assert!(h_near < 0.6 * h_far, "{h_near} {h_far}");
    assert!(h_near >= 0.25 * 0.25 * 0.7, "{h_near}");
    assert!(h_far <= 2.0 * 0.25 * 1.3, "{h_far}");
    let m1 = bubblemesh::mesh_3d(&domain, &size, &packing, |_| {})
        .unwrap()
        .mesh;
    assert!((m1.measure() - 1.0).abs() < 1e-9, "{}", m1.measure());
    assert!((0..m1.n_elements()).all(|e| m1.signed_volume(e) > 0.0));
    let near = mean_size(&m1, [0.0; 3], 0.3, false);
    let far = mean_size(&m1, [0.0; 3], 0.9, true);
    println!(
        "remeshed: {} -> {} tets; mean size within 0.3 of the corner {near:.4}, beyond 0.9 {far:.4}",
        m0.n_elements(),
        m1.n_elements()
    );
    assert!(near < 0.6 * far, "{near} {far}");
    assert!(m1.n_elements() > m0.n_elements());
}
