//! Timings of `tetrahedralize` on random points (ignored by default; run with `--ignored
//! --nocapture`). `D3_POINTS=file.node` times the points of a TetGen `.node` file instead (the
//! file `benches/tetgen_compare.py` writes), `D3_REPS` sets the number of runs (default 5).
//! Reading the file is not timed.

use bubblemesh::delaunay::d3::tetrahedralize;
use std::time::Instant;

fn lcg(s: &mut u64) -> f64 {
    *s = s
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    (*s >> 11) as f64 / (1u64 << 53) as f64
}

fn read_node(path: &str) -> Vec<[f64; 3]> {
    let text = std::fs::read_to_string(path).expect("read .node");
    let mut lines = text
        .lines()
        .map(|l| l.split('#').next().unwrap().trim())
        .filter(|l| !l.is_empty());
    let n: usize = lines
        .next()
        .unwrap()
        .split_whitespace()
        .next()
        .unwrap()
        .parse()
        .unwrap();
    lines
        .take(n)
        .map(|l| {
            let v: Vec<f64> = l
                .split_whitespace()
                .skip(1)
                .take(3)
                .map(|x| x.parse().unwrap())
                .collect();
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
    let reps: usize = std::env::var("D3_REPS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(5);
    if let Ok(path) = std::env::var("D3_POINTS") {
        let p = read_node(&path);
        let (s, nt) = time(&p, reps);
        println!("points={} tets={nt} seconds={s:.4}", p.len());
        return;
    }
    for n in [10_000usize, 100_000, 1_000_000] {
        let mut s = 12345u64;
        let p: Vec<[f64; 3]> = (0..n)
            .map(|_| [lcg(&mut s), lcg(&mut s), lcg(&mut s)])
            .collect();
        let (t, nt) = time(&p, reps);
        println!(
            "points={n} tets={nt} median_seconds={t:.4} per_point_us={:.3}",
            1e6 * t / n as f64
        );
    }
}

#[test]
#[ignore]
fn work_counts() {
    for n in [10_000usize, 100_000, 1_000_000] {
        let mut s = 12345u64;
        let p: Vec<[f64; 3]> = (0..n)
            .map(|_| [lcg(&mut s), lcg(&mut s), lcg(&mut s)])
            .collect();
        let b = bubblemesh::delaunay::d3::build(&p).unwrap();
        let st = b.kernel.stats;
        println!(
            "n={n} cavity/pt={:.2} bnd/pt={:.2} walk/pt={:.2}",
            st[0] as f64 / n as f64,
            st[1] as f64 / n as f64,
            st[2] as f64 / n as f64
        );
    }
}

#[test]
#[ignore]
fn one_run() {
    let n: usize = std::env::var("D3_N")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(100_000);
    let mut s = 12345u64;
    let p: Vec<[f64; 3]> = (0..n)
        .map(|_| [lcg(&mut s), lcg(&mut s), lcg(&mut s)])
        .collect();
    let t0 = Instant::now();
    let t = tetrahedralize(&p).unwrap();
    println!(
        "n={n} tets={} seconds={:.4}",
        t.tets.len(),
        t0.elapsed().as_secs_f64()
    );
}

#[test]
#[ignore]
fn sphere_run() {
    let n: usize = std::env::var("D3_N")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(100_000);
    let g = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    let p: Vec<[f64; 3]> = (0..n)
        .map(|i| {
            let z = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
            let r = (1.0 - z * z).sqrt();
            [r * (g * i as f64).cos(), r * (g * i as f64).sin(), z]
        })
        .collect();
    let t0 = Instant::now();
    let b = bubblemesh::delaunay::d3::build(&p).unwrap();
    let secs = t0.elapsed().as_secs_f64();
    b.kernel.sanity_check().unwrap();
    b.kernel.check_delaunay().unwrap();
    let st = b.kernel.stats;
    println!("sphere n={n} tets={} seconds={secs:.3} cavity/pt={:.1} (sanity and empty-sphere checks passed)", b.kernel.finite_tets().len(), st[0] as f64 / n as f64);
}

#[test]
#[ignore]
fn phases() {
    let n: usize = std::env::var("D3_N")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1_000_000);
    let mut s = 12345u64;
    let p: Vec<[f64; 3]> = (0..n)
        .map(|_| [lcg(&mut s), lcg(&mut s), lcg(&mut s)])
        .collect();
    let t0 = Instant::now();
    let o = bubblemesh::delaunay::d3::sort::brio_order(&p, 1);
    let t1 = t0.elapsed().as_secs_f64();
    let t0 = Instant::now();
    let b = bubblemesh::delaunay::d3::build(&p).unwrap();
    let t2 = t0.elapsed().as_secs_f64();
    let t0 = Instant::now();
    let t = b.kernel.finite_tets();
    let t3 = t0.elapsed().as_secs_f64();
    println!(
        "n={n} sort={t1:.3} build={t2:.3} extract={t3:.3} ({} {})",
        o.len(),
        t.len()
    );
}
