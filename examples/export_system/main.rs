//! The 3D elasticity system of a structured tetrahedral cube, for the side-by-side run against
//! pyamg (benches/amg_pyamg.py): `export N DIR` writes K (full CSR), f and the coordinates as raw
//! little-endian arrays; `solve DIR KIND RUNS` reads them back and solves with bubblemesh's
//! solver (KIND: cholesky, amg, amg-gs, amg-cheb1..4), one JSON line per run.
//!
//! cargo run --release --example export_system -- export 32 /tmp/cube32

mod cube;

use bubblemesh::fem::amg::{AmgParams, Csr, Smoother};
use bubblemesh::fem::constraints::NodeDofs;
use bubblemesh::fem::linsolve::{solve_amg, solve_spd, SolverKind, SolverOptions};
use faer::sparse::Triplet;
use std::path::Path;
use std::time::Instant;

fn write<T: Copy, const B: usize>(path: &Path, v: &[T], bytes: impl Fn(T) -> [u8; B]) {
    let mut out = Vec::with_capacity(v.len() * B);
    for &x in v {
        out.extend_from_slice(&bytes(x));
    }
    std::fs::write(path, out).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
}

fn read<T, const B: usize>(path: &Path, from: impl Fn([u8; B]) -> T) -> Vec<T> {
    let raw = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    raw.chunks_exact(B)
        .map(|c| from(c.try_into().unwrap()))
        .collect()
}

fn export(cells: usize, dir: &Path) {
    let clock = Instant::now();
    let s = cube::cube(cells, 0.2);
    let assembled = clock.elapsed().as_secs_f64();
    let a = Csr::from_lower_triplets(s.n, &s.lower).expect("a lower triangle");
    drop(s.lower);
    std::fs::create_dir_all(dir).expect("the output folder");
    let free: Vec<u32> = (0..s.nodes.len() as u32)
        .filter(|&v| s.dofs[v as usize].n_free > 0)
        .collect();
    write(&dir.join("indptr.u64"), &a.ptr, |x| {
        (x as u64).to_le_bytes()
    });
    write(&dir.join("indices.u32"), &a.col, u32::to_le_bytes);
    write(&dir.join("data.f64"), &a.val, f64::to_le_bytes);
    write(&dir.join("rhs.f64"), &s.rhs, f64::to_le_bytes);
    let xyz: Vec<f64> = s.nodes.iter().flatten().copied().collect();
    write(&dir.join("nodes.f64"), &xyz, f64::to_le_bytes);
    write(&dir.join("free_nodes.u32"), &free, u32::to_le_bytes);
    println!(
        "{{\"cells\": {cells}, \"unknowns\": {}, \"nodes\": {}, \"nnz\": {}, \"assemble_s\": {assembled:.3}}}",
        s.n,
        s.nodes.len(),
        a.nnz()
    );
}

fn solve(dir: &Path, kind: &str, runs: usize) {
    let ptr: Vec<usize> = read(&dir.join("indptr.u64"), |b| u64::from_le_bytes(b) as usize);
    let col: Vec<u32> = read(&dir.join("indices.u32"), u32::from_le_bytes);
    let val: Vec<f64> = read(&dir.join("data.f64"), f64::from_le_bytes);
    let rhs: Vec<f64> = read(&dir.join("rhs.f64"), f64::from_le_bytes);
    let xyz: Vec<f64> = read(&dir.join("nodes.f64"), f64::from_le_bytes);
    let free: Vec<u32> = read(&dir.join("free_nodes.u32"), u32::from_le_bytes);
    let n = rhs.len();
    let mut lower = Vec::with_capacity(val.len() / 2 + n);
    for i in 0..n {
        for p in ptr[i]..ptr[i + 1] {
            if col[p] as usize <= i {
                lower.push(Triplet::new(i as u32, col[p], val[p]));
            }
        }
    }
    drop((ptr, col, val));
    let nodes: Vec<[f64; 3]> = xyz.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
    let eye = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let mut dofs = vec![
        NodeDofs {
            u0: [0.0; 3],
            dirs: eye,
            n_free: 0,
            first: 0,
        };
        nodes.len()
    ];
    for (k, &v) in free.iter().enumerate() {
        dofs[v as usize].n_free = 3;
        dofs[v as usize].first = 3 * k as u32;
    }
    let smoother = match kind {
        "amg-gs" => Smoother::GaussSeidel,
        "cholesky" => Smoother::GaussSeidel,
        "amg" => AmgParams::default().smoother,
        k if k.starts_with("amg-cheb") => Smoother::Chebyshev(k[8..].parse().expect("a degree")),
        _ => panic!("kind: cholesky, amg, amg-gs or amg-chebN"),
    };
    let params = AmgParams {
        smoother,
        ..AmgParams::default()
    };
    let options = SolverOptions {
        kind: SolverKind::Amg,
        ..Default::default()
    };
    for run in 0..runs {
        let mut x = rhs.clone();
        let clock = Instant::now();
        let t = if kind == "cholesky" {
            solve_spd(n, &lower, &mut x, 1).expect("the factor")
        } else {
            solve_amg(n, &lower, &mut x, &nodes, &dofs, &options, &params).expect("convergence")
        };
        let total = clock.elapsed().as_secs_f64();
        // A checksum of the solution, to see the same bytes on any thread count.
        let sum: u64 = x
            .iter()
            .fold(0u64, |h, v| (h ^ v.to_bits()).wrapping_mul(0x100_0000_01b3));
        println!(
            "{{\"solver\": \"bubblemesh-{kind}\", \"run\": {run}, \"unknowns\": {n}, \"setup_s\": {:.3}, \"solve_s\": {:.3}, \"total_s\": {total:.3}, \"iterations\": {}, \"residual\": {:.3e}, \"levels\": {}, \"operator_complexity\": {:.3}, \"factor_nnz\": {}, \"threads\": {}, \"hash\": \"{sum:016x}\"}}",
            t.matrix + t.symbolic + t.numeric,
            t.solve,
            t.iterations,
            t.residual,
            t.levels,
            t.operator_complexity,
            t.factor_nnz,
            rayon::current_num_threads(),
        );
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.iter().map(String::as_str).collect::<Vec<_>>()[..] {
        ["export", cells, dir] => export(cells.parse().expect("a cell count"), Path::new(dir)),
        ["solve", dir, kind, runs] => solve(Path::new(dir), kind, runs.parse().expect("a count")),
        _ => {
            eprintln!("usage: export_system export CELLS DIR | solve DIR KIND RUNS");
            std::process::exit(2);
        }
    }
}
