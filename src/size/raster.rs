//! Which cells of a grid the 2D domain's boundary touches, and, for the others, whether they
//! lie inside: the element estimate (`count`) then asks the domain's exact inside and distance
//! queries only near the boundary, where they were 60 % of its time on every cell and node.

use crate::geometry::Domain2;

/// A grid's cells (`n` along each axis, the first fastest, of width `w` from `lo`): touched by
/// the boundary, or the side of the boundary their connected region lies on.
pub(super) struct Raster {
    n: [usize; 2],
    /// Per cell: touched (conservatively: every cell the boundary meets is marked, with a
    /// margin), or the region's side.
    side: Vec<Side>,
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Side {
    Touched,
    Unknown,
    Inside,
    Outside,
}

/// The margin, in cells, by which a segment's clipping is widened: far above the rounding of
/// the clip, far below a cell.
const MARGIN: f64 = 1e-6;

impl Raster {
    /// Marks the cells each segment meets (row by row: the segment clipped to the row's band,
    /// widened by the margin), then gives each region of untouched cells (4-connected: two
    /// such cells share an edge no segment meets, so no boundary lies between them) the side
    /// of one of its centres, by the domain's exact test.
    pub fn new(domain: &Domain2, lo: [f64; 2], w: f64, n: [usize; 2]) -> Raster {
        let mut side = vec![Side::Unknown; n[0] * n[1]];
        let cell = |v: f64, k: usize| ((v - lo[k]) / w).floor();
        let clamp = |c: f64, k: usize| c.clamp(0.0, (n[k] - 1) as f64) as usize;
        for s in &domain.segments {
            let (a, b) = (s.a, s.b);
            let (y_lo, y_hi) = (a[1].min(b[1]), a[1].max(b[1]));
            let j0 = clamp(cell(y_lo, 1) - 1.0, 1);
            let j1 = clamp(cell(y_hi, 1) + 1.0, 1);
            for j in j0..=j1 {
                let band = [
                    lo[1] + (j as f64 - MARGIN) * w,
                    lo[1] + (j as f64 + 1.0 + MARGIN) * w,
                ];
                let dy = b[1] - a[1];
                let (t0, t1) = if dy == 0.0 {
                    if a[1] < band[0] || a[1] > band[1] {
                        continue;
                    }
                    (0.0, 1.0)
                } else {
                    let (u, v) = ((band[0] - a[1]) / dy, (band[1] - a[1]) / dy);
                    (u.min(v).max(0.0), u.max(v).min(1.0))
                };
                if t0 > t1 {
                    continue;
                }
                let x = |t: f64| a[0] + t * (b[0] - a[0]);
                let (x0, x1) = (x(t0).min(x(t1)), x(t0).max(x(t1)));
                let i0 = clamp(((x0 - lo[0]) / w - MARGIN).floor(), 0);
                let i1 = clamp(((x1 - lo[0]) / w + MARGIN).floor(), 0);
                for i in i0..=i1 {
                    side[j * n[0] + i] = Side::Touched;
                }
            }
        }
        let mut stack = Vec::new();
        for start in 0..side.len() {
            if side[start] != Side::Unknown {
                continue;
            }
            let (i, j) = (start % n[0], start / n[0]);
            let c = [lo[0] + (i as f64 + 0.5) * w, lo[1] + (j as f64 + 0.5) * w];
            let s = if domain.contains(c) {
                Side::Inside
            } else {
                Side::Outside
            };
            side[start] = s;
            stack.push(start);
            while let Some(k) = stack.pop() {
                let (i, j) = (k % n[0], k / n[0]);
                let mut visit = |m: usize| {
                    if side[m] == Side::Unknown {
                        side[m] = s;
                        stack.push(m);
                    }
                };
                if i > 0 {
                    visit(k - 1);
                }
                if i + 1 < n[0] {
                    visit(k + 1);
                }
                if j > 0 {
                    visit(k - n[0]);
                }
                if j + 1 < n[1] {
                    visit(k + n[0]);
                }
            }
        }
        Raster { n, side }
    }

    /// The side of cell `g`, None when the boundary touches it (or it is off the grid).
    fn cell(&self, g: [isize; 2]) -> Option<bool> {
        if g[0] < 0 || g[1] < 0 || g[0] as usize >= self.n[0] || g[1] as usize >= self.n[1] {
            return None;
        }
        match self.side[g[1] as usize * self.n[0] + g[0] as usize] {
            Side::Inside => Some(true),
            Side::Outside => Some(false),
            _ => None,
        }
    }

    /// The side of every cell `g + o` for o in `from..to` along both axes, when the boundary
    /// touches none of them.
    fn block(&self, g: [usize; 2], from: isize, to: isize) -> Option<bool> {
        let mut out = None;
        for dj in from..to {
            for di in from..to {
                let s = self.cell([g[0] as isize + di, g[1] as isize + dj])?;
                if out.is_some_and(|o| o != s) {
                    return None;
                }
                out = Some(s);
            }
        }
        out
    }

    /// The side of node `g` (a corner of cells g - 1 and g along each axis) when none of its
    /// four cells is touched.
    pub fn node_side(&self, g: [usize; 2]) -> Option<bool> {
        self.block(g, -1, 1)
    }

    /// Whether no boundary point lies within one cell width of node `g`: the 4 x 4 cells
    /// about it (those whose closed squares meet the disc of radius w) are untouched.
    pub fn node_clear(&self, g: [usize; 2]) -> bool {
        self.block(g, -2, 2).is_some()
    }

    /// The side of cell `g` when untouched.
    pub fn cell_side(&self, g: [usize; 2]) -> Option<bool> {
        self.cell([g[0] as isize, g[1] as isize])
    }

    /// Whether no boundary point lies within half a cell's diagonal of cell `g`'s centre: the
    /// 3 x 3 cells about it are untouched.
    pub fn cell_clear(&self, g: [usize; 2]) -> bool {
        self.block(g, -1, 2).is_some()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A star with a hole, both with edges at every slope (and one axis-aligned).
    fn star_with_hole() -> Domain2 {
        let outer: Vec<[f64; 2]> = (0..37)
            .map(|k| {
                let a = k as f64 * std::f64::consts::TAU / 37.0;
                let r = 1.0 + 0.35 * (5.0 * a).sin();
                [r * a.cos(), r * a.sin()]
            })
            .collect();
        let hole = vec![[-0.2, -0.2], [-0.2, 0.2], [0.25, 0.2], [0.25, -0.2]];
        Domain2::from_loops(vec![outer, hole], vec![vec![1; 37], vec![2; 4]]).unwrap()
    }

    /// Every untouched cell's side is the exact test's at points all over it, corners and
    /// edges included; every touched cell is near the boundary; the clear blocks are as far
    /// from it as they claim.
    #[test]
    fn untouched_cells_take_the_exact_side() {
        let d = star_with_hole();
        let (lo, hi) = d.bounding_box();
        for cells in [7usize, 40, 128] {
            let w = (hi[0] - lo[0]).max(hi[1] - lo[1]) / cells as f64;
            let n = [0, 1].map(|k| (((hi[k] - lo[k]) / w).ceil() as usize).max(1));
            let r = Raster::new(&d, lo, w, n);
            let (mut known, mut touched) = (0, 0);
            for j in 0..n[1] {
                for i in 0..n[0] {
                    let at =
                        |u: f64, v: f64| [lo[0] + (i as f64 + u) * w, lo[1] + (j as f64 + v) * w];
                    let c = at(0.5, 0.5);
                    match r.cell_side([i, j]) {
                        Some(s) => {
                            known += 1;
                            for k in 0..=8 {
                                for l in 0..=8 {
                                    let p = at(k as f64 / 8.0, l as f64 / 8.0);
                                    assert_eq!(d.contains(p), s, "cells {cells}, cell {i} {j}");
                                }
                            }
                            assert!(d.boundary_distance(c, w) > 0.0);
                        }
                        None => {
                            touched += 1;
                            // the boundary passes within the cell's half diagonal, or nearly
                            assert!(d.boundary_distance(c, w) <= 0.7072 * w * (1.0 + 1e-5));
                        }
                    }
                    if r.cell_clear([i, j]) {
                        assert!(d.boundary_distance(c, w) >= 0.5 * 2f64.sqrt() * w);
                    }
                }
            }
            for j in 0..=n[1] {
                for i in 0..=n[0] {
                    let p = [lo[0] + i as f64 * w, lo[1] + j as f64 * w];
                    if let Some(s) = r.node_side([i, j]) {
                        assert_eq!(d.contains(p), s);
                    }
                    if r.node_clear([i, j]) {
                        assert!(d.boundary_distance(p, 2.0 * w) >= w);
                    }
                }
            }
            assert!(
                known > 0 && touched > 0,
                "cells {cells}: {known} known, {touched} touched"
            );
        }
    }
}
