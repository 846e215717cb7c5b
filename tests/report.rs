//! The pictures: well-formed, self-contained SVG with the parts a reader needs.

mod io_support;

use bubblemesh::app::write_mesh;
use bubblemesh::io::MeshData;
use bubblemesh::report::{
    svg_convergence, svg_error_distribution, svg_mesh_quality, svg_mesh_scalar,
};
use io_support::{grid2, grid3};

fn well_formed(s: &str) {
    assert!(
        s.starts_with("<svg xmlns=\"http://www.w3.org/2000/svg\""),
        "{}",
        &s[..80]
    );
    assert!(s.trim_end().ends_with("</svg>"));
    assert!(
        !s.contains("NaN") && !s.contains("inf"),
        "non-finite coordinates"
    );
    assert_eq!(s.matches("<g").count(), s.matches("</g>").count());
}

#[test]
fn mesh_pictures() {
    let m = grid2(20, 10, 2.0, 1.0, 0.5);
    let s = svg_mesh_quality(&m);
    well_formed(&s);
    assert!(s.contains("mean q") && s.contains("min q") && s.contains("linearGradient"));
    let err: Vec<f64> = (0..m.n_elements())
        .map(|e| 10f64.powf(-3.0 + 2.0 * e as f64 / 400.0))
        .collect();
    let s = svg_mesh_scalar(&m, &err, "element error", true);
    well_formed(&s);
    assert!(s.contains("element error"));
    let m3 = grid3(4, 1.0, 0.3);
    let s = svg_mesh_quality(&m3);
    well_formed(&s);
    // Only the front half of the boundary is drawn: 3 of the 6 faces of the cube.
    assert_eq!(s.matches("<path").count(), 3 * 2 * 16);
    let d = tempfile::tempdir().unwrap();
    write_mesh(&d.path().join("m.svg"), &m3, &MeshData::none()).unwrap();
    let big = grid2(250, 200, 1.25, 1.0, 0.3); // 10^5 elements
    let s = svg_mesh_quality(&big);
    well_formed(&s);
    assert!(s.len() < 6_000_000, "{} bytes", s.len());
}

#[test]
fn plots() {
    let steps: Vec<(String, Vec<f64>)> = (0..4)
        .map(|k| {
            let n = 200 * (k + 1);
            let spread = 2.0 / (k + 1) as f64;
            let v = (0..n)
                .map(|i| 10f64.powf(-2.0 - k as f64 * 0.3 + spread * (i as f64 / n as f64 - 0.5)))
                .collect();
            (format!("step {k}"), v)
        })
        .collect();
    let s = svg_error_distribution(&steps);
    well_formed(&s);
    assert!(s.contains("step 3") && s.matches("<polyline").count() == 4);
    let series = vec![
        (
            "bubble".to_string(),
            vec![(100.0, 0.2), (400.0, 0.1), (1600.0, 0.05)],
        ),
        (
            "uniform".to_string(),
            vec![(100.0, 0.25), (400.0, 0.16), (1600.0, 0.1)],
        ),
    ];
    let s = svg_convergence(&series, Some(-0.5));
    well_formed(&s);
    assert!(s.contains("slope -1/2") && s.contains("degrees of freedom"));
    well_formed(&svg_convergence(&[], None));
    well_formed(&svg_error_distribution(&[]));
}

#[test]
#[ignore]
fn dump_pictures_for_inspection() {
    let d = &std::env::temp_dir().join("iot");
    std::fs::create_dir_all(d).unwrap();
    let m = grid2(20, 10, 2.0, 1.0, 0.6);
    std::fs::write(d.join("q2.svg"), svg_mesh_quality(&m)).unwrap();
    let err: Vec<f64> = (0..m.n_elements())
        .map(|e| 10f64.powf(-3.0 + 2.0 * ((e * 37) % 400) as f64 / 400.0))
        .collect();
    std::fs::write(
        d.join("err2.svg"),
        svg_mesh_scalar(&m, &err, "element error", true),
    )
    .unwrap();
    std::fs::write(d.join("q3.svg"), svg_mesh_quality(&grid3(6, 1.0, 0.3))).unwrap();
    std::fs::write(
        d.join("big.svg"),
        svg_mesh_quality(&grid2(250, 200, 1.25, 1.0, 0.3)),
    )
    .unwrap();
    let steps: Vec<(String, Vec<f64>)> = (0..4)
        .map(|k| {
            let n = 200 * (k + 1);
            let spread = 2.0 / (k + 1) as f64;
            let v = (0..n)
                .map(|i| 10f64.powf(-2.0 - k as f64 * 0.3 + spread * (i as f64 / n as f64 - 0.5)))
                .collect();
            (format!("step {k}"), v)
        })
        .collect();
    std::fs::write(d.join("dist.svg"), svg_error_distribution(&steps)).unwrap();
    let series = vec![
        (
            "bubble".to_string(),
            vec![(100.0, 0.2), (400.0, 0.1), (1600.0, 0.05), (6400.0, 0.026)],
        ),
        (
            "uniform".to_string(),
            vec![(100.0, 0.25), (400.0, 0.16), (1600.0, 0.1)],
        ),
    ];
    std::fs::write(d.join("conv.svg"), svg_convergence(&series, Some(-0.5))).unwrap();
}
