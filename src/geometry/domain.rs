//! A polygon with holes and a marker on every boundary edge: built from its loops, validated
//! with exact predicates (no zero-length edge, no repeated vertex, no crossing, holes inside the
//! outer loop and outside one another), with inside tests and boundary projection through a tree of the segments.

use super::polygon::{bbox, point_in_loop, signed_area};
use super::predicates::{orient2d, segments_intersect};
use super::segtree::SegTree;
use crate::{Error, Result};

/// A boundary segment of a 2D domain.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Segment {
    /// Start point.
    pub a: [f64; 2],
    /// End point.
    pub b: [f64; 2],
    /// The marker carried to the mesh's boundary edges.
    pub marker: i32,
    /// Indices of the start and end vertices in `Domain2::vertices`.
    pub ends: [usize; 2],
    /// True when the domain lies to the left of a -> b.
    pub inside_left: bool,
}

impl Segment {
    /// The point at parameter `u` in [0, 1], on the segment or, where rounding puts it off the
    /// line, a few ulps to the domain's side of it, never outside: three consecutive boundary
    /// points then never enclose a sliver triangle inside the domain.
    pub fn point_at(&self, u: f64) -> [f64; 2] {
        let (a, b) = (self.a, self.b);
        let mut p = [a[0] + u * (b[0] - a[0]), a[1] + u * (b[1] - a[1])];
        let t = [b[0] - a[0], b[1] - a[1]];
        let n = if self.inside_left {
            [-t[1], t[0]]
        } else {
            [t[1], -t[0]]
        };
        for _ in 0..16 {
            let o = orient2d(a, b, p);
            if o == 0.0 || (o > 0.0) == self.inside_left {
                break;
            }
            let step = |x: f64, d: f64| {
                if d > 0.0 {
                    x.next_up()
                } else if d < 0.0 {
                    x.next_down()
                } else {
                    x
                }
            };
            p = [step(p[0], n[0]), step(p[1], n[1])];
        }
        p
    }
}

/// A polygon with holes: loop 0 is the outer boundary, the others are holes. Loops may have
/// either orientation; the inside is what the outer loop encloses and no hole does.
#[derive(Clone, Debug, PartialEq)]
pub struct Domain2 {
    /// The loops' vertices, loop after loop.
    pub vertices: Vec<[f64; 2]>,
    /// Where each loop starts in `vertices` (and, last, `vertices.len()`).
    pub loop_starts: Vec<usize>,
    /// The boundary segments: edge i of a loop joins its vertex i to vertex i + 1.
    pub segments: Vec<Segment>,
    /// A bounding-volume tree of the segments, so that no query scans every segment.
    tree: SegTree,
    /// Whether each loop runs counter-clockwise (kept: the sum over a loop's vertices had
    /// made every corner's interior angle cost the whole loop).
    loop_ccw: Vec<bool>,
}

impl Domain2 {
    /// Builds and validates a domain from loops (outer first) and the marker of each edge.
    /// `names` name the loops in error messages (e.g. `geometry.outer`, `geometry.holes[0]`).
    pub fn from_named_loops(
        loops: Vec<Vec<[f64; 2]>>,
        markers: Vec<Vec<i32>>,
        names: &[String],
    ) -> Result<Self> {
        let name = |k: usize| names.get(k).cloned().unwrap_or_else(|| format!("loop {k}"));
        if loops.is_empty() {
            return Err(Error::input("geometry: no outer loop"));
        }
        for (k, lp) in loops.iter().enumerate() {
            if lp.len() < 3 {
                return Err(Error::input(format!(
                    "{}: {} vertices; a loop needs at least 3",
                    name(k),
                    lp.len()
                )));
            }
            if let Some((i, x, why)) = super::first_coordinate_problem(lp) {
                return Err(Error::input(match x.is_finite() {
                    false => format!("{}: vertex {i} has a non-finite coordinate", name(k)),
                    true => format!("{}: vertex {i}: coordinate {x:e} {why}", name(k)),
                }));
            }
            if markers[k].len() != lp.len() {
                return Err(Error::input(format!(
                    "{}: {} markers for {} edges",
                    name(k),
                    markers[k].len(),
                    lp.len()
                )));
            }
        }
        let mut vertices = Vec::new();
        let mut loop_starts = vec![0];
        let mut segments = Vec::new();
        for (k, (lp, mk)) in loops.iter().zip(&markers).enumerate() {
            let s = vertices.len();
            let n = lp.len();
            vertices.extend_from_slice(lp);
            // the inside is left of a counter-clockwise outer loop and of a clockwise hole
            let inside_left = (signed_area(lp) > 0.0) == (k == 0);
            for i in 0..n {
                segments.push(Segment {
                    a: lp[i],
                    b: lp[(i + 1) % n],
                    marker: mk[i],
                    ends: [s + i, s + (i + 1) % n],
                    inside_left,
                });
            }
            loop_starts.push(vertices.len());
        }
        let ends: Vec<([f64; 2], [f64; 2])> = segments.iter().map(|s| (s.a, s.b)).collect();
        let tree = SegTree::new(&ends);
        let loop_ccw = loops.iter().map(|lp| signed_area(lp) > 0.0).collect();
        let d = Domain2 {
            vertices,
            loop_starts,
            segments,
            tree,
            loop_ccw,
        };
        d.validate(&name)?;
        Ok(d)
    }

    /// [`Domain2::from_named_loops`] with loops named `loop 0`, `loop 1`, ...
    pub fn from_loops(loops: Vec<Vec<[f64; 2]>>, markers: Vec<Vec<i32>>) -> Result<Self> {
        Self::from_named_loops(loops, markers, &[])
    }

    /// The number of loops.
    pub fn n_loops(&self) -> usize {
        self.loop_starts.len() - 1
    }

    /// The vertices of loop `k`.
    pub fn loop_vertices(&self, k: usize) -> &[[f64; 2]] {
        &self.vertices[self.loop_starts[k]..self.loop_starts[k + 1]]
    }

    /// Which loop vertex `v` belongs to.
    pub fn loop_of_vertex(&self, v: usize) -> usize {
        self.loop_starts.partition_point(|&s| s <= v) - 1
    }

    /// Area: the outer loop's less the holes'.
    pub fn area(&self) -> f64 {
        let a = |k: usize| signed_area(self.loop_vertices(k)).abs();
        a(0) - (1..self.n_loops()).map(a).sum::<f64>()
    }

    /// Axis-aligned bounding box (min, max).
    pub fn bounding_box(&self) -> ([f64; 2], [f64; 2]) {
        bbox(self.loop_vertices(0))
    }

    /// The interior angle at vertex `v` in radians (measured inside the domain).
    pub fn interior_angle(&self, v: usize) -> f64 {
        let k = self.loop_of_vertex(v);
        let (s, e) = (self.loop_starts[k], self.loop_starts[k + 1]);
        let n = e - s;
        let i = v - s;
        let prev = self.vertices[s + (i + n - 1) % n];
        let next = self.vertices[s + (i + 1) % n];
        let p = self.vertices[v];
        let a1 = (prev[1] - p[1]).atan2(prev[0] - p[0]);
        let a2 = (next[1] - p[1]).atan2(next[0] - p[0]);
        let mut ang = a1 - a2; // counter-clockwise sweep from next to prev
        while ang < 0.0 {
            ang += 2.0 * std::f64::consts::PI;
        }
        // The sweep from next to prev is inside for a counter-clockwise outer loop and for a
        // clockwise hole; flip it otherwise.
        if self.loop_ccw[k] == (k == 0) {
            ang
        } else {
            2.0 * std::f64::consts::PI - ang
        }
    }

    /// True when `p` lies strictly inside the domain (even-odd rule over all loops; points on
    /// the boundary may go either way).
    pub fn contains(&self, p: [f64; 2]) -> bool {
        self.tree.ray_parity(p, |k| self.ends(k))
    }

    #[inline]
    fn ends(&self, k: usize) -> ([f64; 2], [f64; 2]) {
        let s = &self.segments[k];
        (s.a, s.b)
    }

    /// The closest boundary point to `p`, with the index of its segment; ties go to the lowest
    /// segment index.
    pub fn closest_boundary_point(&self, p: [f64; 2]) -> ([f64; 2], usize) {
        match self
            .tree
            .nearest(p, f64::INFINITY, |k| self.ends(k), |_| true)
        {
            Some((_, k, q)) => (q, k),
            None => (p, self.segments.len() - 1),
        }
    }

    /// The distance from `p` to the nearest boundary segment, or `limit` when that is farther;
    /// only the segments within `limit` are looked at.
    pub fn boundary_distance(&self, p: [f64; 2], limit: f64) -> f64 {
        self.distance_to_segments(p, limit, |_| true)
    }

    /// The segments before and after segment `k` in its loop (they share its ends).
    pub fn adjacent_segments(&self, k: usize) -> [usize; 2] {
        let l = self.loop_of_vertex(k);
        let (s, e) = (self.loop_starts[l], self.loop_starts[l + 1]);
        let n = e - s;
        [s + (k - s + n - 1) % n, s + (k - s + 1) % n]
    }

    /// [`Domain2::boundary_distance`] leaving out the segments `skip`.
    pub fn boundary_distance_except(&self, p: [f64; 2], limit: f64, skip: &[usize]) -> f64 {
        self.distance_to_segments(p, limit, |s| !skip.contains(&s))
    }

    /// The distance from `p` to the nearest segment that `keep` accepts, or `limit` when that
    /// is farther; boxes farther than `limit` are never opened.
    #[inline]
    fn distance_to_segments(&self, p: [f64; 2], limit: f64, keep: impl Fn(usize) -> bool) -> f64 {
        match self.tree.nearest(p, limit * limit, |k| self.ends(k), keep) {
            Some((d2, _, _)) => d2.sqrt(),
            // as the banded scan gave it, to the last bit
            None => (limit * limit).sqrt(),
        }
    }

    /// Checks the loops in the order a user would fix them: zero-length edges, repeated
    /// vertices, crossings, then the holes' places.
    fn validate(&self, name: &dyn Fn(usize) -> String) -> Result<()> {
        let loop_of_seg: Vec<usize> = (0..self.segments.len())
            .map(|s| self.loop_of_vertex(self.segments[s].ends[0]))
            .collect();
        self.check_edge_lengths(name, &loop_of_seg)?;
        self.check_distinct_vertices(name)?;
        if let Some((i, j)) = self.first_crossing() {
            return Err(self.crossing_error(name, &loop_of_seg, i, j));
        }
        self.check_holes_placed(name)
    }

    /// No edge of zero length.
    fn check_edge_lengths(
        &self,
        name: &dyn Fn(usize) -> String,
        loop_of_seg: &[usize],
    ) -> Result<()> {
        for (s, seg) in self.segments.iter().enumerate() {
            if seg.a == seg.b {
                let k = loop_of_seg[s];
                let i = s - self.loop_starts[k];
                let n = self.loop_vertices(k).len();
                return Err(Error::input(format!(
                    "{}: edge {i} (vertex {i} -> {}) has zero length at {}",
                    name(k),
                    (i + 1) % n,
                    fmt_pt(seg.a)
                )));
            }
        }
        Ok(())
    }

    /// No two vertices at the same point, in one loop or across loops.
    fn check_distinct_vertices(&self, name: &dyn Fn(usize) -> String) -> Result<()> {
        let mut order: Vec<usize> = (0..self.vertices.len()).collect();
        order.sort_by(|&i, &j| {
            self.vertices[i]
                .partial_cmp(&self.vertices[j])
                .unwrap()
                .then(i.cmp(&j))
        });
        for w in order.windows(2) {
            if self.vertices[w[0]] == self.vertices[w[1]] {
                let (ka, kb) = (self.loop_of_vertex(w[0]), self.loop_of_vertex(w[1]));
                let (ia, ib) = (w[0] - self.loop_starts[ka], w[1] - self.loop_starts[kb]);
                let what = if ka == kb {
                    format!("{}: vertices {ia} and {ib} coincide", name(ka))
                } else {
                    format!(
                        "{} vertex {ia} and {} vertex {ib} coincide",
                        name(ka),
                        name(kb)
                    )
                };
                return Err(Error::input(format!(
                    "{what} at {}",
                    fmt_pt(self.vertices[w[0]])
                )));
            }
        }
        Ok(())
    }

    /// The lowest pair (i, j), i < j, of segments that cross or fold back on each other.
    fn first_crossing(&self) -> Option<(usize, usize)> {
        // each segment meets the few whose boxes overlap its own: near-linear for any outline
        for (i, si) in self.segments.iter().enumerate() {
            let bx = [
                si.a[0].min(si.b[0]),
                si.a[1].min(si.b[1]),
                si.a[0].max(si.b[0]),
                si.a[1].max(si.b[1]),
            ];
            let mut first: Option<usize> = None;
            self.tree.overlapping(
                bx,
                |k| self.ends(k),
                |j| {
                    if j > i && first.is_none_or(|f| j < f) && meet_badly(si, &self.segments[j]) {
                        first = Some(j);
                    }
                },
            );
            if let Some(j) = first {
                return Some((i, j));
            }
        }
        None
    }

    /// The error for segments `i` < `j` that cross: within one loop or between two.
    fn crossing_error(
        &self,
        name: &dyn Fn(usize) -> String,
        loop_of_seg: &[usize],
        i: usize,
        j: usize,
    ) -> Error {
        let local = |s: usize| s - self.loop_starts[loop_of_seg[s]];
        let (ki, kj) = (loop_of_seg[i], loop_of_seg[j]);
        let near = fmt_pt(self.segments[j].a);
        Error::input(if ki == kj {
            format!(
                "{}: self-intersecting: edge {} crosses edge {} (near {near})",
                name(ki),
                local(i),
                local(j)
            )
        } else {
            format!(
                "{} edge {} crosses {} edge {} (near {near})",
                name(kj),
                local(j),
                name(ki),
                local(i)
            )
        })
    }

    /// Every hole inside the outer loop and outside the other holes. With no crossings, each
    /// hole is wholly inside or outside every other loop, so one vertex tells.
    fn check_holes_placed(&self, name: &dyn Fn(usize) -> String) -> Result<()> {
        let nl = self.n_loops();
        let inside_loop = |p: [f64; 2], k: usize| point_in_loop(p, self.loop_vertices(k));
        for h in 1..nl {
            let p = self.loop_vertices(h)[0];
            if !inside_loop(p, 0) {
                return Err(Error::input(format!(
                    "{} lies outside {}",
                    name(h),
                    name(0)
                )));
            }
            for g in 1..nl {
                if g != h && inside_loop(p, g) {
                    return Err(Error::input(format!("{} lies inside {}", name(h), name(g))));
                }
            }
        }
        Ok(())
    }
}

/// True when two boundary segments whose boxes overlap cross, or, when they share a vertex,
/// one folds back along the other.
fn meet_badly(si: &Segment, sj: &Segment) -> bool {
    let shared = si.ends.iter().any(|v| sj.ends.contains(v));
    if shared {
        // adjacent edges meet only at their shared vertex unless one folds back
        let (p, q, r) = if si.ends[1] == sj.ends[0] {
            (si.a, si.b, sj.b)
        } else if sj.ends[1] == si.ends[0] {
            (sj.a, sj.b, si.b)
        } else {
            (si.a, si.b, sj.a) // a two-edge loop cannot occur (loops have >= 3)
        };
        orient2d(p, q, r) == 0.0
            && (q[0] - p[0]) * (r[0] - q[0]) + (q[1] - p[1]) * (r[1] - q[1]) < 0.0
    } else {
        segments_intersect(si.a, si.b, sj.a, sj.b)
    }
}

/// A point as the messages print it.
fn fmt_pt(p: [f64; 2]) -> String {
    format!("({}, {})", p[0], p[1])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sq() -> Vec<[f64; 2]> {
        vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]
    }

    fn names() -> Vec<String> {
        vec![
            "geometry.outer".into(),
            "geometry.holes[0]".into(),
            "geometry.holes[1]".into(),
        ]
    }

    fn err(loops: Vec<Vec<[f64; 2]>>) -> String {
        let markers = loops.iter().map(|l| vec![1; l.len()]).collect();
        Domain2::from_named_loops(loops, markers, &names())
            .unwrap_err()
            .to_string()
    }

    #[test]
    fn lshape_area_inside_angles() {
        let l = vec![
            [0.0, 0.0],
            [1.0, 0.0],
            [1.0, 0.5],
            [0.5, 0.5],
            [0.5, 1.0],
            [0.0, 1.0],
        ];
        let d = Domain2::from_loops(vec![l], vec![vec![1, 2, 3, 4, 5, 6]]).unwrap();
        assert!((d.area() - 0.75).abs() < 1e-15);
        assert!(d.contains([0.25, 0.75]) && !d.contains([0.75, 0.75]) && !d.contains([2.0, 0.1]));
        assert!((d.interior_angle(3) - 1.5 * std::f64::consts::PI).abs() < 1e-12);
        assert!((d.interior_angle(0) - 0.5 * std::f64::consts::PI).abs() < 1e-12);
    }

    #[test]
    fn holes_of_either_orientation() {
        let hole = vec![[0.4, 0.4], [0.4, 0.6], [0.6, 0.6], [0.6, 0.4]];
        let d = Domain2::from_loops(vec![sq(), hole], vec![vec![1; 4], vec![0; 4]]).unwrap();
        assert!((d.area() - 0.96).abs() < 1e-12);
        assert!(!d.contains([0.5, 0.5]) && d.contains([0.2, 0.5]));
        assert!((d.interior_angle(5) - 1.5 * std::f64::consts::PI).abs() < 1e-12);
    }

    #[test]
    fn bad_loops_are_named() {
        assert_eq!(
            err(vec![vec![[0.0, 0.0], [1.0, 0.0]]]),
            "geometry.outer: 2 vertices; a loop needs at least 3"
        );
        assert_eq!(
            err(vec![vec![[0.0, 0.0], [f64::NAN, 0.0], [1.0, 1.0]]]),
            "geometry.outer: vertex 1 has a non-finite coordinate"
        );
        // Found by fuzzing: spade refuses such magnitudes, which was an internal error.
        assert_eq!(
            err(vec![vec![[0.0, 0.0], [1.0, 1e-50], [1.0, 1.0]]]),
            "geometry.outer: vertex 1: coordinate 1e-50 is out of range (0, or a magnitude from 1.8e-43 to 3.2e60)"
        );
        assert_eq!(
            err(vec![vec![[0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [0.0, 1.0]]]),
            "geometry.outer: edge 1 (vertex 1 -> 2) has zero length at (1, 0)"
        );
        assert_eq!(
            err(vec![vec![
                [0.0, 0.0],
                [1.0, 0.0],
                [0.5, 0.5],
                [1.0, 1.0],
                [0.0, 1.0],
                [0.5, 0.5]
            ]]),
            "geometry.outer: vertices 2 and 5 coincide at (0.5, 0.5)"
        );
        assert_eq!(
            err(vec![vec![[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]]]),
            "geometry.outer: self-intersecting: edge 0 crosses edge 2 (near (1, 0))"
        );
        let crossing = vec![[0.5, 0.5], [1.5, 0.5], [1.5, 0.7]];
        assert_eq!(
            err(vec![sq(), crossing]),
            "geometry.holes[0] edge 0 crosses geometry.outer edge 1 (near (0.5, 0.5))"
        );
        let outside = vec![[2.0, 2.0], [3.0, 2.0], [3.0, 3.0]];
        assert_eq!(
            err(vec![sq(), outside]),
            "geometry.holes[0] lies outside geometry.outer"
        );
        let big = vec![[0.2, 0.2], [0.8, 0.2], [0.8, 0.8], [0.2, 0.8]];
        let small = vec![[0.4, 0.4], [0.6, 0.4], [0.6, 0.6]];
        assert_eq!(
            err(vec![sq(), big, small]),
            "geometry.holes[1] lies inside geometry.holes[0]"
        );
        let a = vec![[0.1, 0.1], [0.5, 0.1], [0.5, 0.5]];
        let b = vec![[0.3, 0.05], [0.6, 0.3], [0.3, 0.3]];
        assert!(err(vec![sq(), a, b]).contains("crosses"));
        // a loop that folds back on itself along a line
        assert!(err(vec![vec![[0.0, 0.0], [2.0, 0.0], [1.0, 0.0]]]).contains("self-intersecting"));
    }
}
