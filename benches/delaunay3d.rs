//! Criterion benchmark of the 3D Delaunay kernel: random points (10^4, 10^5, 10^6, and on one
//! thread), a regular grid,
//! points on a sphere, and conforming recovery of a cube. `cargo bench --bench delaunay3d`.

use bubblemesh::delaunay::d3::{conforming_tetrahedralization, tetrahedralize, ConformingOptions};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use std::hint::black_box;

mod common;
use common::{cube_surface, grid, random, random_interior, sphere};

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
    let (mut p, s) = cube_surface(10);
    p.extend(random_interior(5000));
    let opts = ConformingOptions::default();
    g.bench_function("cube_10x10_faces_5000_interior", |b| {
        b.iter(|| conforming_tetrahedralization(black_box(&p), &s, &[], &opts).unwrap())
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
