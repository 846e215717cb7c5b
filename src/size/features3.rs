//! Sizes from a 3D domain's small features (the 3D form of `features`): where a boundary point
//! lies closer than h to a facet that neither is its own nor touches it (a thin slab's other
//! side, a narrow slot's far wall, a small hole's opposite wall), bubbles of diameter h cannot
//! fit, so h is capped there by that distance and the cap grows away at the grading limit.

use super::graded::point_text;
use super::{Features, SizeField};
use crate::geometry::{dist2, Domain3};
use crate::Result;

/// A triangle piece's farthest point from its nearest corner is at most this many times its
/// longest side (the circumradius of an equilateral triangle, 1/sqrt(3), rounded up).
const COVER: f64 = 0.58;

/// One boundary sample: the point, its feature distance and h there.
type Sample = ([f64; 3], f64, f64);

/// The boundary points of `domain` whose local feature size is below `size` there, with that
/// size; `None` when there is none. Each facet triangle is split in four until its pieces are
/// no longer than the feature size at their corners, or until the distance (which changes at
/// most as fast as the position) cannot fall below h on a piece. More than `limit` samples is
/// an input error naming the point.
pub fn boundary_features_3d(
    domain: &Domain3,
    size: &SizeField,
    grading: f64,
    limit: usize,
) -> Result<Option<Features<3>>> {
    let touching = domain.touching_facets();
    let mut pts = Vec::new();
    let mut sizes = Vec::new();
    let mut samples = 0usize;
    for (f, skip) in touching.iter().enumerate() {
        let mut eval = |p: [f64; 3]| -> Result<Sample> {
            let h = size.h_checked(&p)?;
            // as in 2D: a reach of 64 h bounds the distances the splitting needs
            let d = domain.boundary_distance_except(p, 64.0 * h, skip);
            samples += 1;
            if samples > limit {
                let at = point_text(&p);
                return Err(super::features::sample_limit_error(d, h, &at, limit));
            }
            if d < h {
                pts.push(p);
                sizes.push(d);
            }
            Ok((p, d, h))
        };
        for t in domain.facet_triangles(f) {
            let corners = t.map(|v| domain.vertices[v as usize]);
            let first = [eval(corners[0])?, eval(corners[1])?, eval(corners[2])?];
            let mut stack = vec![(first, 0u32)];
            while let Some((tri, depth)) = stack.pop() {
                let longest = (0..3)
                    .map(|k| dist2(tri[k].0, tri[(k + 1) % 3].0))
                    .fold(0.0, f64::max)
                    .sqrt();
                let r = COVER * longest;
                let lowest = tri.iter().map(|s| s.1).fold(f64::INFINITY, f64::min) - r;
                let highest_h = tri.iter().map(|s| s.2).fold(0.0, f64::max) + grading * r;
                if lowest >= highest_h || longest <= lowest + r || depth >= 40 {
                    continue;
                }
                let mid = |a: &Sample, b: &Sample| -> [f64; 3] {
                    std::array::from_fn(|k| 0.5 * (a.0[k] + b.0[k]))
                };
                let [a, b, c] = tri;
                let ab = eval(mid(&a, &b))?;
                let bc = eval(mid(&b, &c))?;
                let ca = eval(mid(&c, &a))?;
                for child in [[a, ab, ca], [ab, b, bc], [ca, bc, c], [ab, bc, ca]] {
                    stack.push((child, depth + 1));
                }
            }
        }
    }
    if pts.is_empty() {
        return Ok(None);
    }
    Ok(Some(Features::from_points(&pts, sizes, grading)))
}
