//! Superconvergent patch recovery (Zienkiewicz and Zhu 1992) for linear elements: on the patch
//! of elements around each interior vertex, fit σ ≈ a + b ξ + c η (+ d ζ) to the element
//! stresses at the centroids (their superconvergent points) by least squares; interior nodes
//! take their own patch's value, boundary nodes the mean of the fits of the interior patches
//! that contain them (in 3D, failing those, of the interior patches one ring further out).

// Small fixed-size matrix kernels read best with explicit indices.
#![allow(clippy::needless_range_loop)]

use super::nodal_average;
use crate::fem::element::Voigt;
use crate::mesh::dim::{Dim, Space};
use crate::mesh::topology::{boundary_nodes, NodeElements};
use crate::mesh::Mesh;
use rayon::prelude::*;

/// A patch fit: centre, length scale and per-component coefficients of the affine basis.
#[derive(Clone)]
struct Fit<const D: usize>
where
    Space<D>: Dim<D>,
{
    centre: [f64; D],
    scale: f64,
    coef: Vec<<Space<D> as Dim<D>>::Affine>,
}

impl<const D: usize> Fit<D>
where
    Space<D>: Dim<D>,
{
    fn eval(&self, x: [f64; D]) -> Voigt<D> {
        let xi: [f64; D] = std::array::from_fn(|k| (x[k] - self.centre[k]) / self.scale);
        let mut s = Voigt::<D>::default();
        for (k, c) in self.coef.iter().enumerate() {
            let mut v = c[0];
            for j in 0..D {
                v += c[j + 1] * xi[j];
            }
            s[k] = v;
        }
        s
    }
}

fn centroid<const D: usize>(mesh: &Mesh<D>, e: usize) -> [f64; D] {
    let t = mesh.element(e);
    std::array::from_fn(|k| {
        t.iter().map(|&v| mesh.nodes[v as usize][k]).sum::<f64>() / (D + 1) as f64
    })
}

/// The affine basis (1, ξ, η[, ζ]) at `x`, centred and scaled.
fn basis<const D: usize>(x: [f64; D], centre: [f64; D], scale: f64) -> <Space<D> as Dim<D>>::Affine
where
    Space<D>: Dim<D>,
{
    let mut p = <Space<D> as Dim<D>>::Affine::default();
    p[0] = 1.0;
    for k in 0..D {
        p[k + 1] = (x[k] - centre[k]) / scale;
    }
    p
}

/// The least-squares affine fit on the patch of `v`, or `None` when the centroids do not span
/// the space (fewer than D + 1, or nearly on a hyperplane).
fn fit<const D: usize>(
    mesh: &Mesh<D>,
    adj: &NodeElements,
    stress: &[Voigt<D>],
    v: usize,
) -> Option<Fit<D>>
where
    Space<D>: Dim<D>,
{
    let patch = adj.of(v);
    let nb = D + 1;
    if patch.len() < nb {
        return None;
    }
    let centre = mesh.nodes[v];
    let scale = patch
        .iter()
        .map(|&e| Space::<D>::norm(&sub(centroid(mesh, e as usize), centre)))
        .fold(0.0, f64::max);
    if scale <= 0.0 {
        return None;
    }
    let voigt = Space::<D>::VOIGT;
    let mut a = <Space<D> as Dim<D>>::AffineMatrix::default();
    let mut b = vec![<Space<D> as Dim<D>>::Affine::default(); voigt];
    for &e in patch {
        let p = basis(centroid(mesh, e as usize), centre, scale);
        for i in 0..nb {
            for j in 0..nb {
                a.as_mut()[i][j] += p[i] * p[j];
            }
            for k in 0..voigt {
                b[k][i] += p[i] * stress[e as usize][k];
            }
        }
    }
    let det = Space::<D>::affine_determinant(&a);
    // The scaled normal matrix has entries of order n; a tiny determinant means the centroids
    // lie nearly on a hyperplane.
    if det.is_nan() || det <= 1e-8 * (patch.len() as f64).powi(nb as i32) {
        return None;
    }
    Some(Fit {
        centre,
        scale,
        coef: b
            .iter()
            .map(|r| Space::<D>::affine_solve(&a, det, r))
            .collect(),
    })
}

fn sub<const D: usize>(a: [f64; D], b: [f64; D]) -> [f64; D] {
    std::array::from_fn(|k| a[k] - b[k])
}

/// The mean of the interior fits found on the nearest ring (2 up to `Dim::SPR_REACH`) of
/// neighbours of `v` that has any, evaluated at `v`, in node order.
fn far_fits<const D: usize>(
    mesh: &Mesh<D>,
    adj: &NodeElements,
    fits: &[Option<Fit<D>>],
    v: usize,
) -> Option<Voigt<D>>
where
    Space<D>: Dim<D>,
{
    let neighbours = |ring: &[u32]| {
        let mut next: Vec<u32> = ring
            .iter()
            .flat_map(|&w| adj.of(w as usize))
            .flat_map(|&e| mesh.element(e as usize).iter().copied())
            .collect();
        next.sort_unstable();
        next.dedup();
        next
    };
    let mut seen = neighbours(&[v as u32]);
    let mut ring = seen.clone();
    for _ in 2..=Space::<D>::SPR_REACH {
        let next: Vec<u32> = neighbours(&ring)
            .into_iter()
            .filter(|w| seen.binary_search(w).is_err())
            .collect();
        let found: Vec<&Fit<D>> = next
            .iter()
            .filter_map(|&w| fits[w as usize].as_ref())
            .collect();
        if !found.is_empty() {
            let mut s = Voigt::<D>::default();
            for f in &found {
                let e = f.eval(mesh.nodes[v]);
                for k in 0..Space::<D>::VOIGT {
                    s[k] += e[k];
                }
            }
            for k in 0..Space::<D>::VOIGT {
                s[k] /= found.len() as f64;
            }
            return Some(s);
        }
        seen.extend_from_slice(&next);
        seen.sort_unstable();
        ring = next;
    }
    None
}

pub(super) fn recover<const D: usize>(mesh: &Mesh<D>, stress: &[Voigt<D>]) -> Vec<Voigt<D>>
where
    Space<D>: Dim<D>,
{
    let n = mesh.nodes.len();
    let voigt = Space::<D>::VOIGT;
    let adj = NodeElements::new(mesh);
    let on_boundary = boundary_nodes(mesh);
    let fits: Vec<Option<Fit<D>>> = (0..n)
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
    let mut sum = vec![Voigt::<D>::default(); n];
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
                    for k in 0..voigt {
                        sum[w as usize][k] += s[k];
                    }
                    count[w as usize] += 1;
                }
            }
        }
    }
    let far: Vec<Option<Voigt<D>>> = (0..n)
        .into_par_iter()
        .map(|v| {
            if fits[v].is_some() || count[v] > 0 {
                None
            } else {
                far_fits(mesh, &adj, &fits, v)
            }
        })
        .collect();
    (0..n)
        .map(|v| {
            if let Some(f) = &fits[v] {
                f.eval(mesh.nodes[v])
            } else if let Some(s) = far[v] {
                s
            } else if count[v] > 0 {
                let mut s = sum[v];
                for k in 0..voigt {
                    s[k] /= count[v] as f64;
                }
                s
            } else if let Some(f) = fit(mesh, &adj, stress, v) {
                // A boundary node with no interior neighbour (a corner of a coarse mesh).
                f.eval(mesh.nodes[v])
            } else {
                nodal_average(mesh, &adj, stress, v)
            }
        })
        .collect()
}
