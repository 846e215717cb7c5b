//! Criterion benchmarks of the 2D mesher: the whole pipeline and its phases (seeding, the
//! relaxation with population control, the constrained Delaunay step) on the unit square and
//! the graded L-shape. Side-by-side timings against Gmsh are in `benches/compare2d.py`.

use bubblemesh::geometry::Domain2;
use bubblemesh::packing::{self, PackingParams, PackingReport};
use bubblemesh::size::{Expr, SizeField};
use criterion::{criterion_group, criterion_main, Criterion};

fn square() -> Domain2 {
    Domain2::from_loops(
        vec![vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]],
        vec![vec![1, 2, 3, 4]],
    )
    .unwrap()
}

fn lshape() -> (Domain2, SizeField) {
    let l = vec![
        [0.0, 0.0],
        [1.0, 0.0],
        [1.0, 0.5],
        [0.5, 0.5],
        [0.5, 1.0],
        [0.0, 1.0],
    ];
    let e = Expr::parse("min(0.05, 0.004 + 0.2*sqrt((x-0.5)^2 + (y-0.5)^2))").unwrap();
    (
        Domain2::from_loops(vec![l], vec![vec![1, 2, 3, 4, 5, 6]]).unwrap(),
        SizeField::expr(e),
    )
}

fn bench(c: &mut Criterion) {
    let params = PackingParams::for_dimension(2);
    let mut g = c.benchmark_group("mesh2d");
    g.sample_size(10);
    let sq = square();
    for h in [0.02, 0.008] {
        let size = SizeField::uniform(h).unwrap();
        g.bench_function(format!("square h={h}: mesh"), |b| {
            b.iter(|| bubblemesh::mesh_2d(&sq, &size, &params, |_| {}).unwrap())
        });
        g.bench_function(format!("square h={h}: seed"), |b| {
            b.iter(|| packing::seed(&sq, &size, &params).unwrap())
        });
        let seeded = packing::seed(&sq, &size, &params).unwrap();
        g.bench_function(format!("square h={h}: relax + population control"), |b| {
            b.iter(|| {
                let mut bb = seeded.clone();
                packing::pack(
                    &mut bb,
                    &sq,
                    &size,
                    &params,
                    &mut PackingReport::default(),
                    &mut |_| {},
                )
                .unwrap();
                bb
            })
        });
        let mut packed = seeded.clone();
        packing::pack(
            &mut packed,
            &sq,
            &size,
            &params,
            &mut PackingReport::default(),
            &mut |_| {},
        )
        .unwrap();
        g.bench_function(format!("square h={h}: constrained Delaunay"), |b| {
            b.iter(|| bubblemesh::triangulate_bubbles(&sq, &packed).unwrap())
        });
    }
    let (l, size) = lshape();
    g.bench_function("graded L-shape: mesh", |b| {
        b.iter(|| bubblemesh::mesh_2d(&l, &size, &params, |_| {}).unwrap())
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
