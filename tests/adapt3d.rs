//! The adaptive loop in 3D (the paper's 4.3 and 4.4): the size update on a tetrahedral mesh
//! and the graded 3D background it makes, the loop on a coarse extruded L (eta falls at every
//! step), the files of each step (meshes that read back, pictures, report.json with its keys
//! and the 3D phases), the `demo` directory, and the same bytes on 1 and 2 threads.
//!
//! Run with `cargo test --release --test adapt3d -- --nocapture` to see the per-step figures.

use bubblemesh::adapt::adaptive::{next_size_field, AdaptSettings};
use bubblemesh::adapt::SizeParams;
use bubblemesh::app::adapt_to_dir;
use bubblemesh::estimate::{ErrorEstimate, Recovery};
use bubblemesh::geometry::Domain3;
use bubblemesh::io::read_mesh;
use bubblemesh::packing::PackingParams;
use bubblemesh::size::SizeField;
use bubblemesh::{Mesh3, Problem};
use std::path::Path;
use std::process::Command;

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
        solver: Default::default(),
        max_elements: None,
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

/// The lshape3d demo made small: h = 20 at the start, eta-bar = 12 %, at most 3 meshes
/// (about 150, 7 000 and 25 000 tets).
fn small_lshape3d() -> String {
    let text = bubblemesh::demos::demo("lshape3d").unwrap();
    let small = text
        .replace("h = 10.0", "h = 20.0")
        .replace("target_error = 0.05", "target_error = 0.12")
        .replace("max_steps = 6", "max_steps = 3");
    assert!(small.contains("h = 20.0") && small.contains("max_steps = 3"));
    small
}

fn bm(dir: &Path, args: &[&str]) -> std::process::Output {
    let o = Command::new(env!("CARGO_BIN_EXE_bubblemesh"))
        .current_dir(dir)
        .args(args)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    o
}

fn read_json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// An SVG document as the report writes it: one root element, closed.
fn assert_svg(path: &Path) {
    let s = std::fs::read_to_string(path).unwrap();
    assert!(
        s.starts_with("<svg") && s.trim_end().ends_with("</svg>"),
        "{}",
        path.display()
    );
    assert_eq!(s.matches("<svg").count(), 1, "{}", path.display());
}

#[test]
fn loop_on_a_coarse_l_block_lowers_eta_at_every_step_and_writes_each_step() {
    let d = tempfile::tempdir().unwrap();
    let problem = Problem::parse(&small_lshape3d(), Path::new("small.toml")).unwrap();
    let out = d.path().join("run");
    let report = adapt_to_dir(&problem, &out, Recovery::Spr, |_| {}).unwrap();
    println!("step nodes elements dofs eta%  pack_surface pack_interior tetrahedralize assemble linear_solve estimate (s)");
    for s in &report.steps {
        let t = &s.seconds;
        println!(
            "{} {} {} {} {:.3} {:.2} {:.2} {:.2} {:.2} {:.2} {:.2}",
            s.step,
            s.nodes,
            s.elements,
            s.dofs,
            100.0 * s.eta,
            t.pack_surface.unwrap(),
            t.pack_interior.unwrap(),
            t.tetrahedralize.unwrap(),
            t.assemble,
            t.linear_solve,
            t.estimate
        );
    }
    assert_eq!(report.steps.len(), 3, "{report:?}");
    assert!(report.converged && report.steps[2].eta <= 0.12);
    for w in report.steps.windows(2) {
        assert!(w[1].eta < w[0].eta, "eta rose: {:?}", report.steps);
        assert!(w[1].dofs > w[0].dofs);
    }
    // the first mesh's estimate is far above the target, the last one meets it
    assert!(report.steps[0].eta > 0.25, "{}", report.steps[0].eta);

    let exact = (80.0 * 80.0 - 40.0 * 40.0) * 40.0;
    for s in &report.steps {
        let k = s.step;
        for ext in ["msh", "vtu"] {
            let path = out.join(format!("step_{k}.{ext}"));
            let (m, data) = read_mesh::<3>(&path).unwrap();
            assert_eq!(m.nodes.len(), s.nodes, "{}", path.display());
            assert_eq!(m.n_elements(), s.elements, "{}", path.display());
            assert!((m.measure() - exact).abs() < 1e-9 * exact);
            let comps = |name: &str, cell: bool| {
                let arrays = if cell {
                    &data.cell_data
                } else {
                    &data.point_data
                };
                let a = arrays
                    .iter()
                    .find(|a| a.name == name)
                    .unwrap_or_else(|| panic!("{}: no {name}", path.display()));
                let n = if cell { s.elements } else { s.nodes };
                assert_eq!(a.values.len(), a.components * n, "{name}");
                assert!(a.values.iter().all(|v| v.is_finite()), "{name}");
                a.components
            };
            assert_eq!(comps("displacement", false), 3);
            assert_eq!(comps("size", false), 1);
            assert_eq!(comps("stress", true), 6);
            assert_eq!(comps("von_mises", true), 1);
            assert_eq!(comps("error", true), 1);
        }
        assert_svg(&out.join(format!("step_{k}_error.svg")));
    }
    assert_svg(&out.join("errors.svg"));
    let conv = std::fs::read_to_string(out.join("convergence.svg")).unwrap();
    assert!(conv.contains("slope -1/3"), "the 3D reference slope");
    assert_svg(&out.join("convergence.svg"));

    let j = read_json(&out.join("report.json"));
    assert_eq!(j["converged"], true);
    assert_eq!(j["target_error"], 0.12);
    let steps = j["steps"].as_array().unwrap();
    assert_eq!(steps.len(), 3);
    for (s, r) in steps.iter().zip(&report.steps) {
        for key in [
            "step",
            "nodes",
            "elements",
            "dofs",
            "eta",
            "energy_norm",
            "error_norm",
        ] {
            assert!(s[key].is_number(), "report.json step lacks {key}: {s}");
        }
        assert_eq!(s["dofs"].as_u64().unwrap() as usize, r.dofs);
        for key in ["tau_mean", "q_mean", "q_min"] {
            assert!(s["quality"][key].is_number(), "quality lacks {key}: {s}");
        }
        let t = &s["seconds"];
        for key in [
            "pack",
            "triangulate",
            "solve",
            "estimate",
            "pack_surface",
            "pack_interior",
            "tetrahedralize",
            "assemble",
            "linear_solve",
        ] {
            assert!(t[key].as_f64().unwrap() >= 0.0, "seconds lacks {key}: {t}");
        }
        // the parts add up to their phases
        let f = |k: &str| t[k].as_f64().unwrap();
        let pack = f("pack_surface") + f("pack_interior");
        assert!((pack - f("pack")).abs() <= 1e-9 * (1.0 + f("pack")), "{t}");
        assert!(f("tetrahedralize") <= f("triangulate") + 1e-12, "{t}");
        let solve = f("assemble") + f("linear_solve");
        assert!(
            (solve - f("solve")).abs() <= 1e-9 * (1.0 + f("solve")),
            "{t}"
        );
    }
}

/// report.json with the clock's figures (each `seconds` object) taken out.
fn untimed_report(path: &Path) -> serde_json::Value {
    let mut j = read_json(path);
    for s in j["steps"].as_array_mut().unwrap() {
        s.as_object_mut().unwrap().remove("seconds");
    }
    j
}

#[test]
fn adapt_in_3d_writes_the_same_bytes_on_one_and_two_threads() {
    let d = tempfile::tempdir().unwrap();
    std::fs::write(d.path().join("small.toml"), small_lshape3d()).unwrap();
    for t in ["1", "2"] {
        let dir = format!("t{t}");
        bm(
            d.path(),
            &[
                "adapt",
                "small.toml",
                "--out-dir",
                &dir,
                "--max-steps",
                "2",
                "--threads",
                t,
                "--quiet",
            ],
        );
    }
    let mut names: Vec<String> = std::fs::read_dir(d.path().join("t1"))
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    names.sort();
    for f in [
        "step_0.msh",
        "step_1.msh",
        "step_1.vtu",
        "step_1_error.svg",
        "errors.svg",
        "convergence.svg",
        "report.json",
    ] {
        assert!(names.iter().any(|n| n == f), "{f} not written: {names:?}");
    }
    for f in &names {
        let (a, b) = (d.path().join("t1").join(f), d.path().join("t2").join(f));
        if f == "report.json" {
            assert_eq!(untimed_report(&a), untimed_report(&b));
        } else {
            assert!(
                std::fs::read(&a).unwrap() == std::fs::read(&b).unwrap(),
                "{f} differs between 1 and 2 threads"
            );
        }
    }
}

#[test]
fn demo_writes_its_directory() {
    let d = tempfile::tempdir().unwrap();
    let o = bm(d.path(), &["demo", "cube3d", "--max-steps", "1"]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("not converged within max_steps"), "{text}");
    let dir = d.path().join("demo-cube3d");
    for f in [
        "step_0.msh",
        "step_0.vtu",
        "step_0_error.svg",
        "report.json",
        "errors.svg",
        "convergence.svg",
    ] {
        assert!(dir.join(f).exists(), "demo-cube3d/{f} not written");
    }
    let j = read_json(&dir.join("report.json"));
    assert_eq!(j["converged"], false);
    assert_eq!(j["target_error"], 0.005);
    let s = &j["steps"][0];
    // the 40-cube at h = 8, fixed at y = 0: three unknowns per node off the fixed face
    let (m, _) = read_mesh::<3>(&dir.join("step_0.msh")).unwrap();
    let fixed = m.nodes.iter().filter(|p| p[1].abs() < 1e-9).count();
    assert_eq!(
        s["dofs"].as_u64().unwrap() as usize,
        3 * (m.nodes.len() - fixed)
    );
    assert!((m.measure() - 64_000.0).abs() < 1e-6);
    let eta = s["eta"].as_f64().unwrap();
    assert!(eta > 0.005 && eta < 1.0, "{eta}");

    let o = Command::new(env!("CARGO_BIN_EXE_bubblemesh"))
        .current_dir(d.path())
        .args(["demo", "cube3d", "--max-steps", "0"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(
        String::from_utf8_lossy(&o.stderr).trim(),
        "bubblemesh: --max-steps 0: need at least 1"
    );
}
