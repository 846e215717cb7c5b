//! The surface bubbles of the 3D mesher (mesher::pack_surface): on boxes, an extruded L with a
//! through-hole, tilted solids and a graded field, the surface is a closed, outward, planar
//! triangulation that covers every facet exactly, with edges near h, the same on 1 and 2
//! threads.

use bubblemesh::delaunay::d3::{conforming_tetrahedralization, ConformingOptions};
use bubblemesh::geometry::Domain3;
use bubblemesh::mesher::{pack_surface, SurfaceMesh, SurfaceReport};
use bubblemesh::packing::{Constraint, PackingParams};
use bubblemesh::size::{Expr, SizeField};
use std::collections::BTreeMap;

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn norm(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}

fn pack(d: &Domain3, size: &SizeField) -> (SurfaceMesh, SurfaceReport) {
    try_pack(d, size).unwrap()
}

fn try_pack(d: &Domain3, size: &SizeField) -> bubblemesh::Result<(SurfaceMesh, SurfaceReport)> {
    pack_surface(d, size, &PackingParams::default(), &mut |_| {})
}

/// A facet's area: its loops' Newell vector areas along its normal (holes run the other way).
fn facet_area(d: &Domain3, f: usize) -> f64 {
    let facet = &d.facets[f];
    let mut a = 0.0;
    for l in &facet.loops {
        let o = d.vertices[l[0] as usize];
        for i in 1..l.len() - 1 {
            let c = cross(
                sub(d.vertices[l[i] as usize], o),
                sub(d.vertices[l[i + 1] as usize], o),
            );
            a += 0.5 * dot(c, facet.normal);
        }
    }
    a
}

/// Every property the 3D mesher relies on; returns the fraction of edges in [0.7, 1.4] h.
fn check(d: &Domain3, size: &SizeField, m: &SurfaceMesh, r: &SurfaceReport) -> f64 {
    let p = &m.bubbles.pos;
    let (lo, hi) = d.bounding_box();
    let diam = norm(sub(hi, lo));
    let nv = d.vertices.len();
    // bubbles: corners (fixed, at their vertex), curve bubbles by edge, facet bubbles by facet
    assert_eq!(m.bubbles.len(), r.corners + r.curve + r.face);
    assert_eq!((r.corners, r.triangles), (nv, m.triangles.len()));
    let mut last = (0, 0u32);
    for (i, c) in m.bubbles.constraint.iter().enumerate() {
        let rank = match *c {
            Constraint::Fixed => {
                assert_eq!(p[i], d.vertices[i], "corner {i}");
                (0, i as u32)
            }
            Constraint::Edge(e) => {
                assert!(i >= nv && i < nv + r.curve);
                let [a, b] = d.edges[e as usize].ends.map(|v| d.vertices[v as usize]);
                let off = norm(cross(sub(p[i], a), sub(b, a))) / norm(sub(b, a));
                assert!(off < 1e-12 * diam, "curve bubble {i} is {off} off edge {e}");
                (1, e)
            }
            Constraint::Face(f) => {
                assert!(i >= nv + r.curve);
                (2, f)
            }
            c => panic!("bubble {i} is {c:?}"),
        };
        assert!(rank >= last, "bubble {i} out of order");
        last = rank;
    }
    // closed: every edge in exactly two triangles, once in each direction
    let mut directed: BTreeMap<[u32; 2], usize> = BTreeMap::new();
    for t in &m.triangles {
        for k in 0..3 {
            *directed.entry([t[k], t[(k + 1) % 3]]).or_default() += 1;
        }
    }
    for (e, n) in &directed {
        assert_eq!(*n, 1, "edge {e:?} used {n} times in one direction");
        assert_eq!(
            directed.get(&[e[1], e[0]]),
            Some(&1),
            "edge {e:?} unmatched"
        );
    }
    // each triangle on its facet's plane, positive along the outward normal, not flat
    let mut area = vec![0.0; d.facets.len()];
    let mut volume = 0.0;
    for (k, t) in m.triangles.iter().enumerate() {
        let f = m.facet_of[k] as usize;
        assert_eq!(m.markers[k], d.facets[f].marker);
        let fr = d.facet_frame(f);
        let [a, b, c] = t.map(|v| p[v as usize]);
        for (v, x) in t.iter().zip([a, b, c]) {
            let dist = dot(sub(x, fr.origin), fr.normal).abs();
            assert!(dist < 1e-12 * diam, "node {v} is {dist} off facet {f}");
            if let Constraint::Face(g) = m.bubbles.constraint[*v as usize] {
                assert_eq!(
                    g as usize, f,
                    "node {v} of facet {g} in a triangle of facet {f}"
                );
            }
        }
        let n = cross(sub(b, a), sub(c, a));
        let a2 = dot(n, d.facets[f].normal);
        assert!(
            a2 > 1e-6 * dot(sub(b, a), sub(b, a)),
            "triangle {k} {t:?}: {a2}"
        );
        area[f] += 0.5 * a2;
        volume += dot(a, cross(b, c)) / 6.0;
    }
    for (f, a) in area.iter().enumerate() {
        let want = facet_area(d, f);
        assert!(((a - want) / want).abs() < 1e-9, "facet {f}: {a} vs {want}");
    }
    let v = d.volume();
    assert!(((volume - v) / v).abs() < 1e-9, "volume {volume} vs {v}");
    assert!(
        r.q_min > 0.3 && r.q_mean > 0.9,
        "q {} {}",
        r.q_min,
        r.q_mean
    );
    // edges in the band: the report's count, recounted
    let (mut inside, mut all) = (0, 0);
    for e in directed.keys().filter(|e| e[0] < e[1]) {
        let (a, b) = (p[e[0] as usize], p[e[1] as usize]);
        let mid = [0, 1, 2].map(|k| 0.5 * (a[k] + b[k]));
        let ratio = norm(sub(b, a)) / size.h(&mid);
        all += 1;
        if (0.7..=1.4).contains(&ratio) {
            inside += 1;
        }
    }
    let band = inside as f64 / all as f64;
    assert_eq!(band, r.edges_in_band);
    assert!(band >= 0.95, "edges in band {band}");
    band
}

/// The surface is recovered by the 3D kernel as it is: every triangle a face of the conforming
/// tetrahedralization of the surface bubbles, no Steiner point.
fn recovered_as_given(m: &SurfaceMesh) {
    let opts = ConformingOptions::default();
    let c = conforming_tetrahedralization(&m.bubbles.pos, &m.triangles, &m.markers, &opts).unwrap();
    assert!(c.complete);
    assert_eq!(c.steiner_points, 0);
    assert_eq!(c.boundary.len(), m.triangles.len());
}

/// The L-shape [0,1]^2 minus [0.5,1]^2 with the square hole [0.15,0.35]^2, extruded by 0.5,
/// facets built by hand (bottom and top with a hole loop).
fn holed_l() -> Domain3 {
    let outer = [
        [0.0, 0.0],
        [1.0, 0.0],
        [1.0, 0.5],
        [0.5, 0.5],
        [0.5, 1.0],
        [0.0, 1.0],
    ];
    // clockwise: the hole's walls face into it, out of the solid
    let hole = [[0.15, 0.15], [0.15, 0.35], [0.35, 0.35], [0.35, 0.15]];
    let mut v = Vec::new();
    for z in [0.0, 0.5] {
        v.extend(outer.iter().map(|p| [p[0], p[1], z]));
    }
    for z in [0.0, 0.5] {
        v.extend(hole.iter().map(|p| [p[0], p[1], z]));
    }
    let (no, nh) = (outer.len() as u32, hole.len() as u32);
    let (bo, to, bh, th) = (0, no, 2 * no, 2 * no + nh);
    let mut facets = Vec::new();
    let bottom_outer: Vec<u32> = (0..no).rev().map(|i| bo + i).collect();
    let bottom_hole: Vec<u32> = (0..nh).rev().map(|i| bh + i).collect();
    facets.push((vec![bottom_outer, bottom_hole], 1));
    facets.push((
        vec![
            (0..no).map(|i| to + i).collect(),
            (0..nh).map(|i| th + i).collect(),
        ],
        2,
    ));
    for (n, b, t, m) in [(no, bo, to, 10), (nh, bh, th, 20)] {
        for i in 0..n {
            let j = (i + 1) % n;
            facets.push((vec![vec![b + i, b + j, t + j, t + i]], m + i as i32));
        }
    }
    Domain3::from_facets(v, facets).unwrap()
}

/// A box rotated about a direction that is no axis, and a tetrahedron.
fn tilted() -> Vec<Domain3> {
    let b = Domain3::cuboid([0.0; 3], [1.0, 0.7, 0.5]).unwrap();
    let axis = [1.0, 2.0, 3.0].map(|x: f64| x / 14f64.sqrt());
    let (s, c) = 0.7f64.sin_cos();
    let rot = |p: [f64; 3]| {
        // Rodrigues
        let k = cross(axis, p);
        let kd = dot(axis, p) * (1.0 - c);
        [0, 1, 2].map(|i| p[i] * c + k[i] * s + axis[i] * kd)
    };
    let v: Vec<[f64; 3]> = b.vertices.iter().map(|&p| rot(p)).collect();
    let facets = b
        .facets
        .iter()
        .map(|f| (f.loops.clone(), f.marker))
        .collect();
    let boxed = Domain3::from_facets(v, facets).unwrap();
    let tv = vec![
        [0.1, 0.0, 0.0],
        [1.0, 0.2, 0.1],
        [0.3, 0.9, 0.05],
        [0.4, 0.35, 0.8],
    ];
    let tf = vec![
        (vec![vec![0, 2, 1]], 1),
        (vec![vec![0, 1, 3]], 2),
        (vec![vec![1, 2, 3]], 3),
        (vec![vec![2, 0, 3]], 4),
    ];
    vec![boxed, Domain3::from_facets(tv, tf).unwrap()]
}

#[test]
fn unit_box_at_two_sizes() {
    let d = Domain3::cuboid([0.0; 3], [1.0; 3]).unwrap();
    for h in [0.1, 0.04] {
        let size = SizeField::uniform(h).unwrap();
        let (m, r) = pack(&d, &size);
        check(&d, &size, &m, &r);
        recovered_as_given(&m);
        // 12 edges of 1/h intervals
        assert_eq!(r.curve, 12 * ((1.0 / h).round() as usize - 1));
        // six faces of a hexagonal lattice's 1 / (sqrt(3)/2 h^2) bubbles per unit area each,
        // less the half cells its outline takes (perimeter / 2h)
        let per_face = 1.0 / (0.75f64.sqrt() * h * h) - 2.0 / h;
        let face = r.face as f64 / 6.0;
        assert!(
            face > 0.85 * per_face && face < 1.1 * per_face,
            "{face} vs {per_face}"
        );
    }
}

#[test]
fn extruded_l_with_a_through_hole() {
    let d = holed_l();
    assert!((d.volume() - 0.71 * 0.5).abs() < 1e-12);
    let size = SizeField::uniform(0.05).unwrap();
    let (m, r) = pack(&d, &size);
    check(&d, &size, &m, &r);
    recovered_as_given(&m);
    // the hole's walls are facets of their own, covered like the others
    assert!(m.markers.contains(&23));
}

#[test]
fn tilted_solids() {
    for (k, d) in tilted().iter().enumerate() {
        let size = SizeField::uniform(0.08).unwrap();
        let (m, r) = pack(d, &size);
        let band = check(d, &size, &m, &r);
        assert!(band > 0.95, "solid {k}: {band}");
    }
}

#[test]
fn strongly_graded_box() {
    let d = Domain3::cuboid([0.0; 3], [1.0; 3]).unwrap();
    // tenfold along x, and along y and z on the edges where x is small
    let size = SizeField::expr(Expr::parse("0.02 + 0.18*x + 0.02*(y + z)").unwrap());
    let (m, r) = pack(&d, &size);
    check(&d, &size, &m, &r);
    // the 1D placement alone on the edges along x: each curve interval near h at its middle
    let p = &m.bubbles.pos;
    for (e, edge) in d.edges.iter().enumerate() {
        let mut chain = vec![edge.ends[0] as usize];
        chain.extend(
            (0..m.bubbles.len()).filter(|&i| m.bubbles.constraint[i] == Constraint::Edge(e as u32)),
        );
        chain.push(edge.ends[1] as usize);
        for w in chain.windows(2) {
            let (a, b) = (p[w[0]], p[w[1]]);
            let mid = [0, 1, 2].map(|k| 0.5 * (a[k] + b[k]));
            let ratio = norm(sub(b, a)) / size.h(&mid);
            assert!((0.8..1.2).contains(&ratio), "edge {e}: {ratio}");
        }
    }
}

#[test]
fn same_surface_on_one_and_two_threads() {
    let d = &tilted()[0];
    let size = SizeField::expr(Expr::parse("0.03 + 0.08*(x*x + y)").unwrap());
    let run = |n: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap();
        pool.install(|| pack(d, &size).0)
    };
    let (a, b) = (run(1), run(2));
    assert_eq!(a.triangles, b.triangles);
    assert_eq!(a.bubbles.pos, b.bubbles.pos);
    assert_eq!(a.markers, b.markers);
}

#[test]
fn a_bad_size_names_the_vertex() {
    let d = Domain3::cuboid([0.0; 3], [1.0; 3]).unwrap();
    let size = SizeField::expr(Expr::parse("x - 0.5").unwrap());
    let err = try_pack(&d, &size).unwrap_err();
    assert!(err.is_input());
    assert_eq!(
        err.to_string(),
        "vertex 0: size.expr: h = -0.5 at (0, 0, 0); sizes must be positive and finite"
    );
}

#[test]
fn a_facet_edge_that_is_no_feature_edge_is_named() {
    let mut d = Domain3::cuboid([0.0; 3], [1.0; 3]).unwrap();
    let gone = d.edges.remove(0);
    let err = try_pack(&d, &SizeField::uniform(0.25).unwrap()).unwrap_err();
    assert!(err.is_input());
    let f = gone.facets[0];
    let msg = err.to_string();
    assert!(msg.starts_with(&format!("facet {f}: its edge ")), "{msg}");
    assert!(msg.ends_with("is no feature edge of the domain"), "{msg}");
}
