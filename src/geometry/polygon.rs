//! Primitives on a closed loop of points and on segments: signed area, the even-odd inside
//! test, the bounding box, the closest point of a segment, squared distance.

use super::predicates::orient2d;

/// Signed area of a closed polygon (positive when counter-clockwise).
pub fn signed_area(lp: &[[f64; 2]]) -> f64 {
    let n = lp.len();
    0.5 * (0..n)
        .map(|i| lp[i][0] * lp[(i + 1) % n][1] - lp[(i + 1) % n][0] * lp[i][1])
        .sum::<f64>()
}

/// Even-odd inside test of `p` against one closed loop.
pub fn point_in_loop(p: [f64; 2], lp: &[[f64; 2]]) -> bool {
    let n = lp.len();
    let mut inside = false;
    for i in 0..n {
        let (a, b) = (lp[i], lp[(i + 1) % n]);
        if (a[1] > p[1]) != (b[1] > p[1]) {
            let o = orient2d(a, b, p);
            if (b[1] > a[1]) == (o > 0.0) {
                inside = !inside;
            }
        }
    }
    inside
}

/// Axis-aligned bounding box of points.
pub fn bbox(pts: &[[f64; 2]]) -> ([f64; 2], [f64; 2]) {
    let mut lo = [f64::INFINITY; 2];
    let mut hi = [f64::NEG_INFINITY; 2];
    for p in pts {
        for d in 0..2 {
            lo[d] = lo[d].min(p[d]);
            hi[d] = hi[d].max(p[d]);
        }
    }
    (lo, hi)
}

/// The point of segment a-b closest to p.
pub fn closest_on_segment(a: [f64; 2], b: [f64; 2], p: [f64; 2]) -> [f64; 2] {
    let ab = [b[0] - a[0], b[1] - a[1]];
    let l2 = ab[0] * ab[0] + ab[1] * ab[1];
    let t = (((p[0] - a[0]) * ab[0] + (p[1] - a[1]) * ab[1]) / l2).clamp(0.0, 1.0);
    [a[0] + t * ab[0], a[1] + t * ab[1]]
}

/// Squared distance.
#[inline]
pub fn dist2<const D: usize>(a: [f64; D], b: [f64; D]) -> f64 {
    let mut s = 0.0;
    for d in 0..D {
        s += (a[d] - b[d]) * (a[d] - b[d]);
    }
    s
}
