//! Exactness and topology of the 3D Delaunay kernel on random, gridded and cospherical points.

use bubblemesh::delaunay::d3::{build, tetrahedralize, D3Error, Delaunay3, Tetrahedralization};
use std::collections::HashMap;

// The point sets the benchmark and the timing example use too.
#[path = "../benches/common/mod.rs"]
mod common;
use common::{grid, lcg, sphere};

fn random(n: usize, seed: u64) -> Vec<[f64; 3]> {
    let mut s = seed;
    (0..n)
        .map(|_| [lcg(&mut s), lcg(&mut s), lcg(&mut s)])
        .collect()
}

fn check(points: &[[f64; 3]]) -> usize {
    let b = build(points).unwrap();
    b.kernel.sanity_check().unwrap();
    b.kernel.check_delaunay().unwrap();
    b.kernel.finite_tets().len()
}

#[test]
fn random_small() {
    for seed in 0..20 {
        check(&random(200, seed));
    }
    check(&random(20000, 99));
}

#[test]
fn grid_small() {
    check(&grid(3));
    check(&grid(10));
}

#[test]
fn cube_corners() {
    let t = tetrahedralize(&grid(2)).unwrap();
    assert!(t.tets.len() == 5 || t.tets.len() == 6);
}

#[test]
fn tiny() {
    for n in 4..40 {
        let p = random(n, 5);
        let b = build(&p).unwrap();
        if let Err(e) = b.kernel.sanity_check() {
            panic!("n={n}: {e}");
        }
    }
}

/// The points of a cube-corner/axis set that lie exactly on the sphere of radius 5 (integer
/// solutions of x^2 + y^2 + z^2 = 25): exactly cospherical.
fn exact_sphere() -> Vec<[f64; 3]> {
    let mut p = Vec::new();
    for x in -5i32..=5 {
        for y in -5i32..=5 {
            for z in -5i32..=5 {
                if x * x + y * y + z * z == 25 {
                    p.push([x as f64, y as f64, z as f64]);
                }
            }
        }
    }
    p
}

/// Checks the output alone, without the kernel: positive tets, every interior face shared by
/// exactly two tets, Euler's formula for a ball, and the plain (unperturbed) empty-sphere
/// property across every interior face: the opposite vertex is never strictly inside.
fn c3(p: &[f64; 3]) -> robust::Coord3D<f64> {
    robust::Coord3D {
        x: p[0],
        y: p[1],
        z: p[2],
    }
}

/// The kernel's conventions, from `robust` alone (the checks must not share the kernel's
/// filters): 1 for a positive tet, and for a point strictly inside the circumsphere.
fn orient_ref(a: &[f64; 3], b: &[f64; 3], c: &[f64; 3], d: &[f64; 3]) -> i32 {
    let s = -robust::orient3d(c3(a), c3(b), c3(c), c3(d));
    (s > 0.0) as i32 - (s < 0.0) as i32
}

fn insphere_ref(a: &[f64; 3], b: &[f64; 3], c: &[f64; 3], d: &[f64; 3], e: &[f64; 3]) -> i32 {
    let s = -robust::insphere(c3(a), c3(b), c3(c), c3(d), c3(e));
    (s > 0.0) as i32 - (s < 0.0) as i32
}

fn check_output(t: &Tetrahedralization) {
    let p = &t.points;
    let fv = [[1, 2, 3], [0, 3, 2], [0, 1, 3], [0, 2, 1]];
    let mut faces: HashMap<[u32; 3], Vec<(usize, usize)>> = HashMap::new();
    let mut edges = Vec::new();
    for (i, w) in t.tets.iter().enumerate() {
        let q = w.map(|v| &p[v as usize]);
        assert_eq!(
            orient_ref(q[0], q[1], q[2], q[3]),
            1,
            "tet {w:?} not positive"
        );
        for (f, fv) in fv.iter().enumerate() {
            let mut k = [w[fv[0]], w[fv[1]], w[fv[2]]];
            k.sort_unstable();
            faces.entry(k).or_default().push((i, f));
        }
        for a in 0..4 {
            for b in a + 1..4 {
                edges.push((w[a].min(w[b]), w[a].max(w[b])));
            }
        }
    }
    for (k, v) in &faces {
        assert!(v.len() <= 2, "face {k:?} in {} tets", v.len());
        if v.len() == 2 {
            let (t0, f0) = v[0];
            let (t1, f1) = v[1];
            let w = t.tets[t0];
            let d = t.tets[t1][f1];
            let q = w.map(|v| &p[v as usize]);
            assert!(
                insphere_ref(q[0], q[1], q[2], q[3], &p[d as usize]) <= 0,
                "vertex {d} inside sphere of {w:?}"
            );
            let _ = f0;
        }
    }
    edges.sort_unstable();
    edges.dedup();
    let mut used: Vec<u32> = t.tets.iter().flatten().copied().collect();
    used.sort_unstable();
    used.dedup();
    assert_eq!(
        used.len() + t.duplicates.len(),
        t.points.len(),
        "some point unused"
    );
    let chi = used.len() as i64 - edges.len() as i64 + faces.len() as i64 - t.tets.len() as i64;
    assert_eq!(chi, 1, "Euler characteristic");
}

#[test]
fn random_output_is_delaunay() {
    for (n, seed) in [(100, 1), (5000, 2), (30000, 3)] {
        check_output(&tetrahedralize(&random(n, seed)).unwrap());
    }
}

#[test]
fn grid_100k_points() {
    // 47^3 = 103 823 points of a regular grid: every cube has 8 cospherical corners.
    let p = grid(47);
    let b = build(&p).unwrap();
    b.kernel.sanity_check().unwrap();
    b.kernel.check_delaunay().unwrap();
    let t = tetrahedralize(&p).unwrap();
    check_output(&t);
    println!("grid 47^3: {} points, {} tets", p.len(), t.tets.len());
}

#[test]
fn sphere_points() {
    // 10^5 points on a sphere, all on the hull and nearly cospherical: the exact empty-sphere
    // test on every tet (through the parallel rounds).
    let p = sphere(100_000);
    assert_eq!(check(&p), tetrahedralize(&p).unwrap().tets.len());
    for n in [10, 1000, 20000] {
        let p = sphere(n);
        check(&p);
        check_output(&tetrahedralize(&p).unwrap());
    }
    // Exactly cospherical (30 integer points on a sphere), plus the centre.
    let mut p = exact_sphere();
    check(&p);
    check_output(&tetrahedralize(&p).unwrap());
    p.push([0.0, 0.0, 0.0]);
    check(&p);
    check_output(&tetrahedralize(&p).unwrap());
}

#[test]
fn grid_with_random_and_sphere_mix() {
    let mut p = grid(12);
    p.extend(random(500, 9).iter().map(|q| q.map(|x| 11.0 * x)));
    p.extend(sphere(300).iter().map(|q| q.map(|x| 5.5 + 3.0 * x)));
    check(&p);
    check_output(&tetrahedralize(&p).unwrap());
}

#[test]
fn tiny_grids_and_slabs() {
    // Thin slabs: two planes of grid points, many coplanar hull faces.
    let mut p = Vec::new();
    for i in 0..10 {
        for j in 0..10 {
            for k in 0..2 {
                p.push([i as f64, j as f64, k as f64]);
            }
        }
    }
    check(&p);
    for k in 2..6 {
        check(&grid(k));
    }
}

#[test]
fn duplicates_are_merged_and_reported() {
    let mut p = random(500, 4);
    p.push(p[10]);
    p.push(p[20]);
    p.push(p[10]);
    let t = tetrahedralize(&p).unwrap();
    assert_eq!(t.duplicates, vec![[500, 10], [501, 20], [502, 10]]);
    check_output(&t);
}

#[test]
fn errors() {
    assert_eq!(tetrahedralize(&random(3, 1)), Err(D3Error::TooFewPoints(3)));
    let flat: Vec<[f64; 3]> = (0..20).map(|i| [i as f64, (i * i) as f64, 0.0]).collect();
    assert_eq!(tetrahedralize(&flat), Err(D3Error::AllCoplanar));
    let mut p = random(10, 1);
    p[7][1] = f64::NAN;
    assert_eq!(tetrahedralize(&p), Err(D3Error::NonFinite { index: 7 }));
}

/// The user-facing error prints the kernel's message behind its context, is bad input (exit
/// code 2), and keeps the typed kernel error as its source.
#[test]
fn errors_reach_the_user_typed() {
    let e = bubblemesh::Error::from(D3Error::TooFewPoints(3)).context("few.node");
    assert_eq!(e.to_string(), "few.node: need at least 4 points, got 3");
    assert!(e.is_input());
    // the kernel's typed error is in the source chain, under the file's context
    let source = std::iter::successors(std::error::Error::source(&e), |s| s.source())
        .find_map(|s| s.downcast_ref::<D3Error>());
    assert_eq!(source, Some(&D3Error::TooFewPoints(3)));
    let plain = bubblemesh::Error::from(D3Error::AllCoplanar);
    assert_eq!(
        plain.to_string(),
        "all points are coplanar: no tetrahedron can be formed"
    );
}

#[test]
fn deterministic_output() {
    let p = random(20000, 8);
    assert_eq!(tetrahedralize(&p).unwrap(), tetrahedralize(&p).unwrap());
    let g = grid(15);
    assert_eq!(tetrahedralize(&g).unwrap(), tetrahedralize(&g).unwrap());
}

#[test]
fn same_tets_as_any_order_for_random() {
    // Random points are in general position: the Delaunay tetrahedralization is unique, so a
    // permuted input must give the same tets.
    let p = random(3000, 6);
    let a = tetrahedralize(&p).unwrap();
    let mut q = p.clone();
    q.reverse();
    let b = tetrahedralize(&q).unwrap();
    let n = p.len() as u32 - 1;
    let norm = |t: &[[u32; 4]], flip: bool| {
        let mut v: Vec<[u32; 4]> = t
            .iter()
            .map(|w| {
                let mut k = w.map(|x| if flip { n - x } else { x });
                k.sort_unstable();
                k
            })
            .collect();
        v.sort_unstable();
        v
    };
    assert_eq!(norm(&a.tets, false), norm(&b.tets, true));
}

fn sorted_tets(tets: &[[u32; 4]]) -> Vec<[u32; 4]> {
    let mut v: Vec<[u32; 4]> = tets
        .iter()
        .map(|w| {
            let mut k = *w;
            k.sort_unstable();
            k
        })
        .collect();
    v.sort_unstable();
    v
}

/// The parallel passes of the large BRIO rounds against one-by-one serial insertion of the same
/// points in the same order: the Delaunay tetrahedralization of points in general position is
/// unique, so the tet sets must agree. 300k points give a last round of 262k, postponed points
/// in every pass and a serial tail, all of which must be exercised here.
#[test]
fn parallel_rounds_match_serial_insertion() {
    let p = random(300_000, 21);
    let b = build(&p).unwrap();
    let postponed = b.kernel.stats()[3];
    assert!(postponed > 20_000, "only {postponed} postponed");
    b.kernel.sanity_check().unwrap();
    b.kernel.check_delaunay().unwrap();
    let pts = b.kernel.points().to_vec();
    let mut serial = Delaunay3::new(pts, [0, 1, 2, 3]);
    for i in 4..p.len() as u32 {
        serial.insert(i);
    }
    assert_eq!(serial.stats()[3], 0);
    assert_eq!(
        sorted_tets(&serial.finite_tets()),
        sorted_tets(&b.kernel.finite_tets())
    );
}

/// The same bytes on 1, 2 and 3 threads: with one parallel pass (50k points, a last round of
/// 43.75k), and with three passes and a serial tail (200k).
#[test]
fn same_bytes_whatever_the_thread_count() {
    for (n, seed) in [(50_000, 11), (200_000, 12)] {
        let p = random(n, seed);
        let run = |threads: usize| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| tetrahedralize(&p).unwrap())
        };
        let one = run(1);
        assert_eq!(one, run(2));
        assert_eq!(one, run(3));
    }
}

/// Duplicates inside a parallel round, and points on a sphere (every one on the hull, so the
/// regions meet through ghost tets everywhere).
#[test]
fn parallel_rounds_with_duplicates_and_on_a_sphere() {
    let mut p = random(100_000, 5);
    let copies: Vec<usize> = (0..50).map(|i| i * 1999).collect();
    for &i in &copies {
        p.push(p[i]);
    }
    let t = tetrahedralize(&p).unwrap();
    let expect: Vec<[u32; 2]> = copies
        .iter()
        .enumerate()
        .map(|(k, &i)| [(100_000 + k) as u32, i as u32])
        .collect();
    assert_eq!(t.duplicates, expect);
    check_output(&t);
    let s = sphere(40_000);
    let b = build(&s).unwrap();
    assert!(b.kernel.stats()[3] > 0);
    b.kernel.sanity_check().unwrap();
    b.kernel.check_delaunay().unwrap();
    check_output(&tetrahedralize(&s).unwrap());
}

/// Awkward distributions through the parallel rounds (40k points, a last round of 35k): a
/// dense cluster inside sparse points, half the points repeated, all but a few points on one
/// plane, half the points on one line, and a thin needle. Each must pass the topology and exact
/// empty-sphere checks, give the same bytes on 1 and 2 threads, and report its duplicates.
#[test]
fn parallel_rounds_on_awkward_distributions() {
    let n = 40_000;
    let mut s = 99u64;
    let mut r = || lcg(&mut s);
    let cluster: Vec<[f64; 3]> = (0..n)
        .map(|i| {
            let c = if i % 10 == 0 { 1.0 } else { 1e-4 };
            [c * r(), c * r(), c * r()]
        })
        .collect();
    let base = random(n / 2, 31);
    let repeated: Vec<[f64; 3]> = base.iter().chain(base.iter()).copied().collect();
    let plane: Vec<[f64; 3]> = (0..n)
        .map(|i| [r(), r(), if i % 1000 == 0 { r() } else { 0.5 }])
        .collect();
    // Half on one line (points on two skew lines would give a quadratic number of tets).
    let line: Vec<[f64; 3]> = (0..n)
        .map(|i| {
            if i % 2 == 0 {
                [r(), 0.5, 0.5]
            } else {
                [r(), r(), r()]
            }
        })
        .collect();
    let needle: Vec<[f64; 3]> = (0..n).map(|_| [r(), 1e-3 * r(), 1e-3 * r()]).collect();
    for (name, p) in [
        ("cluster", cluster),
        ("repeated", repeated),
        ("plane", plane),
        ("line", line),
        ("needle", needle),
    ] {
        let b = build(&p).unwrap();
        b.kernel
            .sanity_check()
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        b.kernel
            .check_delaunay()
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        let one = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap()
            .install(|| tetrahedralize(&p).unwrap());
        let two = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap()
            .install(|| tetrahedralize(&p).unwrap());
        assert_eq!(one, two, "{name}: thread counts differ");
        // Every duplicate names an equal point with a smaller index, and each distinct point
        // is either in a tet or a duplicate.
        for &[d, k] in &one.duplicates {
            assert!(
                k < d && p[k as usize] == p[d as usize],
                "{name}: {d} -> {k}"
            );
        }
        let mut used = vec![false; p.len()];
        for w in &one.tets {
            for &v in w {
                used[v as usize] = true;
            }
        }
        let dups: std::collections::HashSet<u32> = one.duplicates.iter().map(|d| d[0]).collect();
        for (i, u) in used.iter().enumerate() {
            assert!(
                *u != dups.contains(&(i as u32)),
                "{name}: point {i} used {u}, duplicate {}",
                dups.contains(&(i as u32))
            );
        }
        if name == "repeated" {
            assert_eq!(one.duplicates.len(), n / 2);
        }
        println!(
            "{name}: {} tets, {} duplicates, {} postponed",
            one.tets.len(),
            one.duplicates.len(),
            b.kernel.stats()[3]
        );
    }
}
