//! New mesh sizes from the Zienkiewicz–Zhu estimate: the refinement index ξ_i = ‖e_i‖ / ē
//! (eq. 15, ē the permissible error of eq. 14), h_new = h_i / ξ_i^(1/p) (eq. 16) with the change
//! per step bounded, and nodal values of the new size for a background size field.

// Small fixed-size matrix kernels read best with explicit indices.
#![allow(clippy::needless_range_loop)]

use crate::estimate::ErrorEstimate;
use crate::fem::topology::NodeElements;
use crate::mesh::Mesh;

/// Bounds and order of the size update.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SizeParams {
    /// Order p of the elements in h_new = h / ξ^(1/p) (1 for linear triangles).
    pub order: f64,
    /// Smallest allowed h_new / h in one step (refinement limit).
    pub min_ratio: f64,
    /// Largest allowed h_new / h in one step (coarsening limit).
    pub max_ratio: f64,
    /// Absolute lower bound on h_new.
    pub h_min: f64,
    /// Absolute upper bound on h_new.
    pub h_max: f64,
}

impl Default for SizeParams {
    /// p = 1; h may shrink by 4 or grow by 2 per step, as Zienkiewicz and Zhu bound it, so that a
    /// poor early estimate cannot send the mesh too far; no absolute bounds.
    fn default() -> Self {
        SizeParams {
            order: 1.0,
            min_ratio: 0.25,
            max_ratio: 2.0,
            h_min: 0.0,
            h_max: f64::INFINITY,
        }
    }
}

/// The size h of triangle `e`: the edge of the equilateral triangle of the same area,
/// (4 A / √3)^½, which is what the mesher produces for a target edge length h.
pub fn element_size(mesh: &Mesh<2>, e: usize) -> f64 {
    (4.0 * mesh.signed_area(e).abs() / 3f64.sqrt()).sqrt()
}

/// [`element_size`] of every element.
pub fn element_sizes(mesh: &Mesh<2>) -> Vec<f64> {
    (0..mesh.n_elements())
        .map(|e| element_size(mesh, e))
        .collect()
}

/// The refinement index ξ_i = ‖e_i‖ / ē of every element (eq. 15), for the target relative
/// error `target` (ē from eq. 14). ξ_i > 1 asks for refinement, ξ_i < 1 allows coarsening.
pub fn refinement_indices(estimate: &ErrorEstimate, target: f64) -> Vec<f64> {
    let allowed = estimate.permissible_error(target);
    estimate
        .element_errors
        .iter()
        .map(|&e| {
            if allowed > 0.0 {
                e / allowed
            } else {
                f64::INFINITY
            }
        })
        .collect()
}

/// The new size of every element, h_new = h_i / ξ_i^(1/p) (eq. 16), coarsening included, with
/// h_new / h_i kept in [min_ratio, max_ratio] and h_new in [h_min, h_max].
pub fn new_element_sizes(
    mesh: &Mesh<2>,
    estimate: &ErrorEstimate,
    target: f64,
    params: &SizeParams,
) -> Vec<f64> {
    let xi = refinement_indices(estimate, target);
    (0..mesh.n_elements())
        .map(|e| {
            let h = element_size(mesh, e);
            let ratio = if xi[e] > 0.0 {
                xi[e].powf(-1.0 / params.order)
            } else {
                f64::INFINITY
            };
            (h * ratio.clamp(params.min_ratio, params.max_ratio)).clamp(params.h_min, params.h_max)
        })
        .collect()
}

/// How element sizes become nodal sizes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum NodalRule {
    /// The smallest size of the elements around the node: no element ends up coarser than
    /// asked, at the price of some over-refinement where the size changes fast.
    #[default]
    Min,
    /// The area-weighted mean of the sizes around the node: smoother, nearer the optimum.
    AreaWeighted,
}

/// Nodal sizes for a background size field, by [`NodalRule::Min`].
pub fn nodal_sizes(mesh: &Mesh<2>, element_sizes: &[f64]) -> Vec<f64> {
    nodal_sizes_with(mesh, element_sizes, NodalRule::Min)
}

/// Nodal sizes from the elements around each node, by `rule`. Nodes no element uses get the
/// largest element size.
pub fn nodal_sizes_with(mesh: &Mesh<2>, element_sizes: &[f64], rule: NodalRule) -> Vec<f64> {
    let adj = NodeElements::new(mesh);
    let fallback = element_sizes.iter().copied().fold(0.0, f64::max);
    (0..mesh.nodes.len())
        .map(|v| {
            let around = adj.of(v);
            if around.is_empty() {
                return fallback;
            }
            match rule {
                NodalRule::Min => around
                    .iter()
                    .map(|&e| element_sizes[e as usize])
                    .fold(f64::INFINITY, f64::min),
                NodalRule::AreaWeighted => {
                    let (mut s, mut w) = (0.0, 0.0);
                    for &e in around {
                        let a = mesh.signed_area(e as usize).abs();
                        s += a * element_sizes[e as usize];
                        w += a;
                    }
                    s / w
                }
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fem::testmesh::rectangle;

    #[test]
    fn sizes_follow_eq16_with_bounds() {
        let mesh = rectangle(2, 2, [0.0, 0.0], [1.0, 1.0], 0.0, 0);
        let m = mesh.n_elements();
        // Element errors chosen so that ξ = 4, 1, 1/4, 0, ...: expect h/4 (bounded), h, 2h, 2h.
        let norms = 1.0;
        let target = 0.1;
        let ebar = target * ((norms * norms) / m as f64).sqrt();
        let mut errs = vec![ebar; m];
        errs[0] = 8.0 * ebar;
        errs[1] = 2.0 * ebar;
        errs[2] = 0.25 * ebar;
        errs[3] = 0.0;
        let est = ErrorEstimate {
            recovered: vec![],
            element_errors: errs,
            error_norm: 0.0,
            energy_norm: norms,
            eta: 0.0,
        };
        let h0 = element_size(&mesh, 0);
        assert!((h0 - (4.0 * 0.125 / 3f64.sqrt()).sqrt()).abs() < 1e-15);
        let h = new_element_sizes(&mesh, &est, target, &SizeParams::default());
        let r: Vec<f64> = h.iter().map(|x| x / h0).collect();
        for (got, want) in r.iter().zip([0.25, 0.5, 2.0, 2.0, 1.0]) {
            assert!((got - want).abs() < 1e-12, "{r:?}");
        }
        let nodal = nodal_sizes(&mesh, &h);
        assert_eq!(nodal.len(), mesh.nodes.len());
        assert!((nodal[0] - 0.25 * h0).abs() < 1e-12);
        let smooth = nodal_sizes_with(&mesh, &h, NodalRule::AreaWeighted);
        assert!(smooth[0] > nodal[0]);
    }
}
