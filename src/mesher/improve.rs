//! Local work on the 2D triangulation once the bubbles are joined: ODT smoothing followed by
//! Lawson flips on one triangle-adjacency structure (instead of a new triangulation after every
//! sweep), then the quality stage for the few bad elements packing leaves: flips that raise the
//! worse radius ratio of two triangles and node moves that raise the worst one of a star.
//! Boundary edges never flip and boundary nodes only slide along their own segment, so the mesh
//! stays conforming; every move keeps every triangle positively oriented (exact predicate).

use crate::delaunay::d2::{Adjacent, NO_TRIANGLE};
use crate::geometry::predicates::{incircle, orient2d};
use crate::geometry::Domain2;
use crate::mesh::topology::NodeElements;
use crate::packing::{Bubbles, Constraint};

const NONE: u32 = NO_TRIANGLE;

/// Elements under this radius ratio are worked on by the quality stage. With 0.9 the worst q
/// of 100 random polygons rose from a median 0.627 to 0.826 (Gmsh 0.709) and their mean q
/// stayed (0.9806); other bounds are not compared yet.
pub(crate) const Q_BAD: f64 = 0.9;

/// Rounds of flips and node moves on the elements still bad (a round that changes nothing
/// ends the stage early); not measured against other counts yet.
const ROUNDS: usize = 4;

/// Bad elements still under this radius ratio after flips and moves try a flip and a node
/// more: above the right isosceles corner triangle (0.828), which a split with the fan
/// placement mends on the square (worst q 0.828 -> 0.906); not compared with other bounds yet.
const Q_SPLIT: f64 = 0.85;

/// What the stage may do with a node.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Kind {
    /// An interior node: moves anywhere its star stays valid.
    Free,
    /// A boundary node on segment k: slides along it.
    Slide(u32),
    /// A corner or a pinned node.
    Held,
}

/// What `try_edge` does with an edge of a bad triangle, cheapest first: the fan placement
/// costs Lawson's flips and two sweeps of node moves over its ring, so it runs only where a
/// plain split failed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Trial {
    /// A flip, with the nodes of both new triangles' stars moved.
    Flip,
    /// A split at the midpoint, with the new node's ring moved.
    Split,
    /// A split whose new node opens a fan (improve_split).
    Fan,
}

/// Triangles (counter-clockwise), their neighbours and the node positions.
#[derive(Clone, Debug)]
pub(crate) struct Triangulation {
    pub pos: Vec<[f64; 2]>,
    pub tri: Vec<[u32; 3]>,
    pub nbr: Vec<[u32; 3]>,
    /// A triangle of each node (kept up to date by flips and splits): where its star starts.
    vt: Vec<u32>,
    /// While a trial runs, what it changed, oldest first, so that it can be undone.
    journal: Option<Vec<Undo>>,
}

/// One change of a trial, as the state before it.
#[derive(Clone, Copy, Debug)]
enum Undo {
    Tri(u32, [u32; 3], [u32; 3]),
    Pos(u32, [f64; 2]),
    Vt(u32, u32),
}

/// q = 2 r_in / r_circ = 16 A^2 / (perimeter la lb lc), the referee's formula; negative for an
/// inverted triangle, 0 for a flat one.
#[inline]
pub(crate) fn tri_q(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    let d = |p: [f64; 2], q: [f64; 2]| ((q[0] - p[0]).powi(2) + (q[1] - p[1]).powi(2)).sqrt();
    let (la, lb, lc) = (d(b, c), d(c, a), d(a, b));
    let area2 = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
    if area2 <= 0.0 {
        return if area2 < 0.0 { -1.0 } else { 0.0 };
    }
    4.0 * area2 * area2 / ((la + lb + lc) * la * lb * lc)
}

/// The flip of the edge opposite corner k of triangle t, as corners: t = (a, b, c), its
/// neighbour u = (d, c, b) with d at index j; None at the boundary.
#[derive(Clone, Copy)]
struct Quad {
    t: usize,
    u: usize,
    k: usize,
    j: usize,
    v: [u32; 4],
}

impl Triangulation {
    pub fn new(pos: Vec<[f64; 2]>, adj: Adjacent) -> Self {
        let mut vt = vec![NONE; pos.len()];
        for (e, t) in adj.triangles.iter().enumerate() {
            for &v in t {
                vt[v as usize] = e as u32;
            }
        }
        Triangulation {
            pos,
            tri: adj.triangles,
            nbr: adj.neighbours,
            vt,
            journal: None,
        }
    }

    fn save_tri(&mut self, t: usize) {
        if let Some(j) = &mut self.journal {
            j.push(Undo::Tri(t as u32, self.tri[t], self.nbr[t]));
        }
    }

    pub(super) fn set_pos(&mut self, i: usize, x: [f64; 2]) {
        if let Some(j) = &mut self.journal {
            j.push(Undo::Pos(i as u32, self.pos[i]));
        }
        self.pos[i] = x;
    }

    fn set_vt(&mut self, v: u32, t: usize) {
        if let Some(j) = &mut self.journal {
            j.push(Undo::Vt(v, self.vt[v as usize]));
        }
        self.vt[v as usize] = t as u32;
    }

    /// Puts `w`'s neighbour link to `from` on `to` (no-op at the boundary).
    fn relink(&mut self, w: u32, from: usize, to: usize) {
        if w != NONE {
            self.save_tri(w as usize);
            for s in self.nbr[w as usize].iter_mut() {
                if *s == from as u32 {
                    *s = to as u32;
                }
            }
        }
    }

    /// The triangles around node v, walking the neighbour links from `vt[v]`.
    pub(super) fn star(&self, v: u32) -> Vec<u32> {
        let t0 = self.vt[v as usize];
        let mut out = vec![t0];
        // counter-clockwise: leave triangle (v, p, q) across the edge q-v, opposite p
        let step = |t: u32, ccw: bool| {
            let c = self.tri[t as usize];
            let i = (0..3).find(|&i| c[i] == v).unwrap_or(0);
            self.nbr[t as usize][if ccw { (i + 1) % 3 } else { (i + 2) % 3 }]
        };
        let mut t = step(t0, true);
        while t != NONE && t != t0 {
            out.push(t);
            t = step(t, true);
        }
        if t == NONE {
            let mut t = step(t0, false);
            while t != NONE {
                out.push(t);
                t = step(t, false);
            }
        }
        out
    }

    fn quad(&self, t: usize, k: usize) -> Option<Quad> {
        let u = self.nbr[t][k];
        if u == NONE {
            return None;
        }
        let u = u as usize;
        let j = (0..3).find(|&j| self.nbr[u][j] == t as u32)?;
        let c = self.tri[t];
        Some(Quad {
            t,
            u,
            k,
            j,
            v: [c[k], c[(k + 1) % 3], c[(k + 2) % 3], self.tri[u][j]],
        })
    }

    pub(super) fn p(&self, v: u32) -> [f64; 2] {
        self.pos[v as usize]
    }

    /// Replaces diagonal b-c of the quad by a-d when both new triangles are positive; returns
    /// whether it did. New t = (a, b, d), new u = (a, d, c).
    fn flip(&mut self, q: Quad) -> bool {
        let [a, b, c, d] = q.v;
        if orient2d(self.p(a), self.p(b), self.p(d)) <= 0.0
            || orient2d(self.p(a), self.p(d), self.p(c)) <= 0.0
        {
            return false;
        }
        let (t, u) = (q.t, q.u);
        let [n_ca, n_ab, n_bd, n_dc] = self.quad_neighbours(q);
        self.save_tri(t);
        self.save_tri(u);
        self.tri[t] = [a, b, d];
        self.nbr[t] = [n_bd, u as u32, n_ab];
        self.tri[u] = [a, d, c];
        self.nbr[u] = [n_dc, n_ca, t as u32];
        self.relink(n_bd, u, t);
        self.relink(n_ca, t, u);
        for (v, w) in [(a, t), (b, t), (d, t), (c, u)] {
            self.set_vt(v, w);
        }
        true
    }

    /// The triangles across the quad's four outer edges c-a, a-b (of t) and b-d, d-c (of u).
    fn quad_neighbours(&self, q: Quad) -> [u32; 4] {
        let (t, u) = (q.t, q.u);
        [
            self.nbr[t][(q.k + 1) % 3],
            self.nbr[t][(q.k + 2) % 3],
            self.nbr[u][(q.j + 1) % 3],
            self.nbr[u][(q.j + 2) % 3],
        ]
    }

    /// Splits the interior edge b-c of the quad at its midpoint m: t = (a, b, m), u = (d, c, m)
    /// and two new triangles (a, m, c), (d, m, b). Returns m.
    fn split(&mut self, q: Quad) -> u32 {
        let [a, b, c, d] = q.v;
        let (pb, pc) = (self.p(b), self.p(c));
        let m = self.pos.len() as u32;
        self.pos
            .push([0.5 * (pb[0] + pc[0]), 0.5 * (pb[1] + pc[1])]);
        self.vt.push(q.t as u32);
        let (t, u) = (q.t, q.u);
        let (t2, u2) = (self.tri.len(), self.tri.len() + 1);
        let [n_ca, n_ab, n_bd, n_dc] = self.quad_neighbours(q);
        self.save_tri(t);
        self.save_tri(u);
        let w = |x: usize| x as u32;
        self.tri[t] = [a, b, m];
        self.nbr[t] = [w(u2), w(t2), n_ab];
        self.tri[u] = [d, c, m];
        self.nbr[u] = [w(t2), w(u2), n_dc];
        self.tri.push([a, m, c]);
        self.nbr.push([w(u), n_ca, w(t)]);
        self.tri.push([d, m, b]);
        self.nbr.push([w(t), n_bd, w(u)]);
        self.relink(n_ca, t, t2);
        self.relink(n_bd, u, u2);
        for (v, x) in [(a, t), (b, t), (c, u), (d, u)] {
            self.set_vt(v, x);
        }
        m
    }

    /// Undoes a trial's journal and drops what it appended.
    fn undo(&mut self, journal: Vec<Undo>, n_tri: usize, n_pos: usize) {
        for e in journal.into_iter().rev() {
            match e {
                Undo::Tri(t, c, n) => {
                    self.tri[t as usize] = c;
                    self.nbr[t as usize] = n;
                }
                Undo::Pos(i, x) => self.pos[i as usize] = x,
                Undo::Vt(v, t) => self.vt[v as usize] = t,
            }
        }
        self.tri.truncate(n_tri);
        self.nbr.truncate(n_tri);
        self.pos.truncate(n_pos);
        self.vt.truncate(n_pos);
    }

    /// Tries, on the interior edge opposite corner k of bad triangle t, a flip (even one that
    /// lowers q, since moving a node after it may pay) or a split at the midpoint, then places
    /// the nodes around for the best worst q, with flips; keeps the result only if the smallest
    /// q of everything it changed rose. Returns whether it kept it.
    fn try_edge(
        &mut self,
        t: usize,
        k: usize,
        trial: Trial,
        kind: &mut Vec<Kind>,
        domain: &Domain2,
    ) -> bool {
        let Some(q) = self.quad(t, k) else {
            return false;
        };
        let (n_tri, n_pos) = (self.tri.len(), self.pos.len());
        self.journal = Some(Vec::new());
        let keys: Vec<u32> = if trial != Trial::Flip {
            let m = self.split(q);
            kind.push(Kind::Free);
            vec![m]
        } else if self.flip(q) {
            vec![q.v[0], q.v[3]]
        } else {
            self.journal = None;
            return false;
        };
        if trial == Trial::Fan {
            if !self.place_fan(keys[0], [q.t as u32, n_tri as u32], kind, domain) {
                // what a sure failure changed goes back at once
                let journal = self.journal.take().unwrap_or_default();
                self.undo(journal, n_tri, n_pos);
                kind.truncate(n_pos);
                return false;
            }
        } else {
            self.place_around(&keys, kind, domain);
        }
        let journal = self.journal.take().unwrap_or_default();
        // what changed: the journal's triangles, the new ones, the stars of moved nodes
        let mut changed: Vec<u32> = (n_tri as u32..self.tri.len() as u32).collect();
        let mut old_pos: Vec<(u32, [f64; 2])> = Vec::new();
        let mut old_tri: Vec<(u32, [u32; 3])> = Vec::new();
        for e in &journal {
            match *e {
                Undo::Tri(t, c, _) => {
                    changed.push(t);
                    if !old_tri.iter().any(|o| o.0 == t) {
                        old_tri.push((t, c));
                    }
                }
                Undo::Pos(i, x) => {
                    if (i as usize) < n_pos && !old_pos.iter().any(|o| o.0 == i) {
                        old_pos.push((i, x));
                    }
                    changed.extend(self.star(i));
                }
                Undo::Vt(..) => {}
            }
        }
        changed.sort_unstable();
        changed.dedup();
        let q_of = |c: [u32; 3], p: &dyn Fn(u32) -> [f64; 2]| tri_q(p(c[0]), p(c[1]), p(c[2]));
        let after = changed
            .iter()
            .map(|&e| q_of(self.tri[e as usize], &|v| self.p(v)))
            .fold(f64::INFINITY, f64::min);
        let old_p = |v: u32| match old_pos.iter().find(|o| o.0 == v) {
            Some(o) => o.1,
            None => self.p(v),
        };
        let before = changed
            .iter()
            .filter(|&&e| (e as usize) < n_tri)
            .map(|&e| {
                let c = match old_tri.iter().find(|o| o.0 == e) {
                    Some(o) => o.1,
                    None => self.tri[e as usize],
                };
                q_of(c, &old_p)
            })
            .fold(f64::INFINITY, f64::min);
        if after > before + 1e-6 {
            true
        } else {
            self.undo(journal, n_tri, n_pos);
            kind.truncate(n_pos);
            false
        }
    }

    /// The four outer edges of a flipped quad, as (triangle, corner).
    fn outer_edges(q: Quad) -> [(u32, u8); 4] {
        let (t, u) = (q.t as u32, q.u as u32);
        [(t, 0), (t, 2), (u, 0), (u, 1)]
    }

    fn interior_edges(&self) -> Vec<(u32, u8)> {
        let mut out = Vec::with_capacity(self.tri.len() * 3 / 2);
        for (t, n) in self.nbr.iter().enumerate() {
            for (k, &u) in n.iter().enumerate() {
                if u != NONE && (t as u32) < u {
                    out.push((t as u32, k as u8));
                }
            }
        }
        out
    }

    /// Lawson's flips until every interior edge is locally Delaunay: the constrained Delaunay
    /// triangulation of the same region. Returns the number of flips.
    pub fn make_delaunay(&mut self) -> usize {
        self.lawson(self.interior_edges())
    }

    /// Lawson's flips from the edges given.
    pub(super) fn lawson(&mut self, mut stack: Vec<(u32, u8)>) -> usize {
        let mut flips = 0;
        while let Some((t, k)) = stack.pop() {
            let Some(q) = self.quad(t as usize, k as usize) else {
                continue;
            };
            let [a, b, c, d] = q.v.map(|v| self.p(v));
            if incircle(a, b, c, d) > 0.0 && self.flip(q) {
                flips += 1;
                stack.extend(Self::outer_edges(q));
            }
        }
        flips
    }

    /// Flips, from the edges given, every edge whose flip raises the smaller q of its two
    /// triangles (strictly, so it ends: the sorted q's rise in lexicographic order).
    pub(super) fn quality_flips(&mut self, mut stack: Vec<(u32, u8)>) -> usize {
        let mut flips = 0;
        while let Some((t, k)) = stack.pop() {
            let Some(q) = self.quad(t as usize, k as usize) else {
                continue;
            };
            let [a, b, c, d] = q.v.map(|v| self.p(v));
            let before = tri_q(a, b, c).min(tri_q(d, c, b));
            if before >= Q_BAD {
                continue;
            }
            let after = tri_q(a, b, d).min(tri_q(a, d, c));
            if after > before + 1e-9 && self.flip(q) {
                flips += 1;
                stack.extend(Self::outer_edges(q));
            }
        }
        flips
    }

    /// One Gauss-Seidel sweep of density-weighted ODT smoothing (Chen and Xu): each free node
    /// moves to the mean of its triangles' circumcentres weighted by area / h^2, when its star
    /// stays valid. `h` is the size at each node (a triangle takes the mean of its three).
    /// Returns whether a node moved.
    pub fn odt_sweep(&mut self, kind: &[Kind], h: &[f64]) -> bool {
        let stars = self.stars();
        let mut any = false;
        for i in 0..self.pos.len() {
            if kind[i] != Kind::Free {
                continue;
            }
            let star = stars.of(i);
            let (mut sx, mut sy, mut sw) = (0.0, 0.0, 0.0);
            let mut ok = !star.is_empty();
            for &e in star {
                let t = self.tri[e as usize];
                let [a, b, c] = t.map(|v| self.p(v));
                let (bx, by, cx, cy) = (b[0] - a[0], b[1] - a[1], c[0] - a[0], c[1] - a[1]);
                let d = 2.0 * (bx * cy - by * cx);
                if d <= 0.0 {
                    ok = false;
                    break;
                }
                let (b2, c2) = (bx * bx + by * by, cx * cx + cy * cy);
                let ht = (h[t[0] as usize] + h[t[1] as usize] + h[t[2] as usize]) / 3.0;
                let w = 0.5 * d / (ht * ht);
                sx += w * (a[0] + (cy * b2 - by * c2) / d);
                sy += w * (a[1] + (bx * c2 - cx * b2) / d);
                sw += w;
            }
            if !ok {
                continue;
            }
            let x = [sx / sw, sy / sw];
            if x[0].is_finite()
                && x[1].is_finite()
                && x != self.pos[i]
                && self.star_valid(star, i as u32, x)
            {
                self.pos[i] = x;
                any = true;
            }
        }
        any
    }

    /// The quality stage: rounds of flips and node moves on the elements under [`Q_BAD`],
    /// worst first. Neither step ever lowers the smallest q of what it touches, so the mesh's
    /// worst q never falls. Returns (flips, moves).
    pub fn improve(&mut self, kind: &mut Vec<Kind>, domain: &Domain2) -> (usize, usize, usize) {
        let (flips, moves) = self.improve_rounds(kind, domain);
        // what flips and moves could not mend: a node more, where it raises the worst q
        let mut splits = 0;
        for t in self.bad_triangles() {
            let t = t as usize;
            let c = self.tri[t];
            if tri_q(self.p(c[0]), self.p(c[1]), self.p(c[2])) >= Q_SPLIT {
                continue;
            }
            // the interior edges, longest first: a flip of each, then a split of each, then a
            // split opening a fan at each wide corner
            let len2 = |k: usize| {
                let (p, q) = (self.p(c[(k + 1) % 3]), self.p(c[(k + 2) % 3]));
                (q[0] - p[0]).powi(2) + (q[1] - p[1]).powi(2)
            };
            let mut edges: Vec<usize> = (0..3).filter(|&k| self.nbr[t][k] != NONE).collect();
            edges.sort_by(|&x, &y| len2(y).total_cmp(&len2(x)).then(x.cmp(&y)));
            'ops: for trial in [Trial::Flip, Trial::Split, Trial::Fan] {
                for &k in &edges {
                    if trial == Trial::Fan && !self.wide_apex(c, k) {
                        continue;
                    }
                    if self.try_edge(t, k, trial, kind, domain) {
                        splits += 1;
                        break 'ops;
                    }
                }
            }
        }
        let (f2, m2) = match splits {
            0 => (0, 0),
            _ => self.improve_rounds(kind, domain),
        };
        (flips + f2, moves + m2, splits)
    }

    fn improve_rounds(&mut self, kind: &[Kind], domain: &Domain2) -> (usize, usize) {
        let (mut flips, mut moves) = (0, 0);
        for _ in 0..ROUNDS {
            let bad = self.bad_triangles();
            if bad.is_empty() {
                break;
            }
            flips += self.quality_flips(self.edges_of(&bad));
            let bad = self.bad_triangles();
            let stars = self.stars();
            let mut seen = vec![false; self.pos.len()];
            let mut moved_round = 0;
            for &t in &bad {
                for v in self.tri[t as usize] {
                    let v = v as usize;
                    if !seen[v] {
                        seen[v] = true;
                        if self.optimise_node(stars.of(v), v, kind[v], domain) {
                            moved_round += 1;
                        }
                    }
                }
            }
            moves += moved_round;
            let bad = self.bad_triangles();
            let f = self.quality_flips(self.edges_of(&bad));
            flips += f;
            if moved_round == 0 && f == 0 {
                break;
            }
        }
        (flips, moves)
    }

    /// The triangles under [`Q_BAD`], worst first (ties by index: the order is the same on
    /// every run).
    fn bad_triangles(&self) -> Vec<u32> {
        let mut bad: Vec<(f64, u32)> = self
            .tri
            .iter()
            .enumerate()
            .filter_map(|(e, t)| {
                let [a, b, c] = t.map(|v| self.p(v));
                let q = tri_q(a, b, c);
                (q < Q_BAD).then_some((q, e as u32))
            })
            .collect();
        bad.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
        bad.into_iter().map(|b| b.1).collect()
    }

    /// The interior edges of `tris`, for a flip stack (worst triangle's on top).
    pub(super) fn edges_of(&self, tris: &[u32]) -> Vec<(u32, u8)> {
        let mut out = Vec::with_capacity(tris.len() * 3);
        for &t in tris.iter().rev() {
            for k in 0..3u8 {
                if self.nbr[t as usize][k as usize] != NONE {
                    out.push((t, k));
                }
            }
        }
        out
    }

    /// What each node may do: boundary nodes of the region slide on their segment (if the
    /// packing let them slide), interior ones move freely.
    pub fn kinds(&self, bubbles: &Bubbles<2>) -> Vec<Kind> {
        let mut on_boundary = vec![false; self.pos.len()];
        for (t, n) in self.tri.iter().zip(&self.nbr) {
            for k in 0..3 {
                if n[k] == NONE {
                    on_boundary[t[(k + 1) % 3] as usize] = true;
                    on_boundary[t[(k + 2) % 3] as usize] = true;
                }
            }
        }
        (0..self.pos.len())
            .map(|i| match (bubbles.constraint[i], on_boundary[i]) {
                (Constraint::Interior, false) => Kind::Free,
                (Constraint::Edge(k), true) => Kind::Slide(k),
                _ => Kind::Held,
            })
            .collect()
    }

    /// The boundary edge between p and q, directed as its triangle runs (counter-clockwise
    /// around the domain), or None when no triangle has it on the boundary.
    pub fn boundary_edge(&self, stars_of_p: &[u32], p: u32, q: u32) -> Option<(u32, u32)> {
        for &e in stars_of_p {
            let t = self.tri[e as usize];
            for k in 0..3 {
                let (a, b) = (t[(k + 1) % 3], t[(k + 2) % 3]);
                if self.nbr[e as usize][k] == NONE && ((a, b) == (p, q) || (a, b) == (q, p)) {
                    return Some((a, b));
                }
            }
        }
        None
    }

    /// The triangles around each node.
    pub fn stars(&self) -> NodeElements {
        NodeElements::from_elements(self.pos.len(), self.tri.as_flattened(), 3)
    }
}
