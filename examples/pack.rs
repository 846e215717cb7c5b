use bubblemesh::{
    geometry::Domain2,
    packing::PackingParams,
    size::{Expr, SizeField},
};
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let which = args.get(1).map(|s| s.as_str()).unwrap_or("square");
    let h: f64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(0.02);
    let (d, size) = if which == "lshape" {
        let l = vec![
            [0.0, 0.0],
            [1.0, 0.0],
            [1.0, 0.5],
            [0.5, 0.5],
            [0.5, 1.0],
            [0.0, 1.0],
        ];
        (
            Domain2::from_loops(vec![l], vec![vec![1, 2, 3, 4, 5, 6]]).unwrap(),
            SizeField::expr(
                Expr::parse("min(0.05, 0.004 + 0.2*sqrt((x-0.5)^2 + (y-0.5)^2))").unwrap(),
            ),
        )
    } else {
        (
            Domain2::from_loops(
                vec![vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]],
                vec![vec![1, 2, 3, 4]],
            )
            .unwrap(),
            SizeField::uniform(h).unwrap(),
        )
    };
    let mut p = PackingParams::default();
    if args.iter().any(|a| a == "--no-relax") {
        p.relax = false;
    }
    let out = bubblemesh::mesh_2d(&d, &size, &p, |_| {}).unwrap();
    let m = &out.mesh;
    let mut qs: Vec<f64> = (0..m.n_elements())
        .map(|e| {
            let c = m.element_coords(e);
            let l =
                |a: [f64; 2], b: [f64; 2]| ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt();
            let (a, b, cc) = (l(c[1], c[2]), l(c[0], c[2]), l(c[0], c[1]));
            let s = 0.5 * (a + b + cc);
            let area = (s * (s - a) * (s - b) * (s - cc)).max(0.0).sqrt();
            let rin = area / s;
            let rc = a * b * cc / (4.0 * area);
            2.0 * rin / rc
        })
        .collect();
    qs.sort_by(f64::total_cmp);
    let mean = qs.iter().sum::<f64>() / qs.len() as f64;
    println!("nodes {} elements {} area {:.12} q_mean {:.4} q_min {:.4} q_p01 {:.4} seed {:.3}s relax {:.3}s tri {:.3}s {:?}",
        m.nodes.len(), m.n_elements(), m.measure(), mean, qs[0], qs[qs.len()/100], out.packing.seconds_seed, out.packing.seconds_relax, out.seconds_triangulate, out.packing);
}
