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
    if let Some(s) = orient_small_integers(a, b, c, d) {
        return s;
    }
    let s = -robust::orient3d(c3(a), c3(b), c3(c), c3(d));
    (s > 0.0) as i32 - (s < 0.0) as i32
}

/// Are `d` exact, and all integer multiples of one power of two 2^m no larger than
/// `limit * 2^m`? Then a polynomial of degree k in them, with integer coefficients, whose
/// every partial result stays below 2^53 * 2^(k m), is computed exactly in floating point:
/// gridded input (integer or dyadic coordinates), whose exactly zero determinants the adaptive
/// predicates otherwise reach through their slowest stage.
#[inline]
fn small_integers(d: &[Dw], limit: f64) -> bool {
    let mut low = i32::MAX;
    let mut big = 0.0f64;
    for x in d {
        if x.1 != 0.0 || !x.0.is_finite() {
            return false;
        }
        if x.0 != 0.0 {
            let bits = x.0.to_bits();
            let e = ((bits >> 52) & 0x7FF) as i32;
            let m = bits & ((1 << 52) - 1);
            let (e, m) = if e == 0 { (1, m) } else { (e, m | (1 << 52)) };
            low = low.min(e - 1075 + m.trailing_zeros() as i32);
            big = max(big, x.0.abs());
        }
    }
    // Far from underflow in a product of five, and within the limit.
    low == i32::MAX || (low > -200 && big <= limit * 2f64.powi(low))
}

/// [`orient`] exactly in floating point when [`small_integers`] allows: differences of at most
/// 2^16 units make every partial result of the 3x3 determinant at most 6 * 2^48 units^3.
fn orient_small_integers(a: &[f64; 3], b: &[f64; 3], c: &[f64; 3], d: &[f64; 3]) -> Option<i32> {
    let q = [b, c, d];
    let all: [Dw; 9] = std::array::from_fn(|i| Dw::diff(q[i / 3][i % 3], a[i % 3]));
    if !small_integers(&all, 65536.0) {
        return None;
    }
    let det = orient_det(a, b, c, d);
    Some((det > 0.0) as i32 - (det < 0.0) as i32)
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
    if let Some(s) = insphere_dw(a, b, c, d, e) {
        return s;
    }
    let s = -robust::insphere(c3(a), c3(b), c3(c), c3(d), c3(e));
    (s > 0.0) as i32 - (s < 0.0) as i32
}

/// A double-word number `hi + lo` with `hi = fl(hi + lo)`.
#[derive(Clone, Copy)]
struct Dw(f64, f64);

#[inline(always)]
fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

#[inline(always)]
fn fast_two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    (s, b - (s - a))
}

/// Veltkamp's split and Dekker's exact product: the target has no FMA by default, and
/// `f64::mul_add` would then be a library call.
#[inline(always)]
fn split(a: f64) -> (f64, f64) {
    let c = 134_217_729.0 * a;
    let hi = c - (c - a);
    (hi, a - hi)
}

#[inline(always)]
fn two_prod(a: f64, b: f64) -> (f64, f64) {
    let p = a * b;
    let (ah, al) = split(a);
    let (bh, bl) = split(b);
    (p, al * bl - (((p - ah * bh) - al * bh) - ah * bl))
}

impl Dw {
    /// The exact difference `a - b`.
    #[inline(always)]
    fn diff(a: f64, b: f64) -> Dw {
        let (s, t) = two_sum(a, -b);
        Dw(s, t)
    }

    /// AccurateDWPlusDW (Joldes, Muller and Popescu 2017, Algorithm 6): relative error at most
    /// 3u^2 + 13u^3.
    #[inline(always)]
    fn add(self, y: Dw) -> Dw {
        let (sh, sl) = two_sum(self.0, y.0);
        let (th, tl) = two_sum(self.1, y.1);
        let (vh, vl) = fast_two_sum(sh, sl + th);
        let (zh, zl) = fast_two_sum(vh, tl + vl);
        Dw(zh, zl)
    }

    #[inline(always)]
    fn sub(self, y: Dw) -> Dw {
        self.add(Dw(-y.0, -y.1))
    }

    /// DWTimesDW1 (ibid., Algorithm 10, no FMA): relative error at most 7u^2.
    #[inline(always)]
    fn mul(self, y: Dw) -> Dw {
        let (ch, cl1) = two_prod(self.0, y.0);
        let cl2 = self.0 * y.1 + self.1 * y.0;
        let (zh, zl) = fast_two_sum(ch, cl1 + cl2);
        Dw(zh, zl)
    }
}

/// The in-sphere sign from the lifted determinant in double-word arithmetic, or `None` when
/// the error bound does not settle it (first, exactly, for [`small_integers`]): the stage between the float filters and `robust`, whose
/// expansions cost about a microsecond per near-cospherical test (points on a sphere, bubble
/// lattices), where this costs a tenth of that.
///
/// Why the bound holds: the differences to `e` are exact double words. Each operation returns
/// its exact result on the computed operands times (1 + t), |t| <= 8u^2 (products) or 4u^2
/// (sums), u = 2^-53; expanding the tree, each monomial of the determinant carries at most 12
/// such factors, so the error is at most ((1 + 8u^2)^12 - 1) P < 97u^2 P, with P the tree
/// evaluated on absolute values. It is tested against 512u^2 P, P rounded up by 1 %, plus 1e-200
/// for underflow (the coordinate range keeps every term far from overflow, and a term that
/// underflows weighs less than that).
#[inline]
fn insphere_dw(
    a: &[f64; 3],
    b: &[f64; 3],
    c: &[f64; 3],
    d: &[f64; 3],
    e: &[f64; 3],
) -> Option<i32> {
    let xs = [a, b, c, d].map(|p| {
        [
            Dw::diff(p[0], e[0]),
            Dw::diff(p[1], e[1]),
            Dw::diff(p[2], e[2]),
        ]
    });
    let diffs: [Dw; 12] = std::array::from_fn(|i| xs[i / 3][i % 3]);
    if small_integers(&diffs, 512.0) {
        // At most 512 units: squares 2^18, lifted entries 3 * 2^18, 2x2 minors 2^19, 3x3
        // minors 3 * 2^28, the determinant and its partial sums 36 * 2^46 < 2^53 units^5: the
        // float evaluation is exact, zero included.
        let det = insphere_det(a, b, c, d, e);
        return Some((det < 0.0) as i32 - (det > 0.0) as i32);
    }
    let abs = xs.map(|x| x.map(|v| v.0.abs()));
    let hi = abs.iter().flatten().fold(0.0f64, |m, &v| max(m, v));
    if !(hi < 1e30) {
        return None;
    }
    let [aw, bw, cw, dw] = xs.map(|x| x[0].mul(x[0]).add(x[1].mul(x[1])).add(x[2].mul(x[2])));
    let [pa, pb, pc, pd] = xs;
    let m = |p: &[Dw; 3], q: &[Dw; 3]| p[1].mul(q[2]).sub(p[2].mul(q[1]));
    let (ab, ac, ad) = (m(&pa, &pb), m(&pa, &pc), m(&pa, &pd));
    let (bc, bd, cd) = (m(&pb, &pc), m(&pb, &pd), m(&pc, &pd));
    let m3 = |x: Dw, yz: Dw, u: Dw, uz: Dw, v: Dw, vz: Dw| x.mul(yz).sub(u.mul(uz)).add(v.mul(vz));
    let abc = m3(pa[0], bc, pb[0], ac, pc[0], ab);
    let abd = m3(pa[0], bd, pb[0], ad, pd[0], ab);
    let acd = m3(pa[0], cd, pc[0], ad, pd[0], ac);
    let bcd = m3(pb[0], cd, pc[0], bd, pd[0], bc);
    let det = bw
        .mul(acd)
        .sub(aw.mul(bcd))
        .sub(cw.mul(abd))
        .add(dw.mul(abc));
    // The same tree on absolute values.
    let [qa, qb, qc, qd] = abs;
    let w = |q: &[f64; 3]| q[0] * q[0] + q[1] * q[1] + q[2] * q[2];
    let pm = |p: &[f64; 3], q: &[f64; 3]| p[1] * q[2] + p[2] * q[1];
    let (pab, pac, pad) = (pm(&qa, &qb), pm(&qa, &qc), pm(&qa, &qd));
    let (pbc, pbd, pcd) = (pm(&qb, &qc), pm(&qb, &qd), pm(&qc, &qd));
    let pabc = qa[0] * pbc + qb[0] * pac + qc[0] * pab;
    let pabd = qa[0] * pbd + qb[0] * pad + qd[0] * pab;
    let pacd = qa[0] * pcd + qc[0] * pad + qd[0] * pac;
    let pbcd = qb[0] * pcd + qc[0] * pbd + qd[0] * pbc;
    let perm = w(&qa) * pbcd + w(&qb) * pacd + w(&qc) * pabd + w(&qd) * pabc;
    const U2: f64 = 1.232_595_164_407_831e-32;
    let bound = 512.0 * U2 * 1.01 * perm + 1e-200;
    // |lo| <= u |hi|, so hi alone beyond the bound (with room for lo) fixes the sign.
    if det.0 > 1.01 * bound {
        Some(-1)
    } else if det.0 < -1.01 * bound {
        Some(1)
    } else {
        None
    }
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

/// [`insphere_sos`] from `robust` alone, none of the filters here: the independent referee of
/// the kernel's own checks ([`super::Delaunay3::check_delaunay`]).
pub fn insphere_sos_reference(p: [&[f64; 3]; 5], ix: [u32; 5]) -> bool {
    let s = -robust::insphere(c3(p[0]), c3(p[1]), c3(p[2]), c3(p[3]), c3(p[4]));
    if s != 0.0 {
        return s > 0.0;
    }
    perturbed(p, ix, |a, b, c, d| {
        let s = -robust::orient3d(c3(a), c3(b), c3(c), c3(d));
        (s > 0.0) as i32 - (s < 0.0) as i32
    })
}

/// The symbolic-perturbation stage of [`insphere_sos`], for an exactly cospherical `p`.
#[cold]
pub fn insphere_perturbed(p: [&[f64; 3]; 5], ix: [u32; 5]) -> bool {
    perturbed(p, ix, orient)
}

fn perturbed(
    p: [&[f64; 3]; 5],
    ix: [u32; 5],
    orient: impl Fn(&[f64; 3], &[f64; 3], &[f64; 3], &[f64; 3]) -> i32,
) -> bool {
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

    /// The sign of a `robust` result (`f64::signum` is 1 for +0).
    fn sign(x: f64) -> i32 {
        (x > 0.0) as i32 - (x < 0.0) as i32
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

    /// The double-word stage against `robust` on near-cospherical configurations: four points
    /// on a sphere (rounded to floats) and a fifth on it or off it by 1e-16 to 1e-8 of the
    /// radius, at several scales and centres. Wherever the stage decides, it must agree; and it
    /// must decide most of these, or it is no use.
    #[test]
    fn double_word_stage_agrees_with_exact() {
        let mut s = 11u64;
        let (mut decided, mut total) = (0, 0);
        for i in 0..40000 {
            let scale = [1e-3, 1.0, 7.5, 1e4][i % 4];
            let centre: f64 = [0.0, 0.3, -12.0, 1e3][(i / 4) % 4] * scale;
            let off = [0.0, 1e-16, 1e-14, 1e-12, 1e-8][(i / 16) % 5];
            let mut on_sphere = |r: f64| {
                let z: f64 = 2.0 * lcg(&mut s) - 1.0;
                let t = std::f64::consts::TAU * lcg(&mut s);
                let q = (1.0 - z * z).sqrt();
                [
                    centre + r * scale * q * t.cos(),
                    centre + r * scale * q * t.sin(),
                    centre + r * scale * z,
                ]
            };
            let mut p = [
                on_sphere(1.0),
                on_sphere(1.0),
                on_sphere(1.0),
                on_sphere(1.0),
            ];
            let sign = if i % 2 == 0 { 1.0 } else { -1.0 };
            let e = on_sphere(1.0 + sign * off);
            if orient(&p[0], &p[1], &p[2], &p[3]) < 0 {
                p.swap(0, 1);
            }
            let exact = -robust::insphere(c3(&p[0]), c3(&p[1]), c3(&p[2]), c3(&p[3]), c3(&e));
            total += 1;
            if let Some(r) = insphere_dw(&p[0], &p[1], &p[2], &p[3], &e) {
                decided += 1;
                assert_eq!(r as f64, exact.signum(), "case {i}: {p:?} {e:?}");
            }
        }
        assert!(decided * 10 > total * 9, "decided {decided} of {total}");
        // Exactly cospherical (integer points on x^2 + y^2 + z^2 = 9): decided exactly, as zero.
        let q = [
            [3.0, 0.0, 0.0],
            [0.0, 3.0, 0.0],
            [0.0, 0.0, 3.0],
            [-3.0, 0.0, 0.0],
        ];
        let o = if orient(&q[0], &q[1], &q[2], &q[3]) > 0 {
            [0, 1]
        } else {
            [1, 0]
        };
        assert_eq!(
            insphere_dw(&q[o[0]], &q[o[1]], &q[2], &q[3], &[2.0, 2.0, 1.0]),
            Some(0)
        );
    }

    /// Gridded points (a 4x4x4 grid, scaled and shifted so that differences stay exact), with
    /// many exact zeros: the small-integer path must take them, and agree with `robust`.
    #[test]
    fn small_integer_path_is_exact() {
        let mut s = 3u64;
        let mut zeros = [0, 0];
        for i in 0..40000 {
            let scale = [1.0, 0.25, 1024.0, 3.0][i % 4];
            let shift = [0.0, 1e3, -7.5][i % 3];
            let mut pt = || [0, 1, 2].map(|_| (lcg(&mut s) * 4.0).floor() * scale + shift);
            let mut p = [pt(), pt(), pt(), pt(), pt()];
            assert!(orient_small_integers(&p[0], &p[1], &p[2], &p[3]).is_some());
            let o = orient(&p[0], &p[1], &p[2], &p[3]);
            let oe = -robust::orient3d(c3(&p[0]), c3(&p[1]), c3(&p[2]), c3(&p[3]));
            assert_eq!(o, sign(oe));
            if o == 0 {
                zeros[0] += 1;
                continue;
            }
            if o < 0 {
                p.swap(0, 1);
            }
            assert!(insphere_dw(&p[0], &p[1], &p[2], &p[3], &p[4]).is_some());
            let r = insphere(&p[0], &p[1], &p[2], &p[3], &p[4]);
            let re = -robust::insphere(c3(&p[0]), c3(&p[1]), c3(&p[2]), c3(&p[3]), c3(&p[4]));
            assert_eq!(r, sign(re), "{p:?}");
            zeros[1] += (r == 0) as usize;
        }
        assert!(zeros[0] > 1000 && zeros[1] > 1000, "{zeros:?}");
        // A difference that is not exact, or too many units, leaves it to the other stages.
        let x = [0.1, 0.0, 0.0];
        assert!(orient_small_integers(&[0.0; 3], &x, &[0.0, 1.0, 0.0], &[0.0, 0.0, 1e9]).is_none());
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
