//! Timings of `tetrahedralize` on random points (ignored by default; run with `--ignored
//! --nocapture`). `D3_POINTS=file.node` times the points of a TetGen `.node` file instead (the
//! file `benches/tetgen_compare.py` writes), `D3_REPS` sets the number of runs (default 5).
//! Reading the file is not timed.

use bubblemesh::delaunay::d3::tetrahedralize;
use std::time::Instant;

fn lcg(s: &mut u64) -> f64 {
    *s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    (*s >> 11) as f64 / (1u64 << 53) as f64
}

fn read_node(path: &str) -> Vec<[f64; 3]> {
    let text = std::fs::read_to_string(path).expect("read .node");
    let mut lines = text
        .lines()
        .map(|l| l.split('#').next().unwrap().trim())
        .filter(|l| !l.is_empty());
    let n: usize = lines.next().unwrap().split_whitespace().next().unwrap().parse().unwrap();
    lines
        .take(n)
        .map(|l| {
            let v: Vec<f64> = l.split_whitespace().skip(1).take(3).map(|x| x.parse().unwrap()).collect();
            [v[0], v[1], v[2]]
        })
        .collect()
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn time(points: &[[f64; 3]], reps: usize) -> (f64, usize) {
    let mut secs = Vec::new();
    let mut nt = 0;
    for _ in 0..reps {
        let t0 = Instant::now();
        let t = tetrahedralize(points).unwrap();
        secs.push(t0.elapsed().as_secs_f64());
        nt = t.tets.len();
    }
    (median(secs), nt)
}

#[test]
#[ignore]
fn timing() {
    let reps: usize = std::env::var("D3_REPS").ok().and_then(|s| s.parse().ok()).unwrap_or(5);
    if let Ok(path) = std::env::var("D3_POINTS") {
        let p = read_node(&path);
        let (s, nt) = time(&p, reps);
        println!("points={} tets={nt} seconds={s:.4}", p.len());
        return;
    }
    for n in [10_000usize, 100_000, 1_000_000] {
        let mut s = 12345u64;
        let p: Vec<[f64; 3]> = (0..n).map(|_| [lcg(&mut s), lcg(&mut s), lcg(&mut s)]).collect();
        let (t, nt) = time(&p, reps);
        println!("points={n} tets={nt} median_seconds={t:.4} per_point_us={:.3}", 1e6 * t / n as f64);
    }
}

#[test]
#[ignore]
fn work_counts() {
    for n in [10_000usize, 100_000, 1_000_000] {
        let mut s = 12345u64;
        let p: Vec<[f64; 3]> = (0..n).map(|_| [lcg(&mut s), lcg(&mut s), lcg(&mut s)]).collect();
        let b = bubblemesh::delaunay::d3::build(&p).unwrap();
        let st = b.kernel.stats;
        println!("n={n} cavity/pt={:.2} bnd/pt={:.2} walk/pt={:.2}", st[0] as f64 / n as f64, st[1] as f64 / n as f64, st[2] as f64 / n as f64);
    }
}

#[test]
#[ignore]
fn one_run() {
    let n: usize = std::env::var("D3_N").ok().and_then(|s| s.parse().ok()).unwrap_or(100_000);
    let mut s = 12345u64;
    let p: Vec<[f64; 3]> = (0..n).map(|_| [lcg(&mut s), lcg(&mut s), lcg(&mut s)]).collect();
    let t0 = Instant::now();
    let t = tetrahedralize(&p).unwrap();
    println!("n={n} tets={} seconds={:.4}", t.tets.len(), t0.elapsed().as_secs_f64());
}
