//! Criterion benchmark of the 3D Delaunay kernel: random points (10^4, 10^5, 10^6, and on one
//! thread), a regular grid,
//! points on a sphere, and conforming recovery of a cube. `cargo bench --bench delaunay3d`.

use bubblemesh::delaunay::d3::{conforming_tetrahedralization, tetrahedralize, ConformingOptions};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use std::hint::black_box;

fn lcg(s: &mut u64) -> f64 {
    *s = s
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    (*s >> 11) as f64 / (1u64 << 53) as f64
}

fn random(n: usize) -> Vec<[f64; 3]> {
    let mut s = 12345u64;
    (0..n)
        .map(|_| [lcg(&mut s), lcg(&mut s), lcg(&mut s)])
        .collect()
}

fn grid(k: usize) -> Vec<[f64; 3]> {
    let mut p = Vec::with_capacity(k * k * k);
    for i in 0..k {
        for j in 0..k {
            for l in 0..k {
                p.push([i as f64, j as f64, l as f64]);
            }
        }
    }
    p
}

fn sphere(n: usize) -> Vec<[f64; 3]> {
    let g = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    (0..n)
        .map(|i| {
            let z = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
            let r = (1.0 - z * z).sqrt();
            [r * (g * i as f64).cos(), r * (g * i as f64).sin(), z]
        })
        .collect()
}

/// A cube of side 1 with a k x k grid of squares per face (two triangles each) and random
/// interior points.
fn cube_surface(k: u32, interior: usize) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    let mut pts = Vec::new();
    let mut index = std::collections::BTreeMap::new();
    let mut id = |c: [u32; 3], pts: &mut Vec<[f64; 3]>| {
        *index.entry(c).or_insert_with(|| {
            pts.push(c.map(|x| x as f64 / k as f64));
            (pts.len() - 1) as u32
        })
    };
    let mut tris = Vec::new();
    for axis in 0..3 {
        for side in 0..2u32 {
            for i in 0..k {
                for j in 0..k {
                    let corner = |a: u32, b: u32| {
                        let mut c = [0; 3];
                        c[axis] = side * k;
                        c[(axis + 1) % 3] = a;
                        c[(axis + 2) % 3] = b;
                        c
                    };
                    let q = [
                        corner(i, j),
                        corner(i + 1, j),
                        corner(i + 1, j + 1),
                        corner(i, j + 1),
                    ];
                    let v: Vec<u32> = q.iter().map(|&c| id(c, &mut pts)).collect();
                    // Counter-clockwise seen from outside on the far side, reversed on the near.
                    if side == 1 {
                        tris.push([v[0], v[1], v[2]]);
                        tris.push([v[0], v[2], v[3]]);
                    } else {
                        tris.push([v[0], v[2], v[1]]);
                        tris.push([v[0], v[3], v[2]]);
                    }
                }
            }
        }
    }
    let mut s = 7u64;
    for _ in 0..interior {
        pts.push([
            0.05 + 0.9 * lcg(&mut s),
            0.05 + 0.9 * lcg(&mut s),
            0.05 + 0.9 * lcg(&mut s),
        ]);
    }
    (pts, tris)
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("tetrahedralize");
    g.sample_size(10);
    // The same algorithm on one thread: what the parallel passes of the large rounds buy.
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    for n in [10_000usize, 100_000, 1_000_000] {
        let p = random(n);
        g.bench_with_input(BenchmarkId::new("random", n), &p, |b, p| {
            b.iter(|| tetrahedralize(black_box(p)).unwrap())
        });
        if n >= 100_000 {
            g.bench_with_input(BenchmarkId::new("random_1_thread", n), &p, |b, p| {
                b.iter(|| one.install(|| tetrahedralize(black_box(p)).unwrap()))
            });
        }
    }
    let p = grid(30);
    g.bench_with_input(BenchmarkId::new("grid", p.len()), &p, |b, p| {
        b.iter(|| tetrahedralize(black_box(p)).unwrap())
    });
    let p = sphere(10_000);
    g.bench_with_input(BenchmarkId::new("sphere", p.len()), &p, |b, p| {
        b.iter(|| tetrahedralize(black_box(p)).unwrap())
    });
    g.finish();

    let mut g = c.benchmark_group("conforming");
    g.sample_size(10);
    let (p, s) = cube_surface(10, 5000);
    let opts = ConformingOptions::default();
    g.bench_function("cube_10x10_faces_5000_interior", |b| {
        b.iter(|| conforming_tetrahedralization(black_box(&p), &s, &[], &opts).unwrap())
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
