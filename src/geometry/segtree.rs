//! A bounding-volume tree over the boundary segments of a domain: nearest-segment queries that
//! prune by distance, the even-odd ray count of the inside test, and the pairs of segments whose
//! boxes overlap. Every query costs about the log of the segment count on tidy outlines, where
//! horizontal bands had cost the square root of it, and the whole outline on a circle.

use super::polygon::{closest_on_segment, dist2};
use super::predicates::orient2d;

/// Segments per leaf: small enough that scanning beats descending.
const LEAF: usize = 8;

/// Relative slack on the pruning distances: a closest point is computed with rounding, a few
/// ulps off its segment and its box, so a box is skipped only when it is clearly farther.
const SLACK: f64 = 1e-10;

/// The tree: a permutation of segment indices, split recursively at medians of the boxes'
/// centres along the wider axis. Children of node n sit at `left` and `left + 1`.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct SegTree {
    idx: Vec<u32>,
    nodes: Vec<Node>,
}

#[derive(Clone, Copy, Debug, PartialEq)]
struct Node {
    /// [xmin, ymin, xmax, ymax] of the node's segments.
    bx: [f64; 4],
    start: u32,
    end: u32,
    /// 0 for a leaf (the root is node 0, so no child is).
    left: u32,
}

fn seg_box(a: [f64; 2], b: [f64; 2]) -> [f64; 4] {
    [
        a[0].min(b[0]),
        a[1].min(b[1]),
        a[0].max(b[0]),
        a[1].max(b[1]),
    ]
}

/// The squared distance from `p` to a box (0 inside).
#[inline]
fn box_dist2(bx: &[f64; 4], p: [f64; 2]) -> f64 {
    let dx = (bx[0] - p[0]).max(p[0] - bx[2]).max(0.0);
    let dy = (bx[1] - p[1]).max(p[1] - bx[3]).max(0.0);
    dx * dx + dy * dy
}

impl SegTree {
    /// Builds the tree over segments given by their ends.
    pub(crate) fn new(ends: &[([f64; 2], [f64; 2])]) -> SegTree {
        let boxes: Vec<[f64; 4]> = ends.iter().map(|&(a, b)| seg_box(a, b)).collect();
        let centre = |k: u32, ax: usize| {
            let b = &boxes[k as usize];
            0.5 * (b[ax] + b[ax + 2])
        };
        let mut t = SegTree {
            idx: (0..ends.len() as u32).collect(),
            nodes: Vec::new(),
        };
        let union = |ids: &[u32]| {
            let mut u = [
                f64::INFINITY,
                f64::INFINITY,
                f64::NEG_INFINITY,
                f64::NEG_INFINITY,
            ];
            for &k in ids {
                let b = &boxes[k as usize];
                u = [
                    u[0].min(b[0]),
                    u[1].min(b[1]),
                    u[2].max(b[2]),
                    u[3].max(b[3]),
                ];
            }
            u
        };
        t.nodes.push(Node {
            bx: union(&t.idx),
            start: 0,
            end: ends.len() as u32,
            left: 0,
        });
        let mut stack = vec![0usize];
        while let Some(n) = stack.pop() {
            let Node { start, end, bx, .. } = t.nodes[n];
            let (s, e) = (start as usize, end as usize);
            if e - s <= LEAF {
                continue;
            }
            let ax = if bx[2] - bx[0] >= bx[3] - bx[1] { 0 } else { 1 };
            let mid = (s + e) / 2;
            t.idx[s..e].select_nth_unstable_by(mid - s, |&i, &j| {
                centre(i, ax).total_cmp(&centre(j, ax)).then(i.cmp(&j))
            });
            let left = t.nodes.len() as u32;
            t.nodes[n].left = left;
            for (a, b) in [(s, mid), (mid, e)] {
                t.nodes.push(Node {
                    bx: union(&t.idx[a..b]),
                    start: a as u32,
                    end: b as u32,
                    left: 0,
                });
            }
            stack.push(left as usize);
            stack.push(left as usize + 1);
        }
        t
    }

    /// The least (squared distance, index) over the segments that `keep` accepts and whose
    /// squared distance from `p` is below `best2` (ties to the lowest index), with the closest
    /// point; `None` when there is none. `seg(k)` gives segment k's ends.
    #[inline]
    pub(crate) fn nearest(
        &self,
        p: [f64; 2],
        best2: f64,
        seg: impl Fn(usize) -> ([f64; 2], [f64; 2]),
        keep: impl Fn(usize) -> bool,
    ) -> Option<(f64, usize, [f64; 2])> {
        let mut best: Option<(f64, usize, [f64; 2])> = None;
        let mut bound = best2;
        // (node, squared distance of its box), the nearer child on top
        let mut stack = [(0u32, 0.0f64); 96];
        let mut top = 1;
        stack[0].1 = box_dist2(&self.nodes[0].bx, p);
        while top > 0 {
            top -= 1;
            let (n, d2) = stack[top];
            if d2 > bound * (1.0 + SLACK) {
                continue;
            }
            let nd = &self.nodes[n as usize];
            if nd.left == 0 {
                for &k in &self.idx[nd.start as usize..nd.end as usize] {
                    let k = k as usize;
                    if !keep(k) {
                        continue;
                    }
                    let (a, b) = seg(k);
                    let q = closest_on_segment(a, b, p);
                    let d = dist2(p, q);
                    let better = match best {
                        None => d < bound,
                        Some((bd, bk, _)) => d < bd || (d == bd && k < bk),
                    };
                    if better {
                        best = Some((d, k, q));
                        bound = d;
                    }
                }
                continue;
            }
            let (l, r) = (nd.left, nd.left + 1);
            let dl = box_dist2(&self.nodes[l as usize].bx, p);
            let dr = box_dist2(&self.nodes[r as usize].bx, p);
            let (near, far) = if dl <= dr {
                ((l, dl), (r, dr))
            } else {
                ((r, dr), (l, dl))
            };
            stack[top] = far;
            stack[top + 1] = near;
            top += 2;
        }
        best
    }

    /// The parity of the segments that a ray from `p` towards +x crosses (the even-odd rule,
    /// with exact orientations): only the boxes that the ray meets are opened.
    #[inline]
    pub(crate) fn ray_parity(
        &self,
        p: [f64; 2],
        seg: impl Fn(usize) -> ([f64; 2], [f64; 2]),
    ) -> bool {
        let mut inside = false;
        let mut stack = [0u32; 64];
        let mut top = 1;
        while top > 0 {
            top -= 1;
            let nd = &self.nodes[stack[top] as usize];
            if !(nd.bx[1] <= p[1] && p[1] <= nd.bx[3] && p[0] <= nd.bx[2]) {
                continue;
            }
            if nd.left == 0 {
                for &k in &self.idx[nd.start as usize..nd.end as usize] {
                    let (a, b) = seg(k as usize);
                    if (a[1] > p[1]) != (b[1] > p[1]) {
                        // the crossing is to the right of p when p is left of the upward edge
                        let o = orient2d(a, b, p);
                        if (b[1] > a[1]) == (o > 0.0) {
                            inside = !inside;
                        }
                    }
                }
                continue;
            }
            stack[top] = nd.left;
            stack[top + 1] = nd.left + 1;
            top += 2;
        }
        inside
    }

    /// Calls `f(k)` for every segment whose box meets the closed box `bx`.
    #[inline]
    pub(crate) fn overlapping(
        &self,
        bx: [f64; 4],
        seg: impl Fn(usize) -> ([f64; 2], [f64; 2]),
        mut f: impl FnMut(usize),
    ) {
        let meets = |b: &[f64; 4]| b[0] <= bx[2] && bx[0] <= b[2] && b[1] <= bx[3] && bx[1] <= b[3];
        let mut stack = [0u32; 64];
        let mut top = 1;
        while top > 0 {
            top -= 1;
            let nd = &self.nodes[stack[top] as usize];
            if !meets(&nd.bx) {
                continue;
            }
            if nd.left == 0 {
                for &k in &self.idx[nd.start as usize..nd.end as usize] {
                    let (a, b) = seg(k as usize);
                    if meets(&seg_box(a, b)) {
                        f(k as usize);
                    }
                }
                continue;
            }
            stack[top] = nd.left;
            stack[top + 1] = nd.left + 1;
            top += 2;
        }
    }
}
