//! Mesh formats: round trips through every writer and reader, meshio and gmsh reading what we
//! write, malformed files reported by file and line, and atomic writes.

mod io_support;

use std::path::{Path, PathBuf};

use bubblemesh::io::{
    read_mesh, read_mesh_any, read_node, read_poly, write_atomic, write_mesh, write_mesh_with,
    AnyMesh, DataArray, MeshData, MshVersion, WriteOptions,
};
use bubblemesh::{Mesh, Mesh2, Mesh3};
use io_support::{grid2, grid3, python, run_python};

fn data_for<const D: usize>(m: &Mesh<D>) -> MeshData {
    let n = m.nodes.len();
    let ne = m.n_elements();
    MeshData {
        point_data: vec![
            DataArray::scalar("size", (0..n).map(|i| 0.5 + i as f64 / 7.0).collect()),
            DataArray::new(
                "displacement",
                D,
                (0..n * D).map(|i| (i as f64).sin()).collect(),
            ),
        ],
        cell_data: vec![DataArray::scalar(
            "error",
            (0..ne).map(|e| 1e-3 * (e + 1) as f64).collect(),
        )],
    }
}

fn close(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len()
        && a.iter()
            .zip(b)
            .all(|(x, y)| x == y || (x - y).abs() <= 1e-15 * x.abs().max(1.0))
}

fn check_same<const D: usize>(a: &Mesh<D>, b: &Mesh<D>, markers: bool) {
    assert_eq!(a.nodes, b.nodes, "nodes");
    assert_eq!(a.elements, b.elements, "elements");
    if markers {
        assert_eq!(a.element_tags, b.element_tags, "element tags");
        assert_eq!(a.boundary, b.boundary, "boundary");
        assert_eq!(a.boundary_markers, b.boundary_markers, "markers");
    }
}

/// Reads back `path` and compares the mesh (markers unless VTU) and, where kept, the data.
fn round_trip<const D: usize>(
    dir: &Path,
    name: &str,
    m: &Mesh<D>,
    data: &MeshData,
    options: WriteOptions,
) {
    let path = dir.join(name);
    write_mesh_with(&path, m, data, options).unwrap();
    let (back, bdata) = read_mesh::<D>(&path).unwrap();
    let vtu = name.ends_with(".vtu");
    check_same(m, &back, !vtu);
    if name.ends_with(".msh") || vtu {
        let size = bdata.point("size").expect("size read back");
        assert!(
            close(&size.values, &data.point("size").unwrap().values),
            "{name}: size"
        );
        let err = bdata.cell("error").expect("error read back");
        assert!(
            close(&err.values, &data.cell("error").unwrap().values),
            "{name}: error"
        );
        let disp = bdata.point("displacement").unwrap();
        if D == 3 {
            assert!(close(
                &disp.values,
                &data.point("displacement").unwrap().values
            ));
        } else {
            // 2D vectors are padded with z = 0 so that Gmsh and ParaView see vectors.
            assert_eq!(disp.components, 3);
            let xy: Vec<f64> = disp.values.chunks(3).flat_map(|c| [c[0], c[1]]).collect();
            assert!(close(&xy, &data.point("displacement").unwrap().values));
            assert!(disp.values.chunks(3).all(|c| c[2] == 0.0));
        }
    }
}

#[test]
fn round_trip_every_format_2d_and_3d() {
    let dir = tempfile::tempdir().unwrap();
    let mut m2 = grid2(5, 4, 2.0, 1.0, 0.3);
    let mut m3 = grid3(3, 1.0, 0.3);
    // Marker 0 (the default of hole edges) and a second element tag must survive too.
    m2.boundary_markers[0] = 0;
    m3.boundary_markers[1] = 0;
    m2.element_tags[3] = 2;
    m3.element_tags[5] = 7;
    let (d2, d3) = (data_for(&m2), data_for(&m3));
    let v22 = WriteOptions {
        msh_version: MshVersion::V22,
    };
    for name in ["a.msh", "a.vtu", "a.mesh", "a.node"] {
        round_trip(dir.path(), name, &m2, &d2, WriteOptions::default());
        round_trip(
            dir.path(),
            &format!("b{name}"),
            &m3,
            &d3,
            WriteOptions::default(),
        );
    }
    round_trip(dir.path(), "c22.msh", &m2, &d2, v22);
    round_trip(dir.path(), "d22.msh", &m3, &d3, v22);
    // The dimension is found from the file.
    assert!(matches!(
        read_mesh_any(&dir.path().join("ba.msh")).unwrap().0,
        AnyMesh::Three(_)
    ));
    assert!(matches!(
        read_mesh_any(&dir.path().join("a.vtu")).unwrap().0,
        AnyMesh::Two(_)
    ));
    let e = read_mesh::<2>(&dir.path().join("ba.vtu"))
        .unwrap_err()
        .to_string();
    assert!(
        e.ends_with("ba.vtu: the file holds tetrahedra where a 2D mesh was expected"),
        "{e}"
    );
}

#[test]
fn triangle_files_and_poly() {
    let dir = tempfile::tempdir().unwrap();
    let m = grid2(3, 2, 3.0, 2.0, 0.0);
    let node = dir.path().join("t.node");
    write_mesh(&node, &m, &MeshData::none()).unwrap();
    assert!(dir.path().join("t.ele").exists() && dir.path().join("t.poly").exists());
    let pts = read_node(&node).unwrap();
    assert_eq!((pts.dim, pts.len(), pts.first_index), (2, 12, 1));
    assert_eq!(pts.points::<2>().unwrap(), m.nodes);
    let poly = read_poly(&dir.path().join("t.poly")).unwrap();
    assert_eq!(poly.vertices, m.nodes);
    assert_eq!(poly.segment_markers, m.boundary_markers);

    // A hand-written 0-based .poly with its own vertices, comments, a hole and region lines.
    let p = dir.path().join("h.poly");
    std::fs::write(
        &p,
        "# square with a square hole\n8 2 0 1\n0 0 0 1\n1 4 0 1\n2 4 4 1\n3 0 4 1\n\
         4 1 1 2\n5 2 1 2\n6 2 2 2\n7 1 2 2\n8 1\n0 0 1 1\n1 1 2 1\n2 2 3 1\n3 3 0 1\n\
         4 4 5 7\n5 5 6 7\n6 6 7 7\n7 7 4 7\n1\n0 1.5 1.5\n1\n0 3 3 5 0.1\n",
    )
    .unwrap();
    let poly = read_poly(&p).unwrap();
    assert_eq!(poly.vertices.len(), 8);
    assert_eq!(poly.vertex_markers[4], 2);
    assert_eq!(poly.segments[4], [4, 5]);
    assert_eq!(poly.segment_markers, vec![1, 1, 1, 1, 7, 7, 7, 7]);
    assert_eq!(poly.holes, vec![[1.5, 1.5]]);

    // A TetGen-style 3D .node with an attribute and no markers.
    let p = dir.path().join("p3.node");
    std::fs::write(&p, "3 3 1 0\n1 0 0 0 9\n2 1 0 0 9\n3 0 1 0.5 9\n").unwrap();
    let pts = read_node(&p).unwrap();
    assert_eq!(
        pts.points::<3>().unwrap(),
        vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.5]]
    );
}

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
            "bin.msh:2: binary .msh files are not supported; save as ASCII (Gmsh: -save_all -format msh41)",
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
}

const MESHIO_COUNTS: &str = r#"
import json, sys, meshio
m = meshio.read(sys.argv[1])
out = {"points": len(m.points), "cells": {}, "point_data": sorted(m.point_data), "cell_data": sorted(m.cell_data)}
for b in m.cells:
    out["cells"][b.type] = out["cells"].get(b.type, 0) + len(b.data)
print(json.dumps(out))
"#;

const GMSH_COUNTS: &str = r#"
import json, sys, gmsh
gmsh.initialize()
gmsh.option.setNumber("General.Verbosity", 0)
gmsh.open(sys.argv[1])
types, tags, _ = gmsh.model.mesh.getElements()
nodes, _, _ = gmsh.model.mesh.getNodes()
groups = sorted(gmsh.model.getPhysicalGroups())
views = len(gmsh.view.getTags())
print(json.dumps({"nodes": len(nodes), "elements": {str(t): len(x) for t, x in zip(types, tags)}, "groups": groups, "views": views}))
gmsh.finalize()
"#;

/// meshio 5.3 cannot read `$ElementData` in MSH 2.2 (it splits the rows by the length of a
/// tuple), even from its own writer: 2.2 files for meshio carry point data only.
fn data_22<const D: usize>(m: &Mesh<D>, v: MshVersion) -> MeshData {
    let mut d = data_for(m);
    if v == MshVersion::V22 {
        d.cell_data.clear();
    }
    d
}

fn write_all_formats(dir: &Path) -> Vec<(PathBuf, usize, usize, usize)> {
    let mut m2 = grid2(6, 5, 3.0, 2.0, 0.3);
    // An unmarked edge (no physical group) and a second domain tag (a group of its own).
    m2.boundary_markers[0] = 0;
    m2.element_tags[0] = 2;
    let m3 = grid3(3, 2.0, 0.2);
    let mut out = Vec::new();
    for name in ["m2.msh", "m2.vtu", "m2.mesh", "m2_22.msh"] {
        let p = dir.join(name);
        let v = if name.contains("22") {
            MshVersion::V22
        } else {
            MshVersion::V41
        };
        write_mesh_with(&p, &m2, &data_22(&m2, v), WriteOptions { msh_version: v }).unwrap();
        out.push((p, 2, m2.n_elements(), m2.n_boundary()));
    }
    // meshio's tetgen reader takes the 3D .node/.ele pair (it has no 2D Triangle reader).
    let p = dir.join("m3.node");
    write_mesh(&p, &m3, &MeshData::none()).unwrap();
    out.push((p, 3, m3.n_elements(), 0));
    for name in ["m3.msh", "m3.vtu", "m3.mesh", "m3_22.msh"] {
        let p = dir.join(name);
        let v = if name.contains("22") {
            MshVersion::V22
        } else {
            MshVersion::V41
        };
        write_mesh_with(&p, &m3, &data_22(&m3, v), WriteOptions { msh_version: v }).unwrap();
        out.push((p, 3, m3.n_elements(), m3.n_boundary()));
    }
    out
}

#[test]
fn meshio_reads_what_we_write() {
    let Some(py) = python() else { return };
    let d = tempfile::tempdir().unwrap();
    for (p, dim, ne, nb) in write_all_formats(d.path()) {
        let js: serde_json::Value =
            serde_json::from_str(&run_python(&py, MESHIO_COUNTS, &[p.to_str().unwrap()])).unwrap();
        let name = p.file_name().unwrap().to_string_lossy().to_string();
        let (dom, bnd) = if dim == 2 {
            ("triangle", "line")
        } else {
            ("tetra", "triangle")
        };
        assert_eq!(js["cells"][dom], ne, "{name}: {js}");
        if !name.ends_with(".vtu") && !name.ends_with(".node") {
            assert_eq!(js["cells"][bnd], nb, "{name}: {js}");
        }
        if name.ends_with(".vtu") || name.ends_with(".msh") {
            let pd: Vec<&str> = js["point_data"]
                .as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_str().unwrap())
                .collect();
            assert!(
                pd.contains(&"size") && pd.contains(&"displacement"),
                "{name}: {js}"
            );
            let cd: Vec<&str> = js["cell_data"]
                .as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_str().unwrap())
                .collect();
            assert!(cd.contains(&"error") || name.contains("22"), "{name}: {js}");
        }
    }
}

#[test]
fn gmsh_reads_what_we_write() {
    let Some(py) = python() else { return };
    let d = tempfile::tempdir().unwrap();
    for (p, dim, ne, nb) in write_all_formats(d.path()) {
        let name = p.file_name().unwrap().to_string_lossy().to_string();
        if !name.ends_with(".msh") {
            continue;
        }
        let js: serde_json::Value = serde_json::from_str(
            run_python(&py, GMSH_COUNTS, &[p.to_str().unwrap()])
                .lines()
                .last()
                .unwrap(),
        )
        .unwrap();
        let (dom, bnd) = if dim == 2 { ("2", "1") } else { ("4", "2") };
        assert_eq!(js["elements"][dom], ne, "{name}: {js}");
        assert_eq!(js["elements"][bnd], nb, "{name}: {js}");
        let groups = js["groups"].as_array().unwrap().len();
        // 2D: markers 0..=4 and tags 1, 2; Gmsh reads physical 0 of MSH 2.2 as "none".
        // 3D: markers 1..=6 and tag 1.
        let want = match (dim, name.contains("22")) {
            (2, false) => 7,
            (2, true) => 6,
            _ => 7,
        };
        assert_eq!(groups, want, "{name}: physical groups {js}");
        let views = if name.contains("22") { 2 } else { 3 };
        assert_eq!(
            js["views"], views,
            "{name}: NodeData/ElementData views {js}"
        );
    }
}

#[test]
fn we_read_what_meshio_writes() {
    let Some(py) = python() else { return };
    let d = tempfile::tempdir().unwrap();
    let src = d.path().join("src.msh");
    // Big enough for several 32 KiB zlib blocks with dynamic Huffman codes.
    let m3 = grid3(7, 1.0, 0.2);
    write_mesh(&src, &m3, &data_for(&m3)).unwrap();
    let script = r#"
import sys, meshio
m = meshio.read(sys.argv[1])
meshio.write(sys.argv[2], m, binary=False)
meshio.write(sys.argv[2].replace(".vtu", "_zlib.vtu"), m)
meshio.write(sys.argv[2].replace(".vtu", "_raw64.vtu"), m, compression=None, header_type="UInt64")
# meshio 5.3 with numpy 2 writes ASCII NodeData / ElementData rows as "1 np.float64(0.5)"
# (a meshio bug: Gmsh cannot read them either), so its .msh files get no data.
m.point_data = {"gmsh:dim_tags": m.point_data["gmsh:dim_tags"]}
m.cell_data = {k: m.cell_data[k] for k in ("gmsh:physical", "gmsh:geometrical")}
m.cell_sets = {}
meshio.write(sys.argv[3], m, file_format="gmsh", binary=False)
meshio.write(sys.argv[4], m, file_format="gmsh22", binary=False)
m.point_data = {}  # meshio would take gmsh:dim_tags as vertex references
meshio.write(sys.argv[5], m)
"#;
    let (a, b, c) = (
        d.path().join("mio.vtu"),
        d.path().join("mio.msh"),
        d.path().join("mio22.msh"),
    );
    let e = d.path().join("mio.mesh");
    run_python(
        &py,
        script,
        &[
            src.to_str().unwrap(),
            a.to_str().unwrap(),
            b.to_str().unwrap(),
            c.to_str().unwrap(),
            e.to_str().unwrap(),
        ],
    );
    let (z, r) = (
        d.path().join("mio_zlib.vtu"),
        d.path().join("mio_raw64.vtu"),
    );
    for p in [a, b, c, e, z, r] {
        let (m, data) = read_mesh::<3>(&p).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(m.elements, m3.elements, "{}", p.display());
        // meshio's ASCII writers round to 12 significant digits or so.
        if p.to_string_lossy().ends_with(".vtu") {
            let want = data_for(&m3);
            let (a, b) = (
                &data.point("size").unwrap().values,
                &want.point("size").unwrap().values,
            );
            assert!(a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-10));
        } else if p.to_string_lossy().ends_with(".msh") {
            // meshio renumbers the elements block by block: compare (face, marker) sets.
            let faces = |m: &Mesh3| {
                let mut v: Vec<(Vec<u32>, i32)> = m
                    .boundary_elements()
                    .map(|f| f.to_vec())
                    .zip(m.boundary_markers.iter().copied())
                    .collect();
                v.sort_unstable();
                v
            };
            assert_eq!(faces(&m), faces(&m3), "{}", p.display());
        }
    }
}

#[test]
fn medit_and_msh_text_is_what_gmsh_users_expect() {
    let d = tempfile::tempdir().unwrap();
    let m = Mesh2 {
        nodes: vec![[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]],
        elements: vec![0, 1, 2],
        element_tags: vec![1],
        boundary: vec![0, 1, 1, 2, 2, 0],
        boundary_markers: vec![3, 4, 3],
    };
    let p = d.path().join("t.mesh");
    write_mesh(&p, &m, &MeshData::none()).unwrap();
    let s = std::fs::read_to_string(&p).unwrap();
    assert!(
        s.contains("Triangles\n1\n1 2 3 1\n") && s.contains("Edges\n3\n1 2 3\n2 3 4\n3 1 3\n"),
        "{s}"
    );
    let p = d.path().join("t.msh");
    write_mesh(&p, &m, &MeshData::none()).unwrap();
    let s = std::fs::read_to_string(&p).unwrap();
    assert!(
        s.starts_with("$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Entities\n0 2 1 0\n"),
        "{s}"
    );
    assert!(
        s.contains("$Elements\n3 4 1 4\n2 1 2 1\n1 1 2 3\n1 1 1 2\n2 1 2\n4 3 1\n1 2 1 1\n3 2 3\n"),
        "{s}"
    );
}

#[test]
#[ignore]
fn dump_formats_for_inspection() {
    let d = Path::new("/tmp/iot");
    std::fs::create_dir_all(d).unwrap();
    write_all_formats(d);
}

#[test]
fn msh_with_sparse_node_tags_and_foreign_elements() {
    // Node tags with gaps, a point element and a quadrangle (skipped), physical names, and
    // an entity without a physical group.
    let text = "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$PhysicalNames\n1\n2 5 \"plate\"\n$EndPhysicalNames\n\
                $Entities\n1 1 1 0\n1 0 0 0 0\n7 0 0 0 1 1 0 0 0\n3 0 0 0 1 1 0 1 5 0\n$EndEntities\n\
                $Nodes\n1 4 10 40\n2 3 0 4\n10\n20\n30\n40\n0 0 0\n1 0 0\n0 1 0\n1 1 0\n$EndNodes\n\
                $Elements\n4 5 1 9\n0 1 15 1\n9 10\n1 7 1 1\n2 10 20\n2 3 2 2\n3 10 20 30\n4 20 40 30\n2 3 3 1\n5 10 20 40 30\n$EndElements\n\
                $NodeData\n1\n\"size\"\n1\n0.0\n3\n0\n1\n2\n40 0.5\n10 0.25\n$EndNodeData\n";
    let d = tempfile::tempdir().unwrap();
    let p = d.path().join("g.msh");
    std::fs::write(&p, text).unwrap();
    let (m, data) = read_mesh::<2>(&p).unwrap();
    assert_eq!(m.nodes.len(), 4);
    assert_eq!(m.elements, vec![0, 1, 2, 1, 3, 2]);
    assert_eq!(m.element_tags, vec![5, 5]);
    // Entity 7 is listed without a physical group: unmarked.
    assert_eq!(
        (m.boundary.clone(), m.boundary_markers.clone()),
        (vec![0, 1], vec![0])
    );
    let size = &data.point("size").unwrap().values;
    assert_eq!((size[0], size[3]), (0.25, 0.5));
    assert!(size[1].is_nan());
}

#[test]
fn we_read_what_gmsh_generates() {
    let Some(py) = python() else { return };
    let d = tempfile::tempdir().unwrap();
    let script = r#"
import sys, gmsh
gmsh.initialize()
gmsh.option.setNumber("General.Verbosity", 0)
for dim, out in ((2, sys.argv[1]), (3, sys.argv[2])):
    gmsh.model.add(f"m{dim}")
    if dim == 2:
        gmsh.model.occ.addRectangle(0, 0, 0, 2, 1)
    else:
        gmsh.model.occ.addBox(0, 0, 0, 1, 1, 1)
    gmsh.model.occ.synchronize()
    for e in gmsh.model.getEntities(dim - 1):
        gmsh.model.addPhysicalGroup(dim - 1, [e[1]], 10 + e[1])
    gmsh.model.addPhysicalGroup(dim, [1], 1)
    gmsh.option.setNumber("Mesh.MeshSizeMax", 0.25)
    gmsh.model.mesh.generate(dim)
    for version, path in ((4.1, out), (2.2, out.replace(".msh", "_22.msh"))):
        gmsh.option.setNumber("Mesh.MshFileVersion", version)
        gmsh.write(path)
    types, tags, _ = gmsh.model.mesh.getElements(dim)
    btypes, btags, _ = gmsh.model.mesh.getElements(dim - 1)
    print(len(tags[0]), sum(len(t) for t in btags))
gmsh.finalize()
"#;
    let (a, b) = (d.path().join("g2.msh"), d.path().join("g3.msh"));
    let out = run_python(&py, script, &[a.to_str().unwrap(), b.to_str().unwrap()]);
    let counts: Vec<Vec<usize>> = out
        .lines()
        .filter(|l| !l.is_empty())
        .map(|l| l.split_whitespace().map(|x| x.parse().unwrap()).collect())
        .collect();
    for p in [&a, &d.path().join("g2_22.msh")] {
        let (m, _) = read_mesh::<2>(p).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(
            (m.n_elements(), m.n_boundary()),
            (counts[0][0], counts[0][1]),
            "{}",
            p.display()
        );
        assert!(m.boundary_markers.iter().all(|&k| (11..=14).contains(&k)));
        assert!(
            (m.measure() - 2.0).abs() < 1e-12,
            "Gmsh's triangles are counter-clockwise"
        );
    }
    for p in [&b, &d.path().join("g3_22.msh")] {
        let (m, _) = read_mesh::<3>(p).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(
            (m.n_elements(), m.n_boundary()),
            (counts[1][0], counts[1][1]),
            "{}",
            p.display()
        );
        assert!(m.boundary_markers.iter().all(|&k| (11..=16).contains(&k)));
        assert!((m.measure() - 1.0).abs() < 1e-12);
    }
}

#[test]
fn vtu_appended_raw_and_base64_zlib() {
    let Some(py) = python() else { return };
    // ParaView's default layout: one appended section, arrays at byte offsets, each with its
    // header, raw or base64, plain or zlib-compressed in blocks.
    let script = r#"
import sys, zlib, base64, struct
import numpy as np
pts = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]], dtype=np.float64)
conn = np.array([0, 1, 2, 1, 3, 2], dtype=np.int32)
offs = np.array([3, 6], dtype=np.int32)
types = np.array([5, 5], dtype=np.uint8)
size = np.array([0.5, 0.25, 0.125, 1.0], dtype=np.float32)
for path, enc, comp in ((sys.argv[1], "raw", False), (sys.argv[2], "base64", True)):
    payload = b""
    heads = []
    for name, a, nc in (("size", size, 1), ("Points", pts, 3), ("connectivity", conn, 1), ("offsets", offs, 1), ("types", types, 1)):
        raw = a.tobytes()
        if comp:
            blocks = [raw[i:i + 16] for i in range(0, len(raw), 16)]
            cb = [zlib.compress(b) for b in blocks]
            head = struct.pack("<%dQ" % (3 + len(cb)), len(cb), 16, len(blocks[-1]), *[len(c) for c in cb])
            chunk = head + b"".join(cb)
            if enc == "base64":
                chunk = base64.b64encode(head) + base64.b64encode(b"".join(cb))
        else:
            chunk = struct.pack("<I", len(raw)) + raw
        t = {np.float64: "Float64", np.float32: "Float32", np.int32: "Int32", np.uint8: "UInt8"}[a.dtype.type]
        heads.append((name, t, nc, len(payload)))
        payload += chunk
    arr = {n: f'<DataArray type="{t}" Name="{n}" NumberOfComponents="{nc}" format="appended" offset="{o}"/>' for n, t, nc, o in heads}
    extra = ' compressor="vtkZLibDataCompressor" header_type="UInt64"' if comp else ""
    xml = (f'<?xml version="1.0"?>\n<VTKFile type="UnstructuredGrid" version="1.0" byte_order="LittleEndian"{extra}>\n'
           f'<UnstructuredGrid>\n<Piece NumberOfPoints="4" NumberOfCells="2">\n<PointData>{arr["size"]}</PointData>\n'
           f'<Points>{arr["Points"]}</Points>\n<Cells>{arr["connectivity"]}{arr["offsets"]}{arr["types"]}</Cells>\n'
           f'</Piece>\n</UnstructuredGrid>\n<AppendedData encoding="{enc}">\n_')
    open(path, "wb").write(xml.encode() + payload + b"\n</AppendedData>\n</VTKFile>\n")
"#;
    let d = tempfile::tempdir().unwrap();
    let (a, b) = (d.path().join("raw.vtu"), d.path().join("b64.vtu"));
    run_python(&py, script, &[a.to_str().unwrap(), b.to_str().unwrap()]);
    for p in [a, b] {
        let (m, data) = read_mesh::<2>(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        assert_eq!(m.elements, vec![0, 1, 2, 1, 3, 2]);
        assert_eq!(m.nodes[3], [1.0, 1.0]);
        assert_eq!(
            data.point("size").unwrap().values,
            vec![0.5, 0.25, 0.125, 1.0]
        );
    }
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

#[test]
#[ignore]
fn dump_triangle_files_for_inspection() {
    let d = Path::new("/tmp/iot");
    write_mesh(
        &d.join("t2.node"),
        &grid2(3, 2, 1.0, 1.0, 0.0),
        &MeshData::none(),
    )
    .unwrap();
    write_mesh(&d.join("t3.node"), &grid3(2, 1.0, 0.0), &MeshData::none()).unwrap();
}

#[test]
fn bare_meshes_without_tags_or_boundary() {
    // What `delaunay` produces: elements only, no tags, no boundary.
    let d = tempfile::tempdir().unwrap();
    let mut m = grid2(3, 3, 1.0, 1.0, 0.2);
    m.element_tags.clear();
    m.boundary.clear();
    m.boundary_markers.clear();
    for name in ["b.msh", "b.vtu", "b.mesh", "b.node", "b.svg"] {
        let p = d.path().join(name);
        write_mesh(&p, &m, &MeshData::none()).unwrap();
        if name.ends_with(".svg") {
            continue;
        }
        let (back, _) = read_mesh::<2>(&p).unwrap();
        assert_eq!(back.elements, m.elements, "{name}");
        assert_eq!(
            back.element_tags,
            vec![1; m.n_elements()],
            "{name}: default tag 1"
        );
        assert!(back.boundary.is_empty(), "{name}");
    }
}
