//! The commands of docs/commands.md end to end: demo, adapt, solve, quality and delaunay, with
//! their files, JSON summaries and exit codes.

use std::process::Output;
#[path = "support/run.rs"]
mod run;
use run::bm;

fn json(o: &Output) -> serde_json::Value {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

#[test]
fn demo_list_print_and_unknown() {
    let d = tempfile::tempdir().unwrap();
    let o = bm(d.path(), &["demo", "--list"]);
    let s = String::from_utf8_lossy(&o.stdout);
    for n in ["square2d", "lshape2d", "cube3d", "lshape3d"] {
        assert!(s.contains(n));
    }
    let o = bm(d.path(), &["demo", "lshape2d", "--print"]);
    let text = String::from_utf8_lossy(&o.stdout).to_string();
    assert!(text.contains("[[bc]]") && text.contains("plane_stress"));
    let o = bm(d.path(), &["demo", "nope"]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(
        String::from_utf8_lossy(&o.stderr),
        "bubblemesh: demo nope: unknown; try `bubblemesh demo --list`\n"
    );
}

#[test]
fn demo_square2d_converges_and_writes_every_step() {
    let d = tempfile::tempdir().unwrap();
    let o = bm(
        d.path(),
        &["demo", "square2d", "--out-dir", "out", "--quiet"],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = d.path().join("out");
    let rep: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    assert_eq!(rep["converged"], true);
    assert_eq!(rep["target_error"], 0.05);
    let steps = rep["steps"].as_array().unwrap();
    assert!(steps.len() >= 2);
    let last = &steps[steps.len() - 1];
    assert!(last["eta"].as_f64().unwrap() <= 0.05);
    for k in [
        "nodes",
        "elements",
        "dofs",
        "eta",
        "energy_norm",
        "error_norm",
    ] {
        assert!(last[k].as_f64().unwrap() > 0.0, "{k}");
    }
    for k in ["pack", "triangulate", "solve", "estimate"] {
        assert!(last["seconds"][k].as_f64().is_some());
    }
    assert!(last["quality"]["q_mean"].as_f64().unwrap() > 0.9);
    // eta falls from step to step
    let etas: Vec<f64> = steps.iter().map(|s| s["eta"].as_f64().unwrap()).collect();
    assert!(etas.windows(2).all(|w| w[1] < w[0]), "{etas:?}");
    for k in 0..steps.len() {
        for f in [
            format!("step_{k}.msh"),
            format!("step_{k}.vtu"),
            format!("step_{k}_error.svg"),
        ] {
            assert!(out.join(&f).exists(), "{f}");
        }
    }
    assert!(out.join("errors.svg").exists() && out.join("convergence.svg").exists());
    let (_, data) = bubblemesh::io::read_mesh::<2>(&out.join("step_0.vtu")).unwrap();
    assert!(data.point("displacement").is_some());
    for name in ["stress", "von_mises", "error"] {
        assert!(data.cell(name).is_some(), "{name}");
    }
}

#[test]
fn solve_quality_and_their_errors() {
    let d = tempfile::tempdir().unwrap();
    let o = bm(d.path(), &["demo", "lshape2d", "--print"]);
    std::fs::write(d.path().join("l.toml"), &o.stdout).unwrap();
    let m = json(&bm(d.path(), &["mesh", "l.toml", "-o", "l.msh", "--json"]));
    assert!(m["nodes"].as_u64().unwrap() > 30 && m["seconds"].as_f64().is_some());
    let s = json(&bm(
        d.path(),
        &[
            "solve", "l.toml", "--mesh", "l.msh", "-o", "l.vtu", "--json",
        ],
    ));
    assert_eq!(s["nodes"], m["nodes"]);
    let eta = s["eta"].as_f64().unwrap();
    assert!(eta > 0.01 && eta < 0.5, "{eta}");
    let (_, data) = bubblemesh::io::read_mesh::<2>(&d.path().join("l.vtu")).unwrap();
    assert_eq!(
        data.cell("error").unwrap().len(),
        m["elements"].as_u64().unwrap() as usize
    );
    let q = json(&bm(
        d.path(),
        &["quality", "l.msh", "--json", "--size", "10"],
    ));
    assert_eq!(q["inverted"], 0);
    assert!((q["measure"].as_f64().unwrap() - 4800.0).abs() < 1e-6);
    for k in ["tau", "q", "angle_min", "angle_max"] {
        for s in ["min", "p01", "mean", "median", "max"] {
            assert!(q[k][s].as_f64().is_some(), "{k}.{s}");
        }
    }
    assert!(q["size_ratio"]["frac_in_0.7_1.4"].as_f64().unwrap() > 0.9);
    assert!(q["frac_angle_lt_30"].as_f64().is_some());
    // a marker no edge carries, and supports that leave a rigid motion free
    let text = String::from_utf8_lossy(&o.stdout).replace(
        "marker = 2\nkind = \"roller\"",
        "marker = 9\nkind = \"roller\"",
    );
    std::fs::write(d.path().join("bad.toml"), text).unwrap();
    let o = bm(
        d.path(),
        &["solve", "bad.toml", "--mesh", "l.msh", "-o", "bad.vtu"],
    );
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.starts_with("bubblemesh: bad.toml: ") && err.contains("marker 9"),
        "{err}"
    );
    assert!(!d.path().join("bad.vtu").exists());
    let o = bm(d.path(), &["quality", "missing.msh"]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn delaunay_command_2d_and_3d() {
    let d = tempfile::tempdir().unwrap();
    // a 2D grid (cocircular quadruples everywhere) and a 3D grid (cospherical octuples)
    let mut s2 = String::from("36 2 0 0\n");
    for k in 0..36 {
        s2 += &format!("{} {} {}\n", k + 1, k % 6, k / 6);
    }
    std::fs::write(d.path().join("p2.node"), s2).unwrap();
    let o = json(&bm(
        d.path(),
        &["delaunay", "p2.node", "-o", "t2.vtu", "--json"],
    ));
    assert_eq!(o["nodes"], 36);
    assert_eq!(o["elements"], 50); // 2 n - 2 - hull vertices = 72 - 2 - 20
    let mut s3 = String::from("125 3 0 0\n");
    for k in 0..125 {
        s3 += &format!("{} {} {} {}\n", k + 1, k % 5, (k / 5) % 5, k / 25);
    }
    std::fs::write(d.path().join("p3.node"), s3).unwrap();
    let o = json(&bm(
        d.path(),
        &["delaunay", "p3.node", "-o", "t3.vtu", "--json"],
    ));
    assert_eq!(o["nodes"], 125);
    let (m, _) = bubblemesh::io::read_mesh::<3>(&d.path().join("t3.vtu")).unwrap();
    assert!((m.measure() - 64.0).abs() < 1e-9, "{}", m.measure());
    assert!((0..m.n_elements()).all(|e| m.signed_volume(e) > 0.0));
    std::fs::write(d.path().join("bad.node"), "3 2 0 0\n1 0 0\n2 1 0\n").unwrap();
    let o = bm(d.path(), &["delaunay", "bad.node", "-o", "x.vtu"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&o.stderr).starts_with("bubblemesh: bad.node"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

#[test]
fn adapt_gives_the_same_bytes_for_any_thread_count() {
    let d = tempfile::tempdir().unwrap();
    for (dir, threads) in [("a", "1"), ("b", "2")] {
        let o = bm(
            d.path(),
            &[
                "demo",
                "lshape2d",
                "--out-dir",
                dir,
                "--threads",
                threads,
                "--quiet",
            ],
        );
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let mut n = 0;
    for e in std::fs::read_dir(d.path().join("a")).unwrap() {
        let name = e.unwrap().file_name();
        if name == "report.json" {
            continue; // holds the seconds
        }
        let a = std::fs::read(d.path().join("a").join(&name)).unwrap();
        let b = std::fs::read(d.path().join("b").join(&name)).unwrap();
        assert!(a == b, "{name:?} differs");
        n += 1;
    }
    assert!(n >= 8);
}
