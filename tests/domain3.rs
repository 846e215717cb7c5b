//! 3D domains from every input form (box, extrude, OFF, STL ASCII and binary, TetGen .poly)
//! through problem files: exact volumes and facet areas per marker, the markers, inside tests
//! and distances, and the exact message of each bad surface.

use bubblemesh::geometry::Domain3;
use bubblemesh::Problem;
use std::collections::BTreeMap;
use std::path::Path;

fn problem(dir: &Path, geometry: &str) -> bubblemesh::Result<Problem> {
    let p = dir.join("p.toml");
    let text = format!("dimension = 3\n[geometry]\n{geometry}\n[size]\nh = 0.1\n");
    std::fs::write(&p, &text).unwrap();
    Problem::read(&p)
}

fn domain(dir: &Path, geometry: &str) -> Domain3 {
    problem(dir, geometry)
        .unwrap_or_else(|e| panic!("{e}"))
        .domain3()
        .unwrap()
        .clone()
}

/// The error of a surface file `name` with `text`, less the problem and file names in front.
fn surface_error(dir: &Path, name: &str, bytes: &[u8]) -> String {
    std::fs::write(dir.join(name), bytes).unwrap();
    let e = problem(dir, &format!("file = \"{name}\""))
        .unwrap_err()
        .to_string();
    let front = format!(
        "{}: {}: ",
        dir.join("p.toml").display(),
        dir.join(name).display()
    );
    assert!(e.starts_with(&front), "{e}");
    e[front.len()..].to_string()
}

fn areas(d: &Domain3) -> BTreeMap<i32, f64> {
    let mut m = BTreeMap::new();
    for f in 0..d.facets.len() {
        *m.entry(d.facets[f].marker).or_insert(0.0) += d.facet_area(f);
    }
    m
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * b.abs().max(1.0)
}

/// Every facet's triangles cover exactly its area and face its way.
fn triangles_cover(d: &Domain3) {
    for f in 0..d.facets.len() {
        let mut a = 0.0;
        for t in d.facet_triangles(f) {
            let [p, q, r] = t.map(|v| d.vertices[v as usize]);
            let u = [q[0] - p[0], q[1] - p[1], q[2] - p[2]];
            let w = [r[0] - p[0], r[1] - p[1], r[2] - p[2]];
            let c = [
                u[1] * w[2] - u[2] * w[1],
                u[2] * w[0] - u[0] * w[2],
                u[0] * w[1] - u[1] * w[0],
            ];
            let n = d.facets[f].normal;
            a += 0.5 * (c[0] * n[0] + c[1] * n[1] + c[2] * n[2]);
        }
        assert!(close(a, d.facet_area(f)), "facet {f}: {a}");
    }
}

/// An OFF file of the given vertices and faces.
fn off(v: &[[f64; 3]], faces: &[Vec<usize>]) -> Vec<u8> {
    let mut s = format!("OFF\n{} {} 0\n", v.len(), faces.len());
    for p in v {
        s += &format!("{} {} {}\n", p[0], p[1], p[2]);
    }
    for f in faces {
        s += &format!("{}", f.len());
        for i in f {
            s += &format!(" {i}");
        }
        s += "\n";
    }
    s.into_bytes()
}

/// The 8 corners of a box and its 6 outward faces, offset by `base` in the vertex numbering.
fn cube(lo: [f64; 3], hi: [f64; 3], base: usize) -> (Vec<[f64; 3]>, Vec<Vec<usize>>) {
    let v = (0..8)
        .map(|i| {
            [
                if i & 1 == 0 { lo[0] } else { hi[0] },
                if i & 2 == 0 { lo[1] } else { hi[1] },
                if i & 4 == 0 { lo[2] } else { hi[2] },
            ]
        })
        .collect();
    let f = [
        [0, 4, 6, 2],
        [1, 3, 7, 5],
        [0, 1, 5, 4],
        [2, 6, 7, 3],
        [0, 2, 3, 1],
        [4, 5, 7, 6],
    ]
    .iter()
    .map(|f| f.iter().map(|i| i + base).collect())
    .collect();
    (v, f)
}

#[test]
fn the_referee_cases_read() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/referee/cases");
    for (case, volume, facets) in [("cube", 1.0, 6), ("lblock", 0.375, 8)] {
        let p = dir.join(format!("{case}.toml"));
        if !p.exists() {
            continue;
        }
        let pr = Problem::read(&p).unwrap();
        let d = pr.domain3().unwrap();
        assert!(close(d.volume(), volume), "{case}: {}", d.volume());
        assert_eq!(d.facets.len(), facets);
        assert_eq!(pr.packing.neighbors_3d, [10, 18]);
    }
}

#[test]
fn box_and_extrude() {
    let t = tempfile::tempdir().unwrap();
    let d = domain(t.path(), "box = { min = [0, 0, 0], max = [2, 1, 0.5] }");
    assert!(close(d.volume(), 1.0));
    let a = areas(&d);
    let want = [0.5, 0.5, 1.0, 1.0, 2.0, 2.0];
    for (m, w) in (1..=6).zip(want) {
        assert!(close(a[&m], w), "marker {m}: {}", a[&m]);
    }
    triangles_cover(&d);
    assert!(d.contains([1.0, 0.5, 0.25]) && !d.contains([1.0, 0.5, 0.6]));
    assert!(close(d.boundary_distance([1.0, 0.5, 0.2], 9.0), 0.2));

    // a frame: a square with a square hole, swept to 0.5, with the default and given markers
    let d = domain(
        t.path(),
        "extrude = { outer = [[0,0],[3,0],[3,3],[0,3]], holes = [[[1,1],[1,2],[2,2],[2,1]]], height = 0.5 }",
    );
    assert!(close(d.volume(), 8.0 * 0.5));
    assert_eq!(d.facets.len(), 10);
    assert_eq!(d.edges.len(), 24);
    let a = areas(&d);
    for m in 1..=4 {
        assert!(close(a[&m], 1.5));
    }
    assert!(close(a[&0], 4.0 * 0.5)); // the hole's sides
    assert!(close(a[&5], 8.0) && close(a[&6], 8.0)); // bottom n + 1, top n + 2
    assert_eq!(d.facets[8].loops.len(), 2);
    assert!(d.facets[8].normal[2] < 0.0 && d.facets[9].normal[2] > 0.0);
    triangles_cover(&d);
    assert!(d.contains([0.5, 0.5, 0.25]) && !d.contains([1.5, 1.5, 0.25]));
    assert!(close(d.boundary_distance([1.5, 0.5, 0.25], 9.0), 0.25));
    assert!(close(d.boundary_distance([1.5, 1.5, 0.25], 9.0), 0.5));

    // markers given, the outer loop clockwise: side i still takes markers[i]
    let d = domain(
        t.path(),
        "extrude = { outer = [[0,0],[0,1],[2,1],[2,0]], markers = [11, 12, 13, 14], height = 1, bottom_marker = 101, top_marker = 102 }",
    );
    let a = areas(&d);
    assert!(close(a[&11], 1.0) && close(a[&12], 2.0) && close(a[&13], 1.0));
    assert!(close(a[&101], 2.0) && close(a[&102], 2.0));
    let side = d.facets.iter().find(|f| f.marker == 11).unwrap();
    assert!(close(side.normal[0], -1.0));
}

#[test]
fn extrude_errors_are_the_2d_ones() {
    let t = tempfile::tempdir().unwrap();
    let err = |g: &str| {
        let e = problem(t.path(), g).unwrap_err().to_string();
        e[e.find(": ").unwrap() + 2..].to_string()
    };
    assert_eq!(
        err("extrude = { outer = [[0,0],[1,1],[1,0],[0,1]], height = 1 }"),
        "geometry.extrude.outer: self-intersecting: edge 0 crosses edge 2 (near (1, 0))"
    );
    assert_eq!(
        err("extrude = { outer = [[0,0],[1,0],[1,1]], height = 0 }"),
        "geometry.extrude.height = 0: must be a positive length"
    );
    assert!(err("extrude = { outer = [[0,0],[1,0],[1,1]], hieght = 1 }")
        .contains("unknown field `hieght`"),);
    assert!(err("box = { min = [0,0,0], max = [1,1,1], mid = 2 }").contains("unknown field `mid`"));
    assert_eq!(
        err("outer = [[0,0],[1,0],[1,1]]"),
        "geometry.outer, markers, holes and hole_markers are 2D forms; dimension is 3 (a prism is geometry.extrude)"
    );
    assert_eq!(
        err("box = { min = [0,0,0], max = [1,1,1] }\nfile = \"a.off\""),
        "geometry: give only one of box, extrude and file"
    );
    assert_eq!(
        err("file = \"part.step\""),
        "geometry.file = \"part.step\": 3D domains are read from .off, .stl or .poly files"
    );
    let p = t.path().join("q.toml");
    std::fs::write(
        &p,
        "dimension = 2\n[geometry]\nbox = { min = [0,0,0], max = [1,1,1] }\n[size]\nh = 1\n",
    )
    .unwrap();
    let e = Problem::read(&p).unwrap_err().to_string();
    assert!(
        e.ends_with("geometry.box and geometry.extrude are 3D forms; dimension is 2"),
        "{e}"
    );
}

#[test]
fn off_surfaces_and_their_errors() {
    let t = tempfile::tempdir().unwrap();
    let dir = t.path();
    let (v, f) = cube([0.0; 3], [1.0, 2.0, 3.0], 0);
    std::fs::write(dir.join("c.off"), off(&v, &f)).unwrap();
    let d = domain(dir, "file = \"c.off\"");
    assert!(close(d.volume(), 6.0));
    assert_eq!(
        d.facets.iter().map(|f| f.marker).collect::<Vec<_>>(),
        [1, 2, 3, 4, 5, 6]
    );
    // inside out: turned without complaint
    let inv: Vec<Vec<usize>> = f
        .iter()
        .map(|l| l.iter().rev().copied().collect())
        .collect();
    std::fs::write(dir.join("inv.off"), off(&v, &inv)).unwrap();
    let e = domain(dir, "file = \"inv.off\"");
    assert!(close(e.volume(), 6.0));
    assert_eq!(e.facets[1].normal, d.facets[1].normal);
    triangles_cover(&e);

    let open = surface_error(dir, "open.off", &off(&v, &f[..5]));
    assert_eq!(
        open,
        "facet 2: edge 4-5 belongs to no other facet (the surface is open)"
    );
    // two boxes sharing only the edge x = y = 1
    let (mut v2, mut f2) = cube([0.0; 3], [1.0; 3], 0);
    let (w, g) = cube([1.0, 1.0, 0.0], [2.0, 2.0, 1.0], 8);
    v2.extend(w);
    f2.extend(g);
    // weld the second box's corners 8 (1,1,0) and 12 (1,1,1) onto the first's 3 and 7
    let weld = |i: usize| match i {
        8 => 3,
        12 => 7,
        i => i,
    };
    let f2: Vec<Vec<usize>> = f2
        .iter()
        .map(|l| l.iter().map(|&i| weld(i)).collect())
        .collect();
    assert_eq!(
        surface_error(dir, "nm.off", &off(&v2, &f2)),
        "edge 3-7 is shared by 4 facets (non-manifold)"
    );
    // two boxes touching at the corner (1, 1, 1) only: every edge has its two facets, but the
    // vertex is pinched
    let (mut v5, mut f5) = cube([0.0; 3], [1.0; 3], 0);
    let (w, g) = cube([1.0; 3], [2.0; 3], 8);
    v5.extend(w);
    f5.extend(g);
    let f5: Vec<Vec<usize>> = f5
        .iter()
        .map(|l| l.iter().map(|&i| if i == 8 { 7 } else { i }).collect())
        .collect();
    assert_eq!(
        surface_error(dir, "pinch.off", &off(&v5, &f5)),
        "vertex 7 at (1, 1, 1) is non-manifold: 2 separate fans of facets meet there (facets 1 and 6 are not joined around it)"
    );
    // two square pyramids tip to tip (a double cone), in STL, where equal corners are welded
    let apex = [0.5, 0.5, 1.0];
    let base = |z: f64| [[0.0, 0.0, z], [1.0, 0.0, z], [1.0, 1.0, z], [0.0, 1.0, z]];
    let mut tris = Vec::new();
    for (z, up) in [(0.0, true), (2.0, false)] {
        let b = base(z);
        for k in 0..4 {
            let (p, q) = (b[k], b[(k + 1) % 4]);
            tris.push(if up { [p, q, apex] } else { [q, p, apex] });
        }
        tris.push(if up {
            [b[0], b[2], b[1]]
        } else {
            [b[0], b[1], b[2]]
        });
        tris.push(if up {
            [b[0], b[3], b[2]]
        } else {
            [b[0], b[2], b[3]]
        });
    }
    let e = surface_error(dir, "cones.stl", &ascii_stl(&tris));
    assert!(
        e.starts_with(
            "vertex 2 at (0.5, 0.5, 1) is non-manifold: 2 separate fans of facets meet there"
        ),
        "{e}"
    );
    let (mut v3, mut f3) = cube([0.0; 3], [1.0; 3], 0);
    let (w, g) = cube([0.5; 3], [1.5; 3], 8);
    v3.extend(w);
    f3.extend(g);
    assert_eq!(
        surface_error(dir, "x.off", &off(&v3, &f3)),
        "facets 1 and 8 intersect (near (1.166667, 0.500000, 1.166667))"
    );
    let (w, g) = cube([2.0; 3], [3.0; 3], 8);
    let (mut v4, mut f4) = cube([0.0; 3], [1.0; 3], 0);
    v4.extend(w);
    f4.extend(g);
    assert_eq!(
        surface_error(dir, "two.off", &off(&v4, &f4)),
        "the surface has 2 disjoint shells (facet 6 is not connected to facet 0); one closed surface is expected"
    );
    let mut bent = v.clone();
    bent[7][2] += 0.01;
    assert_eq!(
        surface_error(dir, "bent.off", &off(&bent, &f)),
        "facet 5 is not planar: vertex 4 lies 2.500e-3 off its plane (tolerance 3.7e-6)"
    );
    let mut flipped = f.clone();
    flipped[2].reverse();
    assert_eq!(
        surface_error(dir, "flip.off", &off(&v, &flipped)),
        "facets 2 and 4 run edge 0-1 the same way: the surface cannot be oriented consistently"
    );
    let mut rep = f.clone();
    rep[3] = vec![2, 6, 6, 3];
    assert_eq!(
        surface_error(dir, "rep.off", &off(&v, &rep)),
        "facet 3: vertex 6 appears twice in loop 0 (a degenerate facet)"
    );
    // a sliver face: the midpoint of edge 0-1 as a third corner
    let mut vs = v.clone();
    vs.push([0.5, 0.0, 0.0]);
    let mut fs = f.clone();
    fs.push(vec![0, 8, 1]);
    assert_eq!(
        surface_error(dir, "zero.off", &off(&vs, &fs)),
        "facet 6 is degenerate (zero area)"
    );
}

/// Triangles of a box with a square through hole along z, as a CAD kernel writes them: the
/// holed faces triangulated over their 8 corners, the side faces as two triangles each, and
/// the bottom's long edges split at their midpoints (corners that merging must drop).
fn holed_block() -> Vec<[[f64; 3]; 3]> {
    let (a, b, h) = (1.0, 3.0, 2.0);
    let out = |z: f64| [[0.0, 0.0, z], [b, 0.0, z], [b, b, z], [0.0, b, z]];
    let inn = |z: f64| [[a, a, z], [b - a, a, z], [b - a, b - a, z], [a, b - a, z]];
    let mut t = Vec::new();
    // the top (z = h), seen from above counter-clockwise: a ring of 8 triangles
    let (o, i) = (out(h), inn(h));
    for k in 0..4 {
        let n = (k + 1) % 4;
        t.push([o[k], o[n], i[n]]);
        t.push([o[k], i[n], i[k]]);
    }
    // the bottom, with the outline's edge y = 0 split at x = 1.5
    let (o, i) = (out(0.0), inn(0.0));
    let m = [1.5, 0.0, 0.0];
    for k in 0..4 {
        let n = (k + 1) % 4;
        if k == 0 {
            t.push([o[k], i[n], m]);
            t.push([m, i[n], o[n]]);
            t.push([o[k], i[k], i[n]]);
        } else {
            t.push([o[k], i[n], o[n]]);
            t.push([o[k], i[k], i[n]]);
        }
    }
    // outer sides, outward; the side y = 0 shares the split corner
    let (ob, ot) = (out(0.0), out(h));
    for k in 0..4 {
        let n = (k + 1) % 4;
        if k == 0 {
            t.push([ob[k], m, ot[k]]);
            t.push([m, ob[n], ot[n]]);
            t.push([m, ot[n], ot[k]]);
        } else {
            t.push([ob[k], ob[n], ot[n]]);
            t.push([ob[k], ot[n], ot[k]]);
        }
    }
    // the hole's walls, facing into the hole
    let (ib, it) = (inn(0.0), inn(h));
    for k in 0..4 {
        let n = (k + 1) % 4;
        t.push([ib[k], it[n], ib[n]]);
        t.push([ib[k], it[k], it[n]]);
    }
    t
}

fn ascii_stl(tris: &[[[f64; 3]; 3]]) -> Vec<u8> {
    let mut s = String::from("solid part\n");
    for t in tris {
        s += "  facet normal 0 0 0\n    outer loop\n";
        for v in t {
            s += &format!("      vertex {:e} {:e} {:e}\n", v[0], v[1], v[2]);
        }
        s += "    endloop\n  endfacet\n";
    }
    s += "endsolid part\n";
    s.into_bytes()
}

fn binary_stl(tris: &[[[f64; 3]; 3]]) -> Vec<u8> {
    let mut b = vec![0u8; 80];
    b.extend((tris.len() as u32).to_le_bytes());
    for t in tris {
        b.extend([0u8; 12]);
        for v in t {
            for x in v {
                b.extend((*x as f32).to_le_bytes());
            }
        }
        b.extend([0u8; 2]);
    }
    b
}

#[test]
fn stl_with_a_through_hole_merges_into_ten_facets() {
    let t = tempfile::tempdir().unwrap();
    let tris = holed_block();
    for (name, bytes) in [
        ("holed.stl", ascii_stl(&tris)),
        ("holed_bin.stl", binary_stl(&tris)),
    ] {
        std::fs::write(t.path().join(name), bytes).unwrap();
        let d = domain(t.path(), &format!("file = \"{name}\""));
        assert_eq!(d.facets.len(), 10, "{name}");
        // numbered in order of first triangle: top, bottom, 4 sides, 4 walls
        assert_eq!(
            d.facets.iter().map(|f| f.marker).collect::<Vec<_>>(),
            (1..=10).collect::<Vec<_>>()
        );
        assert_eq!(d.facets[0].loops.len(), 2);
        assert_eq!(d.facets[1].loops.len(), 2);
        // the split corner of the bottom edge is gone: 16 corners, 24 edges
        assert_eq!((d.vertices.len(), d.edges.len()), (16, 24));
        assert!(close(d.volume(), 8.0 * 2.0));
        assert!(close(d.facet_area(0), 8.0) && close(d.facet_area(1), 8.0));
        assert!(d.facets[0].normal[2] > 0.0 && d.facets[1].normal[2] < 0.0);
        for f in 2..10 {
            assert!(close(d.facet_area(f), 2.0 * if f < 6 { 3.0 } else { 1.0 }));
        }
        triangles_cover(&d);
        assert!(d.contains([0.5, 0.5, 1.0]) && !d.contains([1.5, 1.5, 1.0]));
        // on the hole's diagonal plane and through its edges: still right
        assert!(d.contains([2.5, 2.5, 1.0]) && d.contains([1.0, 0.5, 1.0]));
        assert!(!d.contains([1.0, 1.0, 2.5]) && d.contains([2.0, 1.5, 1.0]));
    }
    // a triangle turned the wrong way inside a facet
    let mut bad = tris.clone();
    bad[1].swap(1, 2);
    assert_eq!(
        surface_error(t.path(), "bad.stl", &ascii_stl(&bad)),
        "triangles 0 and 1 run edge 0-2 the same way: the surface cannot be oriented consistently"
    );
}

#[test]
fn tetgen_poly_with_holed_facets_in_any_orientation() {
    let t = tempfile::tempdir().unwrap();
    // the frame of `box_and_extrude` as a .poly: 16 vertices, polygons in mixed orientations
    let mut s = String::from("16 3 0 0\n");
    let ring = [
        [0.0, 0.0],
        [3.0, 0.0],
        [3.0, 3.0],
        [0.0, 3.0],
        [1.0, 1.0],
        [2.0, 1.0],
        [2.0, 2.0],
        [1.0, 2.0],
    ];
    for (k, z) in [0.0, 0.5].iter().enumerate() {
        for (i, p) in ring.iter().enumerate() {
            s += &format!("{} {} {} {}\n", 8 * k + i + 1, p[0], p[1], z);
        }
    }
    s += "10 1\n";
    for k in 0..4 {
        let n = (k + 1) % 4;
        s += &format!("1 0 {}\n4 {} {} {} {}\n", k + 1, k + 1, n + 1, n + 9, k + 9);
    }
    for k in 0..4 {
        let n = (k + 1) % 4;
        s += &format!("1 0 7\n4 {} {} {} {}\n", k + 5, k + 13, n + 13, n + 5);
    }
    s += "2 1 5\n4 1 2 3 4\n4 5 6 7 8\n1 1.5 1.5 0\n";
    s += "2 1 6\n4 9 10 11 12\n4 16 15 14 13\n1 1.5 1.5 0.5\n0\n";
    std::fs::write(t.path().join("frame.poly"), s).unwrap();
    let d = domain(t.path(), "file = \"frame.poly\"");
    assert!(close(d.volume(), 4.0));
    let a = areas(&d);
    assert!(close(a[&1], 1.5) && close(a[&7], 2.0) && close(a[&5], 8.0) && close(a[&6], 8.0));
    assert!(d.facets[8].normal[2] < 0.0 && d.facets[9].normal[2] > 0.0);
    triangles_cover(&d);
}

#[test]
fn inside_test_is_exact_on_a_lattice_through_edges() {
    // the L-block's corners lie on the lattice, so many rays from lattice points graze edges
    let p = Path::new("lblock.toml");
    let text = "dimension = 3\n[geometry]\nextrude = { outer = [[0.0, 0.0], [1.0, 0.0], [1.0, 0.5], [0.5, 0.5], [0.5, 1.0], [0.0, 1.0]], height = 0.5 }\n[size]\nh = 0.1\n";
    let pr = Problem::parse(text, p).unwrap();
    let d = pr.domain3().unwrap();
    let n = 16;
    for i in -1..=n + 1 {
        for j in -1..=n + 1 {
            for k in -1..=n / 2 + 1 {
                let q = [
                    i as f64 / n as f64,
                    j as f64 / n as f64,
                    k as f64 / n as f64,
                ];
                let inside = (0.0..=1.0).contains(&q[0])
                    && (0.0..=1.0).contains(&q[1])
                    && (0.0..=0.5).contains(&q[2])
                    && !(q[0] > 0.5 && q[1] > 0.5);
                assert_eq!(d.contains(q), inside, "{q:?}");
                if inside {
                    let l = [
                        [0.0, 0.0],
                        [1.0, 0.0],
                        [1.0, 0.5],
                        [0.5, 0.5],
                        [0.5, 1.0],
                        [0.0, 1.0],
                    ];
                    let want = (0..6)
                        .map(|s| segment_distance([q[0], q[1]], l[s], l[(s + 1) % 6]))
                        .fold(q[2].min(0.5 - q[2]), f64::min);
                    let got = d.boundary_distance(q, 10.0);
                    assert!((got - want).abs() < 1e-12, "{q:?}: {got} {want}");
                }
            }
        }
    }
}

fn segment_distance(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let t = (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / (dx * dx + dy * dy)).clamp(0.0, 1.0);
    (p[0] - a[0] - t * dx).hypot(p[1] - a[1] - t * dy)
}

#[test]
fn the_3d_demos_read_with_their_elasticity() {
    for (name, volume) in [("cube3d", 64_000.0), ("lshape3d", 4800.0 * 40.0)] {
        let text = bubblemesh::demos::demo(name).unwrap();
        let p = Problem::parse(text, Path::new(name)).unwrap();
        assert!(close(p.domain3().unwrap().volume(), volume), "{name}");
        assert!(p.has_elasticity && p.elasticity.bcs.is_empty());
        let bcs = &p.elasticity3.bcs;
        assert!(!bcs.is_empty());
        for b in bcs {
            if let bubblemesh::fem::BcKind::Traction(v) = &b.kind {
                assert_eq!(v.len(), 3);
                assert!(v[0]([1.0, 2.0, 3.0]).abs() == 1.0 && v[2]([1.0, 2.0, 3.0]) == 0.0);
            }
        }
    }
    let t = tempfile::tempdir().unwrap();
    let bad = "box = { min = [0,0,0], max = [1,1,1] }\n[[bc]]\nmarker = 1\nkind = \"traction\"\nvalue = [1, 0]";
    let e = problem(t.path(), bad).unwrap_err().to_string();
    assert!(
        e.ends_with("bc[0] (marker 1): value has 2 components; 3D needs 3"),
        "{e}"
    );
    let z = "box = { min = [0,0,0], max = [1,1,1] }\n[[bc]]\nmarker = 1\nkind = \"displacement\"\nvalue = [\"z\", 0, \"x*y\"]";
    let p = problem(t.path(), z).unwrap();
    match &p.elasticity3.bcs[0].kind {
        bubblemesh::fem::BcKind::Displacement([Some(a), _, Some(c)]) => {
            assert_eq!((a([1.0, 2.0, 3.0]), c([2.0, 3.0, 0.0])), (3.0, 6.0));
        }
        _ => panic!("not a displacement"),
    }
}

/// Found by fuzzing: a binary STL vertex at 1e-44 (an f32 denormal) stopped the facet
/// triangulation with an internal error; it is a coordinate out of range, named.
#[test]
fn out_of_range_coordinates_are_input_errors() {
    let t = tempfile::tempdir().unwrap();
    let mut tris = holed_block();
    // the face x = 0 moved by 1e-44: the same solid, merged the same way
    for x in tris.iter_mut().flatten().map(|v| &mut v[0]) {
        if *x == 0.0 {
            *x = 1e-44;
        }
    }
    let e = surface_error(t.path(), "tiny.stl", &binary_stl(&tris));
    assert!(
        e.ends_with("is out of range (0, or a magnitude from 1.8e-43 to 3.2e60)"),
        "{e}"
    );
}
