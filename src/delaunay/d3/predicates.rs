//! The only place in `d3` that calls `robust`, and the one place that fixes the orientation
//! convention: `orient(a, b, c, d) > 0` means positive volume by the right-hand rule,
//! det[b-a, c-a, d-a] > 0 (Shewchuk's `orient3d` has the opposite sign, so it is negated here).
//!
//! Each predicate runs in three stages, as in HXT (`hxt_tetDelaunay.c`) and CGAL's static
//! filters: a semi-static floating-point filter (error bounds of Meyer and Pion's FPG, the
//! constants CGAL and TetGen use), then Shewchuk's adaptive exact predicate, then, for `insphere`
//! only, symbolic perturbation on vertex indices (Devillers and Teillaud, "Perturbations for
//! Delaunay and weighted Delaunay 3D triangulations", 2011, the scheme of CGAL's
//! `side_of_oriented_sphere` with `perturb = true`), so that no exactly cospherical configuration
//! is ever left undecided.

use robust::Coord3D;

#[inline(always)]
fn c3(p: &[f64; 3]) -> Coord3D<f64> {
    Coord3D {
        x: p[0],
        y: p[1],
        z: p[2],
    }
}

// `f64::max` pays for NaN semantics; coordinates are finite here, so plain compares do.
#[inline(always)]
fn max(a: f64, b: f64) -> f64 {
    if a > b {
        a
    } else {
        b
    }
}

#[inline(always)]
fn min(a: f64, b: f64) -> f64 {
    if a < b {
        a
    } else {
        b
    }
}

/// Static error bounds for points within a known bounding box (TetGen's and HXT's first
/// stage): with every coordinate difference bounded by the box's extent, the semi-static
/// bounds become constants, and the filter costs no more than the determinant itself.
#[derive(Clone, Copy, Debug)]
pub struct StaticFilter {
    pub(crate) orient: f64,
    insphere: f64,
}

impl StaticFilter {
    /// A filter that always defers to the semi-static stage.
    pub const NONE: StaticFilter = StaticFilter {
        orient: f64::INFINITY,
        insphere: f64::INFINITY,
    };

    /// Bounds valid for points in the box `[lo, hi]`.
    pub fn new(lo: [f64; 3], hi: [f64; 3]) -> Self {
        let mut e = [hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]];
        e.sort_by(f64::total_cmp);
        if !(e[0] > 1e-58 && e[2] < 1e61) {
            return Self::NONE;
        }
        StaticFilter {
            orient: 5.110_712_782_997_33e-15 * e[0] * e[1] * e[2],
            insphere: 1.246_613_653_102_729_8e-13 * e[0] * e[1] * e[2] * e[2] * e[2],
        }
    }
}

/// The floating-point orientation determinant of [`orient_s`]: its sign is certain when its
/// magnitude exceeds the static filter's `orient` bound.
#[inline(always)]
pub fn orient_det(a: &[f64; 3], b: &[f64; 3], c: &[f64; 3], d: &[f64; 3]) -> f64 {
    let (bx, by, bz) = (b[0] - a[0], b[1] - a[1], b[2] - a[2]);
    let (cx, cy, cz) = (c[0] - a[0], c[1] - a[1], c[2] - a[2]);
    let (dx, dy, dz) = (d[0] - a[0], d[1] - a[1], d[2] - a[2]);
    bx * (cy * dz - cz * dy) - by * (cx * dz - cz * dx) + bz * (cx * dy - cy * dx)
}

/// [`orient`] with a static filter first.
#[inline(always)]
pub fn orient_s(a: &[f64; 3], b: &[f64; 3], c: &[f64; 3], d: &[f64; 3], sf: &StaticFilter) -> i32 {
    let det = orient_det(a, b, c, d);
    if det > sf.orient {
        1
    } else if det < -sf.orient {
        -1
    } else {
        orient(a, b, c, d)
    }
}

/// The lifted 4x4 determinant of [`insphere`], translated to `e`; positive when `e` is outside
/// a positive tet.
#[inline(always)]
fn insphere_det(a: &[f64; 3], b: &[f64; 3], c: &[f64; 3], d: &[f64; 3], e: &[f64; 3]) -> f64 {
    let (ax, ay, az) = (a[0] - e[0], a[1] - e[1], a[2] - e[2]);
    let (bx, by, bz) = (b[0] - e[0], b[1] - e[1], b[2] - e[2]);
    let (cx, cy, cz) = (c[0] - e[0], c[1] - e[1], c[2] - e[2]);
    let (dx, dy, dz) = (d[0] - e[0], d[1] - e[1], d[2] - e[2]);
    let (aw, bw) = (ax * ax + ay * ay + az * az, bx * bx + by * by + bz * bz);
    let (cw, dw) = (cx * cx + cy * cy + cz * cz, dx * dx + dy * dy + dz * dz);
    let ab = ay * bz - az * by;
    let ac = ay * cz - az * cy;
    let ad = ay * dz - az * dy;
    let bc = by * cz - bz * cy;
    let bd = by * dz - bz * dy;
    let cd = cy * dz - cz * dy;
    let abc = ax * bc - bx * ac + cx * ab;
    let abd = ax * bd - bx * ad + dx * ab;
    let acd = ax * cd - cx * ad + dx * ac;
    let bcd = bx * cd - cx * bd + dx * bc;
    -aw * bcd + bw * acd - cw * abd + dw * abc
}

/// [`insphere`] with a static filter first.
#[inline(always)]
pub fn insphere_s(
    a: &[f64; 3],
    b: &[f64; 3],
    c: &[f64; 3],
    d: &[f64; 3],
    e: &[f64; 3],
    sf: &StaticFilter,
) -> i32 {
    let det = insphere_det(a, b, c, d, e);
    if det > sf.insphere {
        -1
    } else if det < -sf.insphere {
        1
    } else {
        insphere(a, b, c, d, e)
    }
}

/// Sign of the volume of `(a, b, c, d)`: 1 positive (right-hand rule), -1 negative, 0 flat. Exact.
#[inline]
pub fn orient(a: &[f64; 3], b: &[f64; 3], c: &[f64; 3], d: &[f64; 3]) -> i32 {
    let (bx, by, bz) = (b[0] - a[0], b[1] - a[1], b[2] - a[2]);
    let (cx, cy, cz) = (c[0] - a[0], c[1] - a[1], c[2] - a[2]);
    let (dx, dy, dz) = (d[0] - a[0], d[1] - a[1], d[2] - a[2]);
    let det = bx * (cy * dz - cz * dy) - by * (cx * dz - cz * dx) + bz * (cx * dy - cy * dx);
    let mx = max(max(bx.abs(), cx.abs()), dx.abs());
    let my = max(max(by.abs(), cy.abs()), dy.abs());
    let mz = max(max(bz.abs(), cz.abs()), dz.abs());
    let lo = min(min(mx, my), mz);
    let hi = max(max(mx, my), mz);
    // Outside this range the bound itself could underflow or the determinant overflow.
    if lo > 1e-97 && hi < 1e102 {
        let eps = 5.110_712_782_997_33e-15 * mx * my * mz;
        if det > eps {
            return 1;
        }
        if det < -eps {
            return -1;
        }
    }
    let s = -robust::orient3d(c3(a), c3(b), c3(c), c3(d));
    (s > 0.0) as i32 - (s < 0.0) as i32
}

/// Sign of the in-sphere determinant for a positively oriented `(a, b, c, d)`: 1 if `e` is
/// strictly inside the circumsphere, -1 strictly outside, 0 on it. Exact, unperturbed.
#[inline]
pub fn insphere(a: &[f64; 3], b: &[f64; 3], c: &[f64; 3], d: &[f64; 3], e: &[f64; 3]) -> i32 {
    let r = |p: &[f64; 3]| {
        let (x, y, z) = (p[0] - e[0], p[1] - e[1], p[2] - e[2]);
        [x, y, z, x * x + y * y + z * z]
    };
    let (pa, pb, pc, pd) = (r(a), r(b), r(c), r(d));
    let mx = max(max(pa[0].abs(), pb[0].abs()), max(pc[0].abs(), pd[0].abs()));
    let my = max(max(pa[1].abs(), pb[1].abs()), max(pc[1].abs(), pd[1].abs()));
    let mz = max(max(pa[2].abs(), pb[2].abs()), max(pc[2].abs(), pd[2].abs()));
    let lo = min(min(mx, my), mz);
    let hi = max(max(mx, my), mz);
    if lo > 1e-58 && hi < 1e61 {
        // Laplace expansion along the lifted column, the 3x3 minors sharing their 2x2 minors
        // of the (y, z) columns.
        let m = |p: &[f64; 4], q: &[f64; 4]| p[1] * q[2] - p[2] * q[1];
        let (ab, ac, ad, bc, bd, cd) = (
            m(&pa, &pb),
            m(&pa, &pc),
            m(&pa, &pd),
            m(&pb, &pc),
            m(&pb, &pd),
            m(&pc, &pd),
        );
        let abc = pa[0] * bc - pb[0] * ac + pc[0] * ab;
        let abd = pa[0] * bd - pb[0] * ad + pd[0] * ab;
        let acd = pa[0] * cd - pc[0] * ad + pd[0] * ac;
        let bcd = pb[0] * cd - pc[0] * bd + pd[0] * bc;
        let det = -pa[3] * bcd + pb[3] * acd - pc[3] * abd + pd[3] * abc;
        let eps = 1.246_613_653_102_729_8e-13 * mx * my * mz * hi * hi;
        // det > 0 here means e is outside for a positive tet (the lifted points below the plane).
        if det > eps {
            return -1;
        }
        if det < -eps {
            return 1;
        }
    }
    let s = -robust::insphere(c3(a), c3(b), c3(c), c3(d), c3(e));
    (s > 0.0) as i32 - (s < 0.0) as i32
}

/// Is `e` inside the circumsphere of the positive tet `(a, b, c, d)` after symbolic perturbation?
/// `ix` are the vertex indices that order the perturbation (larger index, larger perturbation);
/// they must be distinct and the points pairwise distinct. Never undecided.
#[inline]
pub fn insphere_sos(p: [&[f64; 3]; 5], ix: [u32; 5]) -> bool {
    insphere_sos_s(p, ix, &StaticFilter::NONE)
}

/// [`insphere_sos`] with a static filter first.
#[inline(always)]
pub fn insphere_sos_s(p: [&[f64; 3]; 5], ix: [u32; 5], sf: &StaticFilter) -> bool {
    let s = insphere_s(p[0], p[1], p[2], p[3], p[4], sf);
    if s != 0 {
        return s > 0;
    }
    insphere_perturbed(p, ix)
}

/// The symbolic-perturbation stage of [`insphere_sos`], for an exactly cospherical `p`.
#[cold]
pub fn insphere_perturbed(p: [&[f64; 3]; 5], ix: [u32; 5]) -> bool {
    let mut order = [0usize, 1, 2, 3, 4];
    order.sort_unstable_by_key(|&k| std::cmp::Reverse(ix[k]));
    // The leading monomials of the perturbed determinant, from the most perturbed point down;
    // three coplanarities in a row would put e on three face planes, i.e. on a vertex.
    for &k in order.iter().take(4) {
        if k == 4 {
            return false;
        }
        let mut q = [p[0], p[1], p[2], p[3]];
        q[k] = p[4];
        let o = orient(q[0], q[1], q[2], q[3]);
        if o != 0 {
            return o > 0;
        }
    }
    debug_assert!(false, "insphere_sos: duplicate points");
    false
}

/// Are `a`, `b`, `c` exactly collinear (all three coordinate projections degenerate)?
pub fn collinear(a: &[f64; 3], b: &[f64; 3], c: &[f64; 3]) -> bool {
    let proj = |i: usize, j: usize| {
        robust::orient2d(
            robust::Coord { x: a[i], y: a[j] },
            robust::Coord { x: b[i], y: b[j] },
            robust::Coord { x: c[i], y: c[j] },
        ) == 0.0
    };
    proj(0, 1) && proj(1, 2) && proj(0, 2)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lcg(s: &mut u64) -> f64 {
        *s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (*s >> 11) as f64 / (1u64 << 53) as f64
    }

    #[test]
    fn conventions() {
        let o = [0.0, 0.0, 0.0];
        let x = [1.0, 0.0, 0.0];
        let y = [0.0, 1.0, 0.0];
        let z = [0.0, 0.0, 1.0];
        assert_eq!(orient(&o, &x, &y, &z), 1);
        assert_eq!(orient(&o, &y, &x, &z), -1);
        assert_eq!(insphere(&o, &x, &y, &z, &[0.2, 0.2, 0.2]), 1);
        assert_eq!(insphere(&o, &x, &y, &z, &[2.0, 2.0, 2.0]), -1);
        assert_eq!(insphere(&o, &x, &y, &z, &[1.0, 1.0, 1.0]), 0);
    }

    #[test]
    fn filter_agrees_with_exact() {
        let mut s = 7u64;
        for _ in 0..20000 {
            let mut p = [[0.0; 3]; 5];
            for q in p.iter_mut() {
                for c in q.iter_mut() {
                    *c = lcg(&mut s);
                }
            }
            let o = orient(&p[0], &p[1], &p[2], &p[3]);
            let oe = -robust::orient3d(c3(&p[0]), c3(&p[1]), c3(&p[2]), c3(&p[3]));
            assert_eq!(o as f64, oe.signum());
            let (a, b) = if o > 0 { (0, 1) } else { (1, 0) };
            let i = insphere(&p[a], &p[b], &p[2], &p[3], &p[4]);
            let ie = -robust::insphere(c3(&p[a]), c3(&p[b]), c3(&p[2]), c3(&p[3]), c3(&p[4]));
            assert_eq!(i as f64, ie.signum());
            let sf = StaticFilter::new([0.0; 3], [1.0; 3]);
            assert_eq!(insphere_s(&p[a], &p[b], &p[2], &p[3], &p[4], &sf), i);
            assert_eq!(orient_s(&p[0], &p[1], &p[2], &p[3], &sf), o);
        }
    }
}
