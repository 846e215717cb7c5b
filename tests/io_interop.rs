//! Mesh formats against the outside tools: meshio and Gmsh's own module reading everything we
//! write (nodes, elements, markers, names, data), and our readers on what meshio and Gmsh write
//! (VTU inline, appended, raw, base64 and zlib; MSH 4.1 ASCII and binary, 2.2 ASCII and binary)
//! as meshes, `quality` input and `background` size fields. The tests need the project's test
//! Python (scripts/test-env.sh): required when `CI` is set, skipped with a message otherwise.

mod io_support;

use std::path::{Path, PathBuf};

use bubblemesh::io::{
    read_mesh, write_mesh, write_mesh_with, AnyMesh, MeshData, MshVersion, WriteOptions,
};
use bubblemesh::{Mesh, Mesh3};
use io_support::{data_for, grid2, grid3, python, run_python};

const MESHIO_DUMP: &str = r#"
import json, sys, meshio
m = meshio.read(sys.argv[1])
cells = []
for k, b in enumerate(m.cells):
    tags = None
    for key in ("gmsh:physical", "medit:ref"):
        if key in m.cell_data:
            tags = [int(t) for t in m.cell_data[key][k]]
    cells.append({"type": b.type, "data": b.data.tolist(), "tags": tags})
ours = lambda d: {k: v for k, v in d.items() if ":" not in k}
print(json.dumps({
    "points": m.points.tolist(),
    "cells": cells,
    "point_data": {k: v.tolist() for k, v in ours(m.point_data).items()},
    "cell_data": {k: [b.tolist() for b in v] for k, v in ours(m.cell_data).items()},
    "field_data": {k: [int(x) for x in v] for k, v in m.field_data.items()},
}))
"#;

const GMSH_DUMP: &str = r#"
import json, sys, gmsh
gmsh.initialize()
gmsh.option.setNumber("General.Verbosity", 0)
gmsh.open(sys.argv[1])
nodes, _, _ = gmsh.model.mesh.getNodes()
groups = []
for dim, tag in gmsh.model.getPhysicalGroups():
    n = 0
    for e in gmsh.model.getEntitiesForPhysicalGroup(dim, tag):
        _, tags, _ = gmsh.model.mesh.getElements(dim, e)
        n += sum(len(t) for t in tags)
    groups.append([dim, tag, gmsh.model.getPhysicalName(dim, tag), n])
types, tags, _ = gmsh.model.mesh.getElements()
print(json.dumps({"nodes": len(nodes), "elements": {str(t): len(x) for t, x in zip(types, tags)},
                  "groups": groups, "views": len(gmsh.view.getTags())}))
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

/// Every format we write, 2D and 3D, with the mesh and data written: (path, mesh, data).
fn write_all_formats(dir: &Path) -> Vec<(PathBuf, AnyMesh, MeshData)> {
    let mut m2 = grid2(6, 5, 3.0, 2.0, 0.3);
    // An unmarked edge (no physical group) and a second domain tag (a group of its own).
    m2.boundary_markers[0] = 0;
    m2.element_tags[0] = 2;
    let m3 = grid3(3, 2.0, 0.2);
    let version = |name: &str| {
        if name.contains("22") {
            MshVersion::V22
        } else {
            MshVersion::V41
        }
    };
    let mut out = Vec::new();
    for name in ["m2.msh", "m2.vtu", "m2.mesh", "m2_22.msh"] {
        let (p, v) = (dir.join(name), version(name));
        let data = data_22(&m2, v);
        write_mesh_with(&p, &m2, &data, WriteOptions { msh_version: v }).unwrap();
        // Medit files carry the mesh alone
        let written = if name.ends_with(".mesh") {
            MeshData::none()
        } else {
            data
        };
        out.push((p, AnyMesh::Two(m2.clone()), written));
    }
    // meshio's tetgen reader takes the 3D .node/.ele pair (it has no 2D Triangle reader).
    let p = dir.join("m3.node");
    write_mesh(&p, &m3, &MeshData::none()).unwrap();
    out.push((p, AnyMesh::Three(m3.clone()), MeshData::none()));
    for name in ["m3.msh", "m3.vtu", "m3.mesh", "m3_22.msh"] {
        let (p, v) = (dir.join(name), version(name));
        let data = data_22(&m3, v);
        write_mesh_with(&p, &m3, &data, WriteOptions { msh_version: v }).unwrap();
        let written = if name.ends_with(".mesh") {
            MeshData::none()
        } else {
            data
        };
        out.push((p, AnyMesh::Three(m3.clone()), written));
    }
    out
}

type Cells = Vec<(Vec<u32>, Option<i32>)>;

/// The cells of one type in meshio's dump, block after block, with their tags if any.
fn cells_of(js: &serde_json::Value, kind: &str) -> Cells {
    let mut out = Vec::new();
    for b in js["cells"].as_array().unwrap() {
        if b["type"] != kind {
            continue;
        }
        let tags = b["tags"].as_array();
        for (i, c) in b["data"].as_array().unwrap().iter().enumerate() {
            let nodes = c
                .as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_u64().unwrap() as u32);
            let tag = tags.map(|t| t[i].as_i64().unwrap() as i32);
            out.push((nodes.collect(), tag));
        }
    }
    out
}

fn sorted(mut v: Cells) -> Cells {
    v.sort_unstable();
    v
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * a.abs().max(b.abs()).max(1.0)
}

/// What meshio found in `path` is what we wrote: the nodes, the elements with their tags, the
/// boundary with its markers, the point and cell data, and the groups' names.
fn same_as_written<const D: usize>(
    name: &str,
    js: &serde_json::Value,
    m: &Mesh<D>,
    data: &MeshData,
) {
    let pts = js["points"].as_array().unwrap();
    assert_eq!(pts.len(), m.nodes.len(), "{name}: nodes");
    for (p, q) in pts.iter().zip(&m.nodes) {
        for k in 0..D {
            assert!(
                close(p[k].as_f64().unwrap(), q[k]),
                "{name}: node {p} vs {q:?}"
            );
        }
    }
    let (dom, bnd) = if D == 2 {
        ("triangle", "line")
    } else {
        ("tetra", "triangle")
    };
    let tagged = name.ends_with(".msh") || name.ends_with(".mesh");
    let elements: Cells = m
        .elements()
        .zip(&m.element_tags)
        .map(|(e, &t)| (e.to_vec(), tagged.then_some(t)))
        .collect();
    let theirs = cells_of(js, dom);
    if tagged {
        assert_eq!(
            sorted(theirs.clone()),
            sorted(elements),
            "{name}: elements and tags"
        );
        let boundary: Cells = m
            .boundary_elements()
            .zip(&m.boundary_markers)
            .map(|(b, &k)| (b.to_vec(), Some(k)))
            .collect();
        assert_eq!(
            sorted(cells_of(js, bnd)),
            sorted(boundary),
            "{name}: boundary and markers"
        );
    } else {
        let nodes = |c: &Cells| c.iter().map(|(n, _)| n.clone()).collect::<Vec<_>>();
        assert_eq!(nodes(&theirs), nodes(&elements), "{name}: elements");
    }
    for a in &data.point_data {
        let v = js["point_data"][&a.name].as_array();
        let v =
            v.unwrap_or_else(|| panic!("{name}: no point data {}: {}", a.name, js["point_data"]));
        assert_eq!(v.len(), m.nodes.len(), "{name}: {}", a.name);
        for (i, row) in v.iter().enumerate() {
            let row: Vec<f64> = match row.as_array() {
                Some(r) => r.iter().map(|x| x.as_f64().unwrap()).collect(),
                None => vec![row.as_f64().unwrap()],
            };
            assert!(row[..a.components]
                .iter()
                .zip(a.item(i))
                .all(|(x, y)| close(*x, *y)));
            assert!(
                row[a.components..].iter().all(|&x| x == 0.0),
                "{name}: padding"
            );
        }
    }
    for a in &data.cell_data {
        let blocks = js["cell_data"][&a.name].as_array();
        let blocks = blocks.unwrap_or_else(|| panic!("{name}: no cell data {}", a.name));
        let mut at = std::collections::HashMap::new();
        for (b, vals) in js["cells"].as_array().unwrap().iter().zip(blocks) {
            if b["type"] == dom {
                for (c, v) in b["data"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .zip(vals.as_array().unwrap())
                {
                    at.insert(c.to_string(), v.as_f64().or_else(|| v[0].as_f64()).unwrap());
                }
            }
        }
        for (e, nodes) in m.elements().enumerate() {
            let key = serde_json::to_string(nodes).unwrap();
            assert!(
                close(at[&key], a.item(e)[0]),
                "{name}: {} of element {e}",
                a.name
            );
        }
    }
    if name.ends_with(".msh") {
        assert_eq!(js["field_data"], expected_names(m), "{name}: names");
    }
}

/// `$PhysicalNames` as meshio gives them: name -> [tag, dim].
fn expected_names<const D: usize>(m: &Mesh<D>) -> serde_json::Value {
    let mut names = serde_json::Map::new();
    for t in distinct(&m.element_tags) {
        names.insert(format!("domain_{t}"), serde_json::json!([t, D]));
    }
    for k in distinct(&m.boundary_markers) {
        if k != 0 {
            names.insert(format!("marker_{k}"), serde_json::json!([k, D - 1]));
        }
    }
    serde_json::Value::Object(names)
}

fn distinct(v: &[i32]) -> Vec<i32> {
    let mut v = v.to_vec();
    v.sort_unstable();
    v.dedup();
    v
}

#[test]
fn meshio_reads_what_we_write() {
    let Some(py) = python() else { return };
    let d = tempfile::tempdir().unwrap();
    for (p, mesh, data) in write_all_formats(d.path()) {
        let js: serde_json::Value =
            serde_json::from_str(&run_python(&py, MESHIO_DUMP, &[p.to_str().unwrap()])).unwrap();
        let name = p.file_name().unwrap().to_string_lossy().to_string();
        match &mesh {
            AnyMesh::Two(m) => same_as_written(&name, &js, m, &data),
            AnyMesh::Three(m) => same_as_written(&name, &js, m, &data),
        }
    }
}

/// The physical groups Gmsh should find: [dim, tag, name, elements], sorted.
fn expected_groups<const D: usize>(m: &Mesh<D>, v22: bool) -> Vec<serde_json::Value> {
    let count = |v: &[i32], t: i32| v.iter().filter(|&&x| x == t).count();
    let mut g = Vec::new();
    for t in distinct(&m.element_tags) {
        g.push(serde_json::json!([
            D,
            t,
            format!("domain_{t}"),
            count(&m.element_tags, t)
        ]));
    }
    for k in distinct(&m.boundary_markers) {
        // MSH 2.2 has no physical group 0: Gmsh reads those elements as in no group; in 4.1
        // group 0 is a group, unnamed
        let name = if k == 0 {
            String::new()
        } else {
            format!("marker_{k}")
        };
        if !(v22 && k == 0) {
            let n = count(&m.boundary_markers, k);
            g.push(serde_json::json!([D - 1, k, name, n]));
        }
    }
    g
}

#[test]
fn gmsh_reads_what_we_write() {
    let Some(py) = python() else { return };
    let d = tempfile::tempdir().unwrap();
    for (p, mesh, data) in write_all_formats(d.path()) {
        let name = p.file_name().unwrap().to_string_lossy().to_string();
        if !name.ends_with(".msh") {
            continue;
        }
        let js: serde_json::Value = serde_json::from_str(
            run_python(&py, GMSH_DUMP, &[p.to_str().unwrap()])
                .lines()
                .last()
                .unwrap(),
        )
        .unwrap();
        let v22 = name.contains("22");
        let (nodes, ne, nb, dim, mut want) = match &mesh {
            AnyMesh::Two(m) => (
                m.nodes.len(),
                m.n_elements(),
                m.n_boundary(),
                2,
                expected_groups(m, v22),
            ),
            AnyMesh::Three(m) => (
                m.nodes.len(),
                m.n_elements(),
                m.n_boundary(),
                3,
                expected_groups(m, v22),
            ),
        };
        let (dom, bnd) = if dim == 2 { ("2", "1") } else { ("4", "2") };
        assert_eq!(js["nodes"], nodes, "{name}: {js}");
        assert_eq!(js["elements"][dom], ne, "{name}: {js}");
        assert_eq!(js["elements"][bnd], nb, "{name}: {js}");
        let mut groups = js["groups"].as_array().unwrap().clone();
        let key = |v: &serde_json::Value| (v[0].as_i64(), v[1].as_i64());
        groups.sort_by_key(key);
        want.sort_by_key(key);
        assert_eq!(
            groups, want,
            "{name}: physical groups with names and element counts"
        );
        let views = data.point_data.len() + data.cell_data.len();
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
meshio.write(sys.argv[3].replace(".msh", "_bin.msh"), m, file_format="gmsh", binary=True)
meshio.write(sys.argv[4].replace(".msh", "_bin.msh"), m, file_format="gmsh22", binary=True)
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
    let (bb, cb) = (d.path().join("mio_bin.msh"), d.path().join("mio22_bin.msh"));
    for p in [a, b, c, e, z, r, bb, cb] {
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
    let d = &std::env::temp_dir().join("iot");
    std::fs::create_dir_all(d).unwrap();
    write_all_formats(d);
}

/// Gmsh meshes a rectangle and a cube with physical groups, writes each as MSH 4.1 ASCII, 4.1
/// binary and 2.2, the binary ones with a nodal `size` view (h = 0.1 + 0.01 x in 2D,
/// 0.15 + 0.05 z in 3D); meshio writes the binary 2D one again as `.vtu`.
const GMSH_GENERATE: &str = r#"
import sys, gmsh, meshio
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
        gmsh.model.addPhysicalGroup(dim - 1, [e[1]], 10 + e[1], f"side_{e[1]}")
    gmsh.model.addPhysicalGroup(dim, [1], 1, "body")
    gmsh.option.setNumber("Mesh.MeshSizeMax", 0.25)
    gmsh.model.mesh.generate(dim)
    gmsh.option.setNumber("Mesh.Binary", 0)
    for version, path in ((4.1, out), (2.2, out.replace(".msh", "_22.msh"))):
        gmsh.option.setNumber("Mesh.MshFileVersion", version)
        gmsh.write(path)
    binary = out.replace(".msh", "_bin.msh")
    gmsh.option.setNumber("Mesh.MshFileVersion", 4.1)
    gmsh.option.setNumber("Mesh.Binary", 1)
    gmsh.write(binary)
    tags, xyz, _ = gmsh.model.mesh.getNodes()
    h = [0.1 + 0.01 * x for x in xyz[0::3]] if dim == 2 else [0.15 + 0.05 * z for z in xyz[2::3]]
    v = gmsh.view.add("size")
    gmsh.view.addModelData(v, 0, f"m{dim}", "NodeData", tags, [[x] for x in h])
    gmsh.option.setNumber("PostProcessing.SaveMesh", 0)
    gmsh.view.write(v, binary, append=True)
    types, tags, _ = gmsh.model.mesh.getElements(dim)
    btypes, btags, _ = gmsh.model.mesh.getElements(dim - 1)
    print(len(tags[0]), sum(len(t) for t in btags))
gmsh.finalize()
m = meshio.read(sys.argv[1].replace(".msh", "_bin.msh"))
m = meshio.Mesh(m.points, [("triangle", m.get_cells_type("triangle"))],
                point_data={"size": m.point_data["size"]})
meshio.write(sys.argv[1].replace(".msh", "_mio.vtu"), m)
"#;

#[test]
fn we_read_what_gmsh_generates() {
    let Some(py) = python() else { return };
    let d = tempfile::tempdir().unwrap();
    let (a, b) = (d.path().join("g2.msh"), d.path().join("g3.msh"));
    let out = run_python(
        &py,
        GMSH_GENERATE,
        &[a.to_str().unwrap(), b.to_str().unwrap()],
    );
    let counts: Vec<Vec<usize>> = out
        .lines()
        .filter(|l| !l.is_empty())
        .map(|l| l.split_whitespace().map(|x| x.parse().unwrap()).collect())
        .collect();
    let bm = |args: &[&str]| {
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_bubblemesh"))
            .current_dir(d.path())
            .args(args)
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "{args:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        serde_json::from_slice::<serde_json::Value>(&o.stdout).unwrap()
    };
    for name in ["g2.msh", "g2_22.msh", "g2_bin.msh", "g2_mio.vtu"] {
        let (m, data) = read_mesh::<2>(&d.path().join(name)).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(m.n_elements(), counts[0][0], "{name}");
        if !name.ends_with(".vtu") {
            assert_eq!(m.n_boundary(), counts[0][1], "{name}");
            assert!(m.boundary_markers.iter().all(|&k| (11..=14).contains(&k)));
        }
        assert!(
            (m.measure() - 2.0).abs() < 1e-12,
            "Gmsh's triangles are counter-clockwise"
        );
        if name.contains("bin") || name.ends_with(".vtu") {
            let h = &data.point("size").unwrap().values;
            assert!(m
                .nodes
                .iter()
                .zip(h)
                .all(|(p, h)| (h - 0.1 - 0.01 * p[0]).abs() < 1e-12));
        }
        let q = bm(&["quality", name, "--json"]);
        assert_eq!(q["n_elements"], counts[0][0], "{name}: {q}");
        assert_eq!(q["inverted"], 0, "{name}");
    }
    for name in ["g3.msh", "g3_22.msh", "g3_bin.msh"] {
        let (m, _) = read_mesh::<3>(&d.path().join(name)).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(
            (m.n_elements(), m.n_boundary()),
            (counts[1][0], counts[1][1]),
            "{name}"
        );
        assert!(m.boundary_markers.iter().all(|&k| (11..=16).contains(&k)));
        assert!((m.measure() - 1.0).abs() < 1e-12);
        let q = bm(&["quality", name, "--json"]);
        assert_eq!(q["n_elements"], counts[1][0], "{name}: {q}");
    }
    // The size views as background fields: the meshes have the element count the integral
    // of h^-D predicts (2.305 x 166.7 triangles; 8.73 x 194.4 tetrahedra).
    for (bg, geometry, want) in [
        (
            "g2_bin.msh",
            "outer = [[0, 0], [2, 0], [2, 1], [0, 1]]",
            384.2,
        ),
        (
            "g2_mio.vtu",
            "outer = [[0, 0], [2, 0], [2, 1], [0, 1]]",
            384.2,
        ),
        (
            "g3_bin.msh",
            "box = { min = [0, 0, 0], max = [1, 1, 1] }",
            1697.5,
        ),
    ] {
        let dim = if geometry.starts_with("box") { 3 } else { 2 };
        let text =
            format!("dimension = {dim}\n[geometry]\n{geometry}\n[size]\nbackground = \"{bg}\"\n");
        std::fs::write(d.path().join("bg.toml"), &text).unwrap();
        let p = bubblemesh::app::problem::Problem::read(&d.path().join("bg.toml")).unwrap();
        assert!(
            (p.estimated_elements / want - 1.0).abs() < 0.02,
            "{bg}: {}",
            p.estimated_elements
        );
        let m = bm(&["mesh", "bg.toml", "-o", "bg.msh", "--json"]);
        let made = m["elements"].as_f64().unwrap();
        assert!(
            (made / want - 1.0).abs() < 0.2,
            "{bg}: {made} elements, {want} expected"
        );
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
