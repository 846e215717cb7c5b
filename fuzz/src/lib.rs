//! The bodies of the fuzz targets, shared by `cargo fuzz` (fuzz/fuzz_targets) and by the plain
//! replay of the committed corpus (tests/fuzz_corpus.rs), so that the two cannot drift: each
//! target feeds its bytes to the entry point a user reaches, and panics when an input gets
//! anything but a result or a clean input error (an inverted or non-conforming mesh included).

use std::cell::RefCell;
use std::path::{Path, PathBuf};

use bubblemesh::app::{delaunay_of_file, mesh_problem_any, quality_of_file, AnyOutput};
use bubblemesh::geometry::predicates::{orient2d, orient3d};
use bubblemesh::io::AnyMesh;
use bubblemesh::size::expr::Expr;
use bubblemesh::{Mesh, Problem};

/// Every target, by the name of its folder in fuzz/corpus and its binary in fuzz/fuzz_targets.
pub const TARGETS: &[&str] = &[
    "problem_toml",
    "size_expr",
    "poly2",
    "poly3",
    "node",
    "off",
    "stl_ascii",
    "stl_binary",
    "msh",
    "vtu",
    "medit",
    "mesh2d",
    "mesh3d",
];

/// Elements a generated mesher input may ask for: enough for real packings, few enough that an
/// input runs in a fraction of a second.
const MAX_ELEMENTS: f64 = 20_000.0;

/// Runs target `name` on one input. Panics on a failure: a panic inside, an error that is not
/// the user's (exit 1), an error of more than one line, or a mesh that breaks an invariant.
pub fn run(name: &str, data: &[u8]) {
    match name {
        "problem_toml" => problem_toml(data),
        "size_expr" => size_expr(data),
        "poly2" => geometry_file(2, "poly", data),
        "poly3" => geometry_file(3, "poly", data),
        "off" => geometry_file(3, "off", data),
        "stl_ascii" => geometry_file(3, "stl", data),
        "stl_binary" => geometry_file(3, "stl", &binary_stl(data)),
        "node" => node(data),
        "msh" => mesh_file("msh", data),
        "vtu" => mesh_file("vtu", data),
        "medit" => mesh_file("mesh", data),
        "mesh2d" => mesher(data, false),
        "mesh3d" => mesher(data, true),
        _ => panic!("no fuzz target {name}"),
    }
}

thread_local! {
    /// A folder of this thread's own for the files a target writes: the readers take paths.
    static SCRATCH: RefCell<Option<Scratch>> = const { RefCell::new(None) };
}

struct Scratch(PathBuf);

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Writes `data` to `NAME` in this thread's scratch folder and returns its path.
fn scratch_file(name: &str, data: &[u8]) -> PathBuf {
    SCRATCH.with(|s| {
        let mut s = s.borrow_mut();
        let dir = &s
            .get_or_insert_with(|| {
                static NEXT: std::sync::atomic::AtomicUsize =
                    std::sync::atomic::AtomicUsize::new(0);
                let k = NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                let dir = std::env::temp_dir()
                    .join(format!("bubblemesh-fuzz-{}-{k}", std::process::id()));
                std::fs::create_dir_all(&dir).expect("a scratch folder");
                Scratch(dir)
            })
            .0;
        let path = dir.join(name);
        std::fs::write(&path, data).expect("a scratch file");
        path
    })
}

/// A result is a pass when it is Ok or a one-line input error (exit code 2).
fn clean<T>(what: &str, r: bubblemesh::Result<T>) -> Option<T> {
    match r {
        Ok(v) => Some(v),
        Err(e) => {
            let msg = e.to_string();
            assert!(e.is_input(), "{what}: not an input error (exit 1): {msg}");
            assert!(
                !msg.trim().is_empty() && !msg.contains('\n'),
                "{what}: the message is not one line: {msg:?}"
            );
            None
        }
    }
}

fn problem_toml(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    // Relative files (geometry.file, size.background) are looked up beside the problem, in
    // the scratch folder, where they do not exist.
    let path = scratch_file("problem.toml", b"");
    let _ = clean(
        "problem",
        Problem::parse_limited(text, &path, Some(MAX_ELEMENTS)),
    );
}

fn size_expr(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(e) = Expr::parse(text) else {
        return;
    };
    let _ = (e.source(), e.constant(), e.uses('x'), e.uses('z'));
    for p in [
        [0.0, 0.0, 0.0],
        [0.5, -1.0, 2.0],
        [1e300, -1e-300, f64::NAN],
    ] {
        let _ = e.eval(p);
        let _ = e.eval_at(&p[..2]);
    }
    // As a size field, through the problem's checks (the sign, the element estimate).
    let toml = format!(
        "dimension = 2\n[geometry]\nouter = [[0,0],[1,0],[1,1],[0,1]]\n[size]\nexpr = {}\n",
        toml_string(text)
    );
    let path = scratch_file("expr.toml", b"");
    let _ = clean(
        "size expression",
        Problem::parse_limited(&toml, &path, Some(MAX_ELEMENTS)),
    );
}

/// `s` as a TOML basic string.
fn toml_string(s: &str) -> String {
    let mut out = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if (c as u32) < 0x20 || c as u32 == 0x7f => {
                out.push_str(&format!("\\u{:04x}", c as u32))
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// A domain file read through a problem's `geometry.file`: the reader and then the
/// validation of the domain it describes.
fn geometry_file(dim: usize, ext: &str, data: &[u8]) {
    let file = scratch_file(&format!("domain.{ext}"), data);
    let toml =
        format!("dimension = {dim}\n[geometry]\nfile = \"domain.{ext}\"\n[size]\nh = 1e30\n");
    let path = file.with_file_name("geometry.toml");
    let _ = clean(
        ext,
        Problem::parse_limited(&toml, &path, Some(MAX_ELEMENTS)),
    );
}

/// The bytes as the triangles of a binary STL: an 80-byte header and the count that makes the
/// file's length right, so that every input takes the binary reader.
fn binary_stl(data: &[u8]) -> Vec<u8> {
    let n = data.len() / 50;
    let mut out = vec![0u8; 80];
    out.extend_from_slice(&(n as u32).to_le_bytes());
    out.extend_from_slice(&data[..50 * n]);
    out
}

/// The `delaunay` command on a `.node` file, checked for positive elements.
fn node(data: &[u8]) {
    let file = scratch_file("points.node", data);
    let Some((mesh, _)) = clean("node", delaunay_of_file(&file)) else {
        return;
    };
    match &mesh {
        AnyMesh::Two(m) => positive_2d(m),
        AnyMesh::Three(m) => positive_3d(m),
    }
}

/// The `quality` command on a mesh file, then the same file as a background size field.
fn mesh_file(ext: &str, data: &[u8]) {
    let file = scratch_file(&format!("mesh.{ext}"), data);
    let Some(report) = clean(ext, quality_of_file(&file, Some("0.1 + x*y"))) else {
        return;
    };
    let _ = serde_json::to_string(&report).expect("a quality report in JSON");
    let dim = match bubblemesh::io::read_mesh_any(&file).expect("read twice").0 {
        AnyMesh::Two(_) => 2,
        AnyMesh::Three(_) => 3,
    };
    let geometry = match dim {
        2 => "outer = [[0,0],[1,0],[1,1],[0,1]]",
        _ => "box = { min = [0,0,0], max = [1,1,1] }",
    };
    let toml =
        format!("dimension = {dim}\n[geometry]\n{geometry}\n[size]\nbackground = \"mesh.{ext}\"\n");
    let _ = clean(
        "background",
        Problem::parse_limited(&toml, &file.with_file_name("bg.toml"), Some(MAX_ELEMENTS)),
    );
}

/// Reads bytes as small numbers, 0 past the end.
struct Bytes<'a>(&'a [u8], usize);

impl Bytes<'_> {
    fn next(&mut self) -> u8 {
        let b = self.0.get(self.1).copied().unwrap_or(0);
        self.1 += 1;
        b
    }

    /// A coordinate on a grid of 1/32 in [0, 1]: coarse, so that collinear and repeated
    /// vertices are common.
    fn coord(&mut self) -> f64 {
        (self.next() % 33) as f64 / 32.0
    }

    fn polygon(&mut self, min: usize, spread: usize) -> Vec<[f64; 2]> {
        let n = min + self.next() as usize % spread;
        (0..n).map(|_| [self.coord(), self.coord()]).collect()
    }
}

fn point_list(p: &[[f64; 2]]) -> String {
    let v: Vec<String> = p.iter().map(|q| format!("[{}, {}]", q[0], q[1])).collect();
    format!("[{}]", v.join(", "))
}

/// The problem file a mesher input stands for: a random polygon (and maybe a hole) on a coarse
/// grid, extruded in 3D, with a uniform or a graded size bounded below.
pub fn mesher_problem(data: &[u8], three: bool) -> String {
    let mut b = Bytes(data, 0);
    let flags = b.next();
    let outer = b.polygon(3, 10);
    let hole = (flags & 1 == 1).then(|| b.polygon(3, 4));
    let (h_min, h_span) = if three { (0.12, 0.3) } else { (0.03, 0.3) };
    let h = h_min + h_span * b.next() as f64 / 255.0;
    let size = match (flags >> 1) % 3 {
        0 => format!("h = {h}"),
        1 => format!(
            "expr = \"{h} + {} * sqrt((x - {})^2 + (y - {})^2)\"",
            b.next() as f64 / 128.0,
            b.coord(),
            b.coord()
        ),
        _ => format!("expr = \"{h} * (1 + {} * x * y)\"", b.next() as f64 / 64.0),
    };
    let seed = b.next();
    let mut geometry = String::new();
    if three {
        let height = 0.1 + b.next() as f64 / 255.0;
        geometry.push_str(&format!(
            "extrude = {{ outer = {}, height = {height}",
            point_list(&outer)
        ));
        if let Some(hole) = &hole {
            geometry.push_str(&format!(", holes = [{}]", point_list(hole)));
        }
        geometry.push_str(" }\n");
    } else {
        geometry.push_str(&format!("outer = {}\n", point_list(&outer)));
        if let Some(hole) = &hole {
            geometry.push_str(&format!("holes = [{}]\n", point_list(hole)));
        }
    }
    format!(
        "dimension = {}\n[geometry]\n{geometry}[size]\n{size}\n[packing]\nseed = {seed}\n",
        if three { 3 } else { 2 }
    )
}

/// The mesher on a generated problem: an error must be a clean input error, a mesh must keep
/// every invariant.
fn mesher(data: &[u8], three: bool) {
    let toml = mesher_problem(data, three);
    let path = scratch_file("mesher.toml", toml.as_bytes());
    let Some(problem) = clean(
        &toml,
        Problem::parse_limited(&toml, &path, Some(MAX_ELEMENTS)),
    ) else {
        return;
    };
    let Some(out) = clean(&toml, mesh_problem_any(&problem, |_| {})) else {
        return;
    };
    match out {
        AnyOutput::Two(out) => check_2d(&problem, &out.mesh, &toml),
        AnyOutput::Three(out) => check_3d(&problem, &out.mesh, &toml),
    }
}

fn positive_2d(m: &Mesh<2>) {
    for t in m.elements.chunks_exact(3) {
        let [a, b, c] = [t[0], t[1], t[2]].map(|v| m.nodes[v as usize]);
        assert!(
            orient2d(a, b, c) > 0.0,
            "triangle {t:?} is not counter-clockwise"
        );
    }
}

fn positive_3d(m: &Mesh<3>) {
    for t in m.elements.chunks_exact(4) {
        let [a, b, c, d] = [t[0], t[1], t[2], t[3]].map(|v| m.nodes[v as usize]);
        // The right-hand rule's positive volume is robust's negative orient3d.
        assert!(orient3d(a, b, c, d) < 0.0, "tet {t:?} is not positive");
    }
}

/// A 2D mesh of the problem's domain: the mesh's own invariants (orientation, conformity,
/// boundary), the domain's area, no node outside.
fn check_2d(problem: &Problem, m: &Mesh<2>, toml: &str) {
    if let Err(e) = m.sanity_check() {
        panic!("{e}\n{toml}");
    }
    let d = problem.domain2();
    let (area, want) = (m.measure(), d.area());
    assert!(
        (area - want).abs() <= 1e-9 * want,
        "area {area} against the domain's {want}\n{toml}"
    );
    for (i, p) in m.nodes.iter().enumerate() {
        assert!(
            d.contains(*p) || d.boundary_distance(*p, 1.0) < 1e-9,
            "node {i} {p:?} is outside\n{toml}"
        );
    }
}

/// A 3D mesh of the problem's domain: positive tets filling its volume, no node outside, the
/// boundary triangles the tets' free faces, each marker's facets covered by its triangles.
fn check_3d(problem: &Problem, m: &Mesh<3>, toml: &str) {
    positive_3d(m);
    let d = problem.domain3().expect("a 3D domain");
    let (vol, want) = (m.measure(), d.volume());
    assert!(
        (vol - want).abs() <= 1e-9 * want,
        "volume {vol} against the domain's {want}\n{toml}"
    );
    for (i, p) in m.nodes.iter().enumerate() {
        assert!(
            d.contains(*p) || d.boundary_distance(*p, 1.0) < 1e-9,
            "node {i} {p:?} is outside\n{toml}"
        );
    }
    // Each boundary triangle is a face of a tet, facing away from it; no face is in three
    // tets; and the faces in one tet only are as many as the boundary triangles.
    let opposite = bubblemesh::mesh::topology::boundary_opposite_vertices(m);
    for (b, o) in opposite.iter().enumerate() {
        let t = &m.boundary[3 * b..3 * b + 3];
        let Some(o) = *o else {
            panic!("boundary triangle {b} {t:?} is in no tet\n{toml}");
        };
        let [a, b2, c, o] = [t[0], t[1], t[2], o].map(|v| m.nodes[v as usize]);
        assert!(
            orient3d(a, b2, c, o) > 0.0,
            "boundary triangle {b} faces inward\n{toml}"
        );
    }
    let mut count = std::collections::HashMap::<[u32; 3], u8>::new();
    for e in m.elements.chunks_exact(4) {
        for skip in 0..4 {
            let mut f = [0u32; 3];
            let mut n = 0;
            for (i, &v) in e.iter().enumerate() {
                if i != skip {
                    f[n] = v;
                    n += 1;
                }
            }
            f.sort_unstable();
            *count.entry(f).or_default() += 1;
        }
    }
    assert!(
        count.values().all(|&c| c <= 2),
        "a face in three tets\n{toml}"
    );
    let free = count.values().filter(|&&c| c == 1).count();
    assert_eq!(
        free,
        m.n_boundary(),
        "free faces and boundary triangles differ\n{toml}"
    );
    let mut by_marker = std::collections::BTreeMap::<i32, f64>::new();
    for (f, facet) in d.facets.iter().enumerate() {
        *by_marker.entry(facet.marker).or_default() += d.facet_area(f);
    }
    for (b, mk) in m.boundary_markers.iter().enumerate() {
        let t: [[f64; 3]; 3] = std::array::from_fn(|i| m.nodes[m.boundary[3 * b + i] as usize]);
        let u = [0, 1, 2].map(|k| t[1][k] - t[0][k]);
        let v = [0, 1, 2].map(|k| t[2][k] - t[0][k]);
        let n = [
            u[1] * v[2] - u[2] * v[1],
            u[2] * v[0] - u[0] * v[2],
            u[0] * v[1] - u[1] * v[0],
        ];
        let a = 0.5 * (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        *by_marker.entry(*mk).or_default() -= a;
    }
    let total: f64 = (0..d.facets.len()).map(|f| d.facet_area(f)).sum();
    for (mk, left) in by_marker {
        assert!(
            left.abs() <= 1e-9 * total,
            "marker {mk}: the facets and their triangles differ in area by {left}\n{toml}"
        );
    }
}

/// The committed corpus of target `name`, in file-name order.
pub fn corpus(root: &Path, name: &str) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = match std::fs::read_dir(root.join(name)) {
        Ok(d) => d.filter_map(|e| e.ok().map(|e| e.path())).collect(),
        Err(_) => Vec::new(),
    };
    files.sort();
    files
}
