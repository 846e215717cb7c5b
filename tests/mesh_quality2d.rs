//! The worst element after the quality stage, on the cases the issue named: the referee's square
//! and L-shape and a plate with a round hole under a steep field (slope 0.2). Each mesh is
//! conforming (sanity check, area, every node inside or on the boundary), its worst radius
//! ratio is above a bound it could not reach before the stage, and it is the same for one
//! thread and two.

use bubblemesh::app::problem::Problem;
use bubblemesh::mesh::quality::element_qs;
use std::path::Path;
use std::process::Command;

const SQUARE: &str = "dimension = 2\n[geometry]\nouter = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]\n[size]\nh = 0.02\n";
const LSHAPE: &str = "dimension = 2\n[geometry]\nouter = [[0.0, 0.0], [1.0, 0.0], [1.0, 0.5], [0.5, 0.5], [0.5, 1.0], [0.0, 1.0]]\n[size]\nexpr = \"min(0.05, 0.004 + 0.2*sqrt((x-0.5)^2 + (y-0.5)^2))\"\n";

/// A 2 x 1 plate with a 32-gon hole of radius 0.25 and a square hole, h from 0.008 at the
/// round hole with slope 0.2.
fn plate() -> String {
    let hole: Vec<String> = (0..32)
        .rev()
        .map(|k| {
            let a = k as f64 * std::f64::consts::PI / 16.0;
            format!("[{}, {}]", 0.6 + 0.25 * a.cos(), 0.5 + 0.25 * a.sin())
        })
        .collect();
    format!(
        "dimension = 2\n[geometry]\nouter = [[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]]\nholes = [[{}], [[1.3, 0.35], [1.3, 0.65], [1.6, 0.65], [1.6, 0.35]]]\n[size]\nexpr = \"min(0.08, 0.008 + 0.2*abs(sqrt((x-0.6)^2 + (y-0.5)^2) - 0.25))\"\n",
        hole.join(", ")
    )
}

fn worst_q(text: &str) -> f64 {
    let p = Problem::parse(text, Path::new("test.toml")).unwrap();
    let d = p.domain2();
    let m = bubblemesh::mesh_2d(d, &p.size, &p.packing, |_| {})
        .unwrap()
        .mesh;
    m.sanity_check().unwrap();
    assert!(((m.measure() - d.area()) / d.area()).abs() < 1e-9);
    for v in &m.nodes {
        assert!(
            d.contains(*v) || d.boundary_distance(*v, 1e-9) < 1e-9,
            "{v:?}"
        );
    }
    element_qs(&m).into_iter().fold(f64::INFINITY, f64::min)
}

/// Before the stage: 0.824 (Gmsh 0.881), 0.784 (Gmsh 0.708), 0.26-0.33 (Gmsh 0.65); after:
/// 0.828, 0.828, 0.79. On the square the worst are the corners' right isosceles triangles
/// (q = 2 sqrt 2 - 2 = 0.8284): the stage mended them on the earlier packing (0.913), not on
/// the packing that runs population control to stability; the bound is just under them.
#[test]
fn the_worst_element_is_lifted() {
    for (name, text, bound) in [
        ("square", SQUARE.to_string(), 0.828),
        ("L-shape", LSHAPE.to_string(), 0.8),
        ("plate", plate(), 0.65),
    ] {
        let q = worst_q(&text);
        assert!(q > bound, "{name}: worst q {q} under {bound}");
    }
}

#[test]
fn the_stage_gives_the_same_bytes_on_any_thread_count() {
    let dir = tempfile::tempdir().unwrap();
    let prob = dir.path().join("p.toml");
    std::fs::write(&prob, plate()).unwrap();
    let mut outs = Vec::new();
    for (k, threads) in ["1", "2"].iter().enumerate() {
        let out = dir.path().join(format!("m{k}.msh"));
        let st = Command::new(env!("CARGO_BIN_EXE_bubblemesh"))
            .args(["mesh", prob.to_str().unwrap(), "-o", out.to_str().unwrap()])
            .args(["--quiet", "--threads", threads])
            .status()
            .unwrap();
        assert!(st.success());
        outs.push(std::fs::read(out).unwrap());
    }
    assert_eq!(outs[0], outs[1]);
}

/// `packing.improve = false` leaves the stage out: no node beyond the packed bubbles, and a
/// worst q the stage then lifts.
#[test]
fn improve_false_keeps_the_bubbles_own_triangulation() {
    let on = Problem::parse(&plate(), Path::new("on.toml")).unwrap();
    let off_text = format!("{}[packing]\nimprove = false\n", plate());
    let off = Problem::parse(&off_text, Path::new("off.toml")).unwrap();
    assert!(on.packing.improve && !off.packing.improve);
    let run = |p: &Problem| bubblemesh::mesh_2d(p.domain2(), &p.size, &p.packing, |_| {}).unwrap();
    let (a, b) = (run(&on), run(&off));
    assert!(
        b.mesh.nodes.len() <= b.packing.bubbles,
        "{} nodes",
        b.mesh.nodes.len()
    );
    let worst = |m: &bubblemesh::Mesh2| element_qs(m).into_iter().fold(f64::INFINITY, f64::min);
    let (qa, qb) = (worst(&a.mesh), worst(&b.mesh));
    assert!(qa > qb, "with the stage {qa}, without {qb}");
}
