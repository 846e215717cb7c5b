//! A static kd-tree over `[f64; D]` points for fixed-radius queries (each with its own radius):
//! the packer's neighbours and the background size field's point location. Built in O(n log n) by median
//! splits over an index permutation; queries visit only the boxes that meet the ball.
//! Written here because it is 100 lines, allocation-free to query, and deterministic.

/// Points of a leaf: small enough that scanning beats descending.
const LEAF: usize = 12;

/// Subtrees larger than this are built on two threads (rayon's join); below it, one thread
/// builds the whole subtree without copying nodes.
const PAR_BUILD: usize = 4096;

/// The tree: a permutation of point indices, split recursively at medians.
#[derive(Clone, Debug)]
pub struct KdTree<const D: usize> {
    /// The points in the permutation's order (`pts[k]` is point `idx[k]`), so that a leaf's
    /// points lie side by side in memory: a leaf scan had read them at random.
    pts: Vec<[f64; D]>,
    idx: Vec<u32>,
    nodes: Vec<Node>,
}

#[derive(Clone, Copy, Debug)]
struct Node {
    // leaf: [start, end) in idx; inner: split value, axis, children at nodes[left], nodes[left+1]
    start: u32,
    end: u32,
    split: f64,
    axis: u8,
    left: u32,
}

impl<const D: usize> KdTree<D> {
    /// Builds the tree over `pts` (copied). Subtrees of more than `PAR_BUILD` (4096) points are
    /// built in parallel; the tree (and so every query's order of visits) is the same for any
    /// thread count, since the splits are the same selections on the same ranges.
    pub fn new(pts: &[[f64; D]]) -> Self {
        let mut idx: Vec<u32> = (0..pts.len() as u32).collect();
        let nodes = build(pts, &mut idx, 0);
        let pts = idx.iter().map(|&i| pts[i as usize]).collect();
        KdTree { pts, idx, nodes }
    }

    /// Calls `f(j, d2)` for the points j of leaf `n` with squared distance d2 < r2 from `q`.
    #[inline]
    fn leaf_within(&self, n: Node, q: &[f64; D], r2: f64, f: &mut impl FnMut(u32, f64)) {
        let (s, e) = (n.start as usize, n.end as usize);
        for (p, &i) in self.pts[s..e].iter().zip(&self.idx[s..e]) {
            let mut d2 = 0.0;
            for d in 0..D {
                d2 += (p[d] - q[d]) * (p[d] - q[d]);
            }
            if d2 < r2 {
                f(i, d2);
            }
        }
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.pts.len()
    }

    /// True when the tree holds no point.
    pub fn is_empty(&self) -> bool {
        self.pts.is_empty()
    }

    /// Calls `f(j, d2)` for every point j with squared distance d2 < r^2 from `q`.
    #[inline]
    pub fn within(&self, q: &[f64; D], r: f64, mut f: impl FnMut(u32, f64)) {
        if self.pts.is_empty() {
            return;
        }
        let r2 = r * r;
        let mut stack = [0u32; 64];
        let mut top = 1usize;
        while top > 0 {
            top -= 1;
            let n = self.nodes[stack[top] as usize];
            if n.left == 0 {
                self.leaf_within(n, q, r2, &mut f);
                continue;
            }
            let diff = q[n.axis as usize] - n.split;
            // the left child holds coordinates <= split, the right >= split
            if diff <= r {
                stack[top] = n.left;
                top += 1;
            }
            if diff >= -r {
                stack[top] = n.left + 1;
                top += 1;
            }
        }
    }
}

/// The squared distance from `q` to the box `[lo, hi]` (0 inside). It never exceeds the squared
/// distance to a point of the box as the leaves compute it, in floating point too: each term is
/// a difference of the same coordinates with one of them moved towards `q`.
#[inline]
fn box_distance2<const D: usize>([lo, hi]: &[[f64; D]; 2], q: &[f64; D]) -> f64 {
    let mut d2 = 0.0;
    for d in 0..D {
        let o = (lo[d] - q[d]).max(q[d] - hi[d]).max(0.0);
        d2 += o * o;
    }
    d2
}

/// The nodes of the subtree over `idx` (which starts at `start` in the whole permutation), its
/// root first; children always follow their parent, as [`KdTree::node_minima`] needs.
fn build<const D: usize>(pts: &[[f64; D]], idx: &mut [u32], start: usize) -> Vec<Node> {
    let n = idx.len();
    if n <= PAR_BUILD {
        return build_serial(pts, idx, start);
    }
    let (axis, mid) = split(pts, idx, &mut Vec::with_capacity(n));
    let at = pts[idx[mid] as usize][axis];
    let (l, r) = idx.split_at_mut(mid);
    let (ln, rn) = rayon::join(|| build(pts, l, start), || build(pts, r, start + mid));
    // root, the two subtree roots, then the rest of each subtree: a subtree's node k > 0 moves
    // to 3 + k - 1 (left) or 3 + (left's length - 1) + k - 1 (right)
    let shift = |nd: Node, off: usize| Node {
        left: if nd.left == 0 {
            0
        } else {
            (nd.left as usize + off) as u32
        },
        ..nd
    };
    let (lo, ro) = (2, 2 + ln.len() - 1);
    let mut nodes = Vec::with_capacity(1 + ln.len() + rn.len());
    nodes.push(Node {
        start: start as u32,
        end: (start + n) as u32,
        split: at,
        axis: axis as u8,
        left: 1,
    });
    nodes.push(shift(ln[0], lo));
    nodes.push(shift(rn[0], ro));
    nodes.extend(ln[1..].iter().map(|&nd| shift(nd, lo)));
    nodes.extend(rn[1..].iter().map(|&nd| shift(nd, ro)));
    nodes
}

/// The widest extent of the points of `idx` and the median along it, selected into place
/// (ties by index, so that the permutation is the same on every run). The selection runs on
/// `keys`, each point's coordinate as an integer of the same order as `f64::total_cmp` beside
/// its index: contiguous and compared in two integer steps, where comparing through `idx` had
/// loaded two points and converted two floats at every comparison (two thirds of a build). The
/// outcome of every comparison, and so the permutation, is the same.
fn split<const D: usize>(
    pts: &[[f64; D]],
    idx: &mut [u32],
    keys: &mut Vec<(u64, u32)>,
) -> (usize, usize) {
    let mut lo = [f64::INFINITY; D];
    let mut hi = [f64::NEG_INFINITY; D];
    for &i in idx.iter() {
        let p = pts[i as usize];
        for d in 0..D {
            lo[d] = lo[d].min(p[d]);
            hi[d] = hi[d].max(p[d]);
        }
    }
    let axis = (0..D)
        .max_by(|&a, &b| (hi[a] - lo[a]).total_cmp(&(hi[b] - lo[b])))
        .unwrap_or(0);
    let mid = idx.len() / 2;
    keys.clear();
    keys.extend(idx.iter().map(|&i| (ordered(pts[i as usize][axis]), i)));
    keys.select_nth_unstable(mid);
    for (slot, &(_, i)) in idx.iter_mut().zip(keys.iter()) {
        *slot = i;
    }
    (axis, mid)
}

/// `x`'s bits as an unsigned integer whose order is `f64::total_cmp`'s: negatives reversed
/// below the positives.
#[inline]
fn ordered(x: f64) -> u64 {
    let b = x.to_bits();
    if b >> 63 == 1 {
        !b
    } else {
        b | (1 << 63)
    }
}

/// [`build`] on one thread: nodes are split in stack order, each pair of children appended.
fn build_serial<const D: usize>(pts: &[[f64; D]], idx: &mut [u32], start: usize) -> Vec<Node> {
    let mut nodes = vec![Node {
        start: start as u32,
        end: (start + idx.len()) as u32,
        split: 0.0,
        axis: 0,
        left: 0,
    }];
    let mut stack = vec![0usize];
    let mut keys = Vec::with_capacity(idx.len());
    while let Some(k) = stack.pop() {
        let Node {
            start: s, end: e, ..
        } = nodes[k];
        let (s, e) = (s as usize, e as usize);
        if e - s <= LEAF {
            continue;
        }
        let (axis, m) = split(pts, &mut idx[s - start..e - start], &mut keys);
        let mid = s + m;
        let left = nodes.len() as u32;
        nodes[k] = Node {
            start: s as u32,
            end: e as u32,
            split: pts[idx[mid - start] as usize][axis],
            axis: axis as u8,
            left,
        };
        for (a, b) in [(s, mid), (mid, e)] {
            nodes.push(Node {
                start: a as u32,
                end: b as u32,
                split: 0.0,
                axis: 0,
                left: 0,
            });
        }
        stack.push(left as usize);
        stack.push(left as usize + 1);
    }
    nodes
}

impl<const D: usize> KdTree<D> {
    /// The least of `w` over each node's points, for [`KdTree::min_weighted`].
    pub fn node_minima(&self, w: &[f64]) -> Vec<f64> {
        let mut m = vec![f64::INFINITY; self.nodes.len()];
        // Children follow their parent in `nodes`, so one backward pass sees them first.
        for n in (0..self.nodes.len()).rev() {
            let nd = self.nodes[n];
            m[n] = if nd.left == 0 {
                self.idx[nd.start as usize..nd.end as usize]
                    .iter()
                    .map(|&i| w[i as usize])
                    .fold(f64::INFINITY, f64::min)
            } else {
                m[nd.left as usize].min(m[nd.left as usize + 1])
            };
        }
        m
    }

    /// The greatest of `w` over each node's points, for [`KdTree::within_weighted`].
    pub fn node_maxima(&self, w: &[f64]) -> Vec<f64> {
        let neg: Vec<f64> = w.iter().map(|x| -x).collect();
        self.node_minima(&neg).into_iter().map(|x| -x).collect()
    }

    /// [`KdTree::within`] for a caller that keeps only the points nearer than `a + b w[j]`
    /// (a, b >= 0, a radius growing with each point's weight): a subtree is skipped when the
    /// distance from `q` to its points' box is at least `a + b` times its greatest `w`, so that
    /// a small radius is not searched as far as the largest weight could reach. Every point with
    /// d2 < min(r, a + b w[j])^2 is still visited, in floating point too: the box's distance
    /// never exceeds a point's, and the bound is widened by a relative 1e-12 against the
    /// rounding of a caller's own `a + b w[j]`. `maxima` is [`KdTree::node_maxima`] of `w`,
    /// `boxes` is [`KdTree::node_boxes`].
    #[allow(clippy::too_many_arguments)]
    pub fn within_weighted(
        &self,
        q: &[f64; D],
        r: f64,
        (a, b): (f64, f64),
        maxima: &[f64],
        boxes: &[[[f64; D]; 2]],
        mut f: impl FnMut(u32, f64),
    ) {
        if self.pts.is_empty() {
            return;
        }
        let r2 = r * r;
        let open = |n: u32| {
            let d2 = box_distance2(&boxes[n as usize], q);
            let reach = (a + b * maxima[n as usize]) * (1.0 + 1e-12);
            d2 < r2 && d2 < reach * reach
        };
        let mut stack = [0u32; 64];
        let mut top = 0usize;
        if open(0) {
            top = 1;
        }
        while top > 0 {
            top -= 1;
            let n = self.nodes[stack[top] as usize];
            if n.left == 0 {
                self.leaf_within(n, q, r2, &mut f);
                continue;
            }
            for c in [n.left, n.left + 1] {
                if open(c) {
                    stack[top] = c;
                    top += 1;
                }
            }
        }
    }

    /// The bounding box (least and greatest corner) of each node's points, for
    /// [`KdTree::min_weighted`].
    pub fn node_boxes(&self) -> Vec<[[f64; D]; 2]> {
        let mut b = vec![[[f64::INFINITY; D], [f64::NEG_INFINITY; D]]; self.nodes.len()];
        // Children follow their parent in `nodes`, so one backward pass sees them first.
        for n in (0..self.nodes.len()).rev() {
            let nd = self.nodes[n];
            let mut bx = [[f64::INFINITY; D], [f64::NEG_INFINITY; D]];
            let mut grow = |o: &[[f64; D]; 2]| {
                for d in 0..D {
                    bx[0][d] = bx[0][d].min(o[0][d]);
                    bx[1][d] = bx[1][d].max(o[1][d]);
                }
            };
            if nd.left == 0 {
                for &p in &self.pts[nd.start as usize..nd.end as usize] {
                    grow(&[p, p]);
                }
            } else {
                grow(&b[nd.left as usize]);
                grow(&b[nd.left as usize + 1]);
            }
            b[n] = bx;
        }
        b
    }

    /// min(`best`, min over points j of `w[j] + g |q - p_j|`), by branch and bound: a subtree is
    /// skipped when its least weight plus g times the distance from `q` to its points' box
    /// cannot go below the best so far. `minima` is [`KdTree::node_minima`] of `w`, `boxes`
    /// is [`KdTree::node_boxes`]; `g` > 0. (The splitting planes alone had bounded the
    /// distance so loosely that a point inside a circle of samples opened most of the tree.)
    pub fn min_weighted(
        &self,
        q: &[f64; D],
        w: &[f64],
        minima: &[f64],
        boxes: &[[[f64; D]; 2]],
        g: f64,
        best: f64,
    ) -> f64 {
        let mut best = best;
        if self.pts.is_empty() {
            return best;
        }
        let lower = |n: u32| minima[n as usize] + g * box_distance2(&boxes[n as usize], q).sqrt();
        // (node, a lower bound of its values); the more promising child on top.
        let mut stack = [(0u32, 0.0f64); 128];
        stack[0].1 = lower(0);
        let mut top = 1usize;
        while top > 0 {
            top -= 1;
            let (n, lb) = stack[top];
            if lb >= best {
                continue;
            }
            let nd = self.nodes[n as usize];
            if nd.left == 0 {
                let (s, e) = (nd.start as usize, nd.end as usize);
                for (p, &i) in self.pts[s..e].iter().zip(&self.idx[s..e]) {
                    let mut d2 = 0.0;
                    for d in 0..D {
                        d2 += (p[d] - q[d]) * (p[d] - q[d]);
                    }
                    best = best.min(w[i as usize] + g * d2.sqrt());
                }
                continue;
            }
            let (l, r) = (nd.left, nd.left + 1);
            let (bl, br) = (lower(l), lower(r));
            let (near, far) = if bl <= br {
                ((l, bl), (r, br))
            } else {
                ((r, br), (l, bl))
            };
            stack[top] = far;
            stack[top + 1] = near;
            top += 2;
        }
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A deterministic generator of numbers in [0, 1).
    fn lcg(mut s: u64) -> impl FnMut() -> f64 {
        move || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    /// The keyed selection puts every point where selecting through the index permutation
    /// with `total_cmp` (ties by index) had put it, so trees and their visits stay as they were;
    /// the keys order as `total_cmp` does, signed zeros and infinities included.
    #[test]
    fn keyed_selection_is_the_comparator_selection() {
        let special = [-f64::INFINITY, -1.5, -0.0, 0.0, 1e-300, 2.0, f64::INFINITY];
        for a in special {
            for b in special {
                assert_eq!(
                    ordered(a).cmp(&ordered(b)),
                    a.total_cmp(&b),
                    "{a} against {b}"
                );
            }
        }
        let mut rnd = lcg(99);
        for n in [2usize, 15, 17, 100, 1000, 5000] {
            // coarse coordinates, so that many ties fall to the index
            let pts: Vec<[f64; 2]> = (0..n)
                .map(|_| [(rnd() * 20.0).floor() - 10.0, rnd() - 0.5])
                .collect();
            let mut old: Vec<u32> = (0..n as u32).rev().collect();
            let mut new = old.clone();
            let (axis, mid) = split(&pts, &mut new, &mut Vec::new());
            old.select_nth_unstable_by(mid, |&a, &b| {
                pts[a as usize][axis]
                    .total_cmp(&pts[b as usize][axis])
                    .then(a.cmp(&b))
            });
            assert_eq!(old, new, "{n} points");
        }
    }

    /// The weighted search visits every point that the caller's growing radius keeps (and
    /// none beyond r), on weights spread over two orders of magnitude.
    #[test]
    fn within_weighted_keeps_what_within_keeps() {
        let mut rnd = lcg(7);
        let pts: Vec<[f64; 2]> = (0..3000).map(|_| [rnd(), rnd()]).collect();
        let w: Vec<f64> = pts.iter().map(|p| 0.002 + 0.2 * p[0] * p[0]).collect();
        let tree = KdTree::new(&pts);
        let (maxima, boxes) = (tree.node_maxima(&w), tree.node_boxes());
        for k in 0..300 {
            let q = pts[k * 7];
            let (r, a, b) = (0.1 * rnd(), 0.01 * rnd(), 0.5);
            let keep = |j: u32, d2: f64| {
                let s = a + b * w[j as usize];
                d2 < s * s
            };
            let mut all = Vec::new();
            tree.within(&q, r, |j, d2| {
                if keep(j, d2) {
                    all.push(j)
                }
            });
            let mut some = Vec::new();
            tree.within_weighted(&q, r, (a, b), &maxima, &boxes, |j, d2| {
                assert!(d2 < r * r);
                if keep(j, d2) {
                    some.push(j)
                }
            });
            all.sort_unstable();
            some.sort_unstable();
            assert_eq!(all, some, "query {k}");
        }
    }

    #[test]
    fn matches_brute_force() {
        let mut rnd = lcg(12345);
        let pts: Vec<[f64; 2]> = (0..3000).map(|_| [rnd(), rnd()]).collect();
        let t = KdTree::new(&pts);
        for k in 0..50 {
            let q = [rnd(), rnd()];
            let r = 0.01 + 0.002 * k as f64;
            let mut got = Vec::new();
            t.within(&q, r, |j, _| got.push(j));
            got.sort();
            let want: Vec<u32> = (0..pts.len() as u32)
                .filter(|&j| crate::geometry::dist2(pts[j as usize], q) < r * r)
                .collect();
            assert_eq!(got, want);
        }
    }

    /// The tree built in parallel visits points in the order of the one built on one thread,
    /// and both find what brute force finds.
    #[test]
    fn parallel_build_visits_as_the_serial_one() {
        let mut rnd = lcg(4242);
        let pts: Vec<[f64; 2]> = (0..5 * PAR_BUILD).map(|_| [rnd(), rnd()]).collect();
        let par = KdTree::new(&pts);
        let mut idx: Vec<u32> = (0..pts.len() as u32).collect();
        let nodes = build_serial(&pts, &mut idx, 0);
        let one = KdTree {
            pts: idx.iter().map(|&i| pts[i as usize]).collect(),
            idx,
            nodes,
        };
        assert_eq!(par.idx, one.idx);
        for k in 0..40 {
            let q = [rnd(), rnd()];
            let r = 0.005 + 0.003 * k as f64;
            let (mut a, mut b) = (Vec::new(), Vec::new());
            par.within(&q, r, |j, d2| a.push((j, d2)));
            one.within(&q, r, |j, d2| b.push((j, d2)));
            assert_eq!(a, b);
            let want = (0..pts.len())
                .filter(|&j| crate::geometry::dist2(pts[j], q) < r * r)
                .count();
            assert_eq!(a.len(), want);
        }
        let w: Vec<f64> = (0..pts.len()).map(|_| 0.1 * rnd()).collect();
        let (mp, bp) = (par.node_minima(&w), par.node_boxes());
        let (mo, bo) = (one.node_minima(&w), one.node_boxes());
        for k in 0..40 {
            let q = [rnd(), rnd()];
            assert_eq!(
                par.min_weighted(&q, &w, &mp, &bp, 0.3, 1.0),
                one.min_weighted(&q, &w, &mo, &bo, 0.3, 1.0),
                "query {k}"
            );
        }
    }

    #[test]
    fn min_weighted_matches_brute_force() {
        let mut rnd = lcg(777);
        let pts: Vec<[f64; 2]> = (0..2000).map(|_| [rnd(), rnd()]).collect();
        let w: Vec<f64> = (0..2000).map(|_| 0.1 * rnd()).collect();
        let t = KdTree::new(&pts);
        let m = t.node_minima(&w);
        let bx = t.node_boxes();
        for k in 0..200 {
            let q = [2.0 * rnd() - 0.5, 2.0 * rnd() - 0.5];
            let g = [0.1, 0.3, 2.0][k % 3];
            let cap = [f64::INFINITY, 0.05, 0.2][k % 3];
            let want = (0..pts.len())
                .map(|j| w[j] + g * crate::geometry::dist2(pts[j], q).sqrt())
                .fold(cap, f64::min);
            assert_eq!(t.min_weighted(&q, &w, &m, &bx, g, cap), want);
        }
    }
}
