//! Times the stages before relaxation on a problem file, one line each: reading (validation and
//! the size field's sampling), the feature sizes, and the seeding, so that their growth with
//! the outline's vertex count can be measured. `cargo run --release --example outline_timing
//! -- P.toml`.

use bubblemesh::app::problem::Problem;
use std::time::Instant;

fn main() {
    let path = std::env::args()
        .nth(1)
        .expect("usage: outline_timing P.toml");
    let t = Instant::now();
    let p = Problem::read(std::path::Path::new(&path)).unwrap();
    println!("read      {:.3} s", t.elapsed().as_secs_f64());
    let d = p.domain2();
    let t = Instant::now();
    let f = p
        .size
        .with_features_2d(d, p.packing.grading, p.packing.max_bubbles / 8)
        .unwrap();
    println!("features  {:.3} s", t.elapsed().as_secs_f64());
    let size = f.as_ref().unwrap_or(&p.size);
    let t = Instant::now();
    let b = bubblemesh::packing::seed(d, size, &p.packing).unwrap();
    println!(
        "seed      {:.3} s ({} bubbles)",
        t.elapsed().as_secs_f64(),
        b.len()
    );
    let t = Instant::now();
    let mut s = 0.0;
    for i in 0..b.len() {
        s += size.h(&b.pos[i]);
    }
    println!("h at bubbles {:.3} s ({s:.3})", t.elapsed().as_secs_f64());
}
