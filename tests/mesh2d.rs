//! The 2D mesher against the properties that matter: the area, every boundary segment covered
//! by mesh edges with its marker, no inverted or duplicate triangle, determinism, and exact
//! errors for bad input (the quality stage flips for q, so the final mesh is not Delaunay).

use bubblemesh::app::problem::Problem;
use bubblemesh::geometry::predicates::orient2d;
use bubblemesh::geometry::Domain2;
use bubblemesh::packing::PackingParams;
use bubblemesh::Mesh2;
use std::collections::{HashMap, HashSet};
use std::path::Path;
use std::process::Command;

fn problem(text: &str) -> Problem {
    Problem::parse(text, Path::new("test.toml")).unwrap()
}

/// Meshes a problem file and checks the mesh's invariants (`Mesh::sanity_check`).
fn mesh(text: &str) -> Mesh2 {
    let p = problem(text);
    let m = bubblemesh::mesh_2d(p.domain2(), &p.size, &p.packing, |_| {})
        .unwrap()
        .mesh;
    if let Err(e) = m.sanity_check() {
        panic!("{e}\n{text}");
    }
    m
}

const CASES: &[&str] = &[
    "dimension = 2\n[geometry]\nouter = [[0,0],[1,0],[1,1],[0,1]]\n[size]\nh = 0.05\n",
    "dimension = 2\n[geometry]\nouter = [[0.0, 0.0], [1.0, 0.0], [1.0, 0.5], [0.5, 0.5], [0.5, 1.0], [0.0, 1.0]]\n[size]\nexpr = \"min(0.05, 0.004 + 0.2*sqrt((x-0.5)^2 + (y-0.5)^2))\"\n",
    // a plate with two holes of either orientation, graded
    "dimension = 2\n[geometry]\nouter = [[0,0],[4,0],[4,2],[0,2]]\nholes = [[[1,0.5],[1.5,0.5],[1.5,1.5],[1,1.5]], [[3,1],[2.6,0.6],[2.6,1.4]]]\nhole_markers = [[7,7,7,7],[8,8,8]]\n[size]\nexpr = \"0.04 + 0.05*abs(x-2)\"\n",
    // a thin sliver of a triangle (5.7 degree corners) with a hole 0.01 from its edge, graded
    // to 0.002: edge bubbles on slanted edges whose interpolated positions round off the line
    "dimension = 2\n[geometry]\nouter = [[0,0],[1,0],[0.02,0.1]]\nholes = [[[0.3,0.01],[0.5,0.01],[0.4,0.04]]]\n[size]\nexpr = \"0.002 + 0.1*x\"\n",
    // a non-convex comb with a sharp 20 degree spike and a steep size jump to be graded
    "dimension = 2\n[geometry]\nouter = [[0,0],[3,0],[3,1],[2.5,1],[2.5,0.3],[2.0,1.8],[1.5,0.3],[1.5,1],[0,1]]\n[size]\nexpr = \"0.02 + 0.2*max(0, min(1, 50*(x-1.5)))\"\n",
    // features far below h: a hole of 0.001, a slit 0.01 wide, a step of 0.005
    TINY_HOLE,
    SLIT,
    STEP,
    SPIKE,
];

/// A thin triangle with a 15.9 degree tip: the tip's first edge bubbles are pinned.
const SPIKE: &str =
    "dimension = 2\n[geometry]\nouter = [[0,0],[1,-0.14],[1,0.14]]\n[size]\nh = 0.05\n";

const TINY_HOLE: &str = "dimension = 2\n[geometry]\nouter = [[0,0],[1,0],[1,1],[0,1]]\nholes = [[[0.5,0.5],[0.501,0.5],[0.501,0.501],[0.5,0.501]]]\n[size]\nh = 0.05\n";
const SLIT: &str = "dimension = 2\n[geometry]\nouter = [[0,0],[1,0],[1,1],[0.5,1],[0.5,0.2],[0.49,0.2],[0.49,1],[0,1]]\n[size]\nh = 0.05\n";
const STEP: &str = "dimension = 2\n[geometry]\nouter = [[0,0],[1,0],[1,0.3],[0.995,0.3],[0.995,1],[0,1]]\n[size]\nh = 0.05\n";

fn segment_set(d: &Domain2) -> Vec<([f64; 2], [f64; 2], i32)> {
    d.segments.iter().map(|s| (s.a, s.b, s.marker)).collect()
}

#[test]
fn area_boundary_orientation_and_delaunay() {
    for text in CASES {
        let p = problem(text);
        let d = p.domain2();
        let m = mesh(text);
        // area to 1e-9 relative
        let area = m.measure();
        assert!(
            ((area - d.area()) / d.area()).abs() < 1e-9,
            "area {area} vs {}",
            d.area()
        );
        // orientation, no duplicate triangle, every node inside or on the boundary
        let mut seen = HashSet::new();
        for e in 0..m.n_elements() {
            assert!(m.signed_area(e) > 0.0, "element {e} not counter-clockwise");
            let mut t = m.element(e).to_vec();
            t.sort();
            assert!(seen.insert(t), "duplicate element {e}");
        }
        // every edge is in one or two triangles; the ones in one are exactly the boundary
        let mut count: HashMap<(u32, u32), usize> = HashMap::new();
        for t in m.elements() {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                *count.entry((a.min(b), a.max(b))).or_default() += 1;
            }
        }
        assert!(count.values().all(|&c| c <= 2));
        let open: HashSet<(u32, u32)> = count
            .iter()
            .filter(|(_, &c)| c == 1)
            .map(|(k, _)| *k)
            .collect();
        let bnd: HashSet<(u32, u32)> = m
            .boundary_elements()
            .map(|b| (b[0].min(b[1]), b[0].max(b[1])))
            .collect();
        assert_eq!(open, bnd, "boundary elements are the open edges");
        // every input segment is covered exactly by boundary edges on it, with its marker
        for (a, b, marker) in segment_set(d) {
            let mut covered = 0.0;
            for (k, e) in m.boundary_elements().enumerate() {
                let (p, q) = (m.nodes[e[0] as usize], m.nodes[e[1] as usize]);
                // on the segment's line up to the rounding of the interpolated edge bubbles
                let len = ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt();
                let off = |x: [f64; 2]| orient2d(a, b, x).abs() / len;
                if off(p) < 1e-12 * len && off(q) < 1e-12 * len {
                    let on = |x: [f64; 2]| {
                        let t = ((x[0] - a[0]) * (b[0] - a[0]) + (x[1] - a[1]) * (b[1] - a[1]))
                            / ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2));
                        (-1e-12..=1.0 + 1e-12).contains(&t)
                    };
                    if on(p) && on(q) {
                        assert_eq!(m.boundary_markers[k], marker);
                        covered += ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt();
                    }
                }
            }
            let len = ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt();
            assert!(
                (covered - len).abs() < 1e-9 * len,
                "segment {a:?}-{b:?} covered {covered} of {len}"
            );
        }
        for v in &m.nodes {
            assert!(
                d.contains(*v) || d.boundary_distance(*v, 1e-9) < 1e-9,
                "node {v:?} outside"
            );
        }
    }
}

#[test]
fn relaxation_beats_the_baseline() {
    use bubblemesh::mesh::quality::element_qs;
    let p = problem(CASES[1]);
    let relaxed = bubblemesh::mesh_2d(p.domain2(), &p.size, &p.packing, |_| {})
        .unwrap()
        .mesh;
    let base = PackingParams {
        relax: false,
        ..p.packing.clone()
    };
    let raw = bubblemesh::mesh_2d(p.domain2(), &p.size, &base, |_| {})
        .unwrap()
        .mesh;
    relaxed.sanity_check().unwrap();
    raw.sanity_check().unwrap();
    let mean = |m: &Mesh2| element_qs(m).iter().sum::<f64>() / m.n_elements() as f64;
    assert!(
        mean(&relaxed) > mean(&raw) + 0.02,
        "{} vs {}",
        mean(&relaxed),
        mean(&raw)
    );
    assert!(mean(&relaxed) > 0.97);
}

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_bubblemesh"))
}

/// Separate processes (whose hash seeds differ) and thread counts give the same bytes. The
/// star with a hole under a graded expression is sampled on a quadtree whose cocircular
/// corners spade's order-keeping bulk loader had triangulated differently in every process.
#[test]
fn same_bytes_for_any_thread_count() {
    const STAR: &str = "dimension = 2\n[geometry]\nouter = [[0.364109, 0.0], [0.27637, 0.478687], [-0.209179, 0.362309], [-0.866273, 0.0], [-0.448842, -0.777417], [0.238054, -0.412322]]\nholes = [[[-0.024065, -0.138134], [-0.012533, -0.018486], [0.076388, -0.068323]]]\n[size]\nexpr = \"0.025 + 0.1*sqrt(x^2+y^2)\"\n";
    for case in [CASES[2], STAR, TINY_HOLE, SPIKE] {
        same_bytes(case);
    }
}

fn same_bytes(case: &str) {
    let dir = tempfile::tempdir().unwrap();
    let prob = dir.path().join("p.toml");
    std::fs::write(&prob, case).unwrap();
    let mut outs = Vec::new();
    for (k, threads) in ["1", "2", "2"].iter().enumerate() {
        let out = dir.path().join(format!("m{k}.msh"));
        let st = bin()
            .args([
                "mesh",
                prob.to_str().unwrap(),
                "-o",
                out.to_str().unwrap(),
                "--quiet",
                "--threads",
                threads,
            ])
            .status()
            .unwrap();
        assert!(st.success());
        outs.push(std::fs::read(out).unwrap());
    }
    assert_eq!(outs[0], outs[1], "{case}");
    assert_eq!(outs[1], outs[2], "{case}");
}

/// `bubblemesh mesh` on `text` exits 2 with one line starting `bubblemesh: want`, and leaves
/// no file in `dir` but the `inputs`.
fn assert_bad_input(dir: &Path, text: &str, want: &str, inputs: &[&str]) {
    std::fs::write(dir.join("p.toml"), text).unwrap();
    let o = bin()
        .current_dir(dir)
        .args(["mesh", "p.toml", "-o", "out.msh", "-o", "out.vtu"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{text}: {err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.starts_with(&format!("bubblemesh: {want}")),
        "got: {err}\nwant: {want}"
    );
    let leftovers: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| !inputs.iter().any(|i| e.file_name() == *i))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
}

#[test]
fn bad_input_exits_2_with_one_line_and_no_file() {
    let dir = tempfile::tempdir().unwrap();
    let cases: &[(&str, &str)] = &[
        ("dimension = 2\n[geometry]\nouter = [[0,0],[1,0]]\n[size]\nh = 0.1\n", "p.toml: geometry.outer: 2 vertices; a loop needs at least 3"),
        ("dimension = 2\n[geometry]\nouter = [[0,0],[1,1],[1,0],[0,1]]\n[size]\nh = 0.1\n", "p.toml: geometry.outer: self-intersecting: edge 0 crosses edge 2 (near (1, 0))"),
        ("dimension = 2\n[geometry]\nouter = [[0,0],[1,0],[1,0],[0,1]]\n[size]\nh = 0.1\n", "p.toml: geometry.outer: edge 1 (vertex 1 -> 2) has zero length at (1, 0)"),
        ("dimension = 2\n[geometry]\nouter = [[0,0],[1,0],[1,1],[0,1]]\nholes = [[[2,2],[3,2],[3,3]]]\n[size]\nh = 0.1\n", "p.toml: geometry.holes[0] lies outside geometry.outer"),
        ("dimension = 2\n[geometry]\nouter = [[0,0],[1,0],[1,1],[0,1]]\nholes = [[[0.5,0.5],[1.5,0.5],[1.5,0.7]]]\n[size]\nh = 0.1\n", "p.toml: geometry.holes[0] edge 0 crosses geometry.outer edge 1 (near (0.5, 0.5))"),
        ("dimension = 2\n[geometry]\nouter = [[0,0],[1,0],[1,1],[0,1]]\n[size]\nh = 0\n", "p.toml: size.h: 0 is not a positive finite length"),
        ("dimension = 2\n[geometry]\nouter = [[0,0],[1,0],[1,1],[0,1]]\n[size]\nh = nan\n", "p.toml: size.h: NaN is not a positive finite length"),
        ("dimension = 2\n[geometry]\nouter = [[0,0],[1,0],[1,1],[0,1]]\n[size]\nexpr = \"0.1 - x\"\n", "p.toml: size.expr: h = -0.9 at (1, 0); sizes must be positive and finite"),
        ("dimension = 2\n[geometry]\nouter = [[0,0],[1,0],[1,1],[0,1]]\ncolour = 3\n[size]\nh = 0.1\n", "p.toml:4: unknown field `colour`"),
        ("dimension = 2\n[geometry]\nouter = [[0,0],[1,0],[1,1],[0,1]]\n[size]\nh = 1e-7\n", "p.toml: size: h asks for about"),
        ("dimension = 2\n[geometry\n", "p.toml:2:"),
    ];
    for (text, want) in cases {
        assert_bad_input(dir.path(), text, want, &["p.toml"]);
    }
}

#[test]
fn more_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let sq = "outer = [[0,0],[1,0],[1,1],[0,1]]";
    let cases: Vec<(String, &str)> = vec![
        ("dimension = 2\n[geometry]\nouter = [[0,0],[1,0],[0.5,0.5],[1,1],[0,1],[0.5,0.5]]\n[size]\nh = 0.1\n".to_string(), "p.toml: geometry.outer: vertices 2 and 5 coincide at (0.5, 0.5)"),
        (format!("dimension = 2\n[geometry]\n{sq}\nholes = [[[0.1,0.1],[0.5,0.1],[0.5,0.5]], [[0.3,0.05],[0.6,0.3],[0.3,0.3]]]\n[size]\nh = 0.1\n"), "p.toml: geometry.holes[1] edge 0 crosses geometry.holes[0] edge 0"),
        ("dimension = 2\n[geometry]\nouter = [[0,0],[1,nan],[1,1],[0,1]]\n[size]\nh = 0.1\n".to_string(), "p.toml: geometry.outer: vertex 1 has a non-finite coordinate"),
        (format!("dimension = 2\n[geometry]\n{sq}\nmarkers = [1, 2]\n[size]\nh = 0.1\n"), "p.toml: geometry.markers: 2 markers for 4 edges"),
        (format!("dimension = 2\n[geometry]\n{sq}\n[size]\nh = 0.1\ngrading = -1\n"), "p.toml: size.grading = -1: must be positive"),
        (format!("dimension = 2\n[geometry]\n{sq}\n[size]\nexpr = \"0.1 + foo(x)\"\n"), "p.toml: size.expr: unknown name 'foo'"),
        // the parser's nesting, on the thread pool that runs the command (it had overflowed)
        (format!("dimension = 2\n[geometry]\n{sq}\n[size]\nexpr = \"{}0.1{}\"\n", "(".repeat(200_000), ")".repeat(200_000)), "p.toml: size.expr: expression nested too deeply (more than 256 levels of brackets, signs or powers) at character 257"),
        (format!("dimension = 2\n[geometry]\n{sq}\n[size]\nbackground = \"missing.msh\"\n"), "p.toml: missing.msh"),
        ("dimension = 2\n[geometry]\nfile = \"bad.poly\"\n[size]\nh = 0.1\n".to_string(), "p.toml: "),
        (format!("dimension = 2\n[geometry]\n{sq}\n[size]\nh = 0.1\n[packing]\niterations = -3\n"), "p.toml:7: packing.iterations: invalid value: integer `-3`"),
        (format!("dimension = 2\n[geometry]\n{sq}\n[size]\nh = \"abc\"\n"), "p.toml:5: size.h: invalid type: string \"abc\", expected f64"),
        ("dimension = 2\n[geometry]\nouter = [[0,0],[1,0],[1,1],\"x\"]\n[size]\nh = 0.1\n".to_string(), "p.toml:3: geometry.outer[3]: invalid type: string \"x\""),
        // a long bad value is shortened, not echoed whole on the one line
        (format!("dimension = 2\n[geometry]\nouter = \"{}\"\n[size]\nh = 0.1\n", "x".repeat(40_000)), "p.toml:3: geometry.outer: invalid type: string \"xxxxxxxxxxxxxxxxxxxxxxxxxxxxxx...\" (40000 characters), expected"),
    ];
    std::fs::write(
        dir.path().join("bad.poly"),
        "4 2 0 0\n1 0 0\n2 1 0\n3 1 1\n4 0 1\n4 1\n1 1 2 1\n2 2 3 1\n3 3 4\n",
    )
    .unwrap();
    for (text, want) in &cases {
        assert_bad_input(dir.path(), text, want, &["p.toml", "bad.poly"]);
    }
}

#[test]
fn poly_geometry_and_background_size() {
    let dir = tempfile::tempdir().unwrap();
    // a square with a square hole, segments in mixed directions, one hole point
    std::fs::write(
        dir.path().join("d.poly"),
        "# square with a hole\n8 2 0 1\n1 0 0 1\n2 2 0 1\n3 2 2 1\n4 0 2 1\n5 0.5 0.5 2\n6 1.5 0.5 2\n7 1.5 1.5 2\n8 0.5 1.5 2\n\
         8 1\n1 1 2 11\n2 3 2 12\n3 3 4 13\n4 4 1 14\n5 5 6 20\n6 6 7 20\n7 7 8 20\n8 8 5 20\n1\n1 1.0 1.0\n",
    )
    .unwrap();
    std::fs::write(
        dir.path().join("p.toml"),
        "dimension = 2\n[geometry]\nfile = \"d.poly\"\n[size]\nexpr = \"0.05 + 0.05*x\"\n",
    )
    .unwrap();
    let st = bin()
        .current_dir(dir.path())
        .args(["mesh", "p.toml", "-o", "m.msh", "--quiet"])
        .status()
        .unwrap();
    assert!(st.success());
    let (m, _) = bubblemesh::io::read_mesh::<2>(&dir.path().join("m.msh")).unwrap();
    assert!((m.measure() - 3.0).abs() < 1e-9, "{}", m.measure());
    let markers: HashSet<i32> = m.boundary_markers.iter().copied().collect();
    assert_eq!(markers, [11, 12, 13, 14, 20].into_iter().collect());
    // that mesh, with nodal sizes h = 0.04 + 0.02 y, as a background field for the next one
    let data = bubblemesh::io::MeshData {
        point_data: vec![bubblemesh::io::DataArray::scalar(
            "size",
            m.nodes.iter().map(|p| 0.04 + 0.02 * p[1]).collect(),
        )],
        cell_data: vec![],
    };
    bubblemesh::io::write_mesh(&dir.path().join("bg.msh"), &m, &data).unwrap();
    std::fs::write(
        dir.path().join("q.toml"),
        "dimension = 2\n[geometry]\nfile = \"d.poly\"\n[size]\nbackground = \"bg.msh\"\n",
    )
    .unwrap();
    let o = bin()
        .current_dir(dir.path())
        .args(["mesh", "q.toml", "-o", "n.vtu", "--json"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (n, _) = bubblemesh::io::read_mesh::<2>(&dir.path().join("n.vtu")).unwrap();
    assert!((n.measure() - 3.0).abs() < 1e-9);
    // the edges follow the background's sizes
    let rep =
        bubblemesh::mesh::quality::QualityReport::new(&n, Some(&|p: &[f64; 2]| 0.04 + 0.02 * p[1]));
    let sr = rep.size_ratio.unwrap();
    assert!(sr.frac_in_07_14 > 0.9, "{sr:?}");
    assert!((sr.mean - 1.0).abs() < 0.1, "{sr:?}");
}

/// Features far below h get elements of their own size, graded back to h: the worst element
/// (radius ratio q) goes from 0.03, 0.31 and 0.18 with h alone to 0.78, 0.71 and 0.42
/// (asserted: 0.7, 0.65, 0.35), while far from the features the edges keep the size h.
#[test]
fn small_features_keep_elements_well_shaped() {
    use bubblemesh::mesh::quality::element_qualities;
    for (text, want) in [(TINY_HOLE, 0.7), (SLIT, 0.65), (STEP, 0.35)] {
        let p = problem(text);
        let m = mesh(text);
        let q = element_qualities(&m)
            .iter()
            .map(|e| e.q)
            .fold(f64::INFINITY, f64::min);
        assert!(q >= want, "worst q {q} < {want}: {text}");
        // The same domain without the features' sizes is the baseline this improves on.
        let plain = PackingParams {
            features: false,
            ..p.packing.clone()
        };
        let m0 = bubblemesh::mesh_2d(p.domain2(), &p.size, &plain, |_| {})
            .unwrap()
            .mesh;
        let q0 = element_qualities(&m0)
            .iter()
            .map(|e| e.q)
            .fold(f64::INFINITY, f64::min);
        // The quality stage now mends the baseline's slivers too (one split at a time), so the
        // features' sizes must only not lose to it.
        assert!(q > q0 - 0.01, "worst q {q} against {q0} without features");
        // `packing.features = false` is that baseline.
        let off = problem(&format!("{text}[packing]\nfeatures = false\n"));
        assert!(!off.packing.features && p.packing.features);
        // Edges away from the features (x < 0.3) keep h within the packing's spread.
        let mut far = Vec::new();
        for t in m.elements() {
            for k in 0..3 {
                let (a, b) = (m.nodes[t[k] as usize], m.nodes[t[(k + 1) % 3] as usize]);
                if a[0] < 0.3 && b[0] < 0.3 {
                    far.push(((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt());
                }
            }
        }
        let mean = far.iter().sum::<f64>() / far.len() as f64;
        assert!((mean / 0.05 - 1.0).abs() < 0.15, "far edges {mean}");
    }
}

#[test]
fn a_feature_too_small_for_the_bubble_limit_is_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    // A slit 1e-9 wide and 0.8 long under h = 0.05 would need 10^9 boundary samples.
    let text = "dimension = 2\n[geometry]\nouter = [[0,0],[1,0],[1,1],[0.5,1],[0.5,0.2],[0.499999999,0.2],[0.499999999,1],[0,1]]\n[size]\nh = 0.05\n[packing]\nmax_bubbles = 100000\n";
    assert_bad_input(
        dir.path(),
        text,
        "p.toml: geometry: a feature of size",
        &["p.toml"],
    );
}

/// At a corner of 15.9 degrees the two edges' first bubbles are pinned at the same distance
/// from the tip: the worst element went from 0.17 (one of them pushed away along its edge by
/// the other, across the wedge) to 0.43; an isosceles tip triangle would give 0.48.
#[test]
fn a_sharp_corner_gets_an_isosceles_tip() {
    use bubblemesh::mesh::quality::element_qualities;
    let m = mesh(SPIKE);
    let q = element_qualities(&m)
        .iter()
        .map(|e| e.q)
        .fold(f64::INFINITY, f64::min);
    assert!(q > 0.4, "worst q {q}");
    // The tip's triangle: the corner and two boundary nodes at the same distance from it.
    let tip = m
        .elements()
        .find(|t| t.iter().any(|&v| m.nodes[v as usize] == [0.0, 0.0]))
        .unwrap();
    let d: Vec<f64> = tip
        .iter()
        .map(|&v| m.nodes[v as usize])
        .filter(|p| *p != [0.0, 0.0])
        .map(|p| (p[0] * p[0] + p[1] * p[1]).sqrt())
        .collect();
    assert!((d[0] - d[1]).abs() < 1e-9 * d[0], "{d:?}");
}
