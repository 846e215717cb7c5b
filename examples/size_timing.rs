//! Times the size field's preparation on problem files: the element estimate
//! (`size::count`) and the grading of an expression (`SizeField::graded_2d`), each the median
//! of 9 runs in one process, with the estimate itself. Files with a uniform h or a background
//! mesh are skipped (their preparation takes no sampling), as is the grading in 3D.
//!
//!     cargo run --release --example size_timing -- a.toml b.toml ...

use bubblemesh::app::problem::{Domain, Problem};
use bubblemesh::size::{count, Expr, SizeField};
use std::path::Path;
use std::time::Instant;

fn median(mut t: Vec<f64>) -> f64 {
    t.sort_by(f64::total_cmp);
    t[t.len() / 2]
}

fn main() {
    println!("| file | estimated elements | estimate s | grading s | both, as read s |");
    println!("|---|---|---|---|---|");
    for path in std::env::args().skip(1) {
        let problem = match Problem::read(Path::new(&path)) {
            Ok(p) => p,
            Err(e) => {
                eprintln!("{path}: {e}");
                continue;
            }
        };
        let text = std::fs::read_to_string(&path).unwrap_or_default();
        // the expression as written, before the grading the problem applied to it
        let Some(expr) = text
            .lines()
            .find(|l| l.trim_start().starts_with("expr"))
            .and_then(|l| l.split('"').nth(1))
            .and_then(|e| Expr::parse(e).ok())
        else {
            continue;
        };
        let size = SizeField::expr(expr);
        let limit = problem.packing.max_bubbles.saturating_mul(4);
        let (mut estimate, mut te, mut tg) = (0.0, Vec::new(), Vec::new());
        for _ in 0..9 {
            let t = Instant::now();
            estimate = match &problem.domain {
                Domain::D2(d) => count::estimated_elements_2d(d, &size, problem.grading),
                Domain::D3(d) => count::estimated_elements_3d(d, &size, problem.grading),
            };
            te.push(t.elapsed().as_secs_f64());
            if let Domain::D2(d) = &problem.domain {
                let t = Instant::now();
                let graded = size.clone().graded_2d(d, problem.grading, limit);
                tg.push(t.elapsed().as_secs_f64());
                std::hint::black_box(graded.is_ok());
            }
        }
        let grading = if tg.is_empty() {
            String::new()
        } else {
            format!("{:.5}", median(tg))
        };
        println!(
            "| {path} | {estimate:.0} | {:.5} | {grading} | {:.5} |",
            median(te),
            problem.seconds_size
        );
    }
}
