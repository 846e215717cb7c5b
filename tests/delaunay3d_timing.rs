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

/// CPU seconds (user + system, all threads) of this process, from /proc/self/stat: on a
/// machine shared with other jobs, wall time measures the queue as much as the code.
fn cpu_seconds() -> f64 {
    let s = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    let rest = s.rsplit(')').next().unwrap_or("");
    let f: Vec<f64> = rest
        .split_whitespace()
        .map(|x| x.parse().unwrap_or(0.0))
        .collect();
    // Fields 14 and 15 of stat (utime, stime) are 12 and 13 after the command name; the clock
    // tick is 100 Hz on Linux.
    if f.len() > 13 {
        (f[11] + f[12]) / 100.0
    } else {
        f64::NAN
    }
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn time(points: &[[f64; 3]], reps: usize) -> (f64, f64, usize) {
    let mut secs = Vec::new();
    let mut cpu = Vec::new();
    let mut nt = 0;
    for _ in 0..reps {
        let c0 = cpu_seconds();
        let t0 = Instant::now();
        let t = tetrahedralize(points).unwrap();
        secs.push(t0.elapsed().as_secs_f64());
        cpu.push(cpu_seconds() - c0);
        nt = t.tets.len();
    }
    (median(secs), median(cpu), nt)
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
        let (s, c, nt) = time(&p, reps);
        println!(
            "points={} tets={nt} seconds={s:.4} cpu_seconds={c:.2}",
            p.len()
        );
        return;
    }
    for n in [10_000usize, 100_000, 1_000_000] {
        let mut s = 12345u64;
        let p: Vec<[f64; 3]> = (0..n)
            .map(|_| [lcg(&mut s), lcg(&mut s), lcg(&mut s)])
            .collect();
        let (t, c, nt) = time(&p, reps);
        println!(
            "points={n} tets={nt} median_seconds={t:.4} median_cpu_seconds={c:.2} per_point_us={:.3}",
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
        let st = b.kernel.stats();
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
    let st = b.kernel.stats();
    println!("sphere n={n} tets={} seconds={secs:.3} cavity/pt={:.1} walk/pt={:.1} postponed={} (sanity and empty-sphere checks passed)", b.kernel.finite_tets().len(), st[0] as f64 / n as f64, st[2] as f64 / n as f64, st[3]);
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

/// A bubble-like conforming problem: the unit cube with a k x k grid on each face and a
/// jittered body-centred lattice inside (spacing 1/k). `D3_K` sets k (default 30).
#[test]
#[ignore]
fn conforming_cube_run() {
    use bubblemesh::delaunay::d3::{conforming_tetrahedralization, ConformingOptions};
    use std::collections::BTreeMap;
    let k: u32 = std::env::var("D3_K")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(30);
    let mut pts = Vec::new();
    let mut index = BTreeMap::new();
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
    let mut s = 5u64;
    let h = 1.0 / k as f64;
    for i in 0..k {
        for j in 0..k {
            for l in 0..k {
                let mut jit = || 0.15 * h * (2.0 * lcg(&mut s) - 1.0);
                pts.push([
                    (i as f64 + 0.5) * h + jit(),
                    (j as f64 + 0.5) * h + jit(),
                    (l as f64 + 0.5) * h + jit(),
                ]);
                if i > 0 && j > 0 && l > 0 {
                    pts.push([
                        i as f64 * h + jit(),
                        j as f64 * h + jit(),
                        l as f64 * h + jit(),
                    ]);
                }
            }
        }
    }
    let t0 = Instant::now();
    let c = conforming_tetrahedralization(&pts, &tris, &[], &ConformingOptions::default()).unwrap();
    let secs = t0.elapsed().as_secs_f64();
    println!(
        "conforming cube k={k}: points {} surface {} -> boundary {} steiner {} complete {} tets {} seconds {secs:.2} | <10deg {} -> {}, <20deg {} -> {}, min {:.2} -> {:.2}, flips {}",
        pts.len(), tris.len(), c.boundary.len(), c.steiner_points, c.complete, c.tets.len(),
        c.slivers_before.below_10, c.slivers_after.below_10, c.slivers_before.below_20, c.slivers_after.below_20,
        c.slivers_before.min_angle, c.slivers_after.min_angle, c.flips
    );
}

#[test]
#[ignore]
fn grid_run() {
    let k: usize = std::env::var("D3_K")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(30);
    let mut p = Vec::new();
    for i in 0..k {
        for j in 0..k {
            for l in 0..k {
                p.push([i as f64, j as f64, l as f64]);
            }
        }
    }
    let t0 = Instant::now();
    let b = bubblemesh::delaunay::d3::build(&p).unwrap();
    let secs = t0.elapsed().as_secs_f64();
    b.kernel.sanity_check().unwrap();
    b.kernel.check_delaunay().unwrap();
    println!(
        "grid k={k} n={} tets={} seconds={secs:.3} (sanity and empty-sphere checks passed)",
        p.len(),
        b.kernel.finite_tets().len()
    );
}
