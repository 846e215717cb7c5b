//! 3D size fields: an expression graded on the octree of the cells that meet the domain (never
//! evaluated outside it), and sizes from the geometry's small features (a thin slab), through
//! problem files and the 3D mesher.

use bubblemesh::delaunay::d3::min_dihedral;
use bubblemesh::geometry::Domain3;
use bubblemesh::mesh::quality::{element_qs, element_signed_measure};
use bubblemesh::mesher::mesh_3d;
use bubblemesh::size::{Expr, SizeField};
use bubblemesh::{Mesh3, Problem};
use std::path::Path;

fn problem(text: &str) -> Problem {
    Problem::parse(text, Path::new("p.toml")).unwrap()
}

fn mesh_of(p: &Problem) -> Mesh3 {
    let d = p.domain3().expect("a 3D problem");
    mesh_3d(d, &p.size, &p.packing, |_| {}).unwrap().mesh
}

fn tet(m: &Mesh3, k: usize) -> [[f64; 3]; 4] {
    std::array::from_fn(|i| m.nodes[m.elements[4 * k + i] as usize])
}

/// (volume, smallest dihedral angle in degrees, mean q, mean edge length); panics on a tet
/// that is not positive.
fn measures(m: &Mesh3) -> (f64, f64, f64, f64) {
    let n = m.elements.len() / 4;
    let (mut vol, mut dmin, mut len, mut edges) = (0.0, 180.0f64, 0.0, 0usize);
    for k in 0..n {
        let t = tet(m, k);
        let v = element_signed_measure(&t);
        assert!(v > 0.0, "tet {k} has volume {v}");
        vol += v;
        dmin = dmin.min(min_dihedral([&t[0], &t[1], &t[2], &t[3]]));
        for i in 0..4 {
            for j in i + 1..4 {
                len += (0..3)
                    .map(|c| (t[i][c] - t[j][c]).powi(2))
                    .sum::<f64>()
                    .sqrt();
                edges += 1;
            }
        }
    }
    let qs = element_qs(m);
    let mean_q = qs.iter().sum::<f64>() / qs.len() as f64;
    (vol, dmin, mean_q, len / edges as f64)
}

const HOLED: &str = "dimension = 3\n[geometry]\nextrude = { outer = [[0, 0], [1, 0], [1, 1], \
    [0, 1]], holes = [[[0.4, 0.4], [0.6, 0.4], [0.6, 0.6], [0.4, 0.6]]], height = 0.3 }\n";

#[test]
fn an_expression_negative_only_outside_the_domain_or_in_a_hole_meshes() {
    // c = 0.1 on the hole's walls; below zero in the hole (c < 0.1), above z = 0.3 and below 0
    let c = "max(abs(x - 0.5), abs(y - 0.5))";
    let e =
        format!("0.06 + 0.2*({c} - 0.1) + 5*min(0, {c} - 0.1) + 5*min(0, 0.3 - z) + 5*min(0, z)");
    let p = problem(&format!("{HOLED}[size]\nexpr = \"{e}\"\n"));
    let expr = Expr::parse(&e).unwrap();
    assert!(expr.eval_at(&[0.5, 0.5, 0.1]) < 0.0 && expr.eval_at(&[0.2, 0.2, 0.9]) < 0.0);
    let m = mesh_of(&p);
    let (vol, dmin, mean_q, _) = measures(&m);
    assert!((vol - 0.3 * 0.96).abs() < 1e-9, "volume {vol}");
    assert!(dmin > 10.0, "smallest dihedral {dmin}");
    assert!(mean_q > 0.8, "mean q {mean_q}");
}

#[test]
fn a_steep_expression_is_graded_and_never_raised() {
    let d = Domain3::cuboid([0.0; 3], [1.0; 3]).unwrap();
    let e = Expr::parse("0.01 + 2*x").unwrap();
    let g = SizeField::expr(e.clone())
        .graded_3d(&d, 0.3, 1 << 22)
        .unwrap();
    // the steepest pair of all, and of pairs where the cones win at both ends
    let (mut worst, mut worst_capped): (f64, f64) = (0.0, 0.0);
    for line in 0..8 {
        let (y, z) = (0.13 + 0.1 * line as f64, 0.71 - 0.09 * line as f64);
        let mut prev: Option<([f64; 3], f64, bool)> = None;
        for i in 0..=200 {
            let p = [i as f64 / 200.0, y, z];
            let v = g.h(&p);
            assert!(v <= e.eval_at(&p), "raised: {v} at {p:?}");
            // the apexes lie on leaf corners, a leaf (at most h there) from the plane x = 0
            assert!(
                v >= 0.01 - 1e-12 && v <= 0.01 + 0.3 * (p[0] + 0.02),
                "{v} at {p:?}"
            );
            let capped = v < e.eval_at(&p) - 1e-12;
            if let Some((q, w, was_capped)) = prev {
                let slope = (v - w).abs() / (p[0] - q[0]);
                worst = worst.max(slope);
                if capped && was_capped {
                    worst_capped = worst_capped.max(slope);
                }
            }
            prev = Some((p, v, capped));
        }
    }
    // the slope limit where the cones win; next to an apex the exact expression wins, and
    // a pair across that (measured: 0.40) is as in 2D within half the limit again
    assert!(
        worst_capped > 0.25 && worst_capped <= 0.3 * (1.0 + 1e-9),
        "{worst_capped}"
    );
    assert!(worst <= 0.3 * 1.5, "slope {worst}");
    // a gentle one is left as it is
    let gentle = Expr::parse("0.05 + 0.2*x + 0.1*z").unwrap();
    let g = SizeField::expr(gentle.clone())
        .graded_3d(&d, 0.3, 1 << 22)
        .unwrap();
    for p in [[0.1, 0.2, 0.3], [0.9, 0.5, 0.99], [1.0, 1.0, 1.0]] {
        assert_eq!(g.h(&p), gentle.eval_at(&p));
    }
}

#[test]
fn a_bad_expression_is_named_at_a_point_of_the_domain() {
    // positive at every corner of the domain, negative in a band inside it
    let err = Problem::parse(
        &format!("{HOLED}[size]\nexpr = \"abs(x - 0.25) - 0.05\"\n"),
        Path::new("p.toml"),
    )
    .unwrap_err()
    .to_string();
    let rest = err
        .strip_prefix("p.toml: size.expr: h = ")
        .unwrap_or_else(|| panic!("{err}"));
    assert!(
        rest.ends_with("; sizes must be positive and finite"),
        "{err}"
    );
    let at = rest
        .split(" at (")
        .nth(1)
        .unwrap()
        .split(')')
        .next()
        .unwrap();
    let p: Vec<f64> = at.split(", ").map(|c| c.parse().unwrap()).collect();
    let p = [p[0], p[1], p[2]];
    assert!((p[0] - 0.25).abs() - 0.05 <= 0.0, "{err}");
    let prob = problem(&format!("{HOLED}[size]\nh = 0.1\n"));
    let dom = prob.domain3().unwrap();
    assert!(
        dom.contains(p) || dom.boundary_distance(p, 1.0) < 1e-12,
        "{err}"
    );
}

#[test]
fn features_of_a_box_and_of_a_thin_slab() {
    let h = SizeField::uniform(0.1).unwrap();
    let cube = Domain3::cuboid([0.0; 3], [1.0; 3]).unwrap();
    assert!(h.with_features_3d(&cube, 0.3, 1 << 20).unwrap().is_none());
    let slab = Domain3::cuboid([0.0; 3], [1.0, 1.0, 0.02]).unwrap();
    let f = h.with_features_3d(&slab, 0.3, 1 << 20).unwrap().unwrap();
    // in the slab h is its thickness, up to the samples' spacing; 0.2 off its edge, at most
    // 0.02 + 0.3 * 0.2
    let v = f.h(&[0.5, 0.5, 0.01]);
    assert!((0.02..=0.02 * 1.2).contains(&v), "{v}");
    let v = f.h(&[1.2, 0.5, 0.01]);
    assert!(v > 0.03 && v <= 0.02 + 0.3 * 0.201, "{v}");
    // the sample limit is an error naming the feature
    let msg = h.with_features_3d(&slab, 0.3, 100).unwrap_err().to_string();
    assert!(
        msg.starts_with("geometry: a feature of size 2.000e-2 at ("),
        "{msg}"
    );
}

const SLAB: &str = "dimension = 3\n[geometry]\nbox = { min = [0, 0, 0], max = [1, 1, 0.02] }\n\
    [size]\nh = 0.2\n";

#[test]
fn a_thin_slab_gets_elements_of_its_thickness() {
    let on = mesh_of(&problem(SLAB));
    let (vol, dmin, mean_q, len) = measures(&on);
    assert!((vol - 0.02).abs() < 1e-9, "volume {vol}");
    assert!(dmin > 10.0, "smallest dihedral {dmin}");
    assert!(mean_q > 0.78, "mean q {mean_q}");
    assert!(len > 0.01 && len < 0.04, "mean edge {len}");
    let off = mesh_of(&problem(&format!("{SLAB}[packing]\nfeatures = false\n")));
    let (vol_off, dmin_off, q_off, len_off) = measures(&off);
    assert!((vol_off - 0.02).abs() < 1e-9, "volume {vol_off}");
    assert!(
        q_off < mean_q - 0.3 && dmin_off < dmin,
        "{q_off} {dmin_off}"
    );
    assert!(len_off > 3.0 * len, "{len_off}");
}
