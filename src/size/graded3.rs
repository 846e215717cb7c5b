//! Grading of a size expression over a 3D domain: h is looked at only inside the domain and on
//! its boundary. Today the expression is checked at the domain's corners and kept exact (the
//! octree of steep samples that caps it by cones, as `graded` does in 2D, is still to come).

use super::{Expr, Kind};
use crate::geometry::Domain3;
use crate::{Error, Result};

/// The field of `expr` over `domain`: an error names a corner where h is no positive finite
/// length.
pub(super) fn graded(expr: Expr, domain: &Domain3, _grading: f64, _limit: usize) -> Result<Kind> {
    for p in &domain.vertices {
        let h = expr.eval_at(p);
        if !(h > 0.0 && h.is_finite()) {
            return Err(Error::input(format!(
                "h = {h} at ({}, {}, {}); sizes must be positive and finite",
                p[0], p[1], p[2]
            )));
        }
    }
    Ok(Kind::Expr(expr))
}
