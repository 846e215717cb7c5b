//! Superconvergent patch recovery (Zienkiewicz and Zhu 1992) for T3: on the patch of elements
//! around each interior vertex, fit σ ≈ a + b ξ + c η to the element stresses at the centroids
//! (their superconvergent points) by least squares; interior nodes take their own patch's value,
//! boundary nodes the mean of the fits of the interior patches that contain them.

// Small fixed-size matrix kernels read best with explicit indices.
#![allow(clippy::needless_range_loop)]

use super::nodal_average;
use crate::fem::topology::{boundary_nodes, NodeElements};
use crate::mesh::Mesh;
use rayon::prelude::*;

/// A patch fit: centre, length scale and per-component coefficients (a, b, c).
#[derive(Clone, Copy)]
struct Fit {
    centre: [f64; 2],
    scale: f64,
    coef: [[f64; 3]; 3],
}

impl Fit {
    fn eval(&self, x: [f64; 2]) -> [f64; 3] {
        let (xi, eta) = (
            (x[0] - self.centre[0]) / self.scale,
            (x[1] - self.centre[1]) / self.scale,
        );
        self.coef.map(|c| c[0] + c[1] * xi + c[2] * eta)
    }
}

fn centroid(mesh: &Mesh<2>, e: usize) -> [f64; 2] {
    let t = mesh.element(e);
    [0, 1].map(|k| t.iter().map(|&v| mesh.nodes[v as usize][k]).sum::<f64>() / 3.0)
}

/// The least-squares linear fit on the patch of `v`, or `None` when the centroids do not span a
/// plane (fewer than three, or nearly collinear).
fn fit(mesh: &Mesh<2>, adj: &NodeElements, stress: &[[f64; 3]], v: usize) -> Option<Fit> {
    let patch = adj.of(v);
    if patch.len() < 3 {
        return None;
    }
    let centre = mesh.nodes[v];
    let scale = patch
        .iter()
        .map(|&e| {
            let c = centroid(mesh, e as usize);
            (c[0] - centre[0]).hypot(c[1] - centre[1])
        })
        .fold(0.0, f64::max);
    if scale <= 0.0 {
        return None;
    }
    let mut a = [[0.0f64; 3]; 3];
    let mut b = [[0.0f64; 3]; 3];
    for &e in patch {
        let c = centroid(mesh, e as usize);
        let p = [1.0, (c[0] - centre[0]) / scale, (c[1] - centre[1]) / scale];
        for i in 0..3 {
            for j in 0..3 {
                a[i][j] += p[i] * p[j];
            }
            for k in 0..3 {
                b[k][i] += p[i] * stress[e as usize][k];
            }
        }
    }
    let det = a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1])
        - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
        + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
    // The scaled normal matrix has entries of order n; a tiny determinant means collinear centroids.
    if det.is_nan() || det <= 1e-8 * (patch.len() as f64).powi(3) {
        return None;
    }
    let inv = |r: [f64; 3]| {
        let col = |m: [[f64; 3]; 3], k: usize, r: [f64; 3]| {
            let mut m = m;
            for i in 0..3 {
                m[i][k] = r[i];
            }
            m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
                - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
                + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
        };
        [col(a, 0, r) / det, col(a, 1, r) / det, col(a, 2, r) / det]
    };
    Some(Fit {
        centre,
        scale,
        coef: [inv(b[0]), inv(b[1]), inv(b[2])],
    })
}

pub(super) fn recover(mesh: &Mesh<2>, stress: &[[f64; 3]]) -> Vec<[f64; 3]> {
    let n = mesh.nodes.len();
    let adj = NodeElements::new(mesh);
    let on_boundary = boundary_nodes(mesh);
    let fits: Vec<Option<Fit>> = (0..n)
        .into_par_iter()
        .map(|v| {
            if on_boundary[v] {
                None
            } else {
                fit(mesh, &adj, stress, v)
            }
        })
        .collect();
    // Boundary nodes (and interior ones whose own fit failed) gather the interior fits that
    // reach them, in node order so that the sums never depend on the thread count.
    let mut sum = vec![[0.0f64; 3]; n];
    let mut count = vec![0u32; n];
    let mut seen: Vec<u32> = Vec::new();
    for v in 0..n {
        let Some(f) = &fits[v] else { continue };
        seen.clear();
        for &e in adj.of(v) {
            for &w in mesh.element(e as usize) {
                if w as usize != v && fits[w as usize].is_none() && !seen.contains(&w) {
                    seen.push(w);
                    let s = f.eval(mesh.nodes[w as usize]);
                    for k in 0..3 {
                        sum[w as usize][k] += s[k];
                    }
                    count[w as usize] += 1;
                }
            }
        }
    }
    (0..n)
        .map(|v| {
            if let Some(f) = &fits[v] {
                f.eval(mesh.nodes[v])
            } else if count[v] > 0 {
                sum[v].map(|s| s / count[v] as f64)
            } else if let Some(f) = fit(mesh, &adj, stress, v) {
                // A boundary node with no interior neighbour (a corner of a coarse mesh).
                f.eval(mesh.nodes[v])
            } else {
                nodal_average(mesh, &adj, stress, v)
            }
        })
        .collect()
}
