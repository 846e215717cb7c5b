//! Mesh formats on bad input: malformed files reported by file and line, damaged files that
//! never panic, and atomic writes that leave nothing behind on error.

mod io_support;

use std::path::Path;

use bubblemesh::app::{write_mesh, write_mesh_with};
use bubblemesh::io::{
    read_mesh_any, read_node, read_poly, write_atomic, MeshData, MshVersion, WriteOptions,
};
use io_support::{data_for, grid2, grid3};

fn err_of(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    let e = if name.ends_with(".poly") {
        read_poly(&p).map(|_| ()).unwrap_err()
    } else if name.ends_with(".node") && !dir.join(name).with_extension("ele").exists() {
        read_node(&p).map(|_| ()).unwrap_err()
    } else {
        read_mesh_any(&p).map(|_| ()).unwrap_err()
    };
    assert!(e.is_input(), "{e}");
    let s = e.to_string();
    // Messages start with the path as given; compare what follows the directory.
    s.strip_prefix(&format!("{}/", dir.display()))
        .unwrap_or(&s)
        .to_string()
}

#[test]
fn malformed_files_name_file_and_line() {
    let d = tempfile::tempdir().unwrap();
    let d = d.path();
    let head = "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n";
    let bin_head = "$MeshFormat\n4.1 1 8\n\u{1}\0\0\0\n$EndMeshFormat\n";
    let cases: Vec<(&str, String, &str)> = vec![
        (
            "short.msh",
            format!("{head}$Nodes\n1 3 1 3\n2 1 0 3\n1\n2\n3\n0 0 0\n1 0\n"),
            "short.msh:11: expected 3 numbers, found 2",
        ),
        (
            "count.msh",
            format!("{head}$Nodes\n1 3 1 3\n"),
            "count.msh: unexpected end of file, expected a node block header",
        ),
        (
            "bin.msh",
            "$MeshFormat\n4.1 1 8\n$EndMeshFormat\n".into(),
            "bin.msh: byte 20: expected the integer 1 in 4 bytes after the version line (a big-endian or damaged binary file)",
        ),
        (
            "trunc.msh",
            format!("{bin_head}$Nodes\n\u{1}\0\0\0\0\0\0\0"),
            "trunc.msh: byte 55: unexpected end of file inside binary data",
        ),
        (
            "huge.msh",
            format!("{bin_head}$Nodes\n\u{7f}{}", "\0".repeat(31)),
            "huge.msh: byte 79: 127 node blocks announced, the rest of the file holds at most 0",
        ),
        (
            "ver.msh",
            "$MeshFormat\n3.0 0 8\n$EndMeshFormat\n".into(),
            "ver.msh:2: MSH version 3.0 is not supported; write 4.1 or 2.2 ASCII",
        ),
        (
            "undef.msh",
            format!(
                "{head}$Nodes\n1 3 1 3\n2 1 0 3\n1\n2\n3\n0 0 0\n1 0 0\n0 1 0\n$EndNodes\n\
                 $Elements\n1 1 1 1\n2 1 2 1\n1 1 2 9\n$EndElements\n"
            ),
            "undef.msh:17: element refers to undefined node 9",
        ),
        (
            "word.msh",
            "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n1\n1 0 zero 0\n$EndNodes\n".into(),
            "word.msh:6: 'zero' is not a valid number",
        ),
        (
            "noend.msh",
            format!("{head}$Nodes\n0 0 0 0\n$Elements\n"),
            "noend.msh:6: expected $EndNodes, found '$Elements'",
        ),
        ("garbage.msh", "hello\n".into(), "garbage.msh:1: expected a section like $Nodes, found 'hello'"),
        ("bad.node", "3 2 0 0\n1 0 0\n2 1\n".into(), "bad.node:3: expected 3 numbers, found 2"),
        ("dim.node", "3 4 0 0\n".into(), "dim.node:1: dimension 4: expected 2 or 3"),
        ("order.node", "2 2 0 0\n1 0 0\n3 1 1\n".into(), "order.node:3: vertex numbered 3, expected 2"),
        (
            "seg.poly",
            "3 2 0 0\n1 0 0\n2 1 0\n3 0 1\n2 0\n1 1 2\n2 2 4\n".into(),
            "seg.poly:7: vertex 4 does not exist (vertices are 1..=3)",
        ),
        (
            "bin.vtu",
            "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\">\n<UnstructuredGrid>\n\
             <Piece NumberOfPoints=\"1\" NumberOfCells=\"0\">\n<Points>\n\
             <DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"binary\">AAAA</DataArray>\n"
                .into(),
            "bin.vtu:6: DataArray \"\": binary data ends inside its header",
        ),
        (
            "nan.vtu",
            "<VTKFile type=\"UnstructuredGrid\"><UnstructuredGrid>\n<Piece NumberOfPoints=\"1\" NumberOfCells=\"0\">\n<Points>\n\
             <DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n0 0\nx\n</DataArray>\n"
                .into(),
            "nan.vtu:6: 'x' is not a number in DataArray \"\"",
        ),
        (
            "pts.vtu",
            "<VTKFile type=\"UnstructuredGrid\"><UnstructuredGrid>\n<Piece NumberOfPoints=\"2\" NumberOfCells=\"0\">\n<Points>\n\
             <DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">0 0 0</DataArray></Points></Piece></UnstructuredGrid></VTKFile>\n"
                .into(),
            "pts.vtu:4: <Points> has 3 values of 3 components, expected 2 points of 3",
        ),
        (
            "kw.mesh",
            "MeshVersionFormatted 2\nDimension 2\nCorners 1\n1\nPyramids\n0\n".into(),
            "kw.mesh:5: unsupported keyword 'Pyramids' (expected Vertices, Edges, Triangles, Tetrahedra or End)",
        ),
        (
            "huge.node",
            "99999999999999 2 0 0\n1 0 0\n".into(),
            "huge.node: unexpected end of file, expected a vertex",
        ),
        (
            "comp.msh",
            format!("{head}$NodeData\n1\n\"s\"\n0\n3\n0\n1000000000000\n0\n$EndNodeData\n"),
            "comp.msh:11: $NodeData with 1000000000000 components per item (at most 64)",
        ),
        ("x.stl", "solid\n".into(), "x.stl: cannot read this mesh format ('.stl'); use .msh, .vtu, .mesh or .node"),
    ];
    for (name, text, want) in cases {
        assert_eq!(err_of(d, name, &text), want, "{name}");
    }
}

/// Found by fuzzing: a message that quotes a damaged file (an attribute running over lines,
/// a line holding control characters, a binary header of garbage) is still one printable line.
#[test]
fn quoted_garbage_stays_one_line() {
    let d = tempfile::tempdir().unwrap();
    let d = d.path();
    let long = "x".repeat(5000);
    let cases: Vec<(&str, String, &str)> = vec![
        (
            "attr.vtu",
            "<VTKFile type=\"UnstructuredGrid\">\n<Piece a=b\nc\u{1b}[31m>".into(),
            "attr.vtu:2: unquoted attribute a in <Piece>",
        ),
        (
            "cr.msh",
            "$MeshFormat\n4.1 0 8\n$EndMeshFormat\nbad\rline\u{7}\n".into(),
            "cr.msh:4: expected a section like $Nodes, found 'bad\\rline\\u{7}'",
        ),
        (
            "long.msh",
            format!("$MeshFormat\n4.1 0 8\n$EndMeshFormat\n{long}\n"),
            "long.msh:4: expected a section like $Nodes, found 'xxxxx",
        ),
    ];
    for (name, text, want) in cases {
        let got = err_of(d, name, &text);
        assert!(got.starts_with(want), "{name}: {got}");
        assert!(!got.chars().any(|c| c.is_control()), "{name}: {got:?}");
        assert!(
            got.chars().count() < 300,
            "{name}: {} characters",
            got.len()
        );
    }
}

#[test]
fn ele_errors_name_the_ele_file() {
    let d = tempfile::tempdir().unwrap();
    std::fs::write(d.path().join("m.node"), "3 2 0 0\n0 0 0\n1 1 0\n2 0 1\n").unwrap();
    std::fs::write(d.path().join("m.ele"), "1 3 0\n0 0 1 3\n").unwrap();
    let e = read_mesh_any(&d.path().join("m.node"))
        .unwrap_err()
        .to_string();
    assert!(
        e.ends_with("m.ele:2: vertex 3 does not exist (vertices are 0..=2)"),
        "{e}"
    );
}

#[test]
fn atomic_write_leaves_nothing_on_error() {
    let d = tempfile::tempdir().unwrap();
    let p = d.path().join("out.msh");
    let r = write_atomic(&p, |w| {
        w.write_all(b"partial")?;
        Err(std::io::Error::other("disk full"))
    });
    assert!(r.is_err());
    assert_eq!(
        std::fs::read_dir(d.path()).unwrap().count(),
        0,
        "no file, no temporary"
    );
    // An existing file survives a failed rewrite untouched.
    std::fs::write(&p, "old").unwrap();
    let _ = write_atomic(&p, |_| Err(std::io::Error::other("no")));
    assert_eq!(std::fs::read_to_string(&p).unwrap(), "old");
    assert_eq!(std::fs::read_dir(d.path()).unwrap().count(), 1);
    // A missing directory is an I/O error naming the file, not a panic.
    let e = write_mesh(
        &d.path().join("no/such/x.vtu"),
        &grid2(1, 1, 1.0, 1.0, 0.0),
        &MeshData::none(),
    );
    assert!(e.unwrap_err().to_string().contains("x.vtu"));
    let e = write_mesh(
        &d.path().join("x.obj"),
        &grid2(1, 1, 1.0, 1.0, 0.0),
        &MeshData::none(),
    );
    assert!(e
        .unwrap_err()
        .to_string()
        .ends_with("x.obj: unknown mesh format ('.obj'); use .msh, .vtu, .mesh, .node or .svg"));
    // io alone writes the mesh formats; the picture is the application's
    let e = bubblemesh::io::write_mesh(
        &d.path().join("x.svg"),
        &grid2(1, 1, 1.0, 1.0, 0.0),
        &MeshData::none(),
    );
    assert!(e
        .unwrap_err()
        .to_string()
        .ends_with("x.svg: unknown mesh format ('.svg'); use .msh, .vtu, .mesh or .node"));
}

/// Truncations and byte flips of valid files: the readers answer with an error or a mesh,
/// never a panic.
#[test]
fn damaged_files_never_panic() {
    let d = tempfile::tempdir().unwrap();
    let m2 = grid2(3, 2, 1.0, 1.0, 0.2);
    let m3 = grid3(2, 1.0, 0.2);
    let mut rng = io_support::Lcg(3);
    let mut files = Vec::new();
    for name in ["a.msh", "a.vtu", "a.mesh", "a.node"] {
        let p = d.path().join(format!("2{name}"));
        write_mesh(&p, &m2, &data_for(&m2)).unwrap();
        files.push(p);
        let p = d.path().join(format!("3{name}"));
        write_mesh(&p, &m3, &data_for(&m3)).unwrap();
        files.push(p);
    }
    let v22 = d.path().join("22.msh");
    write_mesh_with(
        &v22,
        &m2,
        &data_for(&m2),
        WriteOptions {
            msh_version: MshVersion::V22,
        },
    )
    .unwrap();
    files.push(v22);
    for p in files {
        let good = std::fs::read(&p).unwrap();
        let ext = p.extension().unwrap().to_string_lossy().to_string();
        let bad = d.path().join(format!("bad.{ext}"));
        if ext == "node" {
            // The .ele beside it stays intact; the .node is damaged.
            std::fs::copy(p.with_extension("ele"), bad.with_extension("ele")).unwrap();
        }
        for trial in 0..60 {
            let mut b = good.clone();
            if trial % 2 == 0 {
                b.truncate((rng.next() * b.len() as f64) as usize);
            } else {
                for _ in 0..3 {
                    let i = (rng.next() * b.len() as f64) as usize;
                    b[i] = b"0123456789 -.e\n$<>\"x"[(rng.next() * 20.0) as usize];
                }
            }
            std::fs::write(&bad, &b).unwrap();
            let _ = read_mesh_any(&bad);
            if ext == "node" {
                let _ = read_node(&bad);
            }
        }
    }
}
