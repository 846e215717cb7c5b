//! A structured tetrahedral cube for the solver benchmarks and tests: n × n × n cells of the
//! unit cube, each cut into the six Kuhn tetrahedra, linear elasticity on linear tetrahedra
//! (Voigt order xx, yy, zz, yz, zx, xy), the face z = 0 fixed and a uniform body force. It
//! assembles the lower triangle of K on the free unknowns, as `fem::solve` hands it to the solver.

use bubblemesh::fem::constraints::NodeDofs;
use faer::sparse::Triplet;

/// An assembled 3D system.
pub struct System {
    /// Unknowns.
    pub n: usize,
    /// Lower-triangle triplets of K (duplicates not summed).
    pub lower: Vec<Triplet<u32, u32, f64>>,
    /// The load vector.
    pub rhs: Vec<f64>,
    /// Node coordinates.
    pub nodes: Vec<[f64; 3]>,
    /// The unknowns of each node (3 free, or none on z = 0).
    pub dofs: Vec<NodeDofs<3>>,
}

fn isotropic(young: f64, nu: f64) -> [[f64; 6]; 6] {
    let l = young * nu / ((1.0 + nu) * (1.0 - 2.0 * nu));
    let mu = young / (2.0 * (1.0 + nu));
    let mut d = [[0.0; 6]; 6];
    for i in 0..3 {
        for j in 0..3 {
            d[i][j] = l;
        }
        d[i][i] = l + 2.0 * mu;
        d[i + 3][i + 3] = mu;
    }
    d
}

/// The stiffness of the linear tetrahedron `x` (12 × 12, node-major) and its volume.
fn tet_stiffness(x: &[[f64; 3]; 4], d: &[[f64; 6]; 6]) -> ([[f64; 12]; 12], f64) {
    let e: [[f64; 3]; 3] = std::array::from_fn(|i| std::array::from_fn(|k| x[i + 1][k] - x[0][k]));
    // Rows of the inverse of J = [e0 e1 e2] (columns) are the gradients of λ1..λ3.
    let c = |a: [f64; 3], b: [f64; 3]| {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    };
    let det: f64 = (0..3).map(|k| e[0][k] * c(e[1], e[2])[k]).sum();
    let g1 = c(e[1], e[2]).map(|v| v / det);
    let g2 = c(e[2], e[0]).map(|v| v / det);
    let g3 = c(e[0], e[1]).map(|v| v / det);
    let g0 = [0, 1, 2].map(|k| -(g1[k] + g2[k] + g3[k]));
    let g = [g0, g1, g2, g3];
    let mut b = [[0.0; 12]; 6];
    for a in 0..4 {
        let [gx, gy, gz] = g[a];
        b[0][3 * a] = gx;
        b[1][3 * a + 1] = gy;
        b[2][3 * a + 2] = gz;
        b[3][3 * a + 1] = gz;
        b[3][3 * a + 2] = gy;
        b[4][3 * a] = gz;
        b[4][3 * a + 2] = gx;
        b[5][3 * a] = gy;
        b[5][3 * a + 1] = gx;
    }
    let vol = det.abs() / 6.0;
    let mut db = [[0.0; 12]; 6];
    for i in 0..6 {
        for j in 0..12 {
            db[i][j] = (0..6).map(|k| d[i][k] * b[k][j]).sum();
        }
    }
    let mut k = [[0.0; 12]; 12];
    for i in 0..12 {
        for j in 0..12 {
            k[i][j] = vol * (0..6).map(|m| b[m][i] * db[m][j]).sum::<f64>();
        }
    }
    (k, vol)
}

/// The cube of `n` cells a side (E = 1e5, ν = 0.3, body force (1, 0.5, −2)); `perturb` moves
/// interior nodes by up to that fraction of a cell (a fixed pseudo-random shift).
pub fn cube(n: usize, perturb: f64) -> System {
    let m = n + 1;
    let id = |i: usize, j: usize, k: usize| (k * m + j) * m + i;
    let h = 1.0 / n as f64;
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    let mut rand = move || {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    let mut nodes = Vec::with_capacity(m * m * m);
    for k in 0..m {
        for j in 0..m {
            for i in 0..m {
                let mut x = [i as f64 * h, j as f64 * h, k as f64 * h];
                let inside = [i, j, k].iter().all(|&c| c > 0 && c < n);
                for v in x.iter_mut() {
                    let r = rand();
                    if inside {
                        *v += perturb * h * r;
                    }
                }
                nodes.push(x);
            }
        }
    }
    let mut dofs = Vec::with_capacity(nodes.len());
    let mut next = 0u32;
    let eye = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    for x in &nodes {
        let free = x[2] > 0.5 * h;
        dofs.push(NodeDofs {
            u0: [0.0; 3],
            dirs: eye,
            n_free: if free { 3 } else { 0 },
            first: next,
        });
        if free {
            next += 3;
        }
    }
    let n_dofs = next as usize;
    let d = isotropic(1.0e5, 0.3);
    let body = [1.0, 0.5, -2.0];
    let mut lower = Vec::with_capacity(n * n * n * 6 * 78);
    let mut rhs = vec![0.0; n_dofs];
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
                for p in &perms {
                    let mut c = [i, j, k];
                    let mut tet = [id(c[0], c[1], c[2]); 4];
                    for (s, &axis) in p.iter().enumerate() {
                        c[axis] += 1;
                        tet[s + 1] = id(c[0], c[1], c[2]);
                    }
                    let x = tet.map(|v| nodes[v]);
                    let (ke, vol) = tet_stiffness(&x, &d);
                    for a in 0..4 {
                        let da = &dofs[tet[a]];
                        if da.n_free == 0 {
                            continue;
                        }
                        for r in 0..3 {
                            let gi = da.first + r as u32;
                            rhs[gi as usize] += vol / 4.0 * body[r];
                            for bn in 0..4 {
                                let db = &dofs[tet[bn]];
                                if db.n_free == 0 {
                                    continue;
                                }
                                for s in 0..3 {
                                    let gj = db.first + s as u32;
                                    if gi >= gj {
                                        lower.push(Triplet::new(gi, gj, ke[3 * a + r][3 * bn + s]));
                                    }
                                }
                            }
                        }
                    }
                }
            }
        }
    }
    System {
        n: n_dofs,
        lower,
        rhs,
        nodes,
        dofs,
    }
}
