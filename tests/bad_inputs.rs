//! The table of bad inputs (docs/bad-inputs.md): each kind of broken problem, geometry, mesh
//! file or command line is given to the binary, which must exit 2 with one line on stderr that
//! names the file, key or line, and leave no output behind. The table is made from the runs, so
//! it cannot go stale: `BUBBLEMESH_BLESS=1 cargo test --release --test bad_inputs` rewrites it.

use std::path::Path;
use std::process::Command;

const SQUARE: &str = "dimension = 2\n[geometry]\nouter = [[0, 0], [1, 0], [1, 1], [0, 1]]\n";
const CUBE: &str = "dimension = 3\n[geometry]\nbox = { min = [0, 0, 0], max = [1, 1, 1] }\n";
const H: &str = "[size]\nh = 0.2\n";

/// One bad input: what it is, its dimension, the files it needs and the command run on them
/// (in a folder of its own), and a word the message must contain (the file, key or line).
struct Case {
    what: &'static str,
    dim: &'static str,
    files: Vec<(&'static str, Vec<u8>)>,
    args: &'static [&'static str],
    names: &'static str,
}

fn case(
    what: &'static str,
    dim: &'static str,
    files: Vec<(&'static str, Vec<u8>)>,
    args: &'static [&'static str],
    names: &'static str,
) -> Case {
    Case {
        what,
        dim,
        files,
        args,
        names,
    }
}

/// A problem file `p.toml` meshed to `out.msh`.
fn problem(what: &'static str, dim: &'static str, text: String, names: &'static str) -> Case {
    case(
        what,
        dim,
        vec![("p.toml", text.into_bytes())],
        &["mesh", "p.toml", "-o", "out.msh"],
        names,
    )
}

/// A problem whose `[geometry]` reads `file`, holding `data`.
fn geometry_file(
    what: &'static str,
    dim: &'static str,
    file: &'static str,
    data: &[u8],
    names: &'static str,
) -> Case {
    let toml = format!(
        "dimension = {}\n[geometry]\nfile = \"{file}\"\n{H}",
        dim.trim_end_matches('D')
    );
    case(
        what,
        dim,
        vec![("p.toml", toml.into_bytes()), (file, data.to_vec())],
        &["mesh", "p.toml", "-o", "out.msh"],
        names,
    )
}

fn square_with(size: &str) -> String {
    format!("{SQUARE}[size]\n{size}\n")
}

fn outer(points: &str) -> String {
    format!("dimension = 2\n[geometry]\nouter = {points}\n{H}")
}

fn cases() -> Vec<Case> {
    let b = |s: &str| s.as_bytes().to_vec();
    let msh_head = "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n";
    let open_off = "OFF\n8 5 0\n0 0 0\n1 0 0\n0 1 0\n1 1 0\n0 0 1\n1 0 1\n0 1 1\n1 1 1\n\
                    4 0 2 3 1\n4 0 1 5 4\n4 2 6 7 3\n4 0 4 6 2\n4 1 3 7 5\n";
    // Two unit cubes that touch at one corner: a non-manifold vertex.
    let mut corner = String::from("OFF\n16 12 0\n");
    for o in [0.0, 1.0] {
        for z in [0.0, 1.0] {
            for y in [0.0, 1.0] {
                for x in [0.0, 1.0] {
                    corner.push_str(&format!("{} {} {}\n", x + o, y + o, z + o));
                }
            }
        }
    }
    for o in [0, 8] {
        for f in [
            [0, 2, 3, 1],
            [4, 5, 7, 6],
            [0, 1, 5, 4],
            [2, 6, 7, 3],
            [0, 4, 6, 2],
            [1, 3, 7, 5],
        ] {
            let f = f.map(|v| v + o);
            corner.push_str(&format!("4 {} {} {} {}\n", f[0], f[1], f[2], f[3]));
        }
    }
    let stl_tri =
        "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\n\
                   endloop\nendfacet\nendsolid t\n";
    vec![
        // The problem file itself.
        case("problem file missing", "-", vec![], &["mesh", "p.toml", "-o", "out.msh"], "p.toml"),
        case(
            "problem file not UTF-8",
            "-",
            vec![("p.toml", vec![0xff, 0xfe, 0x00, 0x41])],
            &["mesh", "p.toml", "-o", "out.msh"],
            "p.toml",
        ),
        problem("TOML syntax error", "2D", format!("{SQUARE}[size\nh = 1\n"), "p.toml:4"),
        problem("unknown top-level key", "2D", format!("dimensoin = 2\n{SQUARE}{H}"), "dimensoin"),
        problem("unknown key in a table", "2D", format!("{SQUARE}{H}[packing]\niteratons = 3\n"), "iteratons"),
        problem("value of the wrong type", "2D", square_with("h = \"fine\""), "size.h"),
        problem("dimension 4", "-", format!("dimension = 4\n[geometry]\nouter = [[0,0],[1,0],[0,1]]\n{H}"), "dimension"),
        problem("no [geometry]", "2D", format!("dimension = 2\n{H}"), "geometry"),
        problem("two size forms", "2D", square_with("h = 0.1\nexpr = \"0.1\""), "size"),
        problem("neighbour bounds reversed", "2D", format!("{SQUARE}{H}[packing]\nneighbors_2d = [8, 5]\n"), "neighbors_2d"),
        // 2D geometry.
        problem("self-intersecting polygon (a bow tie)", "2D", outer("[[0,0],[1,1],[1,0],[0,1]]"), "geometry.outer"),
        problem("repeated vertex", "2D", outer("[[0,0],[1,0],[1,0],[1,1],[0,1]]"), "geometry.outer"),
        problem("two vertices", "2D", outer("[[0,0],[1,0]]"), "geometry.outer"),
        problem("all vertices on a line", "2D", outer("[[0,0],[1,0],[2,0]]"), "geometry.outer"),
        problem("NaN coordinate", "2D", outer("[[0,0],[nan,0],[1,1],[0,1]]"), "geometry.outer"),
        problem("infinite coordinate", "2D", outer("[[0,0],[inf,0],[1,1],[0,1]]"), "geometry.outer"),
        problem("markers of the wrong length", "2D", format!("{SQUARE}markers = [1, 2]\n{H}"), "markers"),
        problem("hole outside the outer loop", "2D", format!("{SQUARE}holes = [[[2,2],[3,2],[3,3]]]\n{H}"), "holes"),
        problem("hole crossing the outer loop", "2D", format!("{SQUARE}holes = [[[0.5,0.5],[1.5,0.5],[1.5,0.6]]]\n{H}"), "holes"),
        geometry_file("`.poly` segment to a missing vertex", "2D", "d.poly", b"3 2 0 0\n1 0 0\n2 1 0\n3 0 1\n3 0\n1 1 2\n2 2 3\n3 3 9\n", "d.poly"),
        geometry_file("`.poly` with a bad number", "2D", "d.poly", b"3 2 0 0\n1 0 0\n2 1 x\n3 0 1\n", "d.poly"),
        // Sizes.
        problem("h = 0", "2D", square_with("h = 0"), "size.h"),
        problem("negative h", "2D", square_with("h = -0.1"), "size.h"),
        problem("h = NaN", "2D", square_with("h = nan"), "size.h"),
        problem("absurd element count (h = 1e-9)", "2D", square_with("h = 1e-9"), "size"),
        problem("expression negative in the domain", "2D", square_with("expr = \"x - 0.5\""), "size.expr"),
        problem("expression syntax error", "2D", square_with("expr = \"min(1,\""), "size.expr"),
        problem("unknown function", "2D", square_with("expr = \"foo(x) + 1\""), "size.expr"),
        problem("unknown variable", "2D", square_with("expr = \"w + 1\""), "size.expr"),
        problem("expression nested 100,000 deep", "2D", square_with(&format!("expr = \"{}x{}\"", "(".repeat(100_000), ")".repeat(100_000))), "size.expr"),
        problem("40,000-character string for the outline", "2D", format!("dimension = 2\n[geometry]\nouter = \"{}\"\n{H}", "x".repeat(40_000)), "(40000 characters)"),
        problem("background file missing", "2D", square_with("background = \"bg.msh\""), "bg.msh"),
        // 3D geometry.
        problem("flat box", "3D", format!("dimension = 3\n[geometry]\nbox = {{ min = [0, 0, 0], max = [1, 1, 0] }}\n{H}"), "geometry.box"),
        problem("extrusion of height 0", "3D", format!("dimension = 3\n[geometry]\nextrude = {{ outer = [[0,0],[1,0],[0,1]], height = 0 }}\n{H}"), "height"),
        problem("self-intersecting extrusion", "3D", format!("dimension = 3\n[geometry]\nextrude = {{ outer = [[0,0],[1,1],[1,0],[0,1]], height = 1 }}\n{H}"), "geometry.extrude.outer"),
        problem("2D form in a 3D problem", "3D", format!("dimension = 3\n[geometry]\nouter = [[0,0],[1,0],[0,1]]\n{H}"), "geometry.outer"),
        problem("absurd element count in 3D", "3D", format!("{CUBE}[size]\nh = 1e-9\n"), "size"),
        geometry_file("open surface (OFF)", "3D", "s.off", open_off.as_bytes(), "s.off"),
        geometry_file("two cubes touching at a corner", "3D", "s.off", corner.as_bytes(), "s.off"),
        geometry_file("OFF face naming a missing vertex", "3D", "s.off", b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n", "s.off"),
        geometry_file("single-triangle STL", "3D", "s.stl", stl_tri.as_bytes(), "s.stl"),
        geometry_file("STL neither binary nor text", "3D", "s.stl", &[0xffu8; 90], "s.stl"),
        geometry_file("STL vertex with a bad number", "3D", "s.stl", b"solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 zero\n", "s.stl"),
        geometry_file("`.poly` with volume holes", "3D", "s.poly", b"4 3 0 0\n1 0 0 0\n2 1 0 0\n3 0 1 0\n4 0 0 1\n4 0\n1\n3 1 3 2\n1\n3 1 2 4\n1\n3 1 4 3\n1\n3 2 3 4\n1\n1 0.1 0.1 0.1\n", "s.poly"),
        // Mesh files read by `quality`, `solve` and `delaunay`.
        case("`.msh` line with too few numbers", "2D", vec![("m.msh", b(&format!("{msh_head}$Nodes\n1 3 1 3\n2 1 0 3\n1\n2\n3\n0 0 0\n1 0\n")))], &["quality", "m.msh"], "m.msh"),
        case("`.msh` binary, truncated", "2D", vec![("m.msh", b("$MeshFormat\n4.1 1 8\n\u{1}\0\0\0\n$EndMeshFormat\n$Nodes\n\u{1}\0\0\0\0\0\0\0"))], &["quality", "m.msh"], "m.msh"),
        case("`.msh` without $MeshFormat", "2D", vec![("m.msh", b("$Nodes\n0\n$EndNodes\n"))], &["quality", "m.msh"], "m.msh"),
        case("`.vtu` that is not XML", "2D", vec![("m.vtu", b("<VTKFile type=\"UnstructuredGrid\"><Piece"))], &["quality", "m.vtu"], "m.vtu"),
        case("`.mesh` of dimension 5", "2D", vec![("m.mesh", b("MeshVersionFormatted 2\nDimension 5\n"))], &["quality", "m.mesh"], "m.mesh"),
        case("mesh of an unknown format", "-", vec![("m.xyz", b("1 2 3\n"))], &["quality", "m.xyz"], "m.xyz"),
        case("`.node` with a bad header", "2D", vec![("p.node", b("three 2 0 0\n"))], &["delaunay", "p.node", "-o", "out.msh"], "p.node"),
        case("`.node` with a NaN point", "2D", vec![("p.node", b("3 2 0 0\n1 0 0\n2 nan 0\n3 0 1\n"))], &["delaunay", "p.node", "-o", "out.msh"], "p.node"),
        case("`.node` of coincident points", "3D", vec![("p.node", b("4 3 0 0\n1 0 0 0\n2 0 0 0\n3 0 0 0\n4 0 0 0\n"))], &["delaunay", "p.node", "-o", "out.msh"], "p.node"),
        // Outputs and the command line.
        case("output of an unknown format", "2D", vec![("p.toml", b(&format!("{SQUARE}{H}")))], &["mesh", "p.toml", "-o", "out.xyz"], "out.xyz"),
        case("output into a missing folder", "2D", vec![("p.toml", b(&format!("{SQUARE}{H}")))], &["mesh", "p.toml", "-o", "no/such/out.msh"], "no/such/out.msh"),
        case("output through a file", "3D", vec![("p.toml", b(&format!("{CUBE}[size]\nh = 0.5\n"))), ("f", b("x"))], &["mesh", "p.toml", "-o", "f/out.msh"], "f/out.msh"),
        case("`--max-elements` not a number", "2D", vec![("p.toml", b(&format!("{SQUARE}{H}")))], &["mesh", "p.toml", "-o", "out.msh", "--max-elements", "abc"], "--max-elements"),
        case("unknown option", "-", vec![], &["mesh", "p.toml", "--fast"], "--fast"),
        case("unknown command", "-", vec![], &["smash", "p.toml"], "smash"),
        case("unknown demo", "-", vec![], &["demo", "lshape9d"], "lshape9d"),
    ]
}

/// A table cell: `|` and newlines escaped.
fn cell(s: &str) -> String {
    s.replace('|', "\\|").replace('\n', " ")
}

/// A code span that may hold backticks.
fn code(s: &str) -> String {
    match s.contains('`') {
        true => format!("`` {} ``", cell(s)),
        false => format!("`{}`", cell(s)),
    }
}

fn table(rows: &[(String, String, String, i32, String)]) -> String {
    let mut t = String::from(
        "# Bad inputs and what the user sees\n\n\
         Each row is a run of the binary in a folder holding only the row's input files; every\n\
         one exits 2 with the single line shown on stderr and leaves no output file. Made by\n\
         `tests/bad_inputs.rs`, which fails when this page and the runs differ; regenerate it with\n\
         `BUBBLEMESH_BLESS=1 cargo test --release --test bad_inputs`.\n\n\
         | # | input | dim | command | exit | the line on stderr |\n|---|---|---|---|---|---|\n",
    );
    for (k, (what, dim, cmd, status, line)) in rows.iter().enumerate() {
        t.push_str(&format!(
            "| {} | {} | {dim} | {} | {status} | {} |\n",
            k + 1,
            cell(what),
            code(cmd),
            code(line)
        ));
    }
    t
}

fn names_in(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn every_bad_input_exits_2_with_one_line_and_the_table_is_current() {
    let root = tempfile::tempdir().unwrap();
    let cases = cases();
    assert!(cases.len() >= 30);
    let mut rows = Vec::new();
    let mut failures = Vec::new();
    for (k, c) in cases.iter().enumerate() {
        let dir = root.path().join(format!("case{k}"));
        std::fs::create_dir(&dir).unwrap();
        for (name, data) in &c.files {
            std::fs::write(dir.join(name), data).unwrap();
        }
        let before = names_in(&dir);
        let o = Command::new(env!("CARGO_BIN_EXE_bubblemesh"))
            .current_dir(&dir)
            .args(c.args)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr).into_owned();
        let line = err.strip_suffix('\n').unwrap_or(&err).to_string();
        let code = o.status.code().unwrap_or(-1);
        let mut wrong = Vec::new();
        if code != 2 {
            wrong.push(format!("exit {code}"));
        }
        if line.is_empty() || line.contains('\n') || !err.ends_with('\n') {
            wrong.push("not one line".to_string());
        }
        if !line.starts_with("bubblemesh: ") {
            wrong.push("no 'bubblemesh: ' prefix".to_string());
        }
        if !line.contains(c.names) {
            wrong.push(format!("does not name '{}'", c.names));
        }
        if names_in(&dir) != before {
            wrong.push(format!("left {:?}", names_in(&dir)));
        }
        if !wrong.is_empty() {
            failures.push(format!("{}: {}: {err:?}", c.what, wrong.join(", ")));
        }
        let cmd = format!("bubblemesh {}", c.args.join(" "));
        rows.push((c.what.to_string(), c.dim.to_string(), cmd, code, line));
    }
    let doc = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/bad-inputs.md");
    let want = table(&rows);
    if std::env::var_os("BUBBLEMESH_BLESS").is_some() {
        std::fs::write(&doc, &want).unwrap();
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    let have = std::fs::read_to_string(&doc).unwrap_or_default();
    assert!(
        have == want,
        "docs/bad-inputs.md is not what the runs give; regenerate it with \
         BUBBLEMESH_BLESS=1 cargo test --release --test bad_inputs"
    );
}
