//! New mesh sizes from the Zienkiewicz–Zhu estimate: the refinement index ξ_i = ‖e_i‖ / ē
//! (eq. 15, ē the permissible error of eq. 14), h_new = h_i / ξ_i^(1/p) (eq. 16) with the change
//! per step bounded, the equidistributing rule with a predicted element count that the adaptive
//! loop uses by default, and nodal values of the new size for a background size field. Written
//! over the dimension: the element measure and the exponent d come from `mesh::dim`.

// Small fixed-size matrix kernels read best with explicit indices.
#![allow(clippy::needless_range_loop)]

use crate::estimate::ErrorEstimate;
use crate::mesh::dim::{Dim, Space};
use crate::mesh::topology::NodeElements;
use crate::mesh::Mesh;

/// How the new element sizes follow from the element errors.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum SizeRule {
    /// The paper's eq. 16: h_new = h / ξ^(1/p), ξ = ‖e_i‖ / ē with ē from the current element
    /// count M (eq. 14). It assumes each element's error scales like h^p; in 2D it scales like
    /// h^(p+1) (the error density like h^p, the area like h^2), so elements far above ē are
    /// refined more than needed: its final meshes have the optimal rate but 10-25 % more exact
    /// error for their dofs than equidistributed ones (20-45 % more dofs for the same error; see
    /// tests/adapt.rs).
    Paper,
    /// Equidistribution with a predicted element count (Oñate and Bugeda 1993, Li and Bettess
    /// 1995): each element's error is taken to scale like h^(p+1), the new mesh is asked to
    /// give every element the same error ē' = η̄' ‖U‖ / √M', and M' is the count that this
    /// very size field predicts, M' = Σ (h_i / h_new,i)^2. For p = 1, M' = (Σ ‖e_i‖ / (η̄' ‖U‖))^2
    /// and h_new = h_i (ē' / ‖e_i‖)^(1/2). η̄' = `aim` × η̄. The default.
    #[default]
    Equidistribute,
}

/// Bounds and order of the size update.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SizeParams {
    /// The rule of the update.
    pub rule: SizeRule,
    /// [`SizeRule::Equidistribute`] aims at `aim` × η̄ (≤ 1): an equidistributed mesh lands a
    /// few per cent above the error it was designed for (the mesher's sizes, the grading and the
    /// step bounds are not exact), so aiming at η̄ itself approaches it from above: measured, 5-9
    /// steps, ending 1-3 % above η̄ (the exact L-shape at 2 % and 1 %, the lshape2d demo at 5 %);
    /// with 0.9, 3-5 steps and about 1/0.9² the dofs of the exactly equidistributed mesh.
    pub aim: f64,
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
    /// Equidistribution aiming at 0.9 η̄; p = 1; h may shrink by 4 or grow by 2 per step, as
    /// Zienkiewicz and Zhu bound it, so that a poor early estimate cannot send the mesh too far;
    /// no absolute bounds.
    fn default() -> Self {
        SizeParams {
            rule: SizeRule::Equidistribute,
            aim: 0.9,
            order: 1.0,
            min_ratio: 0.25,
            max_ratio: 2.0,
            h_min: 0.0,
            h_max: f64::INFINITY,
        }
    }
}

/// The size h of element `e`: the edge of the regular element of the same measure ((4 A / √3)^½
/// for a triangle), which is what the mesher produces for a target edge length h.
pub fn element_size<const D: usize>(mesh: &Mesh<D>, e: usize) -> f64
where
    Space<D>: Dim<D>,
{
    Space::<D>::size_of_measure(Space::<D>::measure(mesh, e))
}

/// [`element_size`] of every element.
pub fn element_sizes<const D: usize>(mesh: &Mesh<D>) -> Vec<f64>
where
    Space<D>: Dim<D>,
{
    (0..mesh.n_elements())
        .map(|e| element_size(mesh, e))
        .collect()
}

/// The refinement index ξ_i = ‖e_i‖ / ē of every element (eq. 15), for the target relative
/// error `target` (ē from eq. 14). ξ_i > 1 asks for refinement, ξ_i < 1 allows coarsening.
pub fn refinement_indices<const D: usize>(estimate: &ErrorEstimate<D>, target: f64) -> Vec<f64>
where
    Space<D>: Dim<D>,
{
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
pub fn new_element_sizes<const D: usize>(
    mesh: &Mesh<D>,
    estimate: &ErrorEstimate<D>,
    target: f64,
    params: &SizeParams,
) -> Vec<f64>
where
    Space<D>: Dim<D>,
{
    let xi = refinement_indices(estimate, target);
    scaled_sizes(mesh, params, |e| {
        if xi[e] > 0.0 {
            xi[e].powf(-1.0 / params.order)
        } else {
            f64::INFINITY
        }
    })
}

/// Each element's size times `ratio(e)`, the ratio kept in [min_ratio, max_ratio] and the size
/// in [h_min, h_max]: the last step of both size rules.
fn scaled_sizes<const D: usize>(
    mesh: &Mesh<D>,
    params: &SizeParams,
    ratio: impl Fn(usize) -> f64,
) -> Vec<f64>
where
    Space<D>: Dim<D>,
{
    (0..mesh.n_elements())
        .map(|e| {
            let h = element_size(mesh, e);
            (h * ratio(e).clamp(params.min_ratio, params.max_ratio))
                .clamp(params.h_min, params.h_max)
        })
        .collect()
}

/// The new size of every element by equidistribution ([`SizeRule::Equidistribute`]): with
/// q = p + d/2 (the exponent of h in an element's error; p + 1 in 2D), ‖U‖² = ‖u_h‖² + ‖e‖²,
/// ε = aim × η̄ ‖U‖, the predicted count M' = Σ (h_i / h_new,i)^d = (Σ (‖e_i‖ / ε)^(d/q))^(q/(q−d/2)),
/// ē' = ε / √M' and h_new = h_i (ē' / ‖e_i‖)^(1/q), with h_new / h_i kept in
/// [min_ratio, max_ratio] and h_new in [h_min, h_max]. For p = 1 on a mesh of equal element
/// errors it gives eq. 16's sizes.
pub fn equidistributed_sizes<const D: usize>(
    mesh: &Mesh<D>,
    estimate: &ErrorEstimate<D>,
    target: f64,
    params: &SizeParams,
) -> Vec<f64>
where
    Space<D>: Dim<D>,
{
    let d = Space::<D>::SIZE_EXPONENT;
    let q = params.order + d / 2.0;
    let u = (estimate.energy_norm.powi(2) + estimate.error_norm.powi(2)).sqrt();
    let eps = params.aim * target * u;
    let sum: f64 = estimate
        .element_errors
        .iter()
        .map(|&e| (e / eps).powf(d / q))
        .sum();
    let m_new = sum.powf(q / (q - d / 2.0));
    let ebar = if m_new > 0.0 && m_new.is_finite() {
        eps / m_new.sqrt()
    } else {
        f64::INFINITY
    };
    scaled_sizes(mesh, params, |e| {
        let err = estimate.element_errors[e];
        if err > 0.0 && ebar.is_finite() {
            (ebar / err).powf(1.0 / q)
        } else {
            f64::INFINITY
        }
    })
}

/// The new element sizes by `params.rule`: [`new_element_sizes`] (eq. 16) or
/// [`equidistributed_sizes`].
pub fn sizes_by_rule<const D: usize>(
    mesh: &Mesh<D>,
    estimate: &ErrorEstimate<D>,
    target: f64,
    params: &SizeParams,
) -> Vec<f64>
where
    Space<D>: Dim<D>,
{
    match params.rule {
        SizeRule::Paper => new_element_sizes(mesh, estimate, target, params),
        SizeRule::Equidistribute => equidistributed_sizes(mesh, estimate, target, params),
    }
}

/// How element sizes become nodal sizes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum NodalRule {
    /// The smallest size of the elements around the node: no element ends up coarser than
    /// asked, at the price of some over-refinement where the size changes fast. The loop's rule.
    #[default]
    Min,
    /// The measure-weighted mean of the sizes around the node: smoother, but it dilutes the small
    /// sizes at a singular corner, and the loop then creeps towards its target from above and
    /// oscillates: 7 steps instead of 3 (5 %) and 5 (2 %) on the exact L-shape of tests/adapt.rs
    /// (`alternatives_for_the_record`); aiming at η̄ itself it stalled above it on both L-shapes
    /// and the square block.
    AreaWeighted,
}

/// Nodal sizes for a background size field, by [`NodalRule::Min`].
pub fn nodal_sizes<const D: usize>(mesh: &Mesh<D>, element_sizes: &[f64]) -> Vec<f64>
where
    Space<D>: Dim<D>,
{
    nodal_sizes_with(mesh, element_sizes, NodalRule::Min)
}

/// Nodal sizes from the elements around each node, by `rule`. Nodes no element uses get the
/// largest element size.
pub fn nodal_sizes_with<const D: usize>(
    mesh: &Mesh<D>,
    element_sizes: &[f64],
    rule: NodalRule,
) -> Vec<f64>
where
    Space<D>: Dim<D>,
{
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
                        let a = Space::<D>::measure(mesh, e as usize).abs();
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

    #[test]
    fn equidistribution_predicts_the_count_and_equalises() {
        let mesh = rectangle(4, 4, [0.0, 0.0], [1.0, 1.0], 0.0, 0);
        let m = mesh.n_elements();
        let h0 = element_size(&mesh, 0);
        let est = |errs: Vec<f64>| {
            let error_norm = errs.iter().map(|e| e * e).sum::<f64>().sqrt();
            ErrorEstimate {
                recovered: vec![],
                element_errors: errs,
                error_norm,
                energy_norm: 1.0,
                eta: 0.0,
            }
        };
        let free = SizeParams {
            aim: 1.0,
            min_ratio: 0.0,
            max_ratio: f64::INFINITY,
            ..SizeParams::default()
        };
        // Equal errors: the same sizes as eq. 16, h η̄ / η.
        let e = est(vec![0.02; m]);
        let u = (1.0 + e.error_norm.powi(2)).sqrt();
        let eta = e.error_norm / u;
        let h = equidistributed_sizes(&mesh, &e, 0.05, &free);
        let paper = new_element_sizes(&mesh, &e, 0.05, &free);
        for (a, b) in h.iter().zip(&paper) {
            assert!((a - b).abs() < 1e-12 * b && (a / h0 - 0.05 / eta).abs() < 1e-12);
        }
        // Unequal errors: with e ~ h^2 the predicted errors ‖e_i‖ (h_new / h)^2 are all equal,
        // their sum of squares is (aim η̄ ‖U‖)^2 and the count is Σ (h / h_new)^2.
        let errs: Vec<f64> = (0..m).map(|i| 0.001 * (1.0 + i as f64)).collect();
        let e = est(errs.clone());
        let p = SizeParams { aim: 0.9, ..free };
        let h = equidistributed_sizes(&mesh, &e, 0.05, &p);
        let pred: Vec<f64> = (0..m).map(|i| errs[i] * (h[i] / h0).powi(2)).collect();
        let count: f64 = h.iter().map(|x| (h0 / x).powi(2)).sum();
        let u = (1.0 + e.error_norm.powi(2)).sqrt();
        for x in &pred {
            assert!((x - pred[0]).abs() < 1e-12 * pred[0]);
        }
        let total = (count * pred[0] * pred[0]).sqrt();
        assert!((total - 0.9 * 0.05 * u).abs() < 1e-12, "{total}");
        // The default rule is this one, and the bounds apply.
        assert_eq!(SizeParams::default().rule, SizeRule::Equidistribute);
        let big = est(vec![1.0; m]);
        let h = sizes_by_rule(&mesh, &big, 0.05, &SizeParams::default());
        assert!(h.iter().all(|x| (x / h0 - 0.25).abs() < 1e-12));
    }
}
