//! Meshes and tools shared by the io, quality and report tests: structured meshes with boundary
//! markers, sample mesh data, the project's test Python and the optional referee (each skipped
//! with a message when absent; the Python is required when `CI` is set).

#![allow(dead_code)]

use std::collections::HashMap;
use std::path::PathBuf;
use std::process::Command;

use bubblemesh::io::{DataArray, MeshData};
use bubblemesh::{Mesh, Mesh2, Mesh3};

/// A tiny deterministic generator, so that jittered meshes are the same on every run.
pub struct Lcg(pub u64);

impl Lcg {
    pub fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// An nx-by-ny grid of the rectangle [0, lx] x [0, ly], two counter-clockwise triangles per
/// cell, interior nodes jittered by `jitter` of a cell; boundary edges marked 1 (y = 0),
/// 2 (x = lx), 3 (y = ly), 4 (x = 0).
pub fn grid2(nx: usize, ny: usize, lx: f64, ly: f64, jitter: f64) -> Mesh2 {
    let mut rng = Lcg(7);
    let id = |i: usize, j: usize| (j * (nx + 1) + i) as u32;
    let mut m = Mesh2::default();
    for j in 0..=ny {
        for i in 0..=nx {
            let (mut x, mut y) = (lx * i as f64 / nx as f64, ly * j as f64 / ny as f64);
            if i > 0 && i < nx && j > 0 && j < ny {
                x += jitter * lx / nx as f64 * (rng.next() - 0.5);
                y += jitter * ly / ny as f64 * (rng.next() - 0.5);
            }
            m.nodes.push([x, y]);
        }
    }
    for j in 0..ny {
        for i in 0..nx {
            let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            m.elements.extend([a, b, c, a, c, d]);
            m.element_tags.extend([1, 1]);
        }
    }
    for i in 0..nx {
        m.boundary.extend([id(i, 0), id(i + 1, 0)]);
        m.boundary_markers.push(1);
        m.boundary.extend([id(i + 1, ny), id(i, ny)]);
        m.boundary_markers.push(3);
    }
    for j in 0..ny {
        m.boundary.extend([id(nx, j), id(nx, j + 1)]);
        m.boundary_markers.push(2);
        m.boundary.extend([id(0, j + 1), id(0, j)]);
        m.boundary_markers.push(4);
    }
    m
}

/// An n^3 grid of the cube [0, l]^3, six positive tetrahedra per cell (Kuhn), interior nodes
/// jittered; boundary triangles marked 1 x=0, 2 x=l, 3 y=0, 4 y=l, 5 z=0, 6 z=l.
pub fn grid3(n: usize, l: f64, jitter: f64) -> Mesh3 {
    let mut rng = Lcg(11);
    let id = |i: usize, j: usize, k: usize| ((k * (n + 1) + j) * (n + 1) + i) as u32;
    let mut m = Mesh3::default();
    for k in 0..=n {
        for j in 0..=n {
            for i in 0..=n {
                let mut p = [i, j, k].map(|c| l * c as f64 / n as f64);
                if [i, j, k].iter().all(|&c| c > 0 && c < n) {
                    for x in &mut p {
                        *x += jitter * l / n as f64 * (rng.next() - 0.5);
                    }
                }
                m.nodes.push(p);
            }
        }
    }
    let perms = [
        [0, 1, 2],
        [0, 2, 1],
        [1, 0, 2],
        [1, 2, 0],
        [2, 0, 1],
        [2, 1, 0],
    ];
    for k in 0..n {
        for j in 0..n {
            for i in 0..n {
                for p in perms {
                    let mut c = [i, j, k];
                    let mut t = vec![id(c[0], c[1], c[2])];
                    for axis in p {
                        c[axis] += 1;
                        t.push(id(c[0], c[1], c[2]));
                    }
                    m.elements.extend(&t);
                    m.element_tags.push(1);
                    let e = m.n_elements() - 1;
                    if m.signed_volume(e) < 0.0 {
                        m.elements.swap(4 * e + 2, 4 * e + 3);
                    }
                }
            }
        }
    }
    // Boundary faces: those of one tetrahedron only, oriented outward.
    let mut faces: HashMap<[u32; 3], ([u32; 3], u32)> = HashMap::new();
    for el in m.elements.chunks_exact(4) {
        for f in 0..4 {
            let tri = [el[(f + 1) % 4], el[(f + 2) % 4], el[(f + 3) % 4]];
            let mut key = tri;
            key.sort_unstable();
            if faces.remove(&key).is_none() {
                faces.insert(key, (tri, el[f]));
            }
        }
    }
    let mut faces: Vec<_> = faces.into_values().collect();
    faces.sort_unstable();
    for (mut tri, opp) in faces {
        let p = |v: u32| m.nodes[v as usize];
        let (a, b, c, o) = (p(tri[0]), p(tri[1]), p(tri[2]), p(opp));
        let u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        let v = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
        let nrm = [
            u[1] * v[2] - u[2] * v[1],
            u[2] * v[0] - u[0] * v[2],
            u[0] * v[1] - u[1] * v[0],
        ];
        let w = [o[0] - a[0], o[1] - a[1], o[2] - a[2]];
        if nrm[0] * w[0] + nrm[1] * w[1] + nrm[2] * w[2] > 0.0 {
            tri.swap(1, 2);
        }
        let cen: Vec<f64> = (0..3).map(|d| (a[d] + b[d] + c[d]) / 3.0).collect();
        let eps = 1e-9 * l;
        let marker = if cen[0] < eps {
            1
        } else if cen[0] > l - eps {
            2
        } else if cen[1] < eps {
            3
        } else if cen[1] > l - eps {
            4
        } else if cen[2] < eps {
            5
        } else {
            6
        };
        m.boundary.extend(tri);
        m.boundary_markers.push(marker);
    }
    m
}

/// Point data (a `size` scalar, a `displacement` vector) and cell data (an `error` scalar)
/// for `m`, with values that tell the nodes and elements apart.
pub fn data_for<const D: usize>(m: &Mesh<D>) -> MeshData {
    let n = m.nodes.len();
    let ne = m.n_elements();
    MeshData {
        point_data: vec![
            DataArray::scalar("size", (0..n).map(|i| 0.5 + i as f64 / 7.0).collect()),
            DataArray::new(
                "displacement",
                D,
                (0..n * D).map(|i| (i as f64).sin()).collect(),
            ),
        ],
        cell_data: vec![DataArray::scalar(
            "error",
            (0..ne).map(|e| 1e-3 * (e + 1) as f64).collect(),
        )],
    }
}

/// Tells the test log what was skipped and why: written to stderr directly, since the test
/// harness captures `eprintln!` of passing tests.
pub fn skip(why: &str) {
    use std::io::Write;
    let _ = writeln!(std::io::stderr(), "skipped: {why}");
}

/// The project's test Python (numpy, meshio, gmsh; `scripts/test-env.sh` makes it):
/// `$BUBBLEMESH_PYTHON` (set by `.ci/run`), else the venv that script makes by default under
/// the user's cache directory; `None` (skip, with a message) when neither exists, a failure
/// when `CI` is set.
pub fn python() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("BUBBLEMESH_PYTHON") {
        let p = PathBuf::from(p);
        assert!(
            p.exists(),
            "BUBBLEMESH_PYTHON={} does not exist",
            p.display()
        );
        return Some(p);
    }
    let cache = std::env::var_os("XDG_CACHE_HOME")
        .filter(|c| !c.is_empty())
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".cache")));
    let p = cache.map(|c| c.join("bubblemesh-test-venv/bin/python"));
    match p {
        Some(p) if p.exists() => Some(p),
        _ if std::env::var_os("CI").is_some() => {
            panic!("CI is set but there is no test Python: run scripts/test-env.sh")
        }
        _ => {
            skip("no test Python (BUBBLEMESH_PYTHON, or the venv of scripts/test-env.sh)");
            None
        }
    }
}

/// Runs `python -c script args...` and returns its stdout; panics with stderr on failure.
pub fn run_python(py: &PathBuf, script: &str, args: &[&str]) -> String {
    let out = Command::new(py)
        .arg("-c")
        .arg(script)
        .args(args)
        .output()
        .expect("python runs");
    assert!(
        out.status.success(),
        "python failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).expect("utf-8")
}

/// The independent referee's folder (its `referee.py`, `cases/`), outside the repository and
/// optional: `$BUBBLEMESH_REFEREE`, else `../shared/referee` beside the repository; `None`
/// (skip, with a message) when absent.
pub fn referee_dir() -> Option<PathBuf> {
    let dir = match std::env::var_os("BUBBLEMESH_REFEREE") {
        Some(d) => PathBuf::from(d),
        None => PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/referee"),
    };
    if dir.join("referee.py").exists() {
        Some(dir)
    } else {
        skip(&format!("no referee at {}", dir.display()));
        None
    }
}
