//! Mesh formats: round trips through every writer and reader, the text the writers give, and
//! the readers on Gmsh's sparse numbering and on meshes without tags or boundary.

mod io_support;

use std::path::Path;

use bubblemesh::app::{write_mesh, write_mesh_with};
use bubblemesh::io::{
    read_mesh, read_mesh_any, read_node, read_poly, AnyMesh, MeshData, MshVersion, WriteOptions,
};
use bubblemesh::{Mesh, Mesh2};
use io_support::{data_for, grid2, grid3};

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
        s.starts_with(
            "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$PhysicalNames\n3\n2 1 \"domain_1\"\n\
             1 3 \"marker_3\"\n1 4 \"marker_4\"\n$EndPhysicalNames\n$Entities\n0 2 1 0\n"
        ),
        "{s}"
    );
    assert!(
        s.contains("$Elements\n3 4 1 4\n2 1 2 1\n1 1 2 3\n1 1 1 2\n2 1 2\n4 3 1\n1 2 1 1\n3 2 3\n"),
        "{s}"
    );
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
#[ignore]
fn dump_triangle_files_for_inspection() {
    let d = &std::env::temp_dir().join("iot");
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
