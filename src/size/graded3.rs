//! Grading of a size expression over a 3D domain: the octree of `graded` (its 2^D-tree with
//! D = 3), so h is looked at only inside the domain and on its boundary, and is capped by cones
//! where it rises faster than the grading limit.

use super::{Expr, Graded, Kind};
use crate::geometry::Domain3;
use crate::Result;

/// The field of `expr` over `domain`, graded at `grading` with at most `limit` octree leaves:
/// an error names a point of the domain where h is no positive finite length.
pub(super) fn graded(expr: Expr, domain: &Domain3, grading: f64, limit: usize) -> Result<Kind> {
    Ok(Kind::Graded3(Graded::<3>::new(
        expr, domain, grading, limit,
    )?))
}
