//! Exactness and topology of the 3D Delaunay kernel on random, gridded and cospherical points.

use bubblemesh::delaunay::d3::{build, tetrahedralize};

fn lcg(s: &mut u64) -> f64 {
    *s = s
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    (*s >> 11) as f64 / (1u64 << 53) as f64
}

fn random(n: usize, seed: u64) -> Vec<[f64; 3]> {
    let mut s = seed;
    (0..n)
        .map(|_| [lcg(&mut s), lcg(&mut s), lcg(&mut s)])
        .collect()
}

fn grid(k: usize) -> Vec<[f64; 3]> {
    let mut p = Vec::new();
    for i in 0..k {
        for j in 0..k {
            for l in 0..k {
                p.push([i as f64, j as f64, l as f64]);
            }
        }
    }
    p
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
