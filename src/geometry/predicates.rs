//! The one place that calls the exact predicates of `robust` (Shewchuk's adaptive arithmetic).
//! Convention: `orient2d(a, b, c) > 0` when a, b, c turn counter-clockwise; `orient3d(a, b, c,
//! d) > 0` when d lies below the plane of a, b, c, below being where a, b, c look clockwise.

use robust::{Coord, Coord3D};

/// Twice the signed area of (a, b, c), with the exact sign: > 0 counter-clockwise, 0 collinear.
#[inline]
pub fn orient2d(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    robust::orient2d(
        Coord { x: a[0], y: a[1] },
        Coord { x: b[0], y: b[1] },
        Coord { x: c[0], y: c[1] },
    )
}

/// Six times the signed volume of (d; a, b, c), with the exact sign: > 0 when d lies on the side
/// of the plane a, b, c from which they turn clockwise, 0 when the four are coplanar.
#[inline]
pub fn orient3d(a: [f64; 3], b: [f64; 3], c: [f64; 3], d: [f64; 3]) -> f64 {
    let p = |p: [f64; 3]| Coord3D {
        x: p[0],
        y: p[1],
        z: p[2],
    };
    robust::orient3d(p(a), p(b), p(c), p(d))
}

/// > 0 when d lies inside the circle through the counter-clockwise a, b, c, with the exact sign.
#[inline]
pub fn incircle(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> f64 {
    let p = |p: [f64; 2]| Coord { x: p[0], y: p[1] };
    robust::incircle(p(a), p(b), p(c), p(d))
}

/// True when c lies in the closed bounding box of the segment a-b (used once collinear).
fn in_box(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> bool {
    c[0] >= a[0].min(b[0])
        && c[0] <= a[0].max(b[0])
        && c[1] >= a[1].min(b[1])
        && c[1] <= a[1].max(b[1])
}

/// True when the closed segments p1-p2 and q1-q2 share a point (touching counts), exactly.
pub fn segments_intersect(p1: [f64; 2], p2: [f64; 2], q1: [f64; 2], q2: [f64; 2]) -> bool {
    let d1 = orient2d(q1, q2, p1);
    let d2 = orient2d(q1, q2, p2);
    let d3 = orient2d(p1, p2, q1);
    let d4 = orient2d(p1, p2, q2);
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
        && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
    {
        return true;
    }
    (d1 == 0.0 && in_box(q1, q2, p1))
        || (d2 == 0.0 && in_box(q1, q2, p2))
        || (d3 == 0.0 && in_box(p1, p2, q1))
        || (d4 == 0.0 && in_box(p1, p2, q2))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn orientation_sign() {
        assert!(orient2d([0.0, 0.0], [1.0, 0.0], [0.0, 1.0]) > 0.0);
        assert!(orient2d([0.0, 0.0], [0.0, 1.0], [1.0, 0.0]) < 0.0);
        assert_eq!(orient2d([0.0, 0.0], [1.0, 1.0], [3.0, 3.0]), 0.0);
        let (o, x, y) = ([0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]);
        assert!(orient3d(o, x, y, [0.0, 0.0, -1.0]) > 0.0);
        assert!(orient3d(o, x, y, [0.2, 0.3, 1.0]) < 0.0);
        assert_eq!(orient3d(o, x, y, [0.1, 0.7, 0.0]), 0.0);
    }

    #[test]
    fn intersections() {
        assert!(segments_intersect(
            [0.0, 0.0],
            [1.0, 1.0],
            [0.0, 1.0],
            [1.0, 0.0]
        ));
        assert!(!segments_intersect(
            [0.0, 0.0],
            [1.0, 0.0],
            [0.0, 1.0],
            [1.0, 1.0]
        ));
        assert!(segments_intersect(
            [0.0, 0.0],
            [2.0, 0.0],
            [1.0, 0.0],
            [1.0, 1.0]
        )); // T touch
        assert!(segments_intersect(
            [0.0, 0.0],
            [2.0, 0.0],
            [1.0, 0.0],
            [3.0, 0.0]
        )); // overlap
        assert!(!segments_intersect(
            [0.0, 0.0],
            [1.0, 0.0],
            [2.0, 0.0],
            [3.0, 0.0]
        ));
    }
}
