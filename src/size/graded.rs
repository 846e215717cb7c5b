//! A size expression graded only where it is steeper than the limit, in 2D and 3D alike. The
//! expression is sampled on a 2^D-tree (a quadtree, an octree) of the cells that meet the domain
//! (never at a point outside it: an outside corner stands for its nearest boundary point), and
//! every sample whose neighbour in its leaf rises faster than `grading` becomes the apex of a
//! cone h_i + grading |x - x_i|; the field is the least of the exact expression and those cones,
//! so |grad h| <= grading wherever a cone wins, and h is exact (and costs one evaluation)
//! wherever none does.

use super::{Expr, Features};
use crate::geometry::{dist2, Domain2, Domain3};
use crate::{Error, Result};
use std::sync::Arc;

/// Leaves of the sampling tree are at most this many h wide. At one h a steep rise is missed
/// only when it is under 0.42 h (0.3 times a diagonal) in 2D: the packer does not see such a
/// rise, and half an h (the old bound) took four times the samples for the same verdicts on
/// every public case.
const SAMPLE_CELL: f64 = 1.0;

/// Relative slack on the slope test, for the rounding of a field exactly at the limit.
const SLOPE_SLACK: f64 = 1e-9;

/// What the sampling asks of a domain of dimension `D`.
pub trait Region<const D: usize>: std::fmt::Debug + Send + Sync {
    /// The least and greatest corners of its box.
    fn bounds(&self) -> ([f64; D], [f64; D]);
    /// True inside or on the boundary.
    fn inside(&self, p: [f64; D]) -> bool;
    /// The distance to the boundary, or `limit` when that is farther.
    fn distance(&self, p: [f64; D], limit: f64) -> f64;
    /// The nearest boundary point.
    fn nearest_boundary(&self, p: [f64; D]) -> [f64; D];
}

impl Region<2> for Domain2 {
    fn bounds(&self) -> ([f64; 2], [f64; 2]) {
        self.bounding_box()
    }
    fn inside(&self, p: [f64; 2]) -> bool {
        self.contains(p)
    }
    fn distance(&self, p: [f64; 2], limit: f64) -> f64 {
        self.boundary_distance(p, limit)
    }
    fn nearest_boundary(&self, p: [f64; 2]) -> [f64; 2] {
        self.closest_boundary_point(p).0
    }
}

impl Region<3> for Domain3 {
    fn bounds(&self) -> ([f64; 3], [f64; 3]) {
        self.bounding_box()
    }
    fn inside(&self, p: [f64; 3]) -> bool {
        self.contains(p)
    }
    fn distance(&self, p: [f64; 3], limit: f64) -> f64 {
        self.boundary_distance(p, limit)
    }
    fn nearest_boundary(&self, p: [f64; 3]) -> [f64; 3] {
        self.closest_boundary_point(p).0
    }
}

/// The expression, the domain (for the points a hair outside it where the expression has no
/// size) and the cones of the steep samples, if any.
#[derive(Clone, Debug)]
pub struct Graded<const D: usize = 2> {
    pub(super) expr: Expr,
    domain: Arc<dyn Region<D>>,
    cones: Option<Features<D>>,
}

impl<const D: usize> Graded<D> {
    /// Samples `expr` over `domain` and keeps the cones of its steep samples. Errors name a
    /// point of the domain where h is not a positive finite length; more than `limit` leaves
    /// is refused (a field far finer than the bubbles allowed).
    pub fn new<M: Region<D> + Clone + 'static>(
        expr: Expr,
        domain: &M,
        grading: f64,
        limit: usize,
    ) -> Result<Graded<D>> {
        let h = |p: &[f64; D]| expr.eval_at(p);
        let (pts, sizes) = steep_samples(&h, domain, grading, limit)?;
        let (lo, hi) = domain.bounds();
        // the grid of lower bounds in 2D only: 3D look-ups are not measured with it
        let cones = (!pts.is_empty()).then(|| match D {
            2 => Features::from_points(&pts, sizes, grading).with_bounds(lo, hi),
            _ => Features::from_points(&pts, sizes, grading),
        });
        Ok(Graded {
            expr,
            domain: Arc::new(domain.clone()),
            cones,
        })
    }

    /// True when some part of the field was steeper than the limit.
    pub fn is_graded(&self) -> bool {
        self.cones.is_some()
    }

    /// h at `p`: the expression capped by the cones. A point outside the domain where the
    /// expression is no size takes it from its nearest boundary point (bubbles on the boundary
    /// and rounding query a hair outside); inside, a bad value is returned for the caller to
    /// report at that point.
    #[inline]
    pub fn eval(&self, p: [f64; D]) -> f64 {
        let mut h = self.expr.eval_at(&p);
        let valid = h > 0.0 && h.is_finite();
        if !(valid || self.domain.inside(p)) {
            let q = self.domain.nearest_boundary(p);
            h = self.expr.eval_at(&q);
        }
        match &self.cones {
            Some(c) if h > 0.0 && h.is_finite() => c.cap(p, h),
            _ => h,
        }
    }
}

/// "(x, y)" or "(x, y, z)".
pub(super) fn point_text<const D: usize>(p: &[f64; D]) -> String {
    let c: Vec<String> = p.iter().map(|c| format!("{c}")).collect();
    format!("({})", c.join(", "))
}

/// The samples of `h` at which it rises faster than `grading` towards another sample of the
/// same leaf, with their values (sorted by position, without repeats); empty when the field is
/// gentle everywhere. Leaves are cells that meet the domain, split until they are at most
/// `SAMPLE_CELL` h wide; their 2^D corners and centre are sampled where they lie in the
/// domain, and replaced by their nearest boundary point where they do not.
///
/// The top of the tree is walked first, then its subtrees in parallel; their steep samples
/// are sorted together, so the result does not depend on the order. A subtree that meets a
/// bad h, or more leaves than `limit` in all, sends the whole walk back to one thread, in
/// depth-first order, so that the error names the point that walk meets first.
pub fn steep_samples<const D: usize>(
    h: &(dyn Fn(&[f64; D]) -> f64 + Sync),
    domain: &dyn Region<D>,
    grading: f64,
    limit: usize,
) -> Result<(Vec<[f64; D]>, Vec<f64>)> {
    let (lo, hi) = domain.bounds();
    let side = (0..D)
        .map(|k| hi[k] - lo[k])
        .fold(f64::NEG_INFINITY, f64::max);
    let root = Cell {
        origin: lo,
        side,
        depth: 0,
        inner: false,
    };
    let mut steep = match parallel_walk(h, domain, grading, root, limit) {
        Some(steep) => steep,
        None => serial_walk(h, domain, grading, vec![root], limit)?.0,
    };
    steep.sort_by(|a, b| {
        (0..D)
            .map(|k| a.0[k].total_cmp(&b.0[k]))
            .fold(std::cmp::Ordering::Equal, std::cmp::Ordering::then)
            .then(a.1.total_cmp(&b.1))
    });
    steep.dedup_by(|a, b| a.0 == b.0);
    Ok(steep.into_iter().unzip())
}

/// A cell of the sampling tree: its least corner, side, depth, and whether it lies wholly
/// inside the domain.
#[derive(Clone, Copy)]
struct Cell<const D: usize> {
    origin: [f64; D],
    side: f64,
    depth: u32,
    inner: bool,
}

/// Steep samples: points and their h.
type Steep<const D: usize> = Vec<([f64; D], f64)>;

/// What a visit of a cell found.
enum Visit<const D: usize> {
    /// The cell misses the domain.
    Outside,
    /// A leaf: its steep samples, and its smallest h and a sample point, for the error of a
    /// walk beyond the limit.
    Leaf(Steep<D>, f64, [f64; D]),
    /// Split into these.
    Split(Vec<Cell<D>>),
}

/// Subtrees walked in parallel once the top of the tree has this many cells.
const PARALLEL_CELLS: usize = 64;

/// The walk with its subtrees in parallel; None when any of them met an error or the leaves
/// passed the limit (the serial walk then reports it).
fn parallel_walk<const D: usize>(
    h: &(dyn Fn(&[f64; D]) -> f64 + Sync),
    domain: &dyn Region<D>,
    grading: f64,
    root: Cell<D>,
    limit: usize,
) -> Option<Steep<D>> {
    use rayon::prelude::*;
    let (mut top, mut steep, mut leaves) = (vec![root], Vec::new(), 0usize);
    while !top.is_empty() && top.len() < PARALLEL_CELLS {
        let mut next = Vec::new();
        for c in top {
            match visit(h, domain, grading, c).ok()? {
                Visit::Outside => {}
                Visit::Leaf(s, ..) => {
                    leaves += 1;
                    steep.extend(s);
                }
                Visit::Split(children) => next.extend(children),
            }
        }
        top = next;
    }
    let parts: Vec<Option<(Steep<D>, usize)>> = top
        .into_par_iter()
        .map(|c| serial_walk(h, domain, grading, vec![c], limit).ok())
        .collect();
    for part in parts {
        let (s, n) = part?;
        leaves += n;
        steep.extend(s);
    }
    (leaves <= limit).then_some(steep)
}

/// The depth-first walk from `stack` (its last cell first): the steep samples and the leaves.
fn serial_walk<const D: usize>(
    h: &(dyn Fn(&[f64; D]) -> f64 + Sync),
    domain: &dyn Region<D>,
    grading: f64,
    mut stack: Vec<Cell<D>>,
    limit: usize,
) -> Result<(Steep<D>, usize)> {
    let (mut steep, mut leaves) = (Vec::new(), 0usize);
    while let Some(c) = stack.pop() {
        match visit(h, domain, grading, c)? {
            Visit::Outside => {}
            Visit::Leaf(s, hmin, p) => {
                leaves += 1;
                if leaves > limit {
                    return Err(Error::input(format!(
                        "h falls to {hmin} at {}: too fine to sample (more than {limit} cells); \
                         raise h or packing.max_bubbles",
                        point_text(&p)
                    )));
                }
                steep.extend(s);
            }
            Visit::Split(children) => stack.extend(children),
        }
    }
    Ok((steep, leaves))
}

/// Samples a cell: outside the domain, a leaf with its steep samples, or split in 2^D.
fn visit<const D: usize>(
    h: &(dyn Fn(&[f64; D]) -> f64 + Sync),
    domain: &dyn Region<D>,
    grading: f64,
    cell: Cell<D>,
) -> Result<Visit<D>> {
    let check = |p: [f64; D]| -> Result<f64> {
        let v = h(&p);
        if v > 0.0 && v.is_finite() {
            Ok(v)
        } else {
            Err(Error::input(format!(
                "h = {v} at {}; sizes must be positive and finite",
                point_text(&p)
            )))
        }
    };
    let Cell {
        origin: o,
        side: s,
        depth,
        inner,
    } = cell;
    let corners = 1usize << D;
    let corner = |o: [f64; D], s: f64, k: usize| -> [f64; D] {
        std::array::from_fn(|i| if k >> i & 1 == 1 { o[i] + s } else { o[i] })
    };
    let c: [f64; D] = std::array::from_fn(|i| o[i] + 0.5 * s);
    let r = 0.5 * s * (D as f64).sqrt();
    let inner = inner || {
        let dist = domain.distance(c, r);
        let c_in = domain.inside(c);
        if !c_in && dist >= r {
            return Ok(Visit::Outside);
        }
        c_in && dist >= r
    };
    let mut pts: Vec<[f64; D]> = Vec::with_capacity(corners + 1);
    let mut vals: Vec<f64> = Vec::with_capacity(corners + 1);
    for p in (0..corners).map(|k| corner(o, s, k)).chain([c]) {
        let q = if inner || domain.inside(p) {
            p
        } else {
            let q = domain.nearest_boundary(p);
            if dist2(q, c) > r * r {
                continue; // it stands for a point of another cell
            }
            q
        };
        pts.push(q);
        vals.push(check(q)?);
    }
    if pts.is_empty() {
        // the boundary crosses the cell between its samples
        let q = domain.nearest_boundary(c);
        pts.push(q);
        vals.push(check(q)?);
    }
    let hmin = vals.iter().copied().fold(f64::INFINITY, f64::min);
    if s > SAMPLE_CELL * hmin && depth < 40 {
        let t = 0.5 * s;
        let children = (0..corners)
            .map(|k| Cell {
                origin: corner(o, t, k),
                side: t,
                depth: depth + 1,
                inner,
            })
            .collect();
        return Ok(Visit::Split(children));
    }
    let mut steep = Vec::new();
    for i in 0..pts.len() {
        let rises = (0..pts.len()).any(|j| {
            let d = dist2(pts[i], pts[j]).sqrt();
            d > 0.0 && vals[j] - vals[i] > grading * d * (1.0 + SLOPE_SLACK)
        });
        if rises {
            steep.push((pts[i], vals[i]));
        }
    }
    Ok(Visit::Leaf(steep, hmin, pts[0]))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plate_with_hole() -> Domain2 {
        let outer = vec![[-3.0, -3.0], [3.0, -3.0], [3.0, 3.0], [-3.0, 3.0]];
        let hole: Vec<[f64; 2]> = (0..64)
            .map(|k| {
                let t = k as f64 * std::f64::consts::TAU / 64.0;
                [t.cos(), t.sin()]
            })
            .collect();
        Domain2::from_loops(vec![outer, hole], vec![vec![1; 4], vec![2; 64]]).unwrap()
    }

    #[test]
    fn a_field_negative_only_in_a_hole_is_accepted() {
        let d = plate_with_hole();
        let e = Expr::parse("0.05 + 0.25*(sqrt(x^2+y^2) - 1)").unwrap();
        let g = Graded::<2>::new(e, &d, 0.3, 1 << 22).unwrap();
        assert!(!g.is_graded());
        // inside the domain the expression itself; a hair inside the hole, its boundary value
        assert_eq!(g.eval([2.0, 0.0]), 0.05 + 0.25);
        let v = g.eval([0.0, 0.0]);
        assert!(v > 0.04 && v < 0.06, "{v}");
    }

    #[test]
    fn a_negative_size_in_the_domain_is_named_there() {
        let d = plate_with_hole();
        let e = Expr::parse("x - 2").unwrap();
        let msg = Graded::<2>::new(e, &d, 0.3, 1 << 22)
            .unwrap_err()
            .to_string();
        let at = msg
            .strip_prefix("h = ")
            .and_then(|m| m.split(" at (").nth(1))
            .and_then(|m| m.split(')').next())
            .expect(&msg);
        let xy: Vec<f64> = at.split(", ").map(|c| c.parse().unwrap()).collect();
        let p = [xy[0], xy[1]];
        assert!(p[0] - 2.0 <= 0.0, "{msg}");
        // inside the domain or on its boundary
        let on = d.boundary_distance(p, 1.0) < 1e-12;
        assert!(d.contains(p) || on, "{msg}");
        assert!(
            msg.ends_with("; sizes must be positive and finite"),
            "{msg}"
        );
    }

    /// The parallel walk finds the serial walk's steep samples; an error found by either is
    /// the serial walk's (the first bad h, the leaf past the limit, in depth-first order).
    #[test]
    fn the_parallel_walk_is_the_serial_walk() {
        let d = plate_with_hole();
        let (lo, hi) = d.bounds();
        let root = Cell {
            origin: lo,
            side: (hi[0] - lo[0]).max(hi[1] - lo[1]),
            depth: 0,
            inner: false,
        };
        let sort = |mut s: Vec<([f64; 2], f64)>| {
            s.sort_by(|a, b| a.0[0].total_cmp(&b.0[0]).then(a.0[1].total_cmp(&b.0[1])));
            s.dedup_by(|a, b| a.0 == b.0);
            s
        };
        let mut kinds = Vec::new();
        for (expr, limit) in [
            ("min(0.5, 0.01 + 2*abs(sqrt(x^2+y^2) - 1))", 1 << 22),
            ("min(0.5, 0.01 + 2*abs(sqrt(x^2+y^2) - 1))", 500),
            (
                "min(0.5, 0.02 + 0.1*x) - 0.15*(y - 2.5 + abs(y - 2.5))",
                1 << 22,
            ),
        ] {
            let e = Expr::parse(expr).unwrap();
            let h = |p: &[f64; 2]| e.eval_at(p);
            let serial = serial_walk(&h, &d, 0.3, vec![root], limit);
            kinds.push(serial.is_ok());
            let got = steep_samples(&h, &d, 0.3, limit);
            match serial {
                Ok((s, leaves)) => {
                    assert!(leaves > 64 && leaves <= limit, "{expr}: {leaves} leaves");
                    let (pts, vals) = got.unwrap();
                    let want = sort(s);
                    assert!(!want.is_empty());
                    assert_eq!(pts, want.iter().map(|w| w.0).collect::<Vec<_>>());
                    assert_eq!(vals, want.iter().map(|w| w.1).collect::<Vec<_>>());
                    let par = parallel_walk(&h, &d, 0.3, root, limit).unwrap();
                    assert_eq!(sort(par), want);
                }
                Err(err) => {
                    assert!(parallel_walk(&h, &d, 0.3, root, limit).is_none());
                    assert_eq!(got.unwrap_err().to_string(), err.to_string(), "{expr}");
                }
            }
        }
        // a field it grades, the same beyond the limit, a negative size in the domain
        assert_eq!(kinds, [true, false, false]);
    }

    #[test]
    fn steep_parts_are_graded_and_never_raised() {
        let sq = vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        let d = Domain2::from_loops(vec![sq], vec![vec![1; 4]]).unwrap();
        // slope 2 away from x = 0: graded to 0.3, exact where it is below the cones
        let e = Expr::parse("0.01 + 2*x").unwrap();
        let g = Graded::<2>::new(e.clone(), &d, 0.3, 1 << 22).unwrap();
        assert!(g.is_graded());
        for i in 0..=100 {
            let p = [i as f64 / 100.0, 0.37];
            let v = g.eval(p);
            // the cones' apexes lie on leaf corners, at most a leaf (0.01 here) from the line
            assert!(
                v <= e.eval_at(&p) && v <= 0.01 + 0.3 * (p[0] + 0.01),
                "{v} at {p:?}"
            );
            assert!(v >= 0.01 - 1e-12, "{v}");
            if i > 0 {
                let q = [(i - 1) as f64 / 100.0, 0.37];
                // the slope limit, up to the exact expression winning right at an apex
                let slope = (v - g.eval(q)).abs() / 0.01;
                assert!(slope <= 0.3 * 1.5, "slope {slope} at {p:?}");
            }
        }
        // too fine for the limit: refused with the size and a point
        let e = Expr::parse("0.0001").unwrap();
        let msg = Graded::<2>::new(e, &d, 0.3, 1000).unwrap_err().to_string();
        assert!(msg.starts_with("h falls to 0.0001 at ("), "{msg}");
    }
}
