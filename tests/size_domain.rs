//! The domain's segment queries against brute force over every segment (inside test, nearest
//! boundary point with its ties, distances under a limit, the first crossing of a long
//! outline), and a size field looked at only in the domain: negative in a hole is fine,
//! negative inside is an error naming a point of the domain.

use bubblemesh::app::problem::Problem;
use bubblemesh::geometry::{closest_on_segment, dist2, point_in_loop, Domain2};
use std::path::Path;

/// A deterministic generator of numbers in [0, 1).
fn lcg(mut s: u64) -> impl FnMut() -> f64 {
    move || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// A star-shaped outline of `n` vertices with random radii, and two polygonal holes.
fn star_with_holes(n: usize, seed: u64) -> Domain2 {
    let mut rnd = lcg(seed);
    let ring = |n: usize, c: [f64; 2], r0: f64, r1: f64, rnd: &mut dyn FnMut() -> f64| {
        (0..n)
            .map(|k| {
                let t = k as f64 * std::f64::consts::TAU / n as f64;
                let r = r0 + (r1 - r0) * rnd();
                [c[0] + r * t.cos(), c[1] + r * t.sin()]
            })
            .collect::<Vec<_>>()
    };
    let outer = ring(n, [0.0, 0.0], 2.0, 3.0, &mut rnd);
    let h1 = ring(n / 4 + 3, [0.8, 0.0], 0.3, 0.5, &mut rnd);
    let h2 = ring(7, [-0.9, 0.3], 0.2, 0.4, &mut rnd);
    let markers = vec![vec![1; outer.len()], vec![2; h1.len()], vec![3; 7]];
    Domain2::from_loops(vec![outer, h1, h2], markers).unwrap()
}

fn brute_nearest(d: &Domain2, p: [f64; 2]) -> (f64, usize, [f64; 2]) {
    let mut best = (f64::INFINITY, usize::MAX, p);
    for (k, s) in d.segments.iter().enumerate() {
        let q = closest_on_segment(s.a, s.b, p);
        let e = dist2(p, q);
        if e < best.0 || (e == best.0 && k < best.1) {
            best = (e, k, q);
        }
    }
    best
}

#[test]
fn segment_queries_match_brute_force() {
    for (n, seed) in [(40, 1), (700, 2), (5000, 3)] {
        let d = star_with_holes(n, seed);
        let mut rnd = lcg(seed + 100);
        for i in 0..600 {
            let p = [7.0 * rnd() - 3.5, 7.0 * rnd() - 3.5];
            // on vertices and segment midpoints too: the ties
            let p = match i % 5 {
                0 => d.vertices[i % d.vertices.len()],
                1 => {
                    let s = &d.segments[i % d.segments.len()];
                    [0.5 * (s.a[0] + s.b[0]), 0.5 * (s.a[1] + s.b[1])]
                }
                _ => p,
            };
            let parity = (0..d.n_loops())
                .filter(|&k| point_in_loop(p, d.loop_vertices(k)))
                .count()
                % 2
                == 1;
            assert_eq!(d.contains(p), parity, "contains {p:?}");
            let (e, k, q) = brute_nearest(&d, p);
            assert_eq!(d.closest_boundary_point(p), (q, k), "nearest {p:?}");
            for limit in [1e-3f64, 0.05, 0.7, 10.0] {
                let want = (limit * limit).min(e).sqrt();
                assert_eq!(
                    d.boundary_distance(p, limit),
                    want,
                    "distance {p:?} {limit}"
                );
            }
            let skip = d.adjacent_segments(k);
            let skip = [skip[0], k, skip[1]];
            let mut e2 = 0.25f64;
            for (j, s) in d.segments.iter().enumerate() {
                if !skip.contains(&j) {
                    e2 = e2.min(dist2(p, closest_on_segment(s.a, s.b, p)));
                }
            }
            assert_eq!(d.boundary_distance_except(p, 0.5, &skip), e2.sqrt());
        }
    }
}

#[test]
fn the_first_crossing_of_a_long_outline_is_named() {
    let n = 20000;
    let mut pts: Vec<[f64; 2]> = (0..n)
        .map(|k| {
            let t = k as f64 * std::f64::consts::TAU / n as f64;
            [t.cos(), t.sin()]
        })
        .collect();
    pts.swap(12345, 12346);
    let err = Domain2::from_loops(vec![pts], vec![vec![1; n]])
        .unwrap_err()
        .to_string();
    assert!(
        err.starts_with("loop 0: self-intersecting: edge 12344 crosses edge 12346 (near ("),
        "{err}"
    );
}

const PLATE: &str = "dimension = 2\n[geometry]\nouter = [[-3,-3],[3,-3],[3,3],[-3,3]]\n";

fn plate_with(expr: &str) -> String {
    let hole: Vec<String> = (0..64)
        .map(|k| {
            let t = k as f64 * std::f64::consts::TAU / 64.0;
            format!("[{}, {}]", t.cos(), t.sin())
        })
        .collect();
    format!(
        "{PLATE}holes = [[{}]]\n[size]\nexpr = \"{expr}\"\n",
        hole.join(", ")
    )
}

#[test]
fn h_negative_only_in_a_hole_meshes() {
    let p = Problem::parse(
        &plate_with("0.1 + 0.25*(sqrt(x^2+y^2) - 1)"),
        Path::new("p.toml"),
    )
    .unwrap();
    let out = bubblemesh::mesh_2d(p.domain2(), &p.size, &p.packing, |_| {}).unwrap();
    out.mesh.sanity_check().unwrap();
    let area: f64 = out
        .mesh
        .elements
        .chunks_exact(3)
        .map(|t| {
            let [a, b, c] = [0, 1, 2].map(|i| out.mesh.nodes[t[i] as usize]);
            0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]))
        })
        .sum();
    assert!((area - p.domain2().area()).abs() < 1e-9 * area, "{area}");
}

#[test]
fn h_negative_inside_is_named_at_a_point_of_the_domain() {
    // negative for x < -2: in the plate, left of the hole
    let err = Problem::parse(&plate_with("0.25 + 0.25*(x + 1)"), Path::new("p.toml"))
        .unwrap_err()
        .to_string();
    assert_eq!(
        err,
        "p.toml: size.expr: h = -0.25 at (-3, -3); sizes must be positive and finite"
    );
    // the same field positive on the plate but negative in the hole's middle is accepted
    assert!(Problem::parse(&plate_with("0.1*(x^2 + y^2 - 0.5)"), Path::new("p.toml")).is_ok());
}
