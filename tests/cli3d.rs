//! `bubblemesh mesh` on 3D problems end to end: every format written, the volume and orientation
//! read back by `quality`, the same bytes at any thread count and across processes, and bad
//! 3D input refused with one line and no file left behind.

use std::process::Output;
#[path = "support/run.rs"]
mod run;
use run::bm;

fn json(o: &Output) -> serde_json::Value {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

const BOX: &str = "dimension = 3\n[geometry]\nbox = { min = [0, 0, 0], max = [1, 0.5, 0.5] }\n\
                   [size]\nh = 0.12\n";

#[test]
fn box_in_every_format_same_bytes_for_any_thread_count() {
    let d = tempfile::tempdir().unwrap();
    std::fs::write(d.path().join("b.toml"), BOX).unwrap();
    let o = bm(
        d.path(),
        &[
            "mesh",
            "b.toml",
            "-o",
            "a.msh",
            "-o",
            "a.vtu",
            "-o",
            "a.mesh",
            "-o",
            "a.node",
            "-o",
            "a.svg",
            "--threads",
            "1",
            "--json",
        ],
    );
    let j = json(&o);
    for k in [
        "nodes",
        "elements",
        "seconds",
        "seconds_surface",
        "seconds_interior",
        "steiner_points",
        "min_dihedral",
    ] {
        assert!(j.get(k).is_some(), "--json lacks {k}: {j}");
    }
    assert!(j["min_dihedral"].as_f64().unwrap() > 20.0, "{j}");
    for f in ["a.msh", "a.vtu", "a.mesh", "a.node", "a.ele", "a.svg"] {
        assert!(d.path().join(f).exists(), "{f} not written");
    }
    let q = json(&bm(d.path(), &["quality", "a.msh", "--json"]));
    assert_eq!(q["inverted"], 0);
    assert!(
        (q["measure"].as_f64().unwrap() - 0.25).abs() < 1e-9 * 0.25,
        "{q}"
    );
    assert!(q["q"]["mean"].as_f64().unwrap() > 0.85, "{q}");
    assert_eq!(q["n_elements"], j["elements"]);

    let a = std::fs::read(d.path().join("a.msh")).unwrap();
    for t in ["2", "4"] {
        let o = bm(
            d.path(),
            &["mesh", "b.toml", "-o", "b.msh", "--threads", t, "--quiet"],
        );
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let b = std::fs::read(d.path().join("b.msh")).unwrap();
        assert!(a == b, "the 3D mesh differs between 1 and {t} threads");
    }
    // another seed moves the sliver stage's trial moves: another valid mesh
    let o = bm(
        d.path(),
        &["mesh", "b.toml", "-o", "c.msh", "--seed", "2", "--quiet"],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(std::fs::read(d.path().join("c.msh")).unwrap() != a);
    let q = json(&bm(d.path(), &["quality", "c.msh", "--json"]));
    assert_eq!(q["inverted"], 0);
    assert!(
        (q["measure"].as_f64().unwrap() - 0.25).abs() < 1e-9 * 0.25,
        "{q}"
    );
}

#[test]
fn extruded_l_of_the_demo_has_its_volume_and_markers() {
    let d = tempfile::tempdir().unwrap();
    let o = bm(d.path(), &["demo", "lshape3d", "--print"]);
    std::fs::write(d.path().join("l.toml"), &o.stdout).unwrap();
    let o = bm(d.path(), &["mesh", "l.toml", "-o", "l.msh", "--quiet"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let q = json(&bm(d.path(), &["quality", "l.msh", "--json"]));
    let exact = (80.0 * 80.0 - 40.0 * 40.0) * 40.0;
    assert!(
        (q["measure"].as_f64().unwrap() - exact).abs() < 1e-9 * exact,
        "{q}"
    );
    assert_eq!(q["inverted"], 0);
    // every facet marker of the problem is a physical group of a boundary surface entity:
    // `tag minx miny minz maxx maxy maxz 1 marker ...` after the `0 0 S V` count line
    let text = std::fs::read_to_string(d.path().join("l.msh")).unwrap();
    let entities = text
        .split("$Entities\n")
        .nth(1)
        .and_then(|s| s.split("$EndEntities").next())
        .unwrap();
    let mut lines = entities.lines();
    let counts: Vec<usize> = lines
        .next()
        .unwrap()
        .split_whitespace()
        .map(|x| x.parse().unwrap())
        .collect();
    let skip = counts[0] + counts[1];
    let groups: Vec<String> = lines
        .skip(skip)
        .take(counts[2])
        .map(|l| l.split_whitespace().nth(8).unwrap().to_string())
        .collect();
    for m in ["1", "2", "3", "4", "5", "6", "101", "102"] {
        assert!(
            groups.iter().any(|g| g == m),
            "marker {m} missing: {groups:?}"
        );
    }
    assert_eq!(groups.len(), 8);
}

#[test]
fn bad_3d_input_is_one_line_exit_2_and_no_file() {
    let d = tempfile::tempdir().unwrap();
    // a cube without its top face
    let off = "OFF\n8 5 0\n0 0 0\n1 0 0\n0 1 0\n1 1 0\n0 0 1\n1 0 1\n0 1 1\n1 1 1\n\
               4 0 2 3 1\n4 0 1 5 4\n4 2 6 7 3\n4 0 4 6 2\n4 1 3 7 5\n";
    std::fs::write(d.path().join("open.off"), off).unwrap();
    let cases = [
        (
            "dimension = 3\n[geometry]\nfile = \"open.off\"\n[size]\nh = 0.3\n",
            "(the surface is open)",
        ),
        (
            "dimension = 3\n[geometry]\nbox = { min = [0, 0, 0], max = [1, 1, 0] }\n[size]\nh = 0.3\n",
            "geometry.box",
        ),
        (
            "dimension = 3\n[geometry]\nbox = { min = [0, 0, 0], max = [1, 1, 1] }\n[size]\nh = -0.3\n",
            "size.h",
        ),
        (
            "dimension = 3\n[geometry]\nbox = { min = [0, 0, 0], max = [1, 1, 1], colour = 1 }\n[size]\nh = 0.3\n",
            "colour",
        ),
    ];
    for (k, (toml, needle)) in cases.iter().enumerate() {
        let p = format!("p{k}.toml");
        std::fs::write(d.path().join(&p), toml).unwrap();
        let o = bm(d.path(), &["mesh", &p, "-o", "out.msh"]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{p}: {err}");
        assert_eq!(err.lines().count(), 1, "{p}: {err}");
        assert!(err.contains(needle) && err.contains(&p), "{p}: {err}");
        assert!(!d.path().join("out.msh").exists(), "{p} left a file");
    }
}
