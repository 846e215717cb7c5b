//! The element count a size field asks for, before any meshing: N ~ c_D * integral of h^-D over
//! the domain (a cell of edge h covers a measure proportional to h^D), with c_D measured on
//! bubblemesh's own meshes, and h the field as the grading will leave it. Cheap, so an absurd h
//! is refused at once.
//!
//! The grading lowers h (never raises it) to at most min over y of h(y) + g |x - y|, the field's
//! lower cone envelope. The estimate integrates that envelope: on a grid of cells over the
//! bounding box (the envelope by two chamfer sweeps), then, where h still varies by more than a
//! quarter across a cell (a thin layer of small h along a boundary, a steep rise), on cells
//! split in 2^D until it does not, up to a budget; a cell left unresolved counts its smallest h,
//! so the estimate errs towards more elements.

use rayon::prelude::*;

use super::graded::Region;
use super::raster::Raster;
use super::{Background, SizeField};
use crate::geometry::{Domain2, Domain3};
use crate::{Error, Result};

/// The element limit when `--max-elements` is not given: what fits in 24 GiB with room for the
/// peaks and the solve, at the resident bytes per element measured at 10^6 elements
/// (`/usr/bin/time -v`, `mesh`): 2D 270 B per triangle, 3D 260 B per tetrahedron; 5e7 such
/// elements take 13 GiB.
pub const DEFAULT_MAX_ELEMENTS: f64 = 5.0e7;

/// Refuses an estimate beyond the limit (`max`, or the default without `--max-elements`):
/// `what` says whose sizes ask for it (`size: h`), `fix` what to change first.
pub fn check_limit(estimate: f64, max: Option<f64>, what: &str, fix: &str) -> Result<()> {
    let (max, flag) = match max {
        Some(m) => (m, format!("--max-elements {m}")),
        None => (
            DEFAULT_MAX_ELEMENTS,
            format!("the default limit {DEFAULT_MAX_ELEMENTS:.1e} (--max-elements)"),
        ),
    };
    if !(estimate <= max) {
        return Err(Error::input(format!(
            "{what} asks for about {estimate:.2e} elements, more than {flag}; raise {fix} or the limit"
        )));
    }
    Ok(())
}

/// The estimated number of elements under the sizes of a background mesh (the adaptive loop's
/// next field, graded): its simplices' measures times the mean of h^-D at their nodes, summed.
pub fn estimated_elements_background<const D: usize>(bg: &Background<D>) -> f64 {
    let (nodes, sizes) = (bg.nodes(), bg.sizes());
    let per = bg
        .simplices()
        .chunks_exact(D + 1)
        .map(|s| {
            let p: Vec<[f64; D]> = s.iter().map(|&v| nodes[v as usize]).collect();
            let inv = s
                .iter()
                .map(|&v| sizes[v as usize].powi(-(D as i32)))
                .sum::<f64>()
                / (D + 1) as f64;
            simplex_measure(&p) * inv
        })
        .sum::<f64>();
    per * if D == 2 {
        ELEMENTS_PER_INTEGRAL_2D
    } else {
        ELEMENTS_PER_INTEGRAL_3D
    }
}

/// The unsigned area of a triangle or volume of a tetrahedron.
fn simplex_measure<const D: usize>(p: &[[f64; D]]) -> f64 {
    let e = |i: usize, k: usize| p[i][k] - p[0][k];
    if D == 2 {
        0.5 * (e(1, 0) * e(2, 1) - e(1, 1) * e(2, 0)).abs()
    } else {
        let det = e(1, 0) * (e(2, 1) * e(3, 2) - e(2, 2) * e(3, 1))
            - e(1, 1) * (e(2, 0) * e(3, 2) - e(2, 2) * e(3, 0))
            + e(1, 2) * (e(2, 0) * e(3, 1) - e(2, 1) * e(3, 0));
        det.abs() / 6.0
    }
}

/// Triangles per unit of the integral of h^-2: 1 024 604 triangles on the unit square at
/// h = 0.0015 (integral 444 444), 2.305; an equilateral triangle of edge h would give 4/sqrt(3).
pub const ELEMENTS_PER_INTEGRAL_2D: f64 = 2.305;

/// Tetrahedra per unit of the integral of h^-3: 1 091 320 tetrahedra on the unit cube at
/// h = 0.02 (integral 125 000), 8.73; a regular tetrahedron of edge h would give 6 sqrt(2).
pub const ELEMENTS_PER_INTEGRAL_3D: f64 = 8.73;

/// Cells along the longest side of the bounding box: 65 536 in the unit square, 64 000 in the
/// unit cube. On the 67 graded cases of `benches/families2d.py`, 256 / 128 / 64 cells gave
/// made / estimated triangles of median 0.940 / 0.942 / 0.945 (95th percentile 1.218 / 1.247 /
/// 1.264) in a median 7.7 / 1.9 / 0.8 ms, but at 128 the field steeper than the grading of
/// the tests below is estimated 0.3 % under its graded integral: the estimate would no longer
/// err high.
const CELLS_2D: usize = 256;
const CELLS_3D: usize = 40;

/// A cell whose samples of h differ by at most this factor is integrated from them; a larger
/// spread splits it.
const RESOLVED: f64 = 1.25;

/// Splits at most this deep (a 256-cell grid then resolves 1/10^6 of the box).
const MAX_DEPTH: u32 = 12;

/// Samples of h in the split cells, at most: about 0.2 s on one core.
const BUDGET: usize = 1 << 21;

/// The chamfer sweeps' distances exceed the Euclidean by at most these factors (8 and 26
/// neighbours); the slope is divided by them so that the envelope stays below the grading's.
const CHAMFER_2D: f64 = 1.0824;
const CHAMFER_3D: f64 = 1.1281;

/// The estimated number of triangles of a mesh of `domain` under `size` graded at `grading`.
pub fn estimated_elements_2d(domain: &Domain2, size: &SizeField, grading: f64) -> f64 {
    ELEMENTS_PER_INTEGRAL_2D * inverse_size_integral_2d(domain, size, grading)
}

/// The estimated number of tetrahedra of a mesh of `domain` under `size` graded at `grading`.
pub fn estimated_elements_3d(domain: &Domain3, size: &SizeField, grading: f64) -> f64 {
    ELEMENTS_PER_INTEGRAL_3D * inverse_size_integral_3d(domain, size, grading)
}

/// The integral of h^-2 over `domain`, h being the lower envelope of `size` under the slope
/// limit `grading`.
pub fn inverse_size_integral_2d(domain: &Domain2, size: &SizeField, grading: f64) -> f64 {
    let measure = domain.area();
    match size.as_uniform() {
        Some(h) => measure / (h * h),
        None => integral(
            domain,
            measure,
            size,
            grading / CHAMFER_2D,
            CELLS_2D,
            domain.vertices[0],
            &|lo, w, n| Box::new(Raster::new(domain, lo, w, n)),
        ),
    }
}

/// The integral of h^-3 over `domain`, as [`inverse_size_integral_2d`] does it in 2D.
pub fn inverse_size_integral_3d(domain: &Domain3, size: &SizeField, grading: f64) -> f64 {
    let measure = domain.volume();
    match size.as_uniform() {
        Some(h) => measure / (h * h * h),
        None => integral(
            domain,
            measure,
            size,
            grading / CHAMFER_3D,
            CELLS_3D,
            domain.vertices[0],
            &|_, _, _| Box::new(Unknown),
        ),
    }
}

/// h where it is a positive finite length, infinity elsewhere (outside the domain, or a bad
/// value the mesher reports itself).
fn size_at<const D: usize>(size: &SizeField, p: &[f64; D]) -> f64 {
    let h = size.h(p);
    if h > 0.0 && h.is_finite() {
        h
    } else {
        f64::INFINITY
    }
}

/// h at `p` inside the domain; outside (the boundary's own points may test either way), the
/// cone from the nearest boundary point when that is within `reach`, so that a small h on the
/// boundary is seen by the grid; infinity farther out.
fn sample<const D: usize>(
    domain: &dyn Region<D>,
    size: &SizeField,
    p: [f64; D],
    reach: f64,
    slope: f64,
) -> f64 {
    if domain.inside(p) {
        return size_inside(size, &p);
    }
    if domain.distance(p, reach) >= reach {
        return f64::INFINITY;
    }
    let q = domain.nearest_boundary(p);
    size_at(size, &q) + slope * distance(&p, &q)
}

/// h at a point inside the domain; NaN marks a bad size there, which the grading names at its
/// point.
fn size_inside<const D: usize>(size: &SizeField, p: &[f64; D]) -> f64 {
    let h = size.h(p);
    if h > 0.0 && h.is_finite() {
        h
    } else {
        f64::NAN
    }
}

/// What a grid knows of its cells and nodes without asking the domain: the raster of a 2D
/// boundary, or nothing.
trait Sides<const D: usize>: Sync {
    /// The side of the boundary node `g` lies on, when its cells are clear of it.
    fn node_side(&self, g: [usize; D]) -> Option<bool>;
    /// Whether no boundary point lies within a cell width of node `g`.
    fn node_clear(&self, g: [usize; D]) -> bool;
    /// The side of cell `g`, when the boundary does not touch it.
    fn cell_side(&self, g: [usize; D]) -> Option<bool>;
    /// Whether no boundary point lies within half a diagonal of cell `g`'s centre.
    fn cell_clear(&self, g: [usize; D]) -> bool;
}

impl Sides<2> for Raster {
    fn node_side(&self, g: [usize; 2]) -> Option<bool> {
        Raster::node_side(self, g)
    }
    fn node_clear(&self, g: [usize; 2]) -> bool {
        Raster::node_clear(self, g)
    }
    fn cell_side(&self, g: [usize; 2]) -> Option<bool> {
        Raster::cell_side(self, g)
    }
    fn cell_clear(&self, g: [usize; 2]) -> bool {
        Raster::cell_clear(self, g)
    }
}

/// No raster: every question goes to the domain.
struct Unknown;

impl<const D: usize> Sides<D> for Unknown {
    fn node_side(&self, _: [usize; D]) -> Option<bool> {
        None
    }
    fn node_clear(&self, _: [usize; D]) -> bool {
        false
    }
    fn cell_side(&self, _: [usize; D]) -> Option<bool> {
        None
    }
    fn cell_clear(&self, _: [usize; D]) -> bool {
        false
    }
}

fn distance<const D: usize>(a: &[f64; D], b: &[f64; D]) -> f64 {
    (0..D).map(|k| (a[k] - b[k]).powi(2)).sum::<f64>().sqrt()
}

/// The sample at `p` of a cell of `width`: h there (inside the domain; for a cell not wholly
/// inside, the cone from the nearest boundary point outside it) capped by the cones of
/// `apexes`. A grid cell's apexes are its corners, whose own samples are the envelope (already
/// at most h and every neighbour's cone), so only its centre is sampled.
fn coned_sample<const D: usize>(
    p: [f64; D],
    width: f64,
    inner: bool,
    domain: &dyn Region<D>,
    size: &SizeField,
    slope: f64,
    apexes: impl Iterator<Item = ([f64; D], f64)>,
) -> f64 {
    let own = if inner {
        size_at(size, &p)
    } else {
        sample(domain, size, p, width, slope)
    };
    let cone = apexes
        .map(|(a, h)| h + slope * distance(&a, &p))
        .fold(f64::INFINITY, f64::min);
    own.min(cone)
}

/// The least and the greatest of a cell's samples of h and the mean of their h^-D, summed in
/// the samples' order (corners, then the centre).
fn sample_stats<const D: usize>(hs: impl Iterator<Item = f64>) -> (f64, f64, f64) {
    let (mut lo, mut hi, mut inv, mut n) = (f64::INFINITY, 0.0f64, 0.0, 0usize);
    for h in hs {
        (lo, hi, inv, n) = (lo.min(h), hi.max(h), inv + inverse_power::<D>(h), n + 1);
    }
    (lo, hi, inv / n as f64)
}

/// Whether samples from `lo` to `hi` are close enough to integrate from.
fn resolved(lo: f64, hi: f64) -> bool {
    hi <= RESOLVED * lo
}

/// h^-D, 0 where h is infinite (no size there).
fn inverse_power<const D: usize>(h: f64) -> f64 {
    if h.is_finite() {
        h.powi(-(D as i32))
    } else {
        0.0
    }
}

/// A cell to integrate: its centre, width, whether it lies wholly inside the domain, and the
/// envelope at its 2^D corners and centre (the centre last).
struct Cell<const D: usize> {
    centre: [f64; D],
    width: f64,
    inner: bool,
    samples: Vec<([f64; D], f64)>,
}

impl<const D: usize> Cell<D> {
    /// The cell about `centre`, its samples the least of h there (inside the domain) and the
    /// cones of `apexes`.
    fn new(
        centre: [f64; D],
        width: f64,
        inner: bool,
        domain: &dyn Region<D>,
        size: &SizeField,
        slope: f64,
        apexes: &[([f64; D], f64)],
    ) -> Cell<D> {
        let half = 0.5 * width;
        let points = (0..1usize << D)
            .map(|k| {
                std::array::from_fn(|i| centre[i] + if k >> i & 1 == 1 { half } else { -half })
            })
            .chain([centre]);
        let samples = points
            .map(|p: [f64; D]| {
                let h = coned_sample(p, width, inner, domain, size, slope, apexes.iter().copied());
                (p, h)
            })
            .collect();
        Cell {
            centre,
            width,
            inner,
            samples,
        }
    }

    /// The least and greatest sample and the mean of h^-D.
    fn stats(&self) -> (f64, f64, f64) {
        sample_stats::<D>(self.samples.iter().map(|s| s.1))
    }

    /// The cell's measure and its integral of h^-D: the mean of its samples', or, unresolved,
    /// its smallest sample's.
    fn integral(&self) -> (f64, f64) {
        let m = self.width.powi(D as i32);
        let (lo, hi, mean) = self.stats();
        let f = if resolved(lo, hi) {
            mean
        } else {
            inverse_power::<D>(lo)
        };
        (m, m * f)
    }

    /// Its 2^D halves that have their centre in the domain, their samples coned from this
    /// cell's.
    fn split(&self, domain: &dyn Region<D>, size: &SizeField, slope: f64) -> Vec<Cell<D>> {
        let q = 0.25 * self.width;
        (0..1usize << D)
            .filter_map(|k| {
                let c: [f64; D] =
                    std::array::from_fn(|i| self.centre[i] + if k >> i & 1 == 1 { q } else { -q });
                (self.inner || domain.inside(c)).then(|| {
                    Cell::new(
                        c,
                        0.5 * self.width,
                        self.inner,
                        domain,
                        size,
                        slope,
                        &self.samples,
                    )
                })
            })
            .collect()
    }
}

/// The integral of envelope^-D over the domain: the sum over the cells whose centres are in
/// the domain, rescaled by the exact `measure` over theirs. The envelope is swept on the grid's
/// nodes (so that h on the domain's boundary counts), then each cell's centre is coned from its
/// corners. A domain too thin for any cell centre is judged by h at `vertex`.
fn integral<const D: usize>(
    domain: &dyn Region<D>,
    measure: f64,
    size: &SizeField,
    slope: f64,
    cells: usize,
    vertex: [f64; D],
    sides: &dyn Fn([f64; D], f64, [usize; D]) -> Box<dyn Sides<D>>,
) -> f64 {
    let (lo, hi) = domain.bounds();
    let side = (0..D).map(|k| hi[k] - lo[k]).fold(0.0, f64::max);
    let w = side / cells as f64;
    let n: [usize; D] = std::array::from_fn(|k| (((hi[k] - lo[k]) / w).ceil() as usize).max(1));
    // nodes: n + 1 along each axis, the first axis fastest
    let m: [usize; D] = std::array::from_fn(|k| n[k] + 1);
    let split = |mut i: usize, dims: &[usize; D]| -> [usize; D] {
        std::array::from_fn(|k| {
            let g = i % dims[k];
            i /= dims[k];
            g
        })
    };
    let node_index = |g: [usize; D]| (0..D).rev().fold(0, |acc, k| acc * m[k] + g[k]);
    let at = |g: [usize; D], shift: f64| -> [f64; D] {
        std::array::from_fn(|k| lo[k] + (g[k] as f64 + shift) * w)
    };
    let known = sides(lo, w, n);
    let node_h: Vec<f64> = (0..m.iter().product::<usize>())
        .into_par_iter()
        .map(|i| {
            let g = split(i, &m);
            let p = at(g, 0.0);
            match known.node_side(g) {
                Some(true) => size_inside(size, &p),
                Some(false) if known.node_clear(g) => f64::INFINITY,
                _ => sample(domain, size, p, w, slope),
            }
        })
        .collect();
    if node_h.iter().any(|h| h.is_nan()) {
        return 0.0;
    }
    let envelope = chamfer_envelope(&node_h, m, w, slope);
    let half_diagonal = 0.5 * w * (D as f64).sqrt();
    // a cell its samples resolve is summed at once; only the others are kept, to be split
    let top: Vec<((f64, f64), Option<Cell<D>>)> = (0..n.iter().product::<usize>())
        .into_par_iter()
        .filter_map(|i| {
            let g = split(i, &n);
            let c = at(g, 0.5);
            if !known.cell_side(g).unwrap_or_else(|| domain.inside(c)) {
                return None;
            }
            let inner = known.cell_clear(g) || domain.distance(c, half_diagonal) >= half_diagonal;
            let corner = |k: usize| -> ([f64; D], f64) {
                let q: [usize; D] = std::array::from_fn(|j| g[j] + (k >> j & 1));
                (at(q, 0.0), envelope[node_index(q)])
            };
            let centre = coned_sample(c, w, inner, domain, size, slope, (0..1 << D).map(corner));
            let hs = (0..1usize << D).map(|k| corner(k).1).chain([centre]);
            let (lo, hi, mean) = sample_stats::<D>(hs);
            if resolved(lo, hi) {
                let measure = w.powi(D as i32);
                return Some(((measure, measure * mean), None));
            }
            let mut samples: Vec<([f64; D], f64)> = (0..1 << D).map(corner).collect();
            samples.push((c, centre));
            let cell = Cell {
                centre: c,
                width: w,
                inner,
                samples,
            };
            Some(((0.0, 0.0), Some(cell)))
        })
        .collect();
    let (mut covered, mut sum) = (0.0, 0.0);
    let mut frontier: Vec<Cell<D>> = Vec::new();
    for ((m, f), cell) in top {
        covered += m;
        sum += f;
        frontier.extend(cell);
    }
    let mut spent = 0usize;
    let samples_per_cell = (1usize << D) + 1;
    for depth in 0..=MAX_DEPTH {
        if frontier.is_empty() {
            break;
        }
        let splits = frontier
            .iter()
            .filter(|c| {
                let (lo, hi, _) = c.stats();
                !resolved(lo, hi)
            })
            .count();
        let cost = splits * (1 << D) * samples_per_cell;
        let last = depth == MAX_DEPTH || spent + cost > BUDGET;
        spent += cost;
        let results: Vec<((f64, f64), Vec<Cell<D>>)> = frontier
            .par_iter()
            .map(|c| {
                let (lo, hi, _) = c.stats();
                if resolved(lo, hi) || last {
                    (c.integral(), Vec::new())
                } else {
                    ((0.0, 0.0), c.split(domain, size, slope))
                }
            })
            .collect();
        frontier = Vec::new();
        for ((m, f), children) in results {
            covered += m;
            sum += f;
            frontier.extend(children);
        }
        if last {
            break;
        }
    }
    if covered == 0.0 {
        let h = size_at(size, &vertex);
        return if h.is_finite() {
            measure * h.powi(-(D as i32))
        } else {
            0.0
        };
    }
    measure * sum / covered
}

/// The lower envelope min_j (h_j + slope * chamfer distance) of the grid values `h` (the cells
/// of widths `w`, `n` along each axis, the first axis fastest): one sweep forward through the
/// neighbours already passed, one backward.
fn chamfer_envelope<const D: usize>(h: &[f64], n: [usize; D], w: f64, slope: f64) -> Vec<f64> {
    let mut e = h.to_vec();
    // The neighbour offsets that come earlier in the order (the last nonzero coordinate of an
    // offset decides), with their lengths.
    let mut before: Vec<([isize; D], f64)> = Vec::new();
    for mut k in 0..3usize.pow(D as u32) {
        let o: [isize; D] = std::array::from_fn(|_| {
            let v = (k % 3) as isize - 1;
            k /= 3;
            v
        });
        if let Some(&last) = o.iter().rev().find(|&&v| v != 0) {
            if last < 0 {
                let len = w * (o.iter().map(|&v| (v * v) as f64).sum::<f64>()).sqrt();
                before.push((o, len));
            }
        }
    }
    let total = e.len();
    let grid = |mut i: usize| -> [usize; D] {
        std::array::from_fn(|k| {
            let g = i % n[k];
            i /= n[k];
            g
        })
    };
    let stride: [isize; D] = std::array::from_fn(|k| n[..k].iter().product::<usize>() as isize);
    let relax = |e: &mut Vec<f64>, i: usize, sign: isize| {
        let g = grid(i);
        let mut best = e[i];
        for (o, len) in &before {
            let mut j = i as isize;
            let mut ok = true;
            for k in 0..D {
                let v = g[k] as isize + sign * o[k];
                if v < 0 || v >= n[k] as isize {
                    ok = false;
                    break;
                }
                j += sign * o[k] * stride[k];
            }
            if ok {
                best = best.min(e[j as usize] + slope * len);
            }
        }
        e[i] = best;
    };
    for i in 0..total {
        relax(&mut e, i, 1);
    }
    for i in (0..total).rev() {
        relax(&mut e, i, -1);
    }
    e
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::size::Expr;

    fn square() -> Domain2 {
        let sq = vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        Domain2::from_loops(vec![sq], vec![vec![1; 4]]).unwrap()
    }

    fn integral_of(expr: &str, grading: f64) -> f64 {
        let f = SizeField::expr(Expr::parse(expr).unwrap());
        inverse_size_integral_2d(&square(), &f, grading)
    }

    /// The raster of the boundary only spares the domain's queries: the estimate is the same
    /// to the last bit with and without it, on a plate with holes under a field steeper than
    /// the grading near one of them.
    #[test]
    fn the_raster_changes_no_estimate() {
        let circle = |cx: f64, cy: f64, r: f64, k: usize| -> Vec<[f64; 2]> {
            (0..k)
                .rev()
                .map(|i| {
                    let a = i as f64 * std::f64::consts::TAU / k as f64;
                    [cx + r * a.cos(), cy + r * a.sin()]
                })
                .collect()
        };
        let outer = vec![[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]];
        let loops = vec![outer, circle(0.6, 0.5, 0.25, 48), circle(1.5, 0.4, 0.1, 17)];
        let markers = loops.iter().map(|l| vec![1; l.len()]).collect();
        let d = Domain2::from_loops(loops, markers).unwrap();
        for expr in [
            "min(0.08, 0.004 + 0.6*abs(sqrt((x-0.6)^2 + (y-0.5)^2) - 0.25))",
            "0.01 + 0.05*x*y",
        ] {
            let f = SizeField::expr(Expr::parse(expr).unwrap());
            let slope = 0.3 / CHAMFER_2D;
            let d = &d;
            let run = |raster: bool| {
                let sides = |lo: [f64; 2], w: f64, n: [usize; 2]| -> Box<dyn Sides<2>> {
                    match raster {
                        true => Box::new(Raster::new(d, lo, w, n)),
                        false => Box::new(Unknown),
                    }
                };
                integral(d, d.area(), &f, slope, CELLS_2D, d.vertices[0], &sides)
            };
            let (with, without) = (run(true), run(false));
            assert!(with > 0.0);
            assert_eq!(
                with.to_bits(),
                without.to_bits(),
                "{expr}: {with} against {without}"
            );
        }
    }

    #[test]
    fn a_thin_layer_of_small_h_is_resolved() {
        // integral of (a + b x)^-2 over [0, 1] = (1/a - 1/(a + b)) / b; the grid alone
        // (first centre at x = 1/512) saw a third of it
        let (a, b) = (1e-5, 0.01);
        let exact = (1.0 / a - 1.0 / (a + b)) / b;
        let got = integral_of("1e-5 + 0.01*x", 0.3);
        assert!(got >= exact && got < 1.1 * exact, "{got} against {exact}");
    }

    #[test]
    fn a_field_steeper_than_the_grading_counts_as_graded() {
        // 1e-3 + 5 x is graded to 1e-3 + 0.3 x: its integral is (1/a - 1/(a + g)) / g
        let (a, g) = (1e-3, 0.3);
        let graded = (1.0 / a - 1.0 / (a + g)) / g;
        let got = integral_of("1e-3 + 5*x", g);
        assert!(
            got >= graded && got < 1.25 * graded,
            "{got} against {graded}"
        );
        // a gentle field is its own envelope, close to the exact integral
        let gentle = integral_of("0.01 + 0.1*x", 0.3);
        let exact = (1.0 / 0.01 - 1.0 / 0.11) / 0.1;
        assert!(
            (gentle / exact - 1.0).abs() < 0.02,
            "{gentle} against {exact}"
        );
    }

    #[test]
    fn the_envelope_keeps_under_the_slope() {
        let n = [9, 7];
        let mut h = vec![f64::INFINITY; 63];
        h[4 + 9 * 3] = 0.1;
        let e = chamfer_envelope(&h, n, 0.5, 0.2);
        for j in 0..7 {
            for i in 0..9 {
                let d = 0.5 * (((i as f64 - 4.0).powi(2) + (j as f64 - 3.0).powi(2)).sqrt());
                let v = e[i + 9 * j];
                // at least the cone, at most the chamfer factor above it
                assert!(v >= 0.1 + 0.2 * d - 1e-12, "{v} at {i} {j}");
                assert!(v <= 0.1 + 0.2 * d * CHAMFER_2D + 1e-12, "{v} at {i} {j}");
            }
        }
    }
}
