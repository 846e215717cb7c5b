//! A background mesh with nodal sizes, interpolated linearly and located through a bucket grid:
//! how the adaptive loop hands its new sizes (eq. 16) to the bubble packer, and how a
//! `background = "previous.msh"` field is read. `grade` limits |grad h| along mesh edges.

use crate::geometry::kdtree::KdTree;
use crate::{Error, Result};
use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// A simplex mesh in `D` dimensions with a size at each node.
#[derive(Clone, Debug)]
pub struct Background<const D: usize> {
    nodes: Vec<[f64; D]>,
    simplices: Vec<u32>,
    sizes: Vec<f64>,
    /// Simplex centroids, for point location.
    centroids: KdTree<D>,
    /// Shortest and longest simplex diameter: a simplex that contains p has its centroid
    /// within its diameter of p, so location searches balls from the one to the other.
    diam: (f64, f64),
}

impl<const D: usize> Background<D> {
    /// Builds the field from nodes, simplices (`D + 1` indices each) and nodal sizes. Sizes must
    /// be positive and finite; `origin` names the source in errors.
    pub fn new(
        nodes: Vec<[f64; D]>,
        simplices: Vec<u32>,
        sizes: Vec<f64>,
        origin: &str,
    ) -> Result<Self> {
        if nodes.len() != sizes.len() {
            return Err(Error::input(format!(
                "{origin}: {} nodes but {} sizes",
                nodes.len(),
                sizes.len()
            )));
        }
        if simplices.is_empty() {
            return Err(Error::input(format!(
                "{origin}: the background mesh has no elements"
            )));
        }
        if let Some(i) = sizes.iter().position(|h| !(*h > 0.0 && h.is_finite())) {
            return Err(Error::input(format!(
                "{origin}: size {} at node {} is not a positive finite length",
                sizes[i],
                i + 1
            )));
        }
        if let Some(i) = nodes.iter().position(|p| p.iter().any(|x| !x.is_finite())) {
            return Err(Error::input(format!(
                "{origin}: node {} has a non-finite coordinate",
                i + 1
            )));
        }
        if let Some(&v) = simplices.iter().find(|&&v| v as usize >= nodes.len()) {
            return Err(Error::input(format!(
                "{origin}: element refers to node {} of {}",
                v + 1,
                nodes.len()
            )));
        }
        let (centroids, diam) = centroid_index(&nodes, &simplices);
        Ok(Background {
            nodes,
            simplices,
            sizes,
            centroids,
            diam,
        })
    }

    /// The nodes.
    pub fn nodes(&self) -> &[[f64; D]] {
        &self.nodes
    }

    /// The simplices, D + 1 node indices each.
    pub fn simplices(&self) -> &[u32] {
        &self.simplices
    }

    /// The nodal sizes.
    pub fn sizes(&self) -> &[f64] {
        &self.sizes
    }

    /// The interpolated size at `p`: in the simplex that contains it (the lowest-numbered
    /// one found, on a shared face), or, outside the mesh, in the nearest simplex clamped to
    /// its nodes' range. Balls around `p` double from the shortest simplex diameter until a
    /// containing simplex is found, so the cost follows the local element size.
    pub fn eval(&self, p: &[f64; D]) -> f64 {
        self.eval_near(p, self.diam.0)
    }

    /// [`Background::eval`] with the search starting from a ball of radius `hint` (the size
    /// expected there): much fewer searches on strongly graded meshes.
    pub fn eval_near(&self, p: &[f64; D], hint: f64) -> f64 {
        let mut r = hint.clamp(self.diam.0, self.diam.1.max(self.diam.0));
        let mut best = (f64::NEG_INFINITY, [0.0; 4], usize::MAX);
        loop {
            let mut inside: Option<(usize, [f64; 4])> = None;
            self.centroids.within(p, r, |s, _| {
                let s = s as usize;
                let (lam, minl) = self.barycentric(s, p);
                if minl >= -1e-10 {
                    if inside.is_none_or(|(k, _)| s < k) {
                        inside = Some((s, lam));
                    }
                } else if minl > best.0 || (minl == best.0 && s < best.2) {
                    best = (minl, lam, s);
                }
            });
            if let Some((s, lam)) = inside {
                return self.interpolate(s, lam);
            }
            // Nodes far apart (1e300) make the longest diameter infinite: the ball that
            // took in everything has been searched.
            if r > self.diam.1 || r == f64::INFINITY {
                break;
            }
            r *= 2.0;
        }
        if best.2 == usize::MAX {
            // farther than any simplex: the nearest node's size
            let mut near = (f64::INFINITY, 0);
            for (i, q) in self.nodes.iter().enumerate() {
                let d = crate::geometry::dist2(*q, *p);
                if d < near.0 {
                    near = (d, i);
                }
            }
            return self.sizes[near.1];
        }
        self.interpolate(best.2, best.1)
    }

    fn interpolate(&self, s: usize, lam: [f64; 4]) -> f64 {
        let simplex = &self.simplices[s * (D + 1)..(s + 1) * (D + 1)];
        // clamp outside points to the simplex so that the value stays within its nodes' range
        let mut lam = lam;
        let mut sum = 0.0;
        for l in lam.iter_mut().take(D + 1) {
            *l = l.max(0.0);
            sum += *l;
        }
        (0..=D)
            .map(|k| lam[k] / sum * self.sizes[simplex[k] as usize])
            .sum()
    }

    /// `eval_near` from a slice of length D (for callers generic over the dimension).
    pub fn eval_slice(&self, p: &[f64], hint: f64) -> f64 {
        let mut q = [0.0; D];
        q.copy_from_slice(&p[..D]);
        self.eval_near(&q, hint)
    }

    fn barycentric(&self, s: usize, p: &[f64; D]) -> ([f64; 4], f64) {
        let v = &self.simplices[s * (D + 1)..(s + 1) * (D + 1)];
        let x0 = self.nodes[v[0] as usize];
        // solve [x1-x0 ... xD-x0] lam' = p - x0 by Cramer's rule (D <= 3)
        let mut m = [[0.0; 3]; 3];
        let mut r = [0.0; 3];
        for i in 0..D {
            for j in 0..D {
                m[i][j] = self.nodes[v[j + 1] as usize][i] - x0[i];
            }
            r[i] = p[i] - x0[i];
        }
        let mut lam = [0.0; 4];
        if D == 2 {
            let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
            lam[1] = (r[0] * m[1][1] - m[0][1] * r[1]) / det;
            lam[2] = (m[0][0] * r[1] - r[0] * m[1][0]) / det;
        } else {
            let det3 = |a: [[f64; 3]; 3]| {
                a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1])
                    - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
                    + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0])
            };
            let det = det3(m);
            for k in 0..3 {
                let mut a = m;
                for i in 0..3 {
                    a[i][k] = r[i];
                }
                lam[k + 1] = det3(a) / det;
            }
        }
        lam[0] = 1.0 - lam[1..=D].iter().sum::<f64>();
        let minl = lam[..=D].iter().copied().fold(f64::INFINITY, f64::min);
        (
            lam,
            if minl.is_nan() {
                f64::NEG_INFINITY
            } else {
                minl
            },
        )
    }

    fn edges(&self) -> Vec<(u32, u32)> {
        let mut e: Vec<(u32, u32)> = Vec::with_capacity(self.simplices.len() * D);
        for s in self.simplices.chunks_exact(D + 1) {
            for i in 0..=D {
                for j in i + 1..=D {
                    e.push((s[i].min(s[j]), s[i].max(s[j])));
                }
            }
        }
        e.sort_unstable();
        e.dedup();
        e
    }

    /// The largest |h_i - h_j| / |x_i - x_j| over the mesh edges.
    pub fn max_gradient(&self) -> f64 {
        self.edges()
            .iter()
            .map(|&(a, b)| {
                let l =
                    crate::geometry::dist2(self.nodes[a as usize], self.nodes[b as usize]).sqrt();
                (self.sizes[a as usize] - self.sizes[b as usize]).abs() / l
            })
            .fold(0.0, f64::max)
    }

    /// Limits the growth of h along edges to `grading`: h_j <= h_i + grading |x_i - x_j|, the
    /// smallest field above the given one with that property on the mesh graph (a Dijkstra
    /// sweep from the smallest sizes, so each node is settled once).
    pub fn grade(&mut self, grading: f64) {
        if !(grading > 0.0 && grading.is_finite()) {
            return;
        }
        let n = self.nodes.len();
        let mut adj_start = vec![0u32; n + 1];
        let edges = self.edges();
        for &(a, b) in &edges {
            adj_start[a as usize + 1] += 1;
            adj_start[b as usize + 1] += 1;
        }
        for i in 0..n {
            adj_start[i + 1] += adj_start[i];
        }
        let mut fill = adj_start.clone();
        let mut adj = vec![0u32; edges.len() * 2];
        for &(a, b) in &edges {
            adj[fill[a as usize] as usize] = b;
            fill[a as usize] += 1;
            adj[fill[b as usize] as usize] = a;
            fill[b as usize] += 1;
        }
        #[derive(PartialEq)]
        struct Item(f64, u32);
        impl Eq for Item {}
        impl PartialOrd for Item {
            fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
                Some(self.cmp(o))
            }
        }
        impl Ord for Item {
            fn cmp(&self, o: &Self) -> Ordering {
                o.0.total_cmp(&self.0).then(o.1.cmp(&self.1))
            }
        }
        let mut heap: BinaryHeap<Item> = (0..n as u32)
            .map(|i| Item(self.sizes[i as usize], i))
            .collect();
        let mut done = vec![false; n];
        while let Some(Item(h, i)) = heap.pop() {
            if done[i as usize] || h > self.sizes[i as usize] {
                continue;
            }
            done[i as usize] = true;
            for &j in &adj[adj_start[i as usize] as usize..adj_start[i as usize + 1] as usize] {
                let l =
                    crate::geometry::dist2(self.nodes[i as usize], self.nodes[j as usize]).sqrt();
                let cand = h + grading * l;
                if cand < self.sizes[j as usize] {
                    self.sizes[j as usize] = cand;
                    heap.push(Item(cand, j));
                }
            }
        }
    }
}

/// The centroid of every simplex in a kd-tree, and the shortest and longest simplex diameter.
fn centroid_index<const D: usize>(
    nodes: &[[f64; D]],
    simplices: &[u32],
) -> (KdTree<D>, (f64, f64)) {
    let mut cents = Vec::with_capacity(simplices.len() / (D + 1));
    let (mut dmin, mut dmax) = (f64::INFINITY, 0.0f64);
    for s in simplices.chunks_exact(D + 1) {
        let mut c = [0.0; D];
        for &v in s {
            for k in 0..D {
                c[k] += nodes[v as usize][k] / (D + 1) as f64;
            }
        }
        let mut d2: f64 = 0.0;
        for i in 0..=D {
            for j in i + 1..=D {
                d2 = d2.max(crate::geometry::dist2(
                    nodes[s[i] as usize],
                    nodes[s[j] as usize],
                ));
            }
        }
        dmin = dmin.min(d2.sqrt());
        dmax = dmax.max(d2.sqrt());
        cents.push(c);
    }
    (KdTree::new(&cents), (dmin.max(f64::MIN_POSITIVE), dmax))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(n: usize, f: impl Fn([f64; 2]) -> f64) -> Background<2> {
        let mut nodes = Vec::new();
        for j in 0..=n {
            for i in 0..=n {
                nodes.push([i as f64 / n as f64, j as f64 / n as f64]);
            }
        }
        let mut tris = Vec::new();
        let id = |i: usize, j: usize| (j * (n + 1) + i) as u32;
        for j in 0..n {
            for i in 0..n {
                tris.extend([
                    id(i, j),
                    id(i + 1, j),
                    id(i + 1, j + 1),
                    id(i, j),
                    id(i + 1, j + 1),
                    id(i, j + 1),
                ]);
            }
        }
        let sizes = nodes.iter().map(|&p| f(p)).collect();
        Background::new(nodes, tris, sizes, "test").unwrap()
    }

    /// Found by fuzzing (a damaged .msh as background): a node at -5e303 made the longest
    /// diameter infinite, and the location search doubled its ball for ever.
    #[test]
    fn far_nodes_end_the_search_and_non_finite_nodes_are_refused() {
        let nodes = vec![[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, -5.5e303]];
        let b = Background::new(nodes, vec![0, 1, 2, 1, 3, 2], vec![0.1; 4], "bg.msh").unwrap();
        assert_eq!(b.eval(&[0.2, 0.2]), 0.1);
        assert_eq!(b.eval(&[-3.0, 7.0]), 0.1);
        let nodes = vec![[0.0, 0.0], [1.0, 0.0], [f64::NAN, 1.0]];
        let e = Background::new(nodes, vec![0, 1, 2], vec![0.1; 3], "bg.msh").unwrap_err();
        assert_eq!(e.to_string(), "bg.msh: node 3 has a non-finite coordinate");
    }

    #[test]
    fn linear_fields_are_reproduced() {
        let b = square(7, |p| 1.0 + 2.0 * p[0] + 3.0 * p[1]);
        for p in [[0.13, 0.77], [0.5, 0.5], [0.999, 0.001], [0.0, 0.0]] {
            assert!((b.eval(&p) - (1.0 + 2.0 * p[0] + 3.0 * p[1])).abs() < 1e-12);
        }
        // outside: clamped to the nearest element's range
        let v = b.eval(&[1.5, 0.5]);
        assert!((1.0..=6.0 + 1e-12).contains(&v));
    }

    #[test]
    fn grading_bounds_the_slope_and_keeps_small_sizes() {
        let mut b = square(20, |p| if p[0] < 0.5 { 0.01 } else { 1.0 });
        b.grade(0.3);
        assert!(b.max_gradient() <= 0.3 + 1e-9);
        assert!((b.eval(&[0.25, 0.5]) - 0.01).abs() < 1e-12);
        assert!((b.eval(&[1.0, 0.5]) - (0.01 + 0.3 * 0.55)).abs() < 1e-9);
    }

    #[test]
    fn bad_sizes_are_named() {
        let e = Background::<2>::new(
            vec![[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]],
            vec![0, 1, 2],
            vec![1.0, -2.0, 1.0],
            "bg.msh",
        );
        assert_eq!(
            e.unwrap_err().to_string(),
            "bg.msh: size -2 at node 2 is not a positive finite length"
        );
    }
}
