//! The interior bubbles of a 3D domain (the paper's section 2.1 in 3D, step 4 of its Fig. 2):
//! seeded at the vertices of a modified octree (Yerry and Shephard 1984) refined to follow h and
//! balanced, kept off the surface, then relaxed by eq. 1-2 with the surface bubbles held still.

use super::tunables::{
    INTERIOR_CLEARANCE, MAX_DEPTH, MAX_LEAVES, OCTREE_CENTRES, OCTREE_SPACING, OCTREE_SPLIT,
    OCTREE_THINNING, PAR_MIN, SURFACE_CLEARANCE,
};
use super::Triangulate;
use super::{pack_with, Bubbles, Constraint, PackingDomain, PackingParams, PackingReport};
use crate::geometry::kdtree::KdTree;
use crate::geometry::{point_in_loop, Domain3};
use crate::size::SizeField;
use crate::{Error, Result};
use rayon::prelude::*;
use std::collections::{BTreeSet, HashSet};

impl PackingDomain<3> for Domain3 {
    fn tangent(&self, c: Constraint, v: [f64; 3]) -> [f64; 3] {
        match c {
            Constraint::Fixed | Constraint::Pinned(_) => [0.0; 3],
            Constraint::Edge(e) => {
                let t = self.edge_vector(e);
                let m = dot(v, t) / dot(t, t);
                t.map(|x| m * x)
            }
            Constraint::Face(f) => {
                let n = self.facets[f as usize].normal;
                let m = dot(v, n);
                [v[0] - m * n[0], v[1] - m * n[1], v[2] - m * n[2]]
            }
            Constraint::Interior => v,
        }
    }

    fn admit(&self, c: Constraint, new: [f64; 3], old: [f64; 3], radius: f64) -> [f64; 3] {
        match c {
            Constraint::Fixed | Constraint::Pinned(_) => old,
            Constraint::Edge(e) => {
                // between the edge's corner bubbles, half a radius from each, as in 2D
                let a = self.vertices[self.edges[e as usize].ends[0] as usize];
                let t = self.edge_vector(e);
                let l2 = dot(t, t);
                let margin = (0.5 * radius / l2.sqrt()).min(0.5);
                let u = (dot(sub(new, a), t) / l2).clamp(margin, 1.0 - margin);
                [a[0] + u * t[0], a[1] + u * t[1], a[2] + u * t[2]]
            }
            Constraint::Face(f) => {
                let fr = self.facet_frame(f as usize);
                let q = fr.to_plane(new);
                let mut inside = false;
                for l in &self.facets[f as usize].loops {
                    let lp: Vec<[f64; 2]> = l
                        .iter()
                        .map(|&v| fr.to_plane(self.vertices[v as usize]))
                        .collect();
                    inside ^= point_in_loop(q, &lp);
                }
                if inside {
                    fr.to_space(q)
                } else {
                    old
                }
            }
            Constraint::Interior => {
                if Domain3::contains(self, new) {
                    new
                } else {
                    old
                }
            }
        }
    }

    fn contains(&self, p: [f64; 3]) -> bool {
        Domain3::contains(self, p)
    }

    fn boundary_distance(&self, p: [f64; 3], limit: f64) -> f64 {
        Domain3::boundary_distance(self, p, limit)
    }
}

trait EdgeVector {
    fn edge_vector(&self, e: u32) -> [f64; 3];
}

impl EdgeVector for Domain3 {
    /// From the edge's first end to its second.
    fn edge_vector(&self, e: u32) -> [f64; 3] {
        let [a, b] = self.edges[e as usize].ends;
        sub(self.vertices[b as usize], self.vertices[a as usize])
    }
}

/// How the interior is seeded; the defaults are the tunables'.
#[derive(Clone, Debug, PartialEq)]
pub struct Seed3Options {
    /// Leaf side per local h that the octree aims at ([`OCTREE_SPACING`]).
    pub spacing: f64,
    /// A leaf is split while wider than this many target sides ([`OCTREE_SPLIT`]).
    pub split: f64,
    /// Seed the leaves' centres too (a BCC lattice), not only their vertices
    /// ([`OCTREE_CENTRES`]).
    pub centres: bool,
    /// Candidates closer than this many h (their own) to the boundary are dropped
    /// ([`INTERIOR_CLEARANCE`]).
    pub clearance: f64,
    /// Candidates closer than this many mean h to a surface bubble are dropped
    /// ([`SURFACE_CLEARANCE`]).
    pub surface_clearance: f64,
    /// Greedy thinning from the smallest h: a kept candidate drops the others closer than this
    /// many mean h ([`OCTREE_THINNING`]; 0: none).
    pub thinning: f64,
}

impl Default for Seed3Options {
    fn default() -> Self {
        Seed3Options {
            spacing: OCTREE_SPACING,
            split: OCTREE_SPLIT,
            centres: OCTREE_CENTRES,
            clearance: INTERIOR_CLEARANCE,
            surface_clearance: SURFACE_CLEARANCE,
            thinning: OCTREE_THINNING,
        }
    }
}

/// The surface bubbles (unchanged, first) and then the interior bubbles at the vertices of a
/// modified octree that follows h, with the default [`Seed3Options`].
pub fn seed_interior(
    domain: &Domain3,
    surface: &Bubbles<3>,
    size: &SizeField,
    params: &PackingParams,
) -> Result<Bubbles<3>> {
    seed_interior_with(domain, surface, size, params, &Seed3Options::default())
}

/// [`seed_interior`] with the seeding's options.
pub fn seed_interior_with(
    domain: &Domain3,
    surface: &Bubbles<3>,
    size: &SizeField,
    params: &PackingParams,
    opt: &Seed3Options,
) -> Result<Bubbles<3>> {
    let mut b = surface.clone();
    if domain.facets.is_empty() {
        return Ok(b);
    }
    let stree = KdTree::new(&surface.pos);
    let smax = surface.radius.iter().fold(0.0f64, |m, r| m.max(*r));
    let oct = Octree::build(domain, surface, &stree, size, opt, params.max_bubbles)?;
    let cand = oct.points(opt.centres);
    // each candidate inside, with its h, unless too near the boundary or a surface bubble
    let kept: Vec<Option<([f64; 3], f64)>> = cand
        .par_iter()
        .with_min_len(PAR_MIN / 16)
        .map(|&p| -> Result<Option<([f64; 3], f64)>> {
            if !domain.contains(p) {
                return Ok(None);
            }
            let h = size.h_checked(&p)?;
            if domain.boundary_distance(p, opt.clearance * h) < opt.clearance * h {
                return Ok(None);
            }
            let mut near = false;
            stree.within(&p, opt.surface_clearance * (0.5 * h + smax), |j, d2| {
                let reach = opt.surface_clearance * (0.5 * h + surface.radius[j as usize]);
                near |= d2 < reach * reach;
            });
            Ok((!near).then_some((p, h)))
        })
        .collect::<Result<_>>()?;
    let kept: Vec<([f64; 3], f64)> = kept.into_iter().flatten().collect();
    let kept = thin(kept, opt.thinning);
    if b.len() + kept.len() > params.max_bubbles {
        return Err(Error::input(format!(
            "the size field asks for more than {} bubbles (packing.max_bubbles)",
            params.max_bubbles
        )));
    }
    for (p, h) in kept {
        b.push(p, 0.5 * h, Constraint::Interior);
    }
    Ok(b)
}

/// Greedy thinning from the smallest h (ties by position in the list): a kept point drops the
/// later ones closer than `t` times the pair's mean h. The result keeps the input's order.
fn thin(pts: Vec<([f64; 3], f64)>, t: f64) -> Vec<([f64; 3], f64)> {
    if t <= 0.0 || pts.is_empty() {
        return pts;
    }
    let pos: Vec<[f64; 3]> = pts.iter().map(|p| p.0).collect();
    let tree = KdTree::new(&pos);
    let hmax = pts.iter().fold(0.0f64, |m, p| m.max(p.1));
    let mut order: Vec<usize> = (0..pts.len()).collect();
    order.sort_by(|&i, &j| pts[i].1.total_cmp(&pts[j].1).then(i.cmp(&j)));
    let mut alive = vec![true; pts.len()];
    for &i in &order {
        if !alive[i] {
            continue;
        }
        let (p, h) = pts[i];
        tree.within(&p, t * 0.5 * (h + hmax), |j, d2| {
            let j = j as usize;
            let reach = t * 0.5 * (h + pts[j].1);
            if j != i && alive[j] && d2 < reach * reach {
                alive[j] = false;
            }
        });
    }
    pts.into_iter()
        .zip(alive)
        .filter_map(|(p, a)| a.then_some(p))
        .collect()
}

/// A cell of the octree: its level and integer position at that level.
type Cell = (u32, [u64; 3]);

/// A balanced octree over a cube around the domain, refined where it is wider than h asks.
struct Octree {
    origin: [f64; 3],
    side: f64,
    leaves: BTreeSet<Cell>,
}

impl Octree {
    /// The root cube's leaves of the target side lie exactly OCTREE_SPACING h_ref apart, h_ref
    /// the smallest surface bubble's h (or h at the box's centre), so a uniform field gets one
    /// lattice of its own spacing, not the nearest power of two of the box.
    fn build(
        domain: &Domain3,
        surface: &Bubbles<3>,
        stree: &KdTree<3>,
        size: &SizeField,
        opt: &Seed3Options,
        max_bubbles: usize,
    ) -> Result<Self> {
        let (lo, hi) = domain.bounding_box();
        let extent = (0..3).map(|k| hi[k] - lo[k]).fold(0.0f64, f64::max);
        let centre = [
            0.5 * (lo[0] + hi[0]),
            0.5 * (lo[1] + hi[1]),
            0.5 * (lo[2] + hi[2]),
        ];
        let href = if surface.is_empty() {
            size.h_checked(&centre)?
        } else {
            2.0 * surface.radius.iter().fold(f64::INFINITY, |m, r| m.min(*r))
        };
        let target = opt.spacing * href;
        let mut depth = 0u32;
        while target * f64::powi(2.0, depth as i32) < extent && depth < MAX_DEPTH {
            depth += 1;
        }
        let side = target * f64::powi(2.0, depth as i32);
        let mut t = Octree {
            origin: lo,
            side,
            leaves: BTreeSet::new(),
        };
        let smax = surface.radius.iter().fold(0.0f64, |m, r| m.max(*r));
        let mut work = vec![(0u32, [0u64; 3])];
        while let Some(c) = work.pop() {
            let (l, _) = c;
            let s = t.cell_side(l);
            let split = l < MAX_DEPTH
                && match t.cell_h(domain, surface, stree, smax, size, c)? {
                    Some(h) => s > opt.split * opt.spacing * h,
                    None => false,
                };
            if split {
                work.extend(children(c));
            } else {
                t.leaves.insert(c);
            }
            if t.leaves.len() > MAX_LEAVES.min(max_bubbles.saturating_mul(8)) {
                return Err(Error::input(format!(
                    "the size field asks for more than {} octree cells",
                    t.leaves.len()
                )));
            }
        }
        t.balance();
        Ok(t)
    }

    fn cell_side(&self, level: u32) -> f64 {
        self.side / f64::powi(2.0, level as i32)
    }

    fn corner(&self, (l, ix): Cell) -> [f64; 3] {
        let s = self.cell_side(l);
        std::array::from_fn(|k| self.origin[k] + ix[k] as f64 * s)
    }

    /// The h the cell must follow: at its centre when inside, else the smallest at its corners
    /// inside and at the surface bubbles within its reach; None when it does not meet the
    /// domain.
    fn cell_h(
        &self,
        domain: &Domain3,
        surface: &Bubbles<3>,
        stree: &KdTree<3>,
        smax: f64,
        size: &SizeField,
        c: Cell,
    ) -> Result<Option<f64>> {
        let s = self.cell_side(c.0);
        let o = self.corner(c);
        let mid = o.map(|x| x + 0.5 * s);
        let half_diag = 0.5 * s * 3f64.sqrt();
        let meets = domain.contains(mid) || domain.boundary_distance(mid, half_diag) < half_diag;
        if !meets {
            return Ok(None);
        }
        // h at the centre: the leaves' sides then straddle the target (from 1/OCTREE_SPLIT to
        // 2/OCTREE_SPLIT of it) where h is graded; the smallest h over the cell had made
        // every graded leaf smaller than its h asks
        if domain.contains(mid) {
            return Ok(Some(size.h_checked(&mid)?));
        }
        let mut h = f64::INFINITY;
        for k in 0..8u32 {
            let p = std::array::from_fn(|d| o[d] + if k >> d & 1 == 1 { s } else { 0.0 });
            if domain.contains(p) {
                h = h.min(size.h_checked(&p)?);
            }
        }
        stree.within(&mid, half_diag + smax, |j, d2| {
            let r = surface.radius[j as usize];
            if d2.sqrt() < half_diag + r {
                h = h.min(2.0 * r);
            }
        });
        Ok(h.is_finite().then_some(h))
    }

    /// Splits leaves until no two leaves that touch (by a face, an edge or a corner) differ by
    /// more than one level.
    fn balance(&mut self) {
        let mut lookup: HashSet<Cell> = self.leaves.iter().copied().collect();
        let mut work: Vec<Cell> = self.leaves.iter().rev().copied().collect();
        while let Some(c) = work.pop() {
            if !lookup.contains(&c) {
                continue;
            }
            let (l, ix) = c;
            if l < 2 {
                continue;
            }
            let n = 1i64 << l;
            for d in 0..27 {
                if d == 13 {
                    continue;
                }
                let off = [d % 3 - 1, d / 3 % 3 - 1, d / 9 - 1];
                let q: [i64; 3] = std::array::from_fn(|k| ix[k] as i64 + off[k] as i64);
                if q.iter().any(|&x| x < 0 || x >= n) {
                    continue;
                }
                // the leaf holding the neighbouring cell, when it is coarser than l - 1
                for m in (0..l - 1).rev() {
                    let a: Cell = (m, q.map(|x| (x >> (l - m)) as u64));
                    if lookup.remove(&a) {
                        self.leaves.remove(&a);
                        for ch in children(a) {
                            lookup.insert(ch);
                            self.leaves.insert(ch);
                            work.push(ch);
                        }
                        // the split may make c's other neighbours need splitting too
                        work.push(c);
                        break;
                    }
                }
            }
        }
    }

    /// The leaves' distinct vertices (and their centres with `centres`), in a fixed order.
    fn points(&self, centres: bool) -> Vec<[f64; 3]> {
        let deepest = self.leaves.iter().map(|c| c.0).max().unwrap_or(0) + 1;
        let mut keys: BTreeSet<[u64; 3]> = BTreeSet::new();
        for &(l, ix) in &self.leaves {
            let sh = deepest - l;
            for k in 0..8u64 {
                keys.insert(std::array::from_fn(|d| (ix[d] + (k >> d & 1)) << sh));
            }
            if centres {
                keys.insert(std::array::from_fn(|d| (ix[d] << sh) + (1 << (sh - 1))));
            }
        }
        let unit = self.cell_side(deepest);
        keys.into_iter()
            .map(|k| std::array::from_fn(|d| self.origin[d] + k[d] as f64 * unit))
            .collect()
    }
}

fn children((l, ix): Cell) -> [Cell; 8] {
    std::array::from_fn(|k| {
        (
            l + 1,
            std::array::from_fn(|d| 2 * ix[d] + (k as u64 >> d & 1)),
        )
    })
}

/// The interior packing of a 3D domain: the surface bubbles (already packed, first and
/// unchanged), then interior bubbles seeded by [`seed_interior`] and, with `params.relax`,
/// relaxed and population-controlled with the surface held still. With `tri` (the mesher's
/// Delaunay tetrahedralization, flat tets) the force acts between Delaunay neighbours only and
/// population control also fills empty circumspheres; without it the force acts on every pair
/// in range, as eq. 2 says, which collapses a 3D packing (see the tunables).
pub fn pack_interior(
    domain: &Domain3,
    surface: &Bubbles<3>,
    size: &SizeField,
    params: &PackingParams,
    tri: Option<&Triangulate<'_, 3>>,
    report: &mut PackingReport,
    progress: &mut dyn FnMut(&str),
) -> Result<Bubbles<3>> {
    pack_interior_with(
        domain,
        surface,
        size,
        params,
        &Seed3Options::default(),
        tri,
        report,
        progress,
    )
}

/// [`pack_interior`] with the seeding's options.
#[allow(clippy::too_many_arguments)]
pub fn pack_interior_with(
    domain: &Domain3,
    surface: &Bubbles<3>,
    size: &SizeField,
    params: &PackingParams,
    opt: &Seed3Options,
    tri: Option<&Triangulate<'_, 3>>,
    report: &mut PackingReport,
    progress: &mut dyn FnMut(&str),
) -> Result<Bubbles<3>> {
    let t = std::time::Instant::now();
    progress("seeding the interior");
    let mut b = seed_interior_with(domain, surface, size, params, opt)?;
    report.seconds_seed = t.elapsed().as_secs_f64();
    let held = surface.len();
    for c in &mut b.constraint[..held] {
        *c = Constraint::Fixed;
    }
    let res = pack_with(&mut b, domain, size, params, tri, report, progress);
    b.constraint[..held].copy_from_slice(&surface.constraint);
    for v in &mut b.vel[..held] {
        *v = [0.0; 3];
    }
    res?;
    Ok(b)
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tangent_and_admit_keep_face_and_edge_bubbles_on_them() {
        let d = Domain3::cuboid([0.0; 3], [1.0; 3]).unwrap();
        // facet 0 is x = 0: a motion loses its x part
        let v = d.tangent(Constraint::Face(0), [1.0, 2.0, 3.0]);
        assert!(v[0].abs() < 1e-15 && (v[1] - 2.0).abs() < 1e-15 && (v[2] - 3.0).abs() < 1e-15);
        let p = d.admit(Constraint::Face(0), [0.1, 0.5, 0.5], [0.0, 0.4, 0.4], 0.05);
        assert!(p[0].abs() < 1e-15 && (p[1] - 0.5).abs() < 1e-12);
        let off = d.admit(Constraint::Face(0), [0.0, 1.5, 0.5], [0.0, 0.4, 0.4], 0.05);
        assert_eq!(off, [0.0, 0.4, 0.4]);
        let e = d.edges[0];
        let a = d.vertices[e.ends[0] as usize];
        let b = d.vertices[e.ends[1] as usize];
        let t = sub(b, a);
        let w = d.tangent(Constraint::Edge(0), [1.0, 1.0, 1.0]);
        let cross = [
            w[1] * t[2] - w[2] * t[1],
            w[2] * t[0] - w[0] * t[2],
            w[0] * t[1] - w[1] * t[0],
        ];
        assert!(cross.iter().all(|x| x.abs() < 1e-15));
        let q = d.admit(Constraint::Edge(0), [5.0, 5.0, 5.0], a, 0.1);
        let u = dot(sub(q, a), t) / dot(t, t);
        assert!(
            (u - 0.95).abs() < 1e-12,
            "clamped half a radius from the end: {u}"
        );
        assert_eq!(d.tangent(Constraint::Fixed, [1.0; 3]), [0.0; 3]);
        let out = d.admit(Constraint::Interior, [1.2, 0.5, 0.5], [0.9, 0.5, 0.5], 0.05);
        assert_eq!(out, [0.9, 0.5, 0.5]);
    }

    #[test]
    fn octree_is_balanced_and_follows_h() {
        let d = Domain3::cuboid([0.0; 3], [1.0; 3]).unwrap();
        let e = crate::size::Expr::parse("0.03 + 0.3 * x").unwrap();
        let size = SizeField::expr(e);
        let opt = Seed3Options::default();
        let t = Octree::build(
            &d,
            &Bubbles::default(),
            &KdTree::new(&[] as &[[f64; 3]]),
            &size,
            &opt,
            1 << 30,
        )
        .unwrap();
        let lookup: HashSet<Cell> = t.leaves.iter().copied().collect();
        let mut levels = BTreeSet::new();
        for &(l, ix) in &t.leaves {
            levels.insert(l);
            // no leaf touching this one is more than one level coarser
            for m in 0..l.saturating_sub(1) {
                for d in 0..27i64 {
                    let off = [d % 3 - 1, d / 3 % 3 - 1, d / 9 - 1];
                    let q: Vec<i64> = (0..3).map(|k| ix[k] as i64 + off[k]).collect();
                    if q.iter().any(|&x| x < 0 || x >= 1 << l) {
                        continue;
                    }
                    let a = (m, [0, 1, 2].map(|k| (q[k] >> (l - m)) as u64));
                    assert!(!lookup.contains(&a), "{:?} touches {:?}", (l, ix), a);
                }
            }
        }
        assert!(
            levels.len() >= 3,
            "a graded field gets several levels: {levels:?}"
        );
    }
}
