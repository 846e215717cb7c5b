//! A bounding-volume tree over 3D boxes (the triangles of a domain's facets): the items whose
//! boxes overlap a box, those a segment may meet, and the nearest item within a limit. Each
//! query opens about log F nodes on a tidy surface, where the scans before cost every facet.

/// Items per leaf: scanning a few beats descending further.
const LEAF: usize = 4;

/// Relative slack on box tests: boxes are widened by this much of the tree's extent so that
/// rounding in a caller's exact test never loses an item the box test should have kept.
const SLACK: f64 = 1e-9;

/// An axis-aligned box, [min, max].
pub(crate) type Aabb = [[f64; 3]; 2];

/// The tree: a permutation of item indices, split at the median of the boxes' centres along the
/// widest axis. The children of an inner node are at `left` and `left + 1`.
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct BoxTree {
    idx: Vec<u32>,
    boxes: Vec<Aabb>,
    nodes: Vec<Node>,
    pad: f64,
}

#[derive(Clone, Copy, Debug, PartialEq)]
struct Node {
    bx: Aabb,
    start: u32,
    end: u32,
    /// 0 for a leaf (the root is node 0, so it is no one's child).
    left: u32,
}

/// The box of a triangle (or any point set).
pub(crate) fn box_of(pts: &[[f64; 3]]) -> Aabb {
    let mut b = [[f64::INFINITY; 3], [f64::NEG_INFINITY; 3]];
    for p in pts {
        for k in 0..3 {
            b[0][k] = b[0][k].min(p[k]);
            b[1][k] = b[1][k].max(p[k]);
        }
    }
    b
}

fn union(a: &Aabb, b: &Aabb) -> Aabb {
    let mut u = *a;
    for k in 0..3 {
        u[0][k] = u[0][k].min(b[0][k]);
        u[1][k] = u[1][k].max(b[1][k]);
    }
    u
}

fn overlaps(a: &Aabb, b: &Aabb, pad: f64) -> bool {
    (0..3).all(|k| a[0][k] <= b[1][k] + pad && b[0][k] <= a[1][k] + pad)
}

/// Squared distance from `p` to a box (0 inside).
fn box_dist2(b: &Aabb, p: [f64; 3]) -> f64 {
    (0..3)
        .map(|k| {
            let d = (b[0][k] - p[k]).max(p[k] - b[1][k]).max(0.0);
            d * d
        })
        .sum()
}

/// True when the segment p-q may meet the box widened by `pad` (slab test).
fn segment_meets(b: &Aabb, p: [f64; 3], q: [f64; 3], pad: f64) -> bool {
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for k in 0..3 {
        let (lo, hi) = (b[0][k] - pad, b[1][k] + pad);
        let d = q[k] - p[k];
        if d == 0.0 {
            if p[k] < lo || p[k] > hi {
                return false;
            }
            continue;
        }
        let (mut a, mut c) = ((lo - p[k]) / d, (hi - p[k]) / d);
        if a > c {
            std::mem::swap(&mut a, &mut c);
        }
        t0 = t0.max(a);
        t1 = t1.min(c);
        if t0 > t1 {
            return false;
        }
    }
    true
}

impl BoxTree {
    /// Builds the tree over `boxes`.
    pub(crate) fn new(boxes: Vec<Aabb>) -> BoxTree {
        let mut t = BoxTree {
            idx: (0..boxes.len() as u32).collect(),
            boxes,
            nodes: Vec::new(),
            pad: 0.0,
        };
        if t.boxes.is_empty() {
            return t;
        }
        t.nodes.push(Node {
            bx: t.boxes[0],
            start: 0,
            end: t.idx.len() as u32,
            left: 0,
        });
        let mut stack = vec![0usize];
        while let Some(n) = stack.pop() {
            let (s, e) = (t.nodes[n].start as usize, t.nodes[n].end as usize);
            let bx = t.idx[s..e]
                .iter()
                .fold(t.boxes[t.idx[s] as usize], |a, &i| {
                    union(&a, &t.boxes[i as usize])
                });
            t.nodes[n].bx = bx;
            if e - s <= LEAF {
                continue;
            }
            let ax = (0..3)
                .max_by(|&a, &b| (bx[1][a] - bx[0][a]).total_cmp(&(bx[1][b] - bx[0][b])))
                .unwrap_or(0);
            let boxes = &t.boxes;
            let centre = |i: u32| boxes[i as usize][0][ax] + boxes[i as usize][1][ax];
            let m = (s + e) / 2;
            // ties by index, so the tree (and every query's order) is one for one input
            t.idx[s..e].select_nth_unstable_by(m - s, |&a, &b| {
                centre(a).total_cmp(&centre(b)).then(a.cmp(&b))
            });
            let left = t.nodes.len();
            t.nodes[n].left = left as u32;
            for (a, b) in [(s, m), (m, e)] {
                t.nodes.push(Node {
                    bx,
                    start: a as u32,
                    end: b as u32,
                    left: 0,
                });
            }
            stack.push(left);
            stack.push(left + 1);
        }
        let r = t.nodes[0].bx;
        let extent = (0..3).map(|k| r[1][k] - r[0][k]).fold(0.0, f64::max);
        let scale = (0..3)
            .map(|k| r[0][k].abs().max(r[1][k].abs()))
            .fold(extent, f64::max);
        t.pad = SLACK * scale;
        t
    }

    /// The box of every item (empty for no item).
    pub(crate) fn bounds(&self) -> Aabb {
        self.nodes
            .first()
            .map_or([[f64::INFINITY; 3], [f64::NEG_INFINITY; 3]], |n| n.bx)
    }

    /// The box of item `i`.
    pub(crate) fn item_box(&self, i: usize) -> &Aabb {
        &self.boxes[i]
    }

    fn walk(&self, mut open: impl FnMut(&Aabb) -> bool, mut visit: impl FnMut(u32)) {
        if self.nodes.is_empty() {
            return;
        }
        let mut stack = vec![0usize];
        while let Some(n) = stack.pop() {
            let node = self.nodes[n];
            if !open(&node.bx) {
                continue;
            }
            if node.left == 0 {
                for &i in &self.idx[node.start as usize..node.end as usize] {
                    if open(&self.boxes[i as usize]) {
                        visit(i);
                    }
                }
            } else {
                stack.push(node.left as usize + 1);
                stack.push(node.left as usize);
            }
        }
    }

    /// Calls `visit` with every item whose box overlaps `bx` (touching counts).
    pub(crate) fn overlapping(&self, bx: &Aabb, visit: impl FnMut(u32)) {
        let pad = self.pad;
        self.walk(|b| overlaps(b, bx, pad), visit);
    }

    /// Calls `visit` with every item whose box the segment p-q may meet.
    pub(crate) fn along_segment(&self, p: [f64; 3], q: [f64; 3], visit: impl FnMut(u32)) {
        let pad = self.pad;
        self.walk(|b| segment_meets(b, p, q, pad), visit);
    }

    /// The least `dist(i)` over the items, or `limit` when none is nearer; boxes farther than
    /// the best so far are skipped, nearer children first.
    pub(crate) fn nearest(&self, p: [f64; 3], limit: f64, dist: impl Fn(u32) -> f64) -> f64 {
        let mut best = limit;
        if self.nodes.is_empty() {
            return best;
        }
        let far = |b: &Aabb, best: f64| {
            let d = box_dist2(b, p).sqrt();
            d > best * (1.0 + 1e-12) + self.pad
        };
        let mut stack = vec![0usize];
        while let Some(n) = stack.pop() {
            let node = self.nodes[n];
            if far(&node.bx, best) {
                continue;
            }
            if node.left == 0 {
                for &i in &self.idx[node.start as usize..node.end as usize] {
                    if !far(&self.boxes[i as usize], best) {
                        best = best.min(dist(i));
                    }
                }
            } else {
                let (a, b) = (node.left as usize, node.left as usize + 1);
                let (da, db) = (
                    box_dist2(&self.nodes[a].bx, p),
                    box_dist2(&self.nodes[b].bx, p),
                );
                if da <= db {
                    stack.push(b);
                    stack.push(a);
                } else {
                    stack.push(a);
                    stack.push(b);
                }
            }
        }
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn queries_match_a_scan() {
        let boxes: Vec<Aabb> = (0..50)
            .map(|i| {
                let x = (i as f64 * 0.37).fract() * 10.0;
                let y = (i as f64 * 0.61).fract() * 10.0;
                let z = (i as f64 * 0.13).fract() * 10.0;
                [[x, y, z], [x + 0.5, y + 0.7, z + 0.3]]
            })
            .collect();
        let t = BoxTree::new(boxes.clone());
        let q = [[2.0, 2.0, 2.0], [5.0, 6.0, 4.0]];
        let mut got = Vec::new();
        t.overlapping(&q, |i| got.push(i));
        got.sort();
        let want: Vec<u32> = (0..50u32)
            .filter(|&i| overlaps(&boxes[i as usize], &q, t.pad))
            .collect();
        assert_eq!(got, want);
        let p = [3.0, 9.0, 1.0];
        let d = |i: u32| box_dist2(&boxes[i as usize], p).sqrt();
        let scan = (0..50u32).map(d).fold(f64::INFINITY, f64::min);
        assert_eq!(t.nearest(p, 100.0, d), scan);
        let mut hit = Vec::new();
        t.along_segment([0.0; 3], [10.0; 3], |i| hit.push(i));
        assert!(hit
            .iter()
            .all(|&i| segment_meets(&boxes[i as usize], [0.0; 3], [10.0; 3], 1e-6)));
    }
}
