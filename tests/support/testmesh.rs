//! Structured triangle meshes for tests, benchmarks and convergence studies while the bubble
//! mesher is elsewhere: a (perturbed) rectangle grid and the Szabo–Babuska L-shape, both with the
//! markers of the problem-file format (docs/problem-files.md): edge i of the outer loop carries
//! marker i + 1. A test helper shared like `exact` (its sibling module).

use super::exact::{self, ExactSolution, LShapeMode1};
use bubblemesh::fem::{Material, PlaneModel, Problem2};
use bubblemesh::mesh::Mesh;
use std::collections::HashMap;
use std::sync::Arc;

/// A grid of `nx × ny` cells on `[lo, hi]`, each cell cut into two counter-clockwise triangles.
/// Interior nodes move by up to `perturb` times the cell size (a fixed-seed pseudo-random shift),
/// for meshes without the superconvergence of a regular grid. Markers: 1 bottom, 2 right,
/// 3 top, 4 left.
pub fn rectangle(
    nx: usize,
    ny: usize,
    lo: [f64; 2],
    hi: [f64; 2],
    perturb: f64,
    seed: u64,
) -> Mesh<2> {
    let (hx, hy) = ((hi[0] - lo[0]) / nx as f64, (hi[1] - lo[1]) / ny as f64);
    let mut rng = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    let mut next = move || {
        rng = rng
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((rng >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    };
    let mut nodes = Vec::with_capacity((nx + 1) * (ny + 1));
    for j in 0..=ny {
        for i in 0..=nx {
            let mut p = [lo[0] + i as f64 * hx, lo[1] + j as f64 * hy];
            if perturb > 0.0 && i > 0 && i < nx && j > 0 && j < ny {
                p[0] += perturb * hx * next();
                p[1] += perturb * hy * next();
            }
            nodes.push(p);
        }
    }
    let id = |i: usize, j: usize| (j * (nx + 1) + i) as u32;
    let mut elements = Vec::with_capacity(6 * nx * ny);
    for j in 0..ny {
        for i in 0..nx {
            let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            elements.extend_from_slice(&[a, b, c, a, c, d]);
        }
    }
    let mut boundary = Vec::new();
    let mut boundary_markers = Vec::new();
    for i in 0..nx {
        boundary.extend_from_slice(&[id(i, 0), id(i + 1, 0)]);
        boundary_markers.push(1);
    }
    for j in 0..ny {
        boundary.extend_from_slice(&[id(nx, j), id(nx, j + 1)]);
        boundary_markers.push(2);
    }
    for i in (0..nx).rev() {
        boundary.extend_from_slice(&[id(i + 1, ny), id(i, ny)]);
        boundary_markers.push(3);
    }
    for j in (0..ny).rev() {
        boundary.extend_from_slice(&[id(0, j + 1), id(0, j)]);
        boundary_markers.push(4);
    }
    let n_el = elements.len() / 3;
    Mesh {
        nodes,
        elements,
        element_tags: vec![1; n_el],
        boundary,
        boundary_markers,
    }
}

/// The L-shape [−1, 1]² minus (0, 1) × (−1, 0), with `n` cells per unit length, re-entrant corner
/// at the origin. The outer loop (−1,−1) → (0,−1) → (0,0) → (1,0) → (1,1) → (−1,1) gives markers
/// 1 (y = −1), 2 (x = 0, a re-entrant face), 3 (y = 0, the other), 4 (x = 1), 5 (y = 1), 6 (x = −1).
pub fn lshape(n: usize) -> Mesh<2> {
    let full = rectangle(2 * n, 2 * n, [-1.0, -1.0], [1.0, 1.0], 0.0, 0);
    let tol = 0.25 / n as f64;
    let mut keep = Vec::new();
    for t in full.elements.chunks_exact(3) {
        let c = [0, 1].map(|k| t.iter().map(|&v| full.nodes[v as usize][k]).sum::<f64>() / 3.0);
        if !(c[0] > 0.0 && c[1] < 0.0) {
            keep.extend_from_slice(t);
        }
    }
    let mut renumber: HashMap<u32, u32> = HashMap::new();
    let mut nodes = Vec::new();
    for v in keep.iter_mut() {
        let next = renumber.len() as u32;
        let new = *renumber.entry(*v).or_insert_with(|| {
            nodes.push(full.nodes[*v as usize]);
            next
        });
        *v = new;
    }
    // Boundary edges are the edges of one element only; classify each by its midpoint.
    let mut count: HashMap<(u32, u32), (u32, u32, u32)> = HashMap::new();
    for t in keep.chunks_exact(3) {
        for i in 0..3 {
            let (a, b) = (t[i], t[(i + 1) % 3]);
            count.entry((a.min(b), a.max(b))).or_insert((a, b, 0)).2 += 1;
        }
    }
    let mut edges: Vec<(u32, u32)> = count
        .values()
        .filter(|c| c.2 == 1)
        .map(|c| (c.0, c.1))
        .collect();
    edges.sort_unstable();
    let mut boundary = Vec::new();
    let mut boundary_markers = Vec::new();
    for (a, b) in edges {
        let (p, q) = (nodes[a as usize], nodes[b as usize]);
        let m = [0.5 * (p[0] + q[0]), 0.5 * (p[1] + q[1])];
        let marker = if (m[1] + 1.0).abs() < tol {
            1
        } else if m[0].abs() < tol && m[1] < 0.0 {
            2
        } else if m[1].abs() < tol && m[0] > 0.0 {
            3
        } else if (m[0] - 1.0).abs() < tol {
            4
        } else if (m[1] - 1.0).abs() < tol {
            5
        } else {
            6
        };
        boundary.extend_from_slice(&[a, b]);
        boundary_markers.push(marker);
    }
    let n_el = keep.len() / 3;
    Mesh {
        nodes,
        elements: keep,
        element_tags: vec![1; n_el],
        boundary,
        boundary_markers,
    }
}

/// The Szabo–Babuska problem on [`lshape`]'s domain: plane strain (E = 1, nu = 0.3), the exact
/// mode I field of the re-entrant corner, its displacement on the left edge (marker 6) and its
/// tractions on the bottom, right arm end and top (markers 1, 4, 5); the notch faces are free.
pub fn lshape_problem() -> (Material, Arc<dyn ExactSolution>, Problem2) {
    let m = Material {
        young: 1.0,
        poisson: 0.3,
        model: PlaneModel::PlaneStrain,
        thickness: 1.0,
    };
    let ex: Arc<dyn ExactSolution> = Arc::new(LShapeMode1::new(&m));
    let p = exact::problem(
        ex.clone(),
        m,
        &[6],
        &[(1, [0.0, -1.0]), (4, [1.0, 0.0]), (5, [0.0, 1.0])],
    );
    (m, ex, p)
}

/// A box `[lo, hi]` of `n[0] × n[1] × n[2]` cells, each cut into the six tetrahedra of Kuhn's
/// triangulation around its diagonal (the same cut in every cell, so faces match), all
/// positively oriented. Interior nodes move by up to `perturb` times the cell size (fixed-seed
/// pseudo-random shift). Boundary triangles face outward (counter-clockwise seen from outside)
/// with the box markers of the problem-file format: 1 x=min, 2 x=max, 3 y=min, 4 y=max,
/// 5 z=min, 6 z=max.
pub fn cuboid(n: [usize; 3], lo: [f64; 3], hi: [f64; 3], perturb: f64, seed: u64) -> Mesh<3> {
    let h: [f64; 3] = std::array::from_fn(|k| (hi[k] - lo[k]) / n[k] as f64);
    let mut rng = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    let mut next = move || {
        rng = rng
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((rng >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    };
    let id = |i: usize, j: usize, k: usize| ((k * (n[1] + 1) + j) * (n[0] + 1) + i) as u32;
    let mut nodes = Vec::with_capacity((n[0] + 1) * (n[1] + 1) * (n[2] + 1));
    for k in 0..=n[2] {
        for j in 0..=n[1] {
            for i in 0..=n[0] {
                let c = [i, j, k];
                let mut p: [f64; 3] = std::array::from_fn(|a| lo[a] + c[a] as f64 * h[a]);
                if perturb > 0.0 && (0..3).all(|a| c[a] > 0 && c[a] < n[a]) {
                    for a in 0..3 {
                        p[a] += perturb * h[a] * next();
                    }
                }
                nodes.push(p);
            }
        }
    }
    let volume = |t: &[u32; 4]| {
        let [a, b, c, d] = t.map(|v| nodes[v as usize]);
        let u: [f64; 3] = std::array::from_fn(|k| b[k] - a[k]);
        let v: [f64; 3] = std::array::from_fn(|k| c[k] - a[k]);
        let w: [f64; 3] = std::array::from_fn(|k| d[k] - a[k]);
        u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0])
            + u[2] * (v[0] * w[1] - v[1] * w[0])
    };
    let perms = [
        [0, 1, 2],
        [0, 2, 1],
        [1, 0, 2],
        [1, 2, 0],
        [2, 0, 1],
        [2, 1, 0],
    ];
    let mut elements = Vec::with_capacity(24 * n[0] * n[1] * n[2]);
    for k in 0..n[2] {
        for j in 0..n[1] {
            for i in 0..n[0] {
                for p in perms {
                    // The path 000 → 111 of the cell stepping along the axes in the order p.
                    let mut c = [i, j, k];
                    let mut t = [id(c[0], c[1], c[2]); 4];
                    for s in 0..3 {
                        c[p[s]] += 1;
                        t[s + 1] = id(c[0], c[1], c[2]);
                    }
                    if volume(&t) < 0.0 {
                        t.swap(2, 3);
                    }
                    elements.extend_from_slice(&t);
                }
            }
        }
    }
    // Boundary triangles: faces of one tetrahedron only, oriented away from its fourth vertex.
    let mut faces: std::collections::BTreeMap<[u32; 3], ([u32; 3], u32, u32)> = Default::default();
    for t in elements.chunks_exact(4) {
        for o in 0..4 {
            // The face opposite vertex o, counter-clockwise seen from outside (its normal
            // (b − a) × (c − a) points away from o).
            let f = match o {
                0 => [t[1], t[2], t[3]],
                1 => [t[0], t[3], t[2]],
                2 => [t[0], t[1], t[3]],
                _ => [t[0], t[2], t[1]],
            };
            let mut key = f;
            key.sort_unstable();
            faces.entry(key).or_insert((f, t[o], 0)).2 += 1;
        }
    }
    let tol: [f64; 3] = h.map(|c| 0.25 * c);
    let mut boundary = Vec::new();
    let mut boundary_markers = Vec::new();
    for (f, _, count) in faces.values() {
        if *count != 1 {
            continue;
        }
        let c: [f64; 3] =
            std::array::from_fn(|k| f.iter().map(|&v| nodes[v as usize][k]).sum::<f64>() / 3.0);
        let marker = (0..3)
            .find_map(|a| {
                if (c[a] - lo[a]).abs() < tol[a] {
                    Some(2 * a as i32 + 1)
                } else if (c[a] - hi[a]).abs() < tol[a] {
                    Some(2 * a as i32 + 2)
                } else {
                    None
                }
            })
            .unwrap_or(0);
        boundary.extend_from_slice(f);
        boundary_markers.push(marker);
    }
    let n_el = elements.len() / 4;
    Mesh {
        nodes,
        elements,
        element_tags: vec![1; n_el],
        boundary,
        boundary_markers,
    }
}
