//! Geometry inputs of 3D domains: OFF, STL (ASCII and binary), TetGen `.poly`.

use bubblemesh::io::{read_off, read_poly3, read_stl};

#[test]
fn off_stl_and_tetgen_poly() {
    let d = tempfile::tempdir().unwrap();
    let p = d.path().join("t.off");
    std::fs::write(
        &p,
        "OFF\n# a tetrahedron\n4 4 6\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 1 2 3 255 0 0\n3 0 3 2\n",
    )
    .unwrap();
    let s = read_off(&p).unwrap();
    assert_eq!((s.vertices.len(), s.faces.len()), (4, 4));
    assert_eq!(s.faces[2], vec![1, 2, 3]);
    assert_eq!(s.face_markers, vec![1, 2, 3, 4]);

    let ascii = d.path().join("t.stl");
    let mut text = String::from("solid t\n");
    let tris = [
        [[0.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]],
        [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]],
    ];
    for t in &tris {
        text.push_str(" facet normal 0 0 0\n  outer loop\n");
        for v in t {
            text.push_str(&format!("   vertex {} {} {}\n", v[0], v[1], v[2]));
        }
        text.push_str("  endloop\n endfacet\n");
    }
    text.push_str("endsolid t\n");
    std::fs::write(&ascii, text).unwrap();
    let mut bin = vec![0u8; 80];
    bin.extend(2u32.to_le_bytes());
    for t in &tris {
        bin.extend([0u8; 12]);
        for v in t {
            for x in v {
                bin.extend((*x as f32).to_le_bytes());
            }
        }
        bin.extend([0u8; 2]);
    }
    let binary = d.path().join("b.stl");
    std::fs::write(&binary, bin).unwrap();
    for p in [ascii, binary] {
        let s = read_stl(&p).unwrap();
        assert_eq!(
            s.vertices.len(),
            4,
            "{}: shared vertices merged",
            p.display()
        );
        assert_eq!(s.faces, vec![vec![0, 1, 2], vec![0, 2, 3]]);
    }

    let p = d.path().join("c.poly");
    std::fs::write(
        &p,
        "# unit cube, one facet with a hole polygon\n8 3 0 0\n1 0 0 0\n2 1 0 0\n3 1 1 0\n4 0 1 0\n\
         5 0 0 1\n6 1 0 1\n7 1 1 1\n8 0 1 1\n6 1\n1 0 5\n4 1 2 3 4\n1 0 5\n4 5 6 7 8\n\
         1 0 1\n4 1 2 6 5\n1 0 2\n4 2 3 7 6\n1 0 3\n4 3 4 8 7\n2 1 4\n4 4 1 5 8\n3 1 5 8\n1 0 0.5 0.5\n\
         1\n1 0.5 0.5 0.5\n",
    )
    .unwrap();
    let s = read_poly3(&p).unwrap();
    assert_eq!(s.vertices.len(), 8);
    assert_eq!(s.facets.len(), 6);
    assert_eq!(s.facets[0].polygons, vec![vec![0, 1, 2, 3]]);
    assert_eq!(s.facets[5].marker, 4);
    assert_eq!(s.facets[5].polygons[1], vec![0, 4, 7]);
    assert_eq!(s.facets[5].holes, vec![[0.0, 0.5, 0.5]]);
    assert_eq!(s.holes, vec![[0.5, 0.5, 0.5]]);

    let bad = d.path().join("bad.off");
    std::fs::write(&bad, "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n").unwrap();
    let e = read_off(&bad).unwrap_err().to_string();
    assert!(
        e.ends_with("bad.off:6: vertex 7 does not exist (vertices are 0..=2)"),
        "{e}"
    );
    let bad = d.path().join("bad.stl");
    std::fs::write(
        &bad,
        "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0\n",
    )
    .unwrap();
    let e = read_stl(&bad).unwrap_err().to_string();
    assert!(e.ends_with("bad.stl:4: expected 3 numbers, found 2"), "{e}");
}
