//! Sizes from the geometry's small features. Where a boundary point lies closer than h to a
//! boundary segment other than its own and its two neighbours (a short edge, a narrow gap, a
//! small hole), bubbles of diameter h cannot fit: h is capped there by that distance, the local
//! feature size, and the cap grows away from the feature at the grading limit, so the elements
//! stay well shaped. Gmsh's size from the boundary mesh and Triangle's quality refinement do the
//! same job. A domain whose features are all at least h gets its size field back unchanged.

use super::SizeField;
use crate::geometry::kdtree::KdTree;
use crate::geometry::{dist2, Domain2};
use crate::{Error, Result};

/// Boundary points with their local feature size, and the graded cap they give.
#[derive(Clone, Debug)]
pub struct Features<const D: usize = 2> {
    tree: KdTree<D>,
    size: Vec<f64>,
    /// The least size under each node of the tree (the root's first: the smallest of all).
    minima: Vec<f64>,
    /// The box of each node's points.
    boxes: Vec<[[f64; D]; 2]>,
    grading: f64,
    /// Lower bounds of the cap over the cells of a box (see [`Features::with_bounds`]).
    grid: Option<LowerGrid<D>>,
}

/// A lower bound of the cones' minimum on each cell of a regular grid over a box: the minimum
/// at the cell's centre less `grading` times the cell's half diagonal (the minimum of cones of
/// slope `grading` changes no faster), a little less for rounding. Where h is at most a cell's
/// bound, no cone can cap it and the weighted search is skipped: on graded_1e4 most look-ups lie
/// far from the holes' features, and the search cost about 1.1k instructions each.
#[derive(Clone, Debug)]
struct LowerGrid<const D: usize> {
    lo: [f64; D],
    hi: [f64; D],
    /// Cells per unit length along each axis.
    scale: [f64; D],
    n: [usize; D],
    lower: Vec<f64>,
}

/// The relative margin by which a cone must pass below another's apex to drop that one: the
/// searches' sums round at about 1e-16 of their values, and a cone matters only where it is
/// below h, so this holds while h varies less than 10^6-fold.
const DOMINATED: f64 = 1e-9;

/// Cells of a [`LowerGrid`]: about 4096, whose construction (one search each) costs a few
/// percent of the look-ups it saves on graded_1e4 (190k look-ups).
const GRID_CELLS: f64 = 4096.0;

impl<const D: usize> Features<D> {
    /// min(h, s_i + grading |p - p_i|) over the features i.
    #[inline]
    pub fn cap(&self, p: [f64; D], h: f64) -> f64 {
        if let Some(g) = &self.grid {
            if g.cell(&p).is_some_and(|c| h <= g.lower[c]) {
                return h;
            }
        }
        self.search(p, h)
    }

    /// The cap by a weighted nearest-point search: along a fine curve every sample is a
    /// feature, and a ball of radius h / grading would hold hundreds of them.
    #[inline]
    fn search(&self, p: [f64; D], h: f64) -> f64 {
        self.tree
            .min_weighted(&p, &self.size, &self.minima, &self.boxes, self.grading, h)
    }

    /// These features with a grid of lower bounds over the box [lo, hi] where the caller will
    /// look (the domain's box), so that [`Features::cap`] returns h at once where no feature
    /// comes near it; the values are the same as without.
    pub fn with_bounds(mut self, lo: [f64; D], hi: [f64; D]) -> Self {
        let ext: [f64; D] = std::array::from_fn(|d| (hi[d] - lo[d]).max(0.0));
        let vol: f64 = ext.iter().map(|e| e.max(1e-300)).product();
        let side = (vol / GRID_CELLS).powf(1.0 / D as f64);
        if !(side > 0.0 && side.is_finite()) {
            return self;
        }
        let n: [usize; D] =
            std::array::from_fn(|d| ((ext[d] / side).ceil() as usize).clamp(1, 4096));
        let cell: [f64; D] = std::array::from_fn(|d| ext[d] / n[d] as f64);
        let half_diag = 0.5 * cell.iter().map(|c| c * c).sum::<f64>().sqrt();
        let total: usize = n.iter().product();
        use rayon::prelude::*;
        let lower: Vec<f64> = (0..total)
            .into_par_iter()
            .map(|k| {
                let mut rest = k;
                let c: [f64; D] = std::array::from_fn(|d| {
                    let i = rest % n[d];
                    rest /= n[d];
                    lo[d] + (i as f64 + 0.5) * cell[d]
                });
                let m = self.search(c, f64::INFINITY);
                // a margin for the rounding of the searches' sums, far above it
                m * (1.0 - 1e-9) - self.grading * half_diag * (1.0 + 1e-9)
            })
            .collect();
        self.grid = Some(LowerGrid {
            lo,
            hi,
            scale: std::array::from_fn(|d| if cell[d] > 0.0 { 1.0 / cell[d] } else { 0.0 }),
            n,
            lower,
        });
        self
    }

    /// The cones of points `pts` with apex sizes `size`, graded at `grading` (the graded
    /// expressions' steep samples use them too), without the cones that others lie below
    /// everywhere: under a field steeper than the grading nearly every sample is such a cone
    /// (its downhill neighbour's cone passes below its apex), and a search among them all had
    /// been a quarter of a steep field's run.
    pub fn from_points(pts: &[[f64; D]], size: Vec<f64>, grading: f64) -> Features<D> {
        let all = Features::all_of(pts, size, grading);
        // cone i lies above cone j everywhere when s_j + g |p_i - p_j| <= s_i (the triangle
        // inequality); asked by a margin far above the searches' rounding, so that the
        // computed cone j stays below the computed cone i and the least of the rest is the
        // least of all, bit for bit
        use rayon::prelude::*;
        let keep: Vec<bool> = (0..pts.len())
            .into_par_iter()
            .map(|i| {
                let bar = all.size[i] * (1.0 - DOMINATED);
                all.search(pts[i], bar) >= bar
            })
            .collect();
        if keep.iter().all(|&k| k) {
            return all;
        }
        let (kept, sizes): (Vec<[f64; D]>, Vec<f64>) = (0..pts.len())
            .filter(|&i| keep[i])
            .map(|i| (pts[i], all.size[i]))
            .unzip();
        Features::all_of(&kept, sizes, grading)
    }

    /// The cones of all of `pts`.
    fn all_of(pts: &[[f64; D]], size: Vec<f64>, grading: f64) -> Features<D> {
        let tree = KdTree::new(pts);
        Features {
            minima: tree.node_minima(&size),
            boxes: tree.node_boxes(),
            tree,
            size,
            grading,
            grid: None,
        }
    }

    /// The smallest feature size (where h <= it, [`Features::cap`] returns at the tree's root).
    pub fn smallest(&self) -> f64 {
        self.minima[0]
    }
}

impl<const D: usize> LowerGrid<D> {
    /// The cell of a point of the box, or None outside it.
    #[inline]
    fn cell(&self, p: &[f64; D]) -> Option<usize> {
        let mut k = 0;
        let mut stride = 1;
        for d in 0..D {
            if !(p[d] >= self.lo[d] && p[d] <= self.hi[d]) {
                return None;
            }
            let i = (((p[d] - self.lo[d]) * self.scale[d]) as usize).min(self.n[d] - 1);
            k += i * stride;
            stride *= self.n[d];
        }
        Some(k)
    }
}

/// The boundary points of `domain` whose local feature size is below `size` there, with that
/// size; `None` when there is none. Each segment is bisected until its pieces are shorter than
/// half the feature size at their ends, or until the distance, which changes at most as fast as
/// the arc length, cannot fall below h on a piece. More than `limit` samples is an input error
/// (a long feature far below h, which would need an absurd number of elements).
///
/// The cap is graded at `grading`, the limit the size field itself keeps, so a feature whose
/// size is at least h at its own point never lowers h anywhere: only the others are kept.
pub fn boundary_features(
    domain: &Domain2,
    size: &SizeField,
    grading: f64,
    limit: usize,
) -> Result<Option<Features>> {
    let mut pts = Vec::new();
    let mut sizes = Vec::new();
    let mut samples = 0usize;
    for (k, seg) in domain.segments.iter().enumerate() {
        let [prev, next] = domain.adjacent_segments(k);
        let skip = [prev, k, next];
        let mut eval = |u: f64| -> Result<([f64; 2], f64, f64)> {
            let p = seg.point_at(u);
            let h = size.h_checked(&p)?;
            // Distances are looked for up to 64 h only: the bisection below uses them as lower
            // bounds, and with that reach a boundary without features is sampled about every
            // 100 h, each sample scanning only the segments nearby.
            let d = domain.boundary_distance_except(p, 64.0 * h, &skip);
            samples += 1;
            if samples > limit {
                let at = format!("({}, {})", p[0], p[1]);
                return Err(sample_limit_error(d, h, &at, limit));
            }
            if d < h {
                pts.push(p);
                sizes.push(d);
            }
            Ok((p, d, h))
        };
        let a = eval(0.0)?;
        let b = eval(1.0)?;
        let mut stack = vec![(0.0, 1.0, a, b)];
        while let Some((u0, u1, (p0, d0, h0), (p1, d1, h1))) = stack.pop() {
            let len = dist2(p0, p1).sqrt();
            // The distance changes at most as fast as the arc length, h at most `grading` times.
            let lowest = 0.5 * (d0 + d1 - len);
            let highest_h = 0.5 * (h0 + h1 + grading * len);
            if lowest >= highest_h || len <= d0.min(d1) || u1 - u0 < 1e-12 {
                continue;
            }
            let um = 0.5 * (u0 + u1);
            let m = eval(um)?;
            stack.push((um, u1, m, (p1, d1, h1)));
            stack.push((u0, um, (p0, d0, h0), m));
        }
    }
    if pts.is_empty() {
        return Ok(None);
    }
    let (lo, hi) = domain.bounding_box();
    Ok(Some(
        Features::from_points(&pts, sizes, grading).with_bounds(lo, hi),
    ))
}

/// The error of a boundary sampling that passed its `limit` at `at`: a feature of size `d`
/// under h, or h itself too small for the domain (2D and 3D alike).
pub(super) fn sample_limit_error(d: f64, h: f64, at: &str, limit: usize) -> Error {
    Error::input(if d < h {
        format!(
            "geometry: a feature of size {d:.3e} at {at}, under h = {h}, needs more than \
             {limit} boundary samples; widen it or raise packing.max_bubbles"
        )
    } else {
        format!(
            "size: h = {h} at {at} needs more than {limit} boundary samples; raise h or \
             packing.max_bubbles"
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn domain(holes: Vec<Vec<[f64; 2]>>) -> Domain2 {
        let mut loops = vec![vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]];
        loops.extend(holes);
        let markers = loops.iter().map(|l| vec![1; l.len()]).collect();
        Domain2::from_loops(loops, markers).unwrap()
    }

    #[test]
    fn no_feature_below_h_leaves_the_field_alone() {
        let d = domain(vec![vec![[0.4, 0.4], [0.6, 0.4], [0.5, 0.6]]]);
        let h = SizeField::uniform(0.05).unwrap();
        assert!(boundary_features(&d, &h, 0.3, 1 << 20).unwrap().is_none());
        assert!(h.with_features_2d(&d, 0.3, 1 << 20).unwrap().is_none());
    }

    /// The grid of lower bounds only skips searches that could not lower h: the cap is the
    /// same, bit for bit, with and without it, and the grid does skip where no feature is near.
    #[test]
    fn the_lower_grid_changes_no_value() {
        let pts: Vec<[f64; 2]> = (0..300)
            .map(|k| {
                let a = k as f64 * 0.021;
                [0.5 + 0.1 * a.cos(), 0.5 + 0.1 * a.sin()]
            })
            .collect();
        let sizes: Vec<f64> = (0..300).map(|k| 0.002 + 0.00001 * k as f64).collect();
        let plain = Features::from_points(&pts, sizes.clone(), 0.3);
        let fast = Features::from_points(&pts, sizes, 0.3).with_bounds([0.0, 0.0], [1.0, 1.0]);
        let grid = fast.grid.as_ref().unwrap();
        let mut skipped = 0;
        for i in 0..=120 {
            for j in 0..=120 {
                let p = [i as f64 / 120.0 - 0.05, j as f64 / 120.0 - 0.05];
                for h in [0.001, 0.01, 0.03, 0.1] {
                    assert_eq!(
                        fast.cap(p, h).to_bits(),
                        plain.cap(p, h).to_bits(),
                        "{p:?} {h}"
                    );
                    skipped += grid.cell(&p).is_some_and(|c| h <= grid.lower[c]) as usize;
                }
            }
        }
        assert!(skipped > 10_000, "{skipped}");
    }

    /// Dropping the cones that others lie below changes no cap, bit for bit: the least over
    /// all cones, by brute force, is what the kept ones give. Under a field steeper than the
    /// grading (samples of h = 0.002 + 0.8 x on a grid, and a dip) most cones go.
    #[test]
    fn dropping_the_cones_below_others_changes_no_value() {
        let mut pts = Vec::new();
        let mut sizes = Vec::new();
        for i in 0..60 {
            for j in 0..30 {
                let p = [i as f64 / 59.0, j as f64 / 29.0 * 0.5];
                let dip = 0.004 * ((p[0] - 0.3).powi(2) + (p[1] - 0.2).powi(2)).sqrt();
                pts.push(p);
                sizes.push(0.002 + 0.8 * p[0] * (0.5 + p[1]) + dip);
            }
        }
        let g = 0.3;
        let f = Features::from_points(&pts, sizes.clone(), g);
        assert!(
            f.size.len() * 10 < pts.len(),
            "{} of {} kept",
            f.size.len(),
            pts.len()
        );
        for i in 0..=80 {
            for j in 0..=40 {
                let p = [i as f64 / 80.0 * 1.1 - 0.05, j as f64 / 40.0 * 0.6 - 0.05];
                let brute = pts
                    .iter()
                    .zip(&sizes)
                    .map(|(q, s)| {
                        let d2: f64 = (0..2).map(|d| (q[d] - p[d]) * (q[d] - p[d])).sum();
                        s + g * d2.sqrt()
                    })
                    .fold(f64::INFINITY, f64::min);
                for h in [0.001, 0.05, 0.3, f64::INFINITY] {
                    assert_eq!(f.cap(p, h).to_bits(), brute.min(h).to_bits(), "{p:?} {h}");
                }
            }
        }
    }

    #[test]
    fn a_gap_caps_h_and_the_cap_grows_at_the_grading_limit() {
        // A square hole 0.01 from the bottom edge: the gap, and the hole's own 0.02 width.
        let d = domain(vec![vec![
            [0.4, 0.01],
            [0.42, 0.01],
            [0.42, 0.03],
            [0.4, 0.03],
        ]]);
        let h = SizeField::uniform(0.1).unwrap();
        let f = boundary_features(&d, &h, 0.3, 1 << 20).unwrap().unwrap();
        assert!((f.smallest() - 0.01).abs() < 1e-12, "{}", f.smallest());
        // In the gap the cap is the gap, up to the sample spacing (at most the feature size,
        // so at most s (1 + g / 2)); 0.2 away it is 0.01 + 0.3 * 0.2 at most; far, h.
        let c = f.cap([0.41, 0.0], 0.1);
        assert!((0.01..=0.01 * 1.15 + 1e-12).contains(&c), "{c}");
        let c = f.cap([0.41, 0.21], 0.1);
        assert!(c > 0.02 && c <= 0.01 + 0.3 * 0.2 + 1e-12, "{c}");
        assert_eq!(f.cap([0.9, 0.9], 0.1), 0.1);
        // The graded field never changes faster than the grading limit.
        let g = h.with_features_2d(&d, 0.3, 1 << 20).unwrap().unwrap();
        for i in 0..200 {
            let (a, b) = ([i as f64 / 200.0, 0.05], [(i + 1) as f64 / 200.0, 0.05]);
            let slope = (g.h(&a) - g.h(&b)).abs() / 0.005;
            assert!(slope <= 0.3 + 1e-9, "slope {slope} at {a:?}");
        }
    }
}
