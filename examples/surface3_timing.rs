//! Figures of the 3D mesher's surface bubbles (`mesher::pack_surface`) on the referee's cube
//! (h = 0.1 and 0.04) and lblock (the L extruded by 0.5 under its graded expression), and on
//! two graded boxes: bubble counts per kind, surface triangle q, edges in [0.7, 1.4] h, the
//! curve intervals against h at their middle, and the median wall seconds of 3 runs.
//!
//! ```text
//! cargo run --release --example surface3_timing
//! ```

use bubblemesh::geometry::Domain3;
use bubblemesh::mesher::pack_surface;
use bubblemesh::packing::{Constraint, PackingParams};
use bubblemesh::size::{Expr, SizeField};

fn lblock() -> Domain3 {
    let outer = [
        [0.0, 0.0],
        [1.0, 0.0],
        [1.0, 0.5],
        [0.5, 0.5],
        [0.5, 1.0],
        [0.0, 1.0],
    ];
    let mut v = Vec::new();
    for z in [0.0, 0.5] {
        v.extend(outer.iter().map(|p| [p[0], p[1], z]));
    }
    let n = outer.len() as u32;
    let mut f = vec![
        (vec![(0..n).rev().collect::<Vec<u32>>()], 1),
        (vec![(n..2 * n).collect()], 2),
    ];
    for i in 0..n {
        let j = (i + 1) % n;
        f.push((vec![vec![i, j, n + j, n + i]], 3 + i as i32));
    }
    Domain3::from_facets(v, f).unwrap()
}

fn main() {
    let cube = Domain3::cuboid([0.0; 3], [1.0; 3]).unwrap();
    let expr = |s: &str| SizeField::expr(Expr::parse(s).unwrap());
    let cases = vec![
        ("cube h=0.1", cube.clone(), SizeField::uniform(0.1).unwrap()),
        (
            "cube h=0.04",
            cube.clone(),
            SizeField::uniform(0.04).unwrap(),
        ),
        (
            "lblock",
            lblock(),
            expr("min(0.1, 0.02 + 0.3*sqrt((x-0.5)^2 + (y-0.5)^2))"),
        ),
        (
            "box 0.02+0.18x",
            cube.clone(),
            expr("0.02 + 0.18*x + 0.02*(y + z)"),
        ),
        ("box 0.01+0.3x^2", cube, expr("0.01 + 0.3*x*x")),
    ];
    let dist = |a: [f64; 3], b: [f64; 3]| {
        ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
    };
    for (name, d, size) in cases {
        let mut secs = Vec::new();
        let mut last = None;
        for _ in 0..3 {
            let run = pack_surface(&d, &size, &PackingParams::default(), &mut |_| {}).unwrap();
            secs.push(run.1.seconds);
            last = Some(run);
        }
        secs.sort_by(f64::total_cmp);
        let (m, r) = last.unwrap();
        let p = &m.bubbles.pos;
        let (mut lo, mut hi) = (f64::INFINITY, 0f64);
        for (e, edge) in d.edges.iter().enumerate() {
            let mut chain = vec![edge.ends[0] as usize];
            chain.extend(
                (0..m.bubbles.len())
                    .filter(|&i| m.bubbles.constraint[i] == Constraint::Edge(e as u32)),
            );
            chain.push(edge.ends[1] as usize);
            for w in chain.windows(2) {
                let (a, b) = (p[w[0]], p[w[1]]);
                let ratio = dist(a, b) / size.h(&[0, 1, 2].map(|k| 0.5 * (a[k] + b[k])));
                (lo, hi) = (lo.min(ratio), hi.max(ratio));
            }
        }
        println!(
            "{name}: bubbles {} corner + {} curve + {} face, {} triangles, q min {:.3} mean {:.4}, \
             edges in band {:.4}, curve intervals {lo:.3}-{hi:.3} h, {:.3} s (median of 3)",
            r.corners, r.curve, r.face, r.triangles, r.q_min, r.q_mean, r.edges_in_band, secs[1]
        );
    }
}
