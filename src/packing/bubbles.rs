//! The bubbles of the paper's section 2 as a structure of arrays (centre, velocity, radius and
//! what each may do), and the domain's side of the packing: how a constraint moves a bubble.

/// How a bubble may move.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Constraint {
    /// A corner: never moves, never deleted.
    Fixed,
    /// Slides along boundary segment (2D) or edge (3D) `k`.
    Edge(u32),
    /// On boundary segment `k` but never moves: the first bubble beside an acute corner, at
    /// the same distance from it on both edges, so that the wedge's tip triangle is isosceles
    /// (across a sharp wedge the first edge bubbles overlap, and sliding pushed one away).
    Pinned(u32),
    /// Moves in the plane of facet `k` (3D surface packing).
    Face(u32),
    /// Free, but kept inside the domain.
    Interior,
}

impl Constraint {
    /// True for a bubble that never moves (a corner or a pinned edge bubble).
    pub fn is_held(self) -> bool {
        matches!(self, Constraint::Fixed | Constraint::Pinned(_))
    }
}

/// The bubbles, as a structure of arrays.
#[derive(Clone, Debug, Default)]
pub struct Bubbles<const D: usize> {
    /// Centres.
    pub pos: Vec<[f64; D]>,
    /// Velocities.
    pub vel: Vec<[f64; D]>,
    /// Radii, h/2 at the centre.
    pub radius: Vec<f64>,
    /// What each bubble may do.
    pub constraint: Vec<Constraint>,
}

impl<const D: usize> Bubbles<D> {
    /// Number of bubbles.
    pub fn len(&self) -> usize {
        self.pos.len()
    }

    /// True when there is no bubble.
    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }

    /// Adds a bubble at rest.
    pub fn push(&mut self, p: [f64; D], radius: f64, c: Constraint) {
        self.pos.push(p);
        self.vel.push([0.0; D]);
        self.radius.push(radius);
        self.constraint.push(c);
    }

    /// Keeps the bubbles for which `keep[i]` is true, in order.
    pub fn retain(&mut self, keep: &[bool]) {
        let mut k = 0;
        for i in 0..self.len() {
            if keep[i] {
                self.pos[k] = self.pos[i];
                self.vel[k] = self.vel[i];
                self.radius[k] = self.radius[i];
                self.constraint[k] = self.constraint[i];
                k += 1;
            }
        }
        self.pos.truncate(k);
        self.vel.truncate(k);
        self.radius.truncate(k);
        self.constraint.truncate(k);
    }
}

/// The constraints of a domain, as the packer needs them.
pub trait PackingDomain<const D: usize>: Sync {
    /// The part of a motion `v` that constraint `c` allows.
    fn tangent(&self, c: Constraint, v: [f64; D]) -> [f64; D];
    /// Where a bubble of `radius` that moved from `old` to `new` may stay: on its edge or
    /// face, inside.
    fn admit(&self, c: Constraint, new: [f64; D], old: [f64; D], radius: f64) -> [f64; D];
    /// True when `p` is strictly inside the domain.
    fn contains(&self, p: [f64; D]) -> bool;
    /// Distance from `p` to the boundary, or `limit` when it is farther than that.
    fn boundary_distance(&self, p: [f64; D], limit: f64) -> f64;
}

/// Drops every bubble that sits exactly where another one does (a corner's or an edge
/// bubble's place wins over an interior one's), so that the Delaunay step sees distinct points.
/// Returns how many were dropped.
pub fn remove_coincident<const D: usize>(b: &mut Bubbles<D>) -> usize {
    let rank = |c: Constraint| match c {
        Constraint::Fixed | Constraint::Pinned(_) => 0,
        Constraint::Edge(_) => 1,
        Constraint::Face(_) => 2,
        Constraint::Interior => 3,
    };
    let mut order: Vec<usize> = (0..b.len()).collect();
    order.sort_by(|&i, &j| {
        b.pos[i]
            .iter()
            .zip(&b.pos[j])
            .map(|(x, y)| x.total_cmp(y))
            .find(|o| o.is_ne())
            .unwrap_or(std::cmp::Ordering::Equal)
            .then(rank(b.constraint[i]).cmp(&rank(b.constraint[j])))
            .then(i.cmp(&j))
    });
    let mut keep = vec![true; b.len()];
    for w in order.windows(2) {
        if b.pos[w[0]] == b.pos[w[1]] {
            keep[w[1]] = false;
        }
    }
    let dropped = keep.iter().filter(|k| !**k).count();
    if dropped > 0 {
        b.retain(&keep);
    }
    dropped
}
