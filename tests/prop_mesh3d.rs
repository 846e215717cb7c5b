//! Property tests of the 3D mesher: random boxes and random extruded star polygons with up to
//! one hole, under random valid size fields, mesh with every invariant of
//! tests/support/invariants.rs (exactly positive tets of the solid's volume, the surface
//! covered facet by facet with each facet's marker, no node outside, every vertex a node).
//! Cases and seed: tests/support/shapes.rs.

#[path = "support/invariants.rs"]
mod invariants;
#[path = "support/shapes.rs"]
mod shapes;

use bubblemesh::app::problem::Problem;
use proptest::prelude::*;
use shapes::{Polygon, Size};
use std::path::Path;

/// A problem file of dimension 3 from its `[geometry]` line and its size.
fn problem_text(geometry: &str, size: &Size, grading: f64) -> String {
    let mut t = format!("dimension = 3\n[geometry]\n{geometry}\n[size]\n");
    for k in size.toml_keys(grading, 3) {
        t += &k;
        t.push('\n');
    }
    t
}

/// Meshes the problem and checks the invariants; the error names the input.
fn meshes_well(text: &str, volume: f64, areas: &[(i32, f64)]) -> Result<(), String> {
    let p = Problem::parse(text, Path::new("prop.toml")).map_err(|e| format!("{e}\n{text}"))?;
    let d = p.domain3().expect("a 3D problem");
    let out =
        bubblemesh::mesh_3d(d, &p.size, &p.packing, |_| {}).map_err(|e| format!("{e}\n{text}"))?;
    invariants::check_3d(d, &out.mesh, volume, areas).map_err(|e| format!("{e}\n{text}"))
}

/// A box's `[geometry]` line, volume and facet areas by marker (1, 2 at x = min, max; 3, 4 in
/// y; 5, 6 in z).
fn cuboid(min: [f64; 3], extent: [f64; 3]) -> (String, f64, Vec<(i32, f64)>) {
    let max: [f64; 3] = std::array::from_fn(|k| min[k] + extent[k]);
    let [a, b, c] = extent;
    let areas = [b * c, b * c, a * c, a * c, a * b, a * b];
    (
        format!("box = {{ min = {min:?}, max = {max:?} }}"),
        a * b * c,
        areas
            .iter()
            .enumerate()
            .map(|(i, &s)| (i as i32 + 1, s))
            .collect(),
    )
}

/// An extrusion's `[geometry]` line, volume and facet areas: outer side i has marker i + 1,
/// side i of hole k 100 + 10 k + i, the bottom 50 and the top 51.
fn extrusion(poly: &Polygon, height: f64) -> (String, f64, Vec<(i32, f64)>) {
    let outer = poly.outer_points();
    let holes = poly.hole_points();
    let (pts, ints) = (shapes::toml_points, shapes::toml_ints);
    let side = |p: &[[f64; 2]], i: usize| {
        let (a, b) = (p[i], p[(i + 1) % p.len()]);
        ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt() * height
    };
    let area = poly.area();
    let mut areas: Vec<(i32, f64)> = (0..outer.len())
        .map(|i| (i as i32 + 1, side(&outer, i)))
        .collect();
    let mut hole_markers = Vec::new();
    for (k, h) in holes.iter().enumerate() {
        let m: Vec<i32> = (0..h.len())
            .map(|i| 100 + 10 * k as i32 + i as i32)
            .collect();
        areas.extend(m.iter().enumerate().map(|(i, &mk)| (mk, side(h, i))));
        hole_markers.push(ints(&m));
    }
    areas.extend([(50, area), (51, area)]);
    let hs: Vec<String> = holes.iter().map(|h| pts(h)).collect();
    let geometry = format!(
        "extrude = {{ outer = {}, markers = {}, holes = [{}], hole_markers = [{}], height = {height:?}, bottom_marker = 50, top_marker = 51 }}",
        pts(&outer),
        ints(&(1..=outer.len() as i32).collect::<Vec<_>>()),
        hs.join(", "),
        hole_markers.join(", ")
    );
    (geometry, area * height, areas)
}

proptest! {
    #![proptest_config(shapes::config(shapes::CASES_3D, "proptest-regressions/prop_mesh3d.txt"))]

    #[test]
    fn random_boxes_mesh_with_every_invariant(
        min in proptest::array::uniform3(-1.0..0.0f64),
        extent in proptest::array::uniform3(0.3..1.0f64),
        (size, grading) in shapes::size(0.25),
    ) {
        let (geometry, volume, areas) = cuboid(min, extent);
        let text = problem_text(&geometry, &size, grading);
        if let Err(e) = meshes_well(&text, volume, &areas) {
            return Err(TestCaseError::fail(e));
        }
    }

    #[test]
    fn random_extrusions_with_a_hole_mesh_with_every_invariant(
        poly in shapes::polygon(5..=8, 1),
        height in 0.3..0.7f64,
        (size, grading) in shapes::size(0.25),
    ) {
        let (geometry, volume, areas) = extrusion(&poly, height);
        let text = problem_text(&geometry, &size, grading);
        if let Err(e) = meshes_well(&text, volume, &areas) {
            return Err(TestCaseError::fail(e));
        }
    }
}

#[test]
fn the_checks_catch_a_broken_mesh() {
    let (geometry, volume, areas) = cuboid([0.0; 3], [1.0; 3]);
    let text = problem_text(&geometry, &Size::Uniform(0.4), 0.3);
    let p = Problem::parse(&text, Path::new("prop.toml")).unwrap();
    let d = p.domain3().unwrap();
    let m = bubblemesh::mesh_3d(d, &p.size, &p.packing, |_| {})
        .unwrap()
        .mesh;
    assert_eq!(invariants::check_3d(d, &m, volume, &areas), Ok(()));
    let mut bad = m.clone();
    bad.boundary_markers[0] = if bad.boundary_markers[0] == 1 { 2 } else { 1 };
    let e = invariants::check_3d(d, &bad, volume, &areas).unwrap_err();
    assert!(e.contains("off its facet's plane"), "{e}");
    let mut bad = m.clone();
    bad.elements.swap(0, 1);
    let e = invariants::check_3d(d, &bad, volume, &areas).unwrap_err();
    assert!(e.contains("inverted or flat"), "{e}");
    let mut wrong = areas.clone();
    wrong[0].1 *= 1.01;
    let e = invariants::check_3d(d, &m, volume, &wrong).unwrap_err();
    assert!(e.contains("(marker 1) covered"), "{e}");
}
