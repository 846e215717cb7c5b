//! Mesh formats against the outside tools: meshio and Gmsh reading what we write, and our readers
//! on what meshio and Gmsh write (VTU inline, appended, raw, base64 and zlib; MSH 4.1 and 2.2).
//! The tests need the referee's Python: required when `CI` is set, skipped otherwise.

mod io_support;

use std::path::{Path, PathBuf};

use bubblemesh::io::{read_mesh, write_mesh, write_mesh_with, MeshData, MshVersion, WriteOptions};
use bubblemesh::{Mesh, Mesh3};
use io_support::{data_for, grid2, grid3, python, run_python};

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
#[ignore]
fn dump_formats_for_inspection() {
    let d = Path::new("/tmp/iot");
    std::fs::create_dir_all(d).unwrap();
    write_all_formats(d);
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
