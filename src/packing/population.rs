//! Population control (the paper's section 2.3): when the system is relatively stable, delete
//! the interior bubbles that are crowded, overlap or stray off the boundary, and insert bubbles
//! where one has too few neighbours or, in 2D, an angular gap wider than a lattice leaves.

use super::force::RANGE;
use super::neighbours::{mirrored_rows, Triangulate};
use super::tunables::{
    ANGULAR_GAP_DEGREES, COUNT_MARGIN, INSERT_CLEARANCE, INSERT_SPACING, OFF_BOUNDARY, OVERLAP,
    PAR_MIN,
};
use super::{Bubbles, Constraint, PackingDomain, PackingParams, SplitMix64};
use crate::geometry::kdtree::KdTree;
use crate::size::SizeField;
use crate::{Error, Result};
use rayon::prelude::*;

/// Every bubble's neighbours within the proximity range: (index, distance / r0), by index;
/// row i is `near[i]` (CSR, from [`mirrored_rows`]).
struct Near {
    start: Vec<u32>,
    list: Vec<(u32, f64)>,
}

impl std::ops::Index<usize> for Near {
    type Output = [(u32, f64)];

    fn index(&self, i: usize) -> &[(u32, f64)] {
        &self.list[self.start[i] as usize..self.start[i + 1] as usize]
    }
}

/// What one population control did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Control {
    /// Bubbles inserted.
    pub inserted: usize,
    /// Bubbles deleted.
    pub deleted: usize,
    /// Insertions that refill the place of a bubble deleted by the same control (closer to
    /// it than their stable distance), each deletion refilled once: a crowded bubble deleted
    /// leaves its neighbours an angular gap, which the insertion rule fills again. Such a swap
    /// moves a bubble by less than its diameter, which is the relaxation's work, and leaves the
    /// count as it was.
    pub swaps: usize,
}

impl Control {
    /// Insertions and deletions other than swaps: the changes the control made to the
    /// population, as against the places of its bubbles.
    pub fn changes(&self) -> usize {
        self.inserted + self.deleted - 2 * self.swaps
    }
}

/// Population control (the paper's section 2.3): deletes a bubble that has more neighbours than
/// the upper bound or overlaps another heavily, and inserts bubbles where one has fewer than the
/// lower bound or (2D) an angular gap between neighbours wider than a lattice can leave, which
/// catches the single vacancies the count cannot see. Only interior bubbles are deleted or added.
pub fn population_control<const D: usize, G: PackingDomain<D>>(
    b: &mut Bubbles<D>,
    dom: &G,
    size: &SizeField,
    params: &PackingParams,
    rng: &mut SplitMix64,
) -> Result<Control> {
    population_control_with(b, dom, size, params, rng, None)
}

/// [`population_control`] that, given the caller's triangulation `tri` (3D), also inserts a
/// bubble at the centre of every empty circumsphere wider than `tri.empty_sphere` h there: the
/// vacancies of a 3D packing, which the neighbour count misses as the 2D angular gaps are.
pub fn population_control_with<const D: usize, G: PackingDomain<D>>(
    b: &mut Bubbles<D>,
    dom: &G,
    size: &SizeField,
    params: &PackingParams,
    rng: &mut SplitMix64,
    tri: Option<&Triangulate<'_, D>>,
) -> Result<Control> {
    let [lower, upper] = params.neighbour_bounds(D);
    let near = near_lists(b);
    let keep = deletions(b, dom, &near, upper);
    // the deleted bubbles, for the swaps
    let gone: Vec<([f64; D], f64)> = (0..b.len())
        .filter(|&i| !keep[i])
        .map(|i| (b.pos[i], b.radius[i]))
        .collect();
    let mut cand = candidates(b, &near, &keep, lower, rng);
    if let Some(tri) = tri {
        cand.extend(empty_spheres(
            b,
            dom,
            &(tri.triangulate)(&b.pos),
            &keep,
            size,
            tri.empty_sphere,
        )?);
    }
    b.retain(&keep);
    let added = accepted(b, dom, size, cand)?;
    let inserted = added.len();
    let swaps = swaps(&gone, &added);
    for (p, r) in added {
        b.push(p, r, Constraint::Interior);
    }
    if b.len() > params.max_bubbles {
        return Err(Error::input(format!(
            "the size field asks for more than {} bubbles (packing.max_bubbles)",
            params.max_bubbles
        )));
    }
    Ok(Control {
        inserted,
        deleted: gone.len(),
        swaps,
    })
}

/// The insertions `added` that refill the place of a deleted bubble of `gone`: each, in order,
/// takes the nearest deletion not yet taken that is closer than their stable distance.
fn swaps<const D: usize>(gone: &[([f64; D], f64)], added: &[([f64; D], f64)]) -> usize {
    if gone.is_empty() || added.is_empty() {
        return 0;
    }
    let pts: Vec<[f64; D]> = gone.iter().map(|g| g.0).collect();
    let tree = KdTree::new(&pts);
    let largest = gone.iter().map(|g| g.1).fold(0.0, f64::max);
    let mut taken = vec![false; gone.len()];
    let mut count = 0;
    for &(p, r) in added {
        let mut best: Option<(f64, u32)> = None;
        tree.within(&p, r + largest, |j, d2| {
            let r0 = r + gone[j as usize].1;
            if !taken[j as usize] && d2 < r0 * r0 && best.is_none_or(|b| (d2, j) < b) {
                best = Some((d2, j));
            }
        });
        if let Some((_, j)) = best {
            taken[j as usize] = true;
            count += 1;
        }
    }
    count
}

/// Every bubble's neighbours within the proximity range: RANGE r0 counts the six of a
/// hexagonal lattice (at r0) but not the next ring (at sqrt(3) r0). Each bubble looks for the
/// partners no larger than itself, within 2 RANGE r (the larger of a pair reaches the smaller),
/// and each pair found goes to both rows: a search of every partner up to three times larger
/// (radius 6 r) had visited four times the points, half of a control's time on graded_1e4.
fn near_lists<const D: usize>(b: &Bubbles<D>) -> Near {
    let tree = KdTree::new(&b.pos);
    let (start, list) = mirrored_rows(
        b.len(),
        |i, row| {
            let ri = b.radius[i];
            tree.within(&b.pos[i], 2.0 * RANGE * ri, |j, d2| {
                let rj = b.radius[j as usize];
                let smaller = rj < ri || (rj == ri && j as usize > i);
                let r0 = ri + rj;
                if smaller && d2 < (RANGE * r0) * (RANGE * r0) * COUNT_MARGIN {
                    row.push((j, d2.sqrt() / r0));
                }
            });
        },
        |e| e.0,
        |i, e| (i, e.1),
    );
    Near { start, list }
}

/// Which bubbles stay: an interior bubble goes when it has more than `upper` neighbours,
/// overlaps a neighbour that stays, or sits off the boundary; crowded bubbles first, and never
/// two neighbours in one pass.
fn deletions<const D: usize, G: PackingDomain<D>>(
    b: &Bubbles<D>,
    dom: &G,
    near: &Near,
    upper: usize,
) -> Vec<bool> {
    let n = b.len();
    let mut keep = vec![true; n];
    let mut touched = vec![false; n];
    let mut order: Vec<usize> = (0..n)
        .filter(|&i| b.constraint[i] == Constraint::Interior)
        .collect();
    order.sort_by_key(|&i| (std::cmp::Reverse(near[i].len()), i));
    // the boundary test of every interior bubble, in parallel: it does not depend on the
    // greedy order, and had been most of a control's time in its serial loop
    let off: Vec<bool> = order
        .par_iter()
        .with_min_len(PAR_MIN)
        .map(|&i| dom.boundary_distance(b.pos[i], b.radius[i]) < OFF_BOUNDARY * b.radius[i])
        .collect();
    for (&i, off) in order.iter().zip(off) {
        if touched[i] {
            continue;
        }
        let crowded = near[i].len() > upper;
        let overlap = near[i]
            .iter()
            .any(|&(j, w)| w < OVERLAP && keep[j as usize]);
        if crowded || overlap || off {
            keep[i] = false;
            for &(j, _) in &near[i] {
                touched[j as usize] = true;
            }
        }
    }
    keep
}

/// Where to insert, from the bubbles that stay: beside an interior bubble with fewer than
/// `lower` neighbours, in its widest gap (anywhere if alone), and in 2D in any bubble's
/// angular gap wider than [`ANGULAR_GAP_DEGREES`].
fn candidates<const D: usize>(
    b: &Bubbles<D>,
    near: &Near,
    keep: &[bool],
    lower: usize,
    rng: &mut SplitMix64,
) -> Vec<[f64; D]> {
    let mut cand = Vec::new();
    for i in 0..b.len() {
        if !keep[i] {
            continue;
        }
        let nbrs: Vec<u32> = near[i]
            .iter()
            .filter(|a| keep[a.0 as usize])
            .map(|a| a.0)
            .collect();
        let h = 2.0 * b.radius[i];
        if b.constraint[i] == Constraint::Interior && nbrs.len() < lower {
            if let Some(p) = widest_gap(&b.pos, i, &nbrs, h, 0.0, rng) {
                cand.push(p);
            }
        } else if D == 2 {
            let min_gap = ANGULAR_GAP_DEGREES.to_radians();
            if let Some(p) = widest_gap(&b.pos, i, &nbrs, h, min_gap, rng) {
                cand.push(p);
            }
        }
    }
    cand
}

/// The centres inside the domain of the simplices of kept bubbles whose circumradius exceeds
/// `wide` times h at the centre (a Delaunay simplex's circumsphere holds no bubble).
fn empty_spheres<const D: usize, G: PackingDomain<D>>(
    b: &Bubbles<D>,
    dom: &G,
    simplices: &[u32],
    keep: &[bool],
    size: &SizeField,
    wide: f64,
) -> Result<Vec<[f64; D]>> {
    let mut out = Vec::new();
    // under a uniform h the radius decides before the domain's inside test, which is most of
    // the work (a ray against every facet, for each of about 5.5 simplices per bubble); the
    // same centres come out in the same order
    let uniform = size.as_uniform();
    for s in simplices.chunks_exact(D + 1) {
        if s.iter()
            .any(|&v| v as usize >= b.len() || !keep[v as usize])
        {
            continue;
        }
        let Some((c, r)) = circumsphere(s.iter().map(|&v| b.pos[v as usize])) else {
            continue;
        };
        if uniform.is_some_and(|h| !(r > wide * h)) {
            continue;
        }
        // a flat simplex on the hull has its centre far outside, where h may not be defined
        if !dom.contains(c) {
            continue;
        }
        let h = size.h_checked(&c)?;
        if r > wide * h {
            out.push(c);
        }
    }
    Ok(out)
}

/// The circumcentre and circumradius of a simplex of `D + 1` points, or None when it is flat:
/// 2 (p_k - p_0) . c = |p_k|^2 - |p_0|^2, solved by elimination with partial pivoting.
fn circumsphere<const D: usize>(
    mut pts: impl Iterator<Item = [f64; D]>,
) -> Option<([f64; D], f64)> {
    let p0 = pts.next()?;
    let mut a = [[0.0; D]; D];
    let mut rhs = [0.0; D];
    for k in 0..D {
        let p = pts.next()?;
        for m in 0..D {
            a[k][m] = p[m] - p0[m];
            rhs[k] += 0.5 * (p[m] - p0[m]) * (p[m] - p0[m]);
        }
    }
    let scale = a.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
    for col in 0..D {
        let piv = (col..D).max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))?;
        if !(a[piv][col].abs() > 1e-12 * scale) {
            return None;
        }
        a.swap(col, piv);
        rhs.swap(col, piv);
        for row in col + 1..D {
            let f = a[row][col] / a[col][col];
            for m in col..D {
                a[row][m] -= f * a[col][m];
            }
            rhs[row] -= f * rhs[col];
        }
    }
    let mut x = [0.0; D];
    for row in (0..D).rev() {
        let mut v = rhs[row];
        for m in row + 1..D {
            v -= a[row][m] * x[m];
        }
        x[row] = v / a[row][row];
    }
    let r = x.iter().map(|v| v * v).sum::<f64>().sqrt();
    let mut c = p0;
    for m in 0..D {
        c[m] += x[m];
    }
    Some((c, r))
}

/// The candidates that are inside, at least [`INSERT_CLEARANCE`] radii from the boundary and
/// [`INSERT_SPACING`] r0 from every bubble and from each other, in order, with their radii.
fn accepted<const D: usize, G: PackingDomain<D>>(
    b: &Bubbles<D>,
    dom: &G,
    size: &SizeField,
    cand: Vec<[f64; D]>,
) -> Result<Vec<([f64; D], f64)>> {
    let tree = KdTree::new(&b.pos);
    let apart = |p: [f64; D], q: [f64; D], r0: f64| {
        crate::geometry::dist2(p, q) >= (INSERT_SPACING * r0) * (INSERT_SPACING * r0)
    };
    let mut added: Vec<([f64; D], f64)> = Vec::new();
    for p in cand {
        if !dom.contains(p) {
            continue;
        }
        let r = 0.5 * size.h_checked(&p)?;
        if dom.boundary_distance(p, 2.0 * r) < INSERT_CLEARANCE * r {
            continue;
        }
        let mut ok = true;
        tree.within(&p, 2.0 * RANGE * r, |j, d2| {
            let r0 = r + b.radius[j as usize];
            if d2 < (INSERT_SPACING * r0) * (INSERT_SPACING * r0) {
                ok = false;
            }
        });
        if ok && added.iter().all(|(q, rq)| apart(*q, p, r + rq)) {
            added.push((p, r));
        }
    }
    Ok(added)
}

/// In 2D: the point at distance h from bubble i along the bisector of the widest angular gap
/// between its neighbours, when that gap is wider than `min_gap`. In 3D: a point at distance h
/// in a random direction (only used for bubbles short of neighbours).
fn widest_gap<const D: usize>(
    pos: &[[f64; D]],
    i: usize,
    nbrs: &[u32],
    h: f64,
    min_gap: f64,
    rng: &mut SplitMix64,
) -> Option<[f64; D]> {
    let xi = pos[i];
    let mut out = xi;
    if D != 2 {
        if min_gap > 0.0 {
            return None;
        }
        // a normalised point of the cube: not uniform on the sphere, enough beside a lonely one
        let mut d = [0.0; D];
        let mut l = 0.0;
        for v in d.iter_mut() {
            *v = rng.next_f64() - 0.5;
            l += *v * *v;
        }
        let l = l.sqrt().max(1e-12);
        for k in 0..D {
            out[k] += h * d[k] / l;
        }
        return Some(out);
    }
    let bis = if nbrs.is_empty() {
        rng.next_f64() * std::f64::consts::TAU
    } else {
        let ang: Vec<f64> = nbrs
            .iter()
            .map(|&j| (pos[j as usize][1] - xi[1]).atan2(pos[j as usize][0] - xi[0]))
            .collect();
        let (gap, bisector) = widest_angle(ang);
        if gap <= min_gap {
            return None;
        }
        bisector
    };
    out[0] += h * bis.cos();
    out[1] += h * bis.sin();
    Some(out)
}

/// The widest gap between consecutive angles (radians, not empty) around the circle, and its
/// bisector.
fn widest_angle(mut ang: Vec<f64>) -> (f64, f64) {
    ang.sort_by(f64::total_cmp);
    let mut best = (f64::NEG_INFINITY, 0.0);
    for k in 0..ang.len() {
        let a = ang[k];
        let b = if k + 1 < ang.len() {
            ang[k + 1]
        } else {
            ang[0] + std::f64::consts::TAU
        };
        if b - a > best.0 {
            best = (b - a, 0.5 * (a + b));
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn circumsphere_of_a_corner_tet() {
        let pts = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
        ];
        let (c, r) = circumsphere(pts.into_iter()).unwrap();
        assert!(c.iter().all(|x| (x - 0.5).abs() < 1e-12));
        assert!((r - 0.75f64.sqrt()).abs() < 1e-12);
        let flat = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [1.0, 1.0, 0.0],
        ];
        assert!(circumsphere(flat.into_iter()).is_none());
    }

    /// A pair within the force's range is in both rows, however different the radii: a bubble
    /// five times smaller than its partner reaches it only through the larger one's search.
    #[test]
    fn near_lists_are_symmetric_across_sizes() {
        let mut b = Bubbles::default();
        b.push([0.0, 0.0], 1.0, Constraint::Interior);
        b.push([1.5, 0.0], 0.2, Constraint::Interior);
        b.push([0.0, 1.9], 0.2, Constraint::Interior); // beyond 1.5 (1.0 + 0.2) 0.995
        b.push([1.5, 0.5], 0.2, Constraint::Interior); // 0.5 from the second
        let near = near_lists(&b);
        let ids = |i: usize| near[i].iter().map(|a| a.0).collect::<Vec<u32>>();
        assert_eq!(ids(0), vec![1, 3]);
        assert_eq!(ids(1), vec![0, 3]);
        assert_eq!(ids(2), Vec::<u32>::new());
        assert_eq!(ids(3), vec![0, 1]);
        let w = near[1][0].1;
        assert!((w - 1.5 / 1.2).abs() < 1e-15 && w == near[0][0].1);
    }

    /// Each insertion takes the nearest deletion within the pair's stable distance, and each
    /// deletion is taken once.
    #[test]
    fn a_swap_refills_the_place_of_a_deletion_once() {
        let gone = [([0.0, 0.0], 0.5), ([3.0, 0.0], 0.5)];
        let added = [
            ([0.3, 0.0], 0.5),  // refills the first
            ([-0.3, 0.0], 0.5), // near the first too, which is taken
            ([3.0, 1.2], 0.5),  // farther from the second than 0.5 + 0.5
            ([2.4, 0.0], 0.25), // 0.6 from the second, under 0.25 + 0.5
        ];
        assert_eq!(swaps(&gone, &added), 2);
        assert_eq!(swaps(&gone, &added[..3]), 1);
        assert_eq!(swaps::<2>(&[], &added), 0);
        let c = Control {
            inserted: 4,
            deleted: 2,
            swaps: 2,
        };
        assert_eq!(c.changes(), 2);
    }

    #[test]
    fn widest_angle_wraps_around() {
        let (gap, bis) = widest_angle(vec![0.25 * PI, -0.25 * PI, 0.0]);
        assert!((gap - 1.5 * PI).abs() < 1e-12 && (bis - PI).abs() < 1e-12);
    }

    /// A hexagonal ring leaves no gap over 60 degrees; a vacancy in it leaves one of 120, which
    /// the angular-gap rule fills at the vacancy, h from the centre.
    #[test]
    fn a_vacancy_is_found_by_its_angular_gap() {
        let ring = |k: usize| {
            let a = k as f64 * PI / 3.0;
            [a.cos(), a.sin()]
        };
        let mut pos = vec![[0.0, 0.0]];
        pos.extend((0..6).map(ring));
        let mut rng = SplitMix64::new(1);
        let gap = ANGULAR_GAP_DEGREES.to_radians();
        let full: Vec<u32> = (1..7).collect();
        assert_eq!(widest_gap(&pos, 0, &full, 1.0, gap, &mut rng), None);
        let vacant: Vec<u32> = (1..7).filter(|&j| j != 3).collect();
        let p = widest_gap(&pos, 0, &vacant, 1.0, gap, &mut rng).unwrap();
        let want = ring(2);
        assert!((p[0] - want[0]).abs() < 1e-12 && (p[1] - want[1]).abs() < 1e-12);
    }
}
