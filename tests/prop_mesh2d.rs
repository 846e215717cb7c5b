//! Property tests of the 2D mesher: random star polygons with up to two holes, under random
//! valid size fields (uniform, linear, radial, a graded step), mesh with every invariant of
//! tests/support/invariants.rs. Cases and seed: tests/support/shapes.rs; failures found are
//! kept in proptest-regressions/ and as plain tests below.

#[path = "support/invariants.rs"]
mod invariants;
#[path = "support/shapes.rs"]
mod shapes;

use bubblemesh::app::problem::Problem;
use proptest::prelude::*;
use shapes::{Polygon, Size};
use std::path::Path;

/// The problem file of a polygon under a size field.
fn problem_text(poly: &Polygon, size: &Size, grading: f64) -> String {
    let mut t = String::from("dimension = 2\n[geometry]\n");
    for k in poly.toml_keys() {
        t += &k;
        t.push('\n');
    }
    t += "[size]\n";
    for k in size.toml_keys(grading, 2) {
        t += &k;
        t.push('\n');
    }
    t
}

/// Meshes the problem and checks the invariants; the error names the input.
fn meshes_well(text: &str, area: f64) -> Result<(), String> {
    let p = Problem::parse(text, Path::new("prop.toml")).map_err(|e| format!("{e}\n{text}"))?;
    let out = bubblemesh::mesh_2d(p.domain2(), &p.size, &p.packing, |_| {})
        .map_err(|e| format!("{e}\n{text}"))?;
    invariants::check_2d(p.domain2(), &out.mesh, area).map_err(|e| format!("{e}\n{text}"))
}

proptest! {
    #![proptest_config(shapes::config(shapes::CASES_2D, "proptest-regressions/prop_mesh2d.txt"))]

    #[test]
    fn random_polygons_with_holes_mesh_with_every_invariant(
        poly in shapes::polygon(5..=10, 2),
        (size, grading) in shapes::size(0.12),
    ) {
        let text = problem_text(&poly, &size, grading);
        if let Err(e) = meshes_well(&text, poly.area()) {
            return Err(TestCaseError::fail(e));
        }
    }
}

#[test]
fn the_generators_make_what_they_claim() {
    // the outline keeps clear of the holes for every vertex count the generator uses
    for n in 5..=10 {
        assert!(shapes::Star::inradius(n, 1.0) > 0.18 + 0.1 + 0.05, "{n}");
    }
    // a square star: the shoelace area and the domain's agree
    let poly = Polygon {
        outer: shapes::Star {
            radii: vec![1.0; 4],
            jitter: vec![0.0; 4],
            rotation: 0.0,
        },
        holes: vec![],
        hole_angle: 0.0,
        markers: vec![1, 2, 3, 4],
    };
    assert!((poly.area() - 2.0).abs() < 1e-12);
    let text = problem_text(&poly, &Size::Uniform(0.1), 0.3);
    let p = Problem::parse(&text, Path::new("prop.toml")).unwrap();
    assert!((p.domain2().area() - 2.0).abs() < 1e-12);
}

#[test]
fn the_checks_catch_a_broken_mesh() {
    let text = "dimension = 2\n[geometry]\nouter = [[0, 0], [1, 0], [1, 1], [0, 1]]\n\
                markers = [1, 2, 3, 4]\n[size]\nh = 0.25\n";
    let p = Problem::parse(text, Path::new("prop.toml")).unwrap();
    let m = bubblemesh::mesh_2d(p.domain2(), &p.size, &p.packing, |_| {})
        .unwrap()
        .mesh;
    assert_eq!(invariants::check_2d(p.domain2(), &m, 1.0), Ok(()));
    let e = invariants::check_2d(p.domain2(), &m, 1.1).unwrap_err();
    assert!(e.starts_with("area: "), "{e}");
    let mut bad = m.clone();
    bad.boundary_markers[0] += 10;
    let e = invariants::check_2d(p.domain2(), &bad, 1.0).unwrap_err();
    assert!(e.contains("has marker"), "{e}");
    let mut bad = m.clone();
    bad.nodes.push([2.0, 2.0]);
    bad.elements.extend([0, 1, bad.nodes.len() as u32 - 1]);
    bad.element_tags.push(1);
    assert!(invariants::check_2d(p.domain2(), &bad, 1.0).is_err());
}
