//! The element count a size field asks for, before any meshing: N ~ c_D * integral of h^-D over
//! the domain (a cell of edge h covers a measure proportional to h^D), with c_D measured on
//! bubblemesh's own meshes. Cheap (a fixed grid of samples), so an absurd h is refused at once.

use rayon::prelude::*;

use super::SizeField;
use crate::geometry::{Domain2, Domain3};

/// Triangles per unit of the integral of h^-2: 1 024 604 triangles on the unit square at
/// h = 0.0015 (integral 444 444), 2.305; an equilateral triangle of edge h would give 4/sqrt(3).
pub const ELEMENTS_PER_INTEGRAL_2D: f64 = 2.305;

/// Tetrahedra per unit of the integral of h^-3: 1 091 320 tetrahedra on the unit cube at
/// h = 0.02 (integral 125 000), 8.73; a regular tetrahedron of edge h would give 6 sqrt(2).
pub const ELEMENTS_PER_INTEGRAL_3D: f64 = 8.73;

/// Samples per axis of the grid over the bounding box: 65 536 in 2D, 64 000 in 3D.
const SAMPLES_2D: usize = 256;
const SAMPLES_3D: usize = 40;

/// The estimated number of triangles of a mesh of `domain` under `size`.
pub fn estimated_elements_2d(domain: &Domain2, size: &SizeField) -> f64 {
    ELEMENTS_PER_INTEGRAL_2D * inverse_size_integral_2d(domain, size)
}

/// The estimated number of tetrahedra of a mesh of `domain` under `size`.
pub fn estimated_elements_3d(domain: &Domain3, size: &SizeField) -> f64 {
    ELEMENTS_PER_INTEGRAL_3D * inverse_size_integral_3d(domain, size)
}

/// The integral of h^-2 over `domain`, by the midpoint rule on a grid over its bounding box,
/// rescaled by the domain's exact area over the area of the cells whose centres fell inside.
/// Points where h is not a positive finite length are left out (the mesher reports them).
pub fn inverse_size_integral_2d(domain: &Domain2, size: &SizeField) -> f64 {
    let area = domain.area();
    if let Some(h) = size.as_uniform() {
        return area / (h * h);
    }
    let (lo, hi) = domain.bounding_box();
    let n = SAMPLES_2D;
    let d = [(hi[0] - lo[0]) / n as f64, (hi[1] - lo[1]) / n as f64];
    let rows: Vec<(f64, usize)> = (0..n)
        .into_par_iter()
        .map(|j| {
            let y = lo[1] + (j as f64 + 0.5) * d[1];
            let (mut sum, mut inside) = (0.0, 0);
            for i in 0..n {
                let p = [lo[0] + (i as f64 + 0.5) * d[0], y];
                if domain.contains(p) {
                    inside += 1;
                    sum += inverse_power(size.h(&p), 2);
                }
            }
            (sum, inside)
        })
        .collect();
    rescaled(&rows, area, |p: &[f64; 2]| size.h(p), domain.vertices[0], 2)
}

/// The integral of h^-3 over `domain`, as [`inverse_size_integral_2d`] does it in 2D.
pub fn inverse_size_integral_3d(domain: &Domain3, size: &SizeField) -> f64 {
    let volume = domain.volume();
    if let Some(h) = size.as_uniform() {
        return volume / (h * h * h);
    }
    let (lo, hi) = domain.bounding_box();
    let n = SAMPLES_3D;
    let d: [f64; 3] = std::array::from_fn(|k| (hi[k] - lo[k]) / n as f64);
    let rows: Vec<(f64, usize)> = (0..n * n)
        .into_par_iter()
        .map(|jk| {
            let (j, k) = (jk % n, jk / n);
            let (y, z) = (
                lo[1] + (j as f64 + 0.5) * d[1],
                lo[2] + (k as f64 + 0.5) * d[2],
            );
            let (mut sum, mut inside) = (0.0, 0);
            for i in 0..n {
                let p = [lo[0] + (i as f64 + 0.5) * d[0], y, z];
                if domain.contains(p) {
                    inside += 1;
                    sum += inverse_power(size.h(&p), 3);
                }
            }
            (sum, inside)
        })
        .collect();
    rescaled(
        &rows,
        volume,
        |p: &[f64; 3]| size.h(p),
        domain.vertices[0],
        3,
    )
}

/// h^-d, or 0 where h is not a positive finite length.
fn inverse_power(h: f64, d: i32) -> f64 {
    if h > 0.0 && h.is_finite() {
        h.powi(-d)
    } else {
        0.0
    }
}

/// The mean of h^-d over the samples inside, times the exact measure; the rows are summed in
/// their fixed order, so the estimate does not depend on the thread count. A domain too thin
/// for every sample to miss it is judged by h at one of its vertices.
fn rescaled<const D: usize>(
    rows: &[(f64, usize)],
    measure: f64,
    h: impl Fn(&[f64; D]) -> f64,
    vertex: [f64; D],
    d: i32,
) -> f64 {
    let (sum, inside) = rows
        .iter()
        .fold((0.0, 0usize), |(s, c), &(rs, rc)| (s + rs, c + rc));
    if inside == 0 {
        measure * inverse_power(h(&vertex), d)
    } else {
        measure * sum / inside as f64
    }
}
