//! The initial bubbles in 2D (the paper's section 2.1): corners first, then the edges, placed
//! in 1D by integrating 1/h along each edge so that their count and spacing follow the size
//! field, then the interior from hexagonal lattices laid on the leaves of a quadtree that
//! follows h, thinned greedily from the smallest h so that the start is near the target density.

use super::tunables::{
    ACUTE, BOUNDARY_CLEARANCE, EDGE_CLEARANCE, EDGE_STEP, ESTIMATE_SLACK, ESTIMATE_VARIATION,
    GRADED_OVERSAMPLE, HALF_DIAGONAL, LATTICE_CELL, LEAF_MAX_SIDE, LEAF_REACH, LEAF_VARIATION,
    MAX_DEPTH, MAX_LEAVES, MIN_EDGE_STEP, PIN_EDGE, PIN_PAIR, THINNING, UNIFORM_LEAF,
};
use super::{Bubbles, Constraint, PackingDomain, PackingParams};
use crate::geometry::kdtree::KdTree;
use crate::geometry::{Domain2, Segment};
use crate::size::SizeField;
use crate::{Error, Result};
use rayon::prelude::*;
use std::sync::atomic::{AtomicUsize, Ordering};

impl PackingDomain<2> for Domain2 {
    fn tangent(&self, c: Constraint, v: [f64; 2]) -> [f64; 2] {
        match c {
            Constraint::Fixed | Constraint::Pinned(_) => [0.0; 2],
            Constraint::Edge(k) => {
                let s = &self.segments[k as usize];
                let t = [s.b[0] - s.a[0], s.b[1] - s.a[1]];
                let m = (v[0] * t[0] + v[1] * t[1]) / (t[0] * t[0] + t[1] * t[1]);
                [m * t[0], m * t[1]]
            }
            _ => v,
        }
    }

    fn admit(&self, c: Constraint, new: [f64; 2], old: [f64; 2], radius: f64) -> [f64; 2] {
        match c {
            Constraint::Fixed | Constraint::Pinned(_) => old,
            Constraint::Edge(k) => {
                // stay between the segment's ends, which hold corner bubbles, at least half
                // the bubble's radius from each: a margin in the segment's own length would
                // pile small bubbles onto one point where h near a corner is tiny
                let s = &self.segments[k as usize];
                let t = [s.b[0] - s.a[0], s.b[1] - s.a[1]];
                let l2 = t[0] * t[0] + t[1] * t[1];
                let margin = (0.5 * radius / l2.sqrt()).min(0.5);
                let u = (((new[0] - s.a[0]) * t[0] + (new[1] - s.a[1]) * t[1]) / l2)
                    .clamp(margin, 1.0 - margin);
                s.point_at(u)
            }
            _ => {
                if self.contains(new) {
                    new
                } else {
                    old
                }
            }
        }
    }

    fn contains(&self, p: [f64; 2]) -> bool {
        Domain2::contains(self, p)
    }

    fn boundary_distance(&self, p: [f64; 2], limit: f64) -> f64 {
        Domain2::boundary_distance(self, p, limit)
    }
}

/// Where each segment's bubbles are: the bubble indices along segment k, from its start corner
/// to its end corner.
pub fn segment_chains(domain: &Domain2, b: &Bubbles<2>) -> Vec<Vec<u32>> {
    let mut chains: Vec<Vec<(f64, u32)>> = vec![Vec::new(); domain.segments.len()];
    for (i, c) in b.constraint.iter().enumerate() {
        if let Constraint::Edge(k) | Constraint::Pinned(k) = c {
            let s = &domain.segments[*k as usize];
            let p = b.pos[i];
            let t = (p[0] - s.a[0]) * (s.b[0] - s.a[0]) + (p[1] - s.a[1]) * (s.b[1] - s.a[1]);
            chains[*k as usize].push((t, i as u32));
        }
    }
    chains
        .into_iter()
        .enumerate()
        .map(|(k, mut c)| {
            c.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            let s = &domain.segments[k];
            let mut out = vec![s.ends[0] as u32];
            out.extend(c.into_iter().map(|a| a.1));
            out.push(s.ends[1] as u32);
            out
        })
        .collect()
}

/// Positions along a segment at equal steps of the integral of 1/h, so that the count and the
/// spacing follow h (the paper's one-dimensional edge calculation). Returns the interior points.
fn edge_points(
    seg: &Segment,
    range: [f64; 2],
    size: &SizeField,
    max_bubbles: usize,
) -> Result<Vec<[f64; 2]>> {
    // The whole edge from its exact ends: `point_at(1.0)` can miss b by an ulp.
    let (a, b) = if range == [0.0, 1.0] {
        (seg.a, seg.b)
    } else {
        (seg.point_at(range[0]), seg.point_at(range[1]))
    };
    let len = crate::geometry::dist2(a, b).sqrt();
    let at = |t: f64| [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])];
    // a table of (t, integral of 1/h) with steps of a fraction of the local h
    let mut table = vec![(0.0, 0.0)];
    let mut t = 0.0;
    let mut inv = 1.0 / size.h_checked(&a)?;
    let mut steps = 0usize;
    while t < 1.0 {
        let dt = (EDGE_STEP / (inv * len)).min(1.0 - t).max(MIN_EDGE_STEP);
        let t2 = (t + dt).min(1.0);
        let inv2 = 1.0 / size.h_checked(&at(t2))?;
        let acc = table.last().unwrap().1 + 0.5 * (inv + inv2) * (t2 - t) * len;
        table.push((t2, acc));
        t = t2;
        inv = inv2;
        steps += 1;
        if steps > 4 * max_bubbles {
            return Err(Error::input(format!(
                "size: h asks for more than packing.max_bubbles = {max_bubbles} bubbles along one boundary edge"
            )));
        }
    }
    let total = table.last().unwrap().1;
    let n = total.round().max(1.0) as usize;
    let mut out = Vec::with_capacity(n.saturating_sub(1));
    let mut k = 0;
    for m in 1..n {
        let target = total * m as f64 / n as f64;
        while table[k + 1].1 < target {
            k += 1;
        }
        let (t0, s0) = table[k];
        let (t1, s1) = table[k + 1];
        let t = t0 + (t1 - t0) * (target - s0) / (s1 - s0);
        out.push(seg.point_at(range[0] + t * (range[1] - range[0])));
    }
    Ok(out)
}

/// A leaf of the seeding quadtree: its square, its lattice spacing (h at its centre), the
/// largest h sampled on it, and whether h is uniform over it (a lattice of h at rest) or graded
/// (a finer lattice of candidates, thinned to the local h).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Leaf {
    origin: [f64; 2],
    side: f64,
    spacing: f64,
    hmax: f64,
    uniform: bool,
}

/// A sample of a quadtree leaf's 3 x 3 grid: the point, whether it is inside, the point it
/// stands for (itself, or the boundary point nearest to it), and h there (NaN: not looked up).
#[derive(Clone, Copy)]
struct GridSample {
    p: [f64; 2],
    q: [f64; 2],
    inside: bool,
    h: f64,
}

impl GridSample {
    const UNKNOWN: GridSample = GridSample {
        p: [f64::NAN; 2],
        q: [f64::NAN; 2],
        inside: false,
        h: f64::NAN,
    };
}

/// The leaves of a quadtree over the box, split until h varies by less than `variation`
/// ([`LEAF_VARIATION`] for seeding) over a leaf (or the leaf is smaller than h), so that a
/// lattice of one spacing fits each leaf, and while a leaf is wider than `max_side` h
/// ([`LEAF_MAX_SIDE`] for seeding; unbounded for the estimate, which an absurd h must reach in
/// few leaves). Besides a 3 x 3 grid of samples, each leaf sees the sizes `samples` (the
/// boundary bubbles: position, h) that lie in it: a grid of a large leaf had missed the small h
/// all along a hole, and seeded it as uniform. The leaves come in depth-first order, and the
/// result (leaves or error) is that of a depth-first walk on one thread, whatever the threads.
fn quadtree_leaves(
    domain: &Domain2,
    size: &SizeField,
    samples: &[([f64; 2], f64)],
    max_side: f64,
    variation: f64,
) -> Result<Vec<Leaf>> {
    Quadtree::new(domain, size, samples, max_side, variation, MAX_LEAVES).leaves()
}

/// The quadtree's cells of the top levels are walked in parallel, four children at a time.
const PARALLEL_DEPTH: u32 = 4;

/// What [`quadtree_leaves`] walks over.
struct Quadtree<'a> {
    domain: &'a Domain2,
    size: &'a SizeField,
    samples: &'a [([f64; 2], f64)],
    tree: KdTree<2>,
    max_side: f64,
    variation: f64,
    hi: [f64; 2],
    /// The most leaves allowed ([`MAX_LEAVES`]).
    limit: usize,
    /// Leaves made so far by every thread: past the limit the walks stop.
    made: AtomicUsize,
}

/// A quadtree cell to visit: its square, its depth, its parent's samples and which child of the
/// parent it is (4: the root).
#[derive(Clone, Copy)]
struct Cell {
    o: [f64; 2],
    s: f64,
    depth: u32,
    parent: [GridSample; 9],
    child: usize,
}

/// What a visit of a cell found.
enum Visit {
    /// The cell misses the domain.
    Skip,
    /// Its four children, in depth-first order (boxed: each carries its parent's samples).
    Split(Box<[Cell; 4]>),
    Leaf(Leaf),
}

/// How a walk ended: every cell visited, a size error at a cell, or stopped by the limit.
enum End {
    Done,
    Failed(Error),
    Abort,
}

impl<'a> Quadtree<'a> {
    fn new(
        domain: &'a Domain2,
        size: &'a SizeField,
        samples: &'a [([f64; 2], f64)],
        max_side: f64,
        variation: f64,
        limit: usize,
    ) -> Self {
        let spots: Vec<[f64; 2]> = samples.iter().map(|s| s.0).collect();
        Quadtree {
            domain,
            size,
            samples,
            tree: KdTree::new(&spots),
            max_side,
            variation,
            hi: domain.bounding_box().1,
            limit,
            made: AtomicUsize::new(0),
        }
    }

    /// The root cell: the domain's bounding square.
    fn root(&self) -> Cell {
        let (lo, hi) = self.domain.bounding_box();
        Cell {
            o: lo,
            s: (hi[0] - lo[0]).max(hi[1] - lo[1]),
            depth: 0,
            parent: [GridSample::UNKNOWN; 9],
            child: 4,
        }
    }

    /// The leaves, walked in parallel.
    fn leaves(&self) -> Result<Vec<Leaf>> {
        let (mut leaves, mut end) = self.parallel(self.root(), PARALLEL_DEPTH);
        if matches!(end, End::Abort) && leaves.len() <= self.limit {
            // the other threads' leaves stopped this walk before the limit was reached on its
            // depth-first prefix: the one-thread walk decides
            (leaves, end) = self.serial(self.root(), false);
        }
        self.finish(leaves, end)
    }

    /// The result of a walk that made `leaves` and ended with `end`: past the limit on the way,
    /// the limit's error; else the size's error where the walk met one.
    fn finish(&self, leaves: Vec<Leaf>, end: End) -> Result<Vec<Leaf>> {
        if leaves.len() > self.limit {
            return Err(Error::input(
                "size: h varies too fast to seed (over 2*10^7 quadtree cells)",
            ));
        }
        match end {
            End::Failed(e) => Err(e),
            _ => Ok(leaves),
        }
    }

    /// The walk of `c`'s subtree, its children's subtrees in parallel down to `depth` more
    /// levels: the leaves in depth-first order up to where the walk ended.
    fn parallel(&self, c: Cell, depth: u32) -> (Vec<Leaf>, End) {
        if depth == 0 {
            return self.serial(c, true);
        }
        match self.visit(&c) {
            Err(e) => (Vec::new(), End::Failed(e)),
            Ok(Visit::Skip) => (Vec::new(), End::Done),
            Ok(Visit::Leaf(l)) => {
                self.made.fetch_add(1, Ordering::Relaxed);
                (vec![l], End::Done)
            }
            Ok(Visit::Split(children)) => {
                let parts: Vec<(Vec<Leaf>, End)> = (*children)
                    .into_par_iter()
                    .map(|k| self.parallel(k, depth - 1))
                    .collect();
                let mut leaves = Vec::new();
                for (l, end) in parts {
                    leaves.extend(l);
                    if !matches!(end, End::Done) {
                        return (leaves, end);
                    }
                }
                (leaves, End::Done)
            }
        }
    }

    /// The depth-first walk of `c`'s subtree on this thread; with `shared`, it stops once every
    /// thread's leaves together pass [`MAX_LEAVES`], without, once its own do.
    fn serial(&self, c: Cell, shared: bool) -> (Vec<Leaf>, End) {
        let mut stack = vec![c];
        let mut leaves = Vec::new();
        while let Some(c) = stack.pop() {
            match self.visit(&c) {
                Err(e) => return (leaves, End::Failed(e)),
                Ok(Visit::Skip) => {}
                Ok(Visit::Split(children)) => stack.extend(children.into_iter().rev()),
                Ok(Visit::Leaf(l)) => {
                    leaves.push(l);
                    let made = match shared {
                        true => self.made.fetch_add(1, Ordering::Relaxed) + 1,
                        false => leaves.len(),
                    };
                    if made > self.limit {
                        return (leaves, End::Abort);
                    }
                }
            }
        }
        (leaves, End::Done)
    }

    /// Samples cell `c` (its parent's corner samples reused) and decides: split, leaf or skip.
    fn visit(&self, c: &Cell) -> Result<Visit> {
        let (domain, size, hi) = (self.domain, self.size, self.hi);
        let (o, s, parent, child, depth) = (c.o, c.s, c.parent, c.child, c.depth);
        // skip leaves that miss the domain's box
        if o[0] > hi[0] || o[1] > hi[1] {
            return Ok(Visit::Skip);
        }
        // h is sampled only inside the domain: outside it a background mesh has no value
        let mut hmin = f64::INFINITY;
        let mut hmax: f64 = 0.0;
        let mut graded_unknown = false;
        let mut grid = [GridSample::UNKNOWN; 9];
        for (k, g) in grid.iter_mut().enumerate() {
            let p = [
                o[0] + s * 0.5 * (k % 3) as f64,
                o[1] + s * 0.5 * (k / 3) as f64,
            ];
            // the parent's sample at this point, when this is a corner of the leaf
            let (a, b) = (k % 3, k / 3);
            let inherited = (a % 2 == 0 && b % 2 == 0 && child < 4)
                .then(|| parent[(child % 2 + a / 2) + 3 * (child / 2 + b / 2)])
                .filter(|g| g.p == p);
            *g = match inherited {
                Some(g) => g,
                None => {
                    let inside = domain.contains(p);
                    let q = if inside {
                        p
                    } else {
                        domain.closest_boundary_point(p).0
                    };
                    GridSample {
                        p,
                        q,
                        inside,
                        h: f64::NAN,
                    }
                }
            };
            // a sample outside stands for the boundary point nearest to it, if that is in
            // the leaf: it sees the small sizes of a corner the leaf straddles
            let q = g.q;
            if !g.inside && (q[0] < o[0] || q[0] > o[0] + s || q[1] < o[1] || q[1] > o[1] + s) {
                continue;
            }
            if g.h.is_nan() {
                g.h = size.h_checked_near(&q, s)?;
            }
            hmin = hmin.min(g.h);
            hmax = hmax.max(g.h);
        }
        let c = [o[0] + 0.5 * s, o[1] + 0.5 * s];
        self.tree.within(&c, HALF_DIAGONAL * s, |j, _| {
            let (q, h) = self.samples[j as usize];
            if q[0] >= o[0] && q[0] <= o[0] + s && q[1] >= o[1] && q[1] <= o[1] + s {
                hmin = hmin.min(h);
                hmax = hmax.max(h);
            }
        });
        if !hmin.is_finite() {
            // no sample inside: the leaf misses the domain unless the boundary passes near
            let c = [o[0] + 0.5 * s, o[1] + 0.5 * s];
            let (q, _) = domain.closest_boundary_point(c);
            if crate::geometry::dist2(q, c).sqrt() > LEAF_REACH * s {
                return Ok(Visit::Skip);
            }
            hmin = size.h_checked(&q)?;
            hmax = hmin;
            // one sample says nothing of how h varies over the leaf
            graded_unknown = true;
        }
        let graded = s > hmin && hmax > self.variation * hmin;
        if (graded || s > self.max_side * hmin) && depth < MAX_DEPTH {
            let t = 0.5 * s;
            Ok(Visit::Split(Box::new(std::array::from_fn(|k| Cell {
                o: [o[0] + t * (k % 2) as f64, o[1] + t * (k / 2) as f64],
                s: t,
                depth: depth + 1,
                parent: grid,
                child: k,
            }))))
        } else {
            // the centre is the grid's middle sample (o + s 0.5 = o + 0.5 s to the bit)
            let centre = grid[4];
            let hc = if centre.inside {
                match centre.h.is_nan() {
                    true => size.h_near(&centre.p, hmin),
                    false => centre.h,
                }
            } else {
                hmin
            };
            let spacing = if hc > 0.0 && hc.is_finite() { hc } else { hmin };
            let uniform = !graded_unknown && hmax <= hmin * (1.0 + UNIFORM_LEAF);
            Ok(Visit::Leaf(Leaf {
                origin: o,
                side: s,
                // a graded leaf's candidates must resolve its smallest h
                spacing: if uniform { spacing } else { hmin.min(spacing) },
                hmax: hmax.max(spacing),
                uniform,
            }))
        }
    }
}

/// The initial bubbles: corners (fixed), edge bubbles, and interior bubbles.
pub fn seed(domain: &Domain2, size: &SizeField, params: &PackingParams) -> Result<Bubbles<2>> {
    let mut b = Bubbles::default();
    for v in &domain.vertices {
        b.push(*v, 0.5 * size.h_checked(v)?, Constraint::Fixed);
    }
    // the estimate comes before the edges are laid, which an absurd h would make endless
    let corners: Vec<([f64; 2], f64)> = (0..b.len())
        .map(|i| (b.pos[i], 2.0 * b.radius[i]))
        .collect();
    let estimate = match params.estimated_bubbles {
        Some(n) => n,
        None => leaves_estimate(&quadtree_leaves(
            domain,
            size,
            &corners,
            f64::INFINITY,
            ESTIMATE_VARIATION,
        )?),
    };
    check_estimate(estimate, params)?;
    let t0 = std::time::Instant::now();
    if params.edge_bubbles {
        edge_bubbles(domain, size, params, &mut b)?;
    }
    let t1 = t0.elapsed().as_secs_f64();
    let boundary: Vec<([f64; 2], f64)> = (0..b.len())
        .map(|i| (b.pos[i], 2.0 * b.radius[i]))
        .collect();
    let leaves = quadtree_leaves(domain, size, &boundary, LEAF_MAX_SIDE, LEAF_VARIATION)?;
    let t2 = t0.elapsed().as_secs_f64();
    let cand = lattice_points(domain, size, &leaves)?;
    let t3 = t0.elapsed().as_secs_f64();
    interior_bubbles(domain, &cand, &mut b);
    let t4 = t0.elapsed().as_secs_f64();
    if params.trace {
        eprintln!(
            "seeding: edges {t1:.4}s, quadtree {:.4}s ({} leaves), lattices {:.4}s ({} \
             candidates), thinning {:.4}s",
            t2 - t1,
            leaves.len(),
            t3 - t2,
            cand.len(),
            t4 - t3
        );
    }
    Ok(b)
}

/// The bubbles of a quadtree's leaves, before any lattice is laid: area / (sqrt(3)/2 h^2) per
/// bubble.
fn leaves_estimate(leaves: &[Leaf]) -> f64 {
    leaves
        .iter()
        .map(|l| l.side * l.side / (LATTICE_CELL * l.spacing * l.spacing))
        .sum()
}

/// Refuses a size field that asks for far more than `max_bubbles`.
fn check_estimate(estimate: f64, params: &PackingParams) -> Result<()> {
    if estimate > params.max_bubbles as f64 * ESTIMATE_SLACK {
        return Err(Error::input(format!(
            "size: h asks for about {estimate:.3e} bubbles, more than packing.max_bubbles = {}",
            params.max_bubbles
        )));
    }
    Ok(())
}

/// The bubbles of each segment, after the corner bubbles (one per vertex, first in `b`, their
/// diameter h there). Beside a convex corner sharper than [`ACUTE`], one pinned bubble on each
/// edge at h(corner) from it, where the edge is long enough; the edge's other bubbles go
/// between its pins.
fn edge_bubbles(
    domain: &Domain2,
    size: &SizeField,
    params: &PackingParams,
    b: &mut Bubbles<2>,
) -> Result<()> {
    let acute: Vec<Option<f64>> = (0..domain.vertices.len())
        .map(|v| (domain.interior_angle(v) < ACUTE).then_some(2.0 * b.radius[v]))
        .collect();
    for (k, s) in domain.segments.iter().enumerate() {
        let len = crate::geometry::dist2(s.a, s.b).sqrt();
        let pin = |v: usize| acute[v].filter(|&h| len > PIN_EDGE * h).map(|h| h / len);
        let (mut p0, mut p1) = (pin(s.ends[0]), pin(s.ends[1]));
        if let (Some(a), Some(b)) = (p0, p1) {
            if a + b > PIN_PAIR {
                // both ends acute on a short edge: leave it to the sliding bubbles
                (p0, p1) = (None, None);
            }
        }
        let (u0, u1) = (p0.unwrap_or(0.0), p1.map_or(1.0, |b| 1.0 - b));
        for u in [p0.map(|_| u0), p1.map(|_| u1)].into_iter().flatten() {
            let p = s.point_at(u);
            b.push(p, 0.5 * size.h_checked(&p)?, Constraint::Pinned(k as u32));
        }
        let range = [u0, u1];
        for p in edge_points(s, range, size, params.max_bubbles)? {
            b.push(p, 0.5 * size.h_checked(&p)?, Constraint::Edge(k as u32));
        }
    }
    Ok(())
}

/// A candidate interior bubble: position, h there, whether it comes from a graded leaf's
/// finer lattice, and whether it may lie near the boundary (its leaf does).
type Candidate = ([f64; 2], f64, bool, bool);

/// The candidates inside the domain, with h there: the points of each uniform leaf's hexagonal
/// lattice of spacing h, and of each graded leaf's lattice of spacing h / [`GRADED_OVERSAMPLE`],
/// which the thinning reduces to the local h. Every lattice is anchored to the bounding box's
/// corner, so that leaves of one spacing make one lattice.
fn lattice_points(domain: &Domain2, size: &SizeField, leaves: &[Leaf]) -> Result<Vec<Candidate>> {
    let (blo, _) = domain.bounding_box();
    let row = 0.5 * 3f64.sqrt();
    let cand_per_leaf: Vec<Vec<Candidate>> = leaves
        .par_iter()
        .map(|l| {
            let s = if l.uniform {
                l.spacing
            } else {
                l.spacing / GRADED_OVERSAMPLE
            };
            // a leaf whose square lies inside, farther from the boundary than the clearance,
            // needs neither the inside test nor the clearance test per point
            let c = [l.origin[0] + 0.5 * l.side, l.origin[1] + 0.5 * l.side];
            let reach = HALF_DIAGONAL * l.side + 2.0 * BOUNDARY_CLEARANCE * l.hmax;
            let clear = domain.contains(c) && domain.boundary_distance(c, reach) >= reach;
            let dy = s * row;
            let j0 = ((l.origin[1] - blo[1]) / dy).ceil() as i64;
            let j1 = ((l.origin[1] + l.side - blo[1]) / dy).ceil() as i64;
            let mut out = Vec::new();
            for j in j0..j1 {
                let y = blo[1] + j as f64 * dy;
                let shift = if j.rem_euclid(2) == 1 { 0.5 } else { 0.0 };
                let i0 = ((l.origin[0] - blo[0]) / s - shift).ceil() as i64;
                let i1 = ((l.origin[0] + l.side - blo[0]) / s - shift).ceil() as i64;
                for i in i0..i1 {
                    let p = [blo[0] + (i as f64 + shift) * s, y];
                    if clear || domain.contains(p) {
                        out.push((p, size.h(&p), !l.uniform, !clear));
                    }
                }
            }
            out
        })
        .collect();
    let cand: Vec<Candidate> = cand_per_leaf.into_iter().flatten().collect();
    if let Some((p, ..)) = cand.iter().find(|(_, h, ..)| !(*h > 0.0 && h.is_finite())) {
        size.h_checked(p)?;
    }
    Ok(cand)
}

/// The interior bubbles from the candidates `cand`: clear of the boundary bubbles already in
/// `b` and of the segments, then thinned greedily from the smallest h (lattice points before
/// finer candidates of the same h, so that a uniform region keeps its lattice): a kept point
/// drops the others closer than [`THINNING`] times their mean h. On a graded leaf's fine
/// candidates this sweeps from the small sizes outward, each new point nestled at the thinning
/// distance from those before it, as an advancing front would place it.
fn interior_bubbles(domain: &Domain2, cand: &[Candidate], b: &mut Bubbles<2>) {
    let pts: Vec<[f64; 2]> = cand.iter().map(|c| c.0).collect();
    let tree = KdTree::new(&pts);
    // the searches reach only as far as the h of the candidates around can carry a drop: on a
    // smooth field about half the radius that the largest h they allow (3 h) would need
    let hs: Vec<f64> = cand.iter().map(|c| c.1).collect();
    let (hmax, boxes) = (tree.node_maxima(&hs), tree.node_boxes());
    let mut alive = vec![true; cand.len()];
    for i in 0..b.len() {
        let (p, hb) = (b.pos[i], 2.0 * b.radius[i]);
        let ab = (EDGE_CLEARANCE * 0.5 * hb, EDGE_CLEARANCE * 0.5);
        tree.within_weighted(&p, 2.0 * hb, ab, &hmax, &boxes, |j, d2| {
            let r = EDGE_CLEARANCE * 0.5 * (hb + cand[j as usize].1);
            if d2 < r * r {
                alive[j as usize] = false;
            }
        });
    }
    let near_boundary: Vec<bool> = cand
        .par_iter()
        .map(|&(p, h, _, near)| {
            let clearance = BOUNDARY_CLEARANCE * h;
            near && domain.boundary_distance(p, clearance) < clearance
        })
        .collect();
    for (a, nb) in alive.iter_mut().zip(near_boundary) {
        *a &= !nb;
    }
    // a total order (ties by index): the parallel sort gives the one-thread order. The keys
    // sit beside the indices, as a comparison through `cand` read it at random; h is positive
    // and finite (lattice_points checked it), so its bits order as its values
    let mut keys: Vec<(u64, bool, u32)> = (0..cand.len() as u32)
        .filter(|&i| alive[i as usize])
        .map(|i| (cand[i as usize].1.to_bits(), cand[i as usize].2, i))
        .collect();
    keys.par_sort_unstable();
    let order: Vec<u32> = keys.into_iter().map(|k| k.2).collect();
    let mut kept = Vec::new();
    for &i in &order {
        if !alive[i as usize] {
            continue;
        }
        let (p, h, ..) = cand[i as usize];
        kept.push(i);
        let ab = (THINNING * 0.5 * h, THINNING * 0.5);
        tree.within_weighted(&p, 2.0 * THINNING * h, ab, &hmax, &boxes, |j, d2| {
            let r = THINNING * 0.5 * (h + cand[j as usize].1);
            if j != i && d2 < r * r {
                alive[j as usize] = false;
            }
        });
        alive[i as usize] = false;
    }
    // in the candidates' order, leaf by leaf, so that neighbours are near in memory: in the
    // thinning's order (by h) the bubbles of one level set of h lay side by side
    kept.sort_unstable();
    for i in kept {
        let (p, h, ..) = cand[i as usize];
        b.push(p, 0.5 * h, Constraint::Interior);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::size::Expr;

    /// A 2 x 1 plate with an octagonal hole of radius 0.25.
    fn plate() -> Domain2 {
        let hole: Vec<[f64; 2]> = (0..8)
            .rev()
            .map(|k| {
                let a = k as f64 * std::f64::consts::PI / 4.0;
                [1.0 + 0.25 * a.cos(), 0.5 + 0.25 * a.sin()]
            })
            .collect();
        let loops = vec![vec![[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]], hole];
        let markers = loops.iter().map(|l| vec![1; l.len()]).collect();
        Domain2::from_loops(loops, markers).unwrap()
    }

    /// The quadtree of the plate under `expr`, allowed `limit` leaves, walked in parallel and
    /// on one thread.
    fn walks(expr: &str, limit: usize) -> [std::result::Result<Vec<Leaf>, String>; 2] {
        let d = plate();
        let size = SizeField::expr(Expr::parse(expr).unwrap());
        let q = Quadtree::new(&d, &size, &[], LEAF_MAX_SIDE, LEAF_VARIATION, limit);
        let par = q.leaves().map_err(|e| e.to_string());
        let (l, e) = q.serial(q.root(), false);
        [par, q.finish(l, e).map_err(|e| e.to_string())]
    }

    /// Whether the walk ends with leaves, at the limit or at a bad size met late in the walk
    /// (h < 0 only near the corner (2, 1), which depth-first order visits last), the parallel
    /// walk gives the one-thread result, leaf for leaf.
    #[test]
    fn the_parallel_walk_gives_the_one_thread_result() {
        let graded = "min(0.2, 0.004 + 0.3*abs(sqrt((x-1)^2 + (y-0.5)^2) - 0.25))";
        let late_bad = format!("min({graded}, 0.3 - 0.3*x*y/1.9)");
        let (mut ok, mut limited, mut bad) = (0, 0, 0);
        for expr in [graded, late_bad.as_str()] {
            for limit in [10, 300, 1000, 100_000] {
                let [par, one] = walks(expr, limit);
                assert_eq!(par, one, "{expr}, limit {limit}");
                match &one {
                    Ok(l) => {
                        assert!(l.len() > 300, "{}", l.len());
                        ok += 1
                    }
                    Err(e) if e.contains("quadtree cells") => limited += 1,
                    Err(e) => {
                        assert!(e.contains("h = -"), "{e}");
                        bad += 1
                    }
                }
            }
        }
        assert!(ok > 0 && limited > 0 && bad > 0, "{ok} {limited} {bad}");
    }

    /// A caller's estimate replaces seeding's own: the same bubbles under it, and the limit
    /// (twice max_bubbles) judged by it.
    #[test]
    fn a_callers_estimate_stands_for_the_quadtrees() {
        let d = plate();
        let size = SizeField::expr(
            Expr::parse("min(0.1, 0.01 + 0.3*abs(sqrt((x-1)^2 + (y-0.5)^2) - 0.25))").unwrap(),
        );
        let own = PackingParams::default();
        let b = seed(&d, &size, &own).unwrap();
        let told = PackingParams {
            estimated_bubbles: Some(b.len() as f64),
            ..own.clone()
        };
        let c = seed(&d, &size, &told).unwrap();
        assert_eq!((&b.pos, &b.radius), (&c.pos, &c.radius));
        let tight = PackingParams {
            max_bubbles: b.len(),
            ..told
        };
        assert!(seed(&d, &size, &tight).is_ok());
        let refused = PackingParams {
            estimated_bubbles: Some(2.5 * b.len() as f64),
            ..tight
        };
        let e = seed(&d, &size, &refused).unwrap_err().to_string();
        let want = format!(
            "size: h asks for about {:.3e} bubbles, more than packing.max_bubbles = {}",
            2.5 * b.len() as f64,
            b.len()
        );
        assert_eq!(e, want);
    }
}
