//! Quality measures on elements with known values, and agreement with the referee's JSON.

mod io_support;

use bubblemesh::app::write_mesh;
use bubblemesh::io::MeshData;
use bubblemesh::mesh::quality::{
    element_angles, element_q, element_tau, percentile_sorted, QualityReport,
};
use io_support::{grid2, grid3, python, referee_dir};

fn near(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * b.abs().max(1.0)
}

#[test]
fn known_triangles() {
    let s3 = 3f64.sqrt();
    let eq = [[0.0, 0.0], [1.0, 0.0], [0.5, s3 / 2.0]];
    assert!(near(element_q(&eq), 1.0, 1e-14));
    assert!(near(element_tau(&eq), 1.0, 1e-14));
    let (lo, hi) = element_angles(&eq);
    assert!(near(lo, 60.0, 1e-12) && near(hi, 60.0, 1e-12));
    // Right isoceles: r = (2 - sqrt 2)/2, R = sqrt 2 / 2, so q = 2 r / R = 2 (sqrt 2 - 1).
    let ri = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]];
    assert!(
        near(element_q(&ri), 2.0 * (2f64.sqrt() - 1.0), 1e-14),
        "{}",
        element_q(&ri)
    );
    assert!(near(element_tau(&ri), 1.0 / 2f64.sqrt(), 1e-14));
    let (lo, hi) = element_angles(&ri);
    assert!(near(lo, 45.0, 1e-12) && near(hi, 90.0, 1e-12));
    // Orientation does not change q; a flat triangle has q = 0.
    assert_eq!(element_q(&[ri[0], ri[2], ri[1]]), element_q(&ri));
    assert_eq!(element_q(&[[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]]), 0.0);
}

#[test]
fn known_tetrahedra() {
    let reg = [
        [1.0, 1.0, 1.0],
        [1.0, -1.0, -1.0],
        [-1.0, 1.0, -1.0],
        [-1.0, -1.0, 1.0],
    ];
    assert!(near(element_q(&reg), 1.0, 1e-14));
    assert!(near(element_tau(&reg), 1.0, 1e-14));
    let (lo, hi) = element_angles(&reg);
    let dihedral = (1.0f64 / 3.0).acos().to_degrees(); // 70.528779...
    assert!(
        near(lo, dihedral, 1e-12) && near(hi, dihedral, 1e-12),
        "{lo} {hi}"
    );
    assert!(near(dihedral, 70.5288, 1e-6));
    // The corner tet: dihedral angles 90 (three) and acos(1/sqrt 3) = 54.7356 (three).
    let corner = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
    ];
    let (lo, hi) = element_angles(&corner);
    assert!(near(lo, (1.0 / 3f64.sqrt()).acos().to_degrees(), 1e-12) && near(hi, 90.0, 1e-12));
    // r_in = 1/(3 + sqrt 3), R = sqrt 3 / 2.
    let q = 3.0 * (1.0 / (3.0 + 3f64.sqrt())) / (3f64.sqrt() / 2.0);
    assert!(near(element_q(&corner), q, 1e-14));
    let flat = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [1.0, 1.0, 0.0],
    ];
    assert_eq!(element_q(&flat), 0.0);
}

#[test]
fn numpy_percentiles() {
    let v: Vec<f64> = (0..10).map(|i| i as f64 * 1.5).collect();
    // np.percentile(np.arange(10) * 1.5, [1, 50, 99.9]) = 0.135, 6.75, 13.4865
    assert!(near(percentile_sorted(&v, 1.0), 0.135, 1e-15));
    assert!(near(percentile_sorted(&v, 50.0), 6.75, 1e-15));
    assert!(near(percentile_sorted(&v, 99.9), 13.4865, 1e-15));
    assert_eq!(percentile_sorted(&[2.0], 1.0), 2.0);
}

#[test]
fn report_json_fields_and_table() {
    let m = grid2(8, 8, 1.0, 1.0, 0.4);
    let h = |_: &[f64; 2]| 0.125;
    let r = QualityReport::new(&m, Some(&h));
    let js: serde_json::Value = serde_json::from_str(&r.to_json()).unwrap();
    let mut keys: Vec<&str> = js.as_object().unwrap().keys().map(|k| k.as_str()).collect();
    keys.sort_unstable();
    assert_eq!(
        keys,
        [
            "angle_max",
            "angle_min",
            "frac_angle_lt_30",
            "frac_tau_gt_0.8",
            "frac_tau_gt_0.9",
            "inverted",
            "measure",
            "n_elements",
            "n_nodes",
            "q",
            "size_ratio",
            "tau"
        ]
    );
    for k in ["min", "p01", "mean", "median", "max"] {
        assert!(js["q"][k].is_f64(), "{k}");
    }
    for k in ["mean", "std", "min", "max", "frac_in_0.7_1.4"] {
        assert!(js["size_ratio"][k].is_f64(), "{k}");
    }
    assert!(near(r.measure, 1.0, 1e-12));
    assert_eq!(r.inverted, 0);
    let text = r.to_string();
    assert!(
        text.contains("tau") && text.contains('#') && text.contains("size ratio"),
        "{text}"
    );
    let r3 = QualityReport::new(&grid3(2, 1.0, 0.0), None);
    let js: serde_json::Value = serde_json::from_str(&r3.to_json()).unwrap();
    assert!(js.get("frac_dihedral_lt_10").is_some() && js.get("frac_angle_lt_30").is_none());
    assert!(js.get("size_ratio").is_none());
}

fn check_against_referee(ours: &QualityReport, theirs: &serde_json::Value, dim: usize) {
    let t = |path: &[&str]| -> f64 {
        let mut v = theirs;
        for p in path {
            v = &v[*p];
        }
        v.as_f64()
            .unwrap_or_else(|| panic!("referee has no {path:?}: {theirs}"))
    };
    let close =
        |a: f64, b: f64, what: &str| assert!(near(a, b, 1e-12), "{what}: ours {a}, referee {b}");
    assert_eq!(ours.n_elements as f64, t(&["n_elements"]));
    assert_eq!(ours.n_nodes as f64, t(&["n_nodes"]));
    close(
        ours.measure,
        t(&[if dim == 2 {
            "total_area"
        } else {
            "total_volume"
        }]),
        "measure",
    );
    for (name, d) in [("tau", &ours.tau), ("q", &ours.q)] {
        close(d.min, t(&[name, "min"]), name);
        close(d.p01, t(&[name, "p1"]), name);
        close(d.mean, t(&[name, "mean"]), name);
        close(d.median, t(&[name, "median"]), name);
    }
    close(
        ours.frac_tau_gt_08,
        t(&["tau", "frac_gt_0.8"]),
        "frac tau 0.8",
    );
    close(
        ours.frac_tau_gt_09,
        t(&["tau", "frac_gt_0.9"]),
        "frac tau 0.9",
    );
    let (sec, emin, lo, hi) = if dim == 2 {
        ("angles_deg", "elem_min_angle", "min_angle", "max_angle")
    } else {
        (
            "dihedral_deg",
            "elem_min_dihedral",
            "min_dihedral",
            "max_dihedral",
        )
    };
    close(ours.angle_min.min, t(&[sec, lo]), "angle min");
    close(ours.angle_max.max, t(&[sec, hi]), "angle max");
    for k in ["mean", "median", "p1"] {
        let o = match k {
            "mean" => ours.angle_min.mean,
            "median" => ours.angle_min.median,
            _ => ours.angle_min.p01,
        };
        close(o, t(&[sec, emin, k]), "element min angle");
    }
    if dim == 2 {
        close(
            ours.frac_angle_lt_30.unwrap(),
            t(&[sec, "frac_min_angle_lt_30"]),
            "frac < 30",
        );
    } else {
        close(
            ours.frac_dihedral_lt_10.unwrap(),
            t(&[sec, "frac_min_dihedral_lt_10"]),
            "< 10",
        );
        close(
            ours.frac_dihedral_lt_20.unwrap(),
            t(&[sec, "frac_min_dihedral_lt_20"]),
            "< 20",
        );
    }
    let s = ours.size_ratio.expect("size ratio");
    close(s.mean, t(&["size", "mean"]), "size mean");
    close(s.std, t(&["size", "std"]), "size std");
    close(s.min, t(&["size", "min"]), "size min");
    close(s.max, t(&["size", "max"]), "size max");
    close(
        s.frac_in_07_14,
        t(&["size", "frac_in_0.7_1.4"]),
        "size frac",
    );
    assert_eq!(t(&["validity", "n_inverted"]), ours.inverted as f64);
}

#[test]
fn agrees_with_the_referee() {
    let Some(py) = python() else { return };
    let Some(referee) = referee_dir() else { return };
    let script = referee.join("referee.py");
    let d = tempfile::tempdir().unwrap();
    let run = |path: &std::path::Path, expr: &str| -> serde_json::Value {
        let out = std::process::Command::new(&py)
            .arg(&script)
            .arg(path)
            .args(["--size", expr])
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        serde_json::from_slice(&out.stdout).unwrap()
    };
    // A jittered, graded 2D mesh: enough spread for percentiles and fractions to mean something.
    let mut m2 = grid2(23, 17, 2.0, 1.5, 0.8);
    for p in &mut m2.nodes {
        p[0] = p[0] * p[0] / 2.0;
    }
    let p2 = d.path().join("m2.msh");
    write_mesh(&p2, &m2, &MeshData::none()).unwrap();
    let h2 = |x: &[f64; 2]| 0.05 + 0.1 * (x[0] * x[0] + x[1] * x[1]).sqrt();
    let ours = QualityReport::new(&m2, Some(&h2));
    check_against_referee(&ours, &run(&p2, "0.05 + 0.1*sqrt(x**2 + y**2)"), 2);

    let m3 = grid3(5, 1.0, 0.5);
    let p3 = d.path().join("m3.vtu");
    write_mesh(&p3, &m3, &MeshData::none()).unwrap();
    let h3 = |x: &[f64; 3]| 0.1 + 0.2 * x[2];
    let ours = QualityReport::new(&m3, Some(&h3));
    check_against_referee(&ours, &run(&p3, "0.1 + 0.2*z"), 3);
}

#[test]
#[ignore]
fn print_table_and_time() {
    let m = grid2(8, 8, 1.0, 1.0, 0.4);
    let h = |_: &[f64; 2]| 0.125;
    println!("{}", QualityReport::new(&m, Some(&h)));
    println!("{}", QualityReport::new(&grid3(4, 1.0, 0.3), None));
    let big = grid2(700, 700, 1.0, 1.0, 0.3);
    let t = std::time::Instant::now();
    let eq = bubblemesh::mesh::quality::element_qualities(&big);
    println!("element_qualities {:?}", t.elapsed());
    let t = std::time::Instant::now();
    let r = bubblemesh::mesh::quality::edge_size_ratios(&big, &h);
    println!(
        "edge ratios {:?} ({} edges, {} elements)",
        t.elapsed(),
        r.len(),
        eq.len()
    );
    let t = std::time::Instant::now();
    let r = QualityReport::new(&big, Some(&h));
    println!("{} elements: quality {:?}", r.n_elements, t.elapsed());
    let d = tempfile::tempdir().unwrap();
    for name in ["big.msh", "big.vtu", "big.svg"] {
        let t = std::time::Instant::now();
        write_mesh(&d.path().join(name), &big, &MeshData::none()).unwrap();
        println!("write {name}: {:?}", t.elapsed());
    }
    for name in ["big.msh", "big.vtu"] {
        let t = std::time::Instant::now();
        bubblemesh::io::read_mesh::<2>(&d.path().join(name)).unwrap();
        println!("read {name}: {:?}", t.elapsed());
    }
}
