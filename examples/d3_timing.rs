//! Timings of the 3D Delaunay kernel, one case per run, for side-by-side comparisons (see
//! `benches/tetgen_compare.py`) and for following the kernel's work; `cargo bench --bench
//! delaunay3d` is the statistical benchmark.
//!
//! ```text
//! cargo run --release --example d3_timing -- node FILE.node [REPS]   # points of a .node file
//! cargo run --release --example d3_timing -- random N [REPS]        # N random points
//! cargo run --release --example d3_timing -- sphere N               # N points on a sphere
//! cargo run --release --example d3_timing -- grid K                 # K^3 grid points
//! cargo run --release --example d3_timing -- conforming K           # bubble-like cube
//! ```
//!
//! Reading a file is not timed. `seconds` is the median wall time, `cpu_seconds` the median
//! CPU time of all threads (on a shared machine wall time also measures the wait for a core).
//! The sphere, grid and conforming cases then check the result (topology, exact empty spheres
//! or conformity) and say so.

use bubblemesh::delaunay::d3::{build, conforming_tetrahedralization, ConformingOptions};
use std::time::Instant;

#[path = "../benches/common/mod.rs"]
mod common;

/// CPU seconds (user + system, all threads) of this process, from /proc/self/stat.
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

/// Builds `reps` times; prints the medians and the kernel's work per point.
fn time(points: &[[f64; 3]], reps: usize) {
    let (mut secs, mut cpu) = (Vec::new(), Vec::new());
    let mut last = None;
    for _ in 0..reps.max(1) {
        let c0 = cpu_seconds();
        let t0 = Instant::now();
        let b = bubblemesh::delaunay::d3::tetrahedralize(points).unwrap();
        secs.push(t0.elapsed().as_secs_f64());
        cpu.push(cpu_seconds() - c0);
        last = Some(b);
    }
    let n = points.len();
    let t = median(secs);
    let st = build(points).unwrap().kernel.stats();
    println!(
        "points={n} tets={} seconds={t:.4} cpu_seconds={:.2} per_point_us={:.3} \
         cavity/pt={:.2} walk/pt={:.2} postponed={}",
        last.map_or(0, |b| b.tets.len()),
        median(cpu),
        1e6 * t / n as f64,
        st[0] as f64 / n as f64,
        st[2] as f64 / n as f64,
        st[3]
    );
}

/// Builds once, checks the topology and the exact empty-sphere property.
fn checked(name: &str, points: &[[f64; 3]]) {
    let t0 = Instant::now();
    let b = build(points).unwrap();
    let secs = t0.elapsed().as_secs_f64();
    b.kernel.sanity_check().unwrap();
    b.kernel.check_delaunay().unwrap();
    println!(
        "{name} points={} tets={} seconds={secs:.3} postponed={} (sanity and empty-sphere checks passed)",
        points.len(),
        b.kernel.finite_tets().len(),
        b.kernel.stats()[3]
    );
}

/// The unit cube with a k x k grid on each face and a jittered body-centred lattice inside.
fn conforming(k: u32) {
    let (mut pts, tris) = common::cube_surface(k);
    pts.extend(common::bcc_interior(k));
    let t0 = Instant::now();
    let c = conforming_tetrahedralization(&pts, &tris, &[], &ConformingOptions::default()).unwrap();
    let secs = t0.elapsed().as_secs_f64();
    println!(
        "conforming cube k={k}: points {} surface {} -> boundary {} steiner {} complete {} \
         tets {} seconds {secs:.2} | <10deg {} -> {}, <20deg {} -> {}, min {:.2} -> {:.2}, flips {}",
        pts.len(),
        tris.len(),
        c.boundary.len(),
        c.steiner_points,
        c.complete,
        c.tets.len(),
        c.slivers_before.below_10,
        c.slivers_after.below_10,
        c.slivers_before.below_20,
        c.slivers_after.below_20,
        c.slivers_before.min_angle,
        c.slivers_after.min_angle,
        c.flips
    );
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let arg = |i: usize, default: usize| -> usize {
        args.get(i)
            .map(|s| s.parse().expect("a number"))
            .unwrap_or(default)
    };
    match args.first().map(String::as_str) {
        Some("node") => {
            let path = args.get(1).expect("node FILE.node [REPS]");
            let p = bubblemesh::io::read_node(std::path::Path::new(path))
                .unwrap()
                .points::<3>()
                .expect("a 3D .node file");
            time(&p, arg(2, 5));
        }
        Some("random") => time(&common::random(arg(1, 1_000_000)), arg(2, 5)),
        Some("sphere") => checked("sphere", &common::sphere(arg(1, 100_000))),
        Some("grid") => checked("grid", &common::grid(arg(1, 47))),
        Some("conforming") => conforming(arg(1, 30) as u32),
        _ => {
            eprintln!("usage: d3_timing node FILE [REPS] | random N [REPS] | sphere N | grid K | conforming K");
            std::process::exit(2);
        }
    }
}
