//! Verlet neighbour lists for the proximity force of eq. 2: every pair within the force's range
//! plus a skin, rebuilt only when a bubble has moved far enough to change them.

use super::force::RANGE;
use super::tunables::{DELAUNAY_SKIN, LOCAL_REPAIR, PAR_MIN, SKIN};
use super::Bubbles;
use crate::geometry::kdtree::KdTree;
use rayon::prelude::*;

/// The rows of a CSR array, `flat[start[i]..start[i + 1]]`, as slices that threads may fill
/// apart.
fn row_slices<'a, T>(flat: &'a mut [T], start: &[u32]) -> Vec<&'a mut [T]> {
    let mut rows = Vec::with_capacity(start.len().saturating_sub(1));
    let mut rest = flat;
    for w in start.windows(2) {
        let (row, r) = rest.split_at_mut((w[1] - w[0]) as usize);
        rows.push(row);
        rest = r;
    }
    rows
}

/// The two largest of two pairs (each largest first), largest first: an exact reduction, the
/// same in any order.
fn top_two(a: (f64, f64), c: (f64, f64)) -> (f64, f64) {
    if a.0 >= c.0 {
        (a.0, a.1.max(c.0))
    } else {
        (c.0, c.1.max(a.0))
    }
}

/// Bubbles per task of [`mirrored_rows`] (about as many as [`PAR_MIN`]).
const BLOCK: usize = 256;

/// Symmetric rows of pairs, in CSR form (row i is `list[start[i]..start[i + 1]]`), from half
/// rows in which each pair is found once: `half(i, row)` pushes onto `row` the entries of the
/// pairs bubble i finds; each entry goes to row i, and `mirror(i, entry)` to the row of its
/// partner `partner(entry)`. The half rows are found in parallel in blocks of [`BLOCK`]
/// bubbles with one flat list each (a vector per bubble had made the allocator a third of a
/// list build); every row comes out in increasing order of partner.
pub(super) fn mirrored_rows<E: Copy + Default + Send + Sync>(
    n: usize,
    half: impl Fn(usize, &mut Vec<E>) + Sync,
    partner: impl Fn(&E) -> u32 + Sync,
    mirror: impl Fn(u32, &E) -> E,
) -> (Vec<u32>, Vec<E>) {
    let blocks: Vec<(Vec<u32>, Vec<E>)> = (0..n.div_ceil(BLOCK))
        .into_par_iter()
        .map(|k| {
            let (lo, hi) = (k * BLOCK, ((k + 1) * BLOCK).min(n));
            let mut lens = Vec::with_capacity(hi - lo);
            let mut flat = Vec::with_capacity(8 * (hi - lo));
            for i in lo..hi {
                let before = flat.len();
                half(i, &mut flat);
                lens.push((flat.len() - before) as u32);
            }
            (lens, flat)
        })
        .collect();
    let rows = || {
        blocks.iter().flat_map(|(lens, flat)| {
            let mut at = 0;
            lens.iter().map(move |&l| {
                let row = &flat[at..at + l as usize];
                at += l as usize;
                row
            })
        })
    };
    let mut start = vec![0u32; n + 1];
    for (i, row) in rows().enumerate() {
        start[i + 1] += row.len() as u32;
        for e in row {
            start[partner(e) as usize + 1] += 1;
        }
    }
    for i in 0..n {
        start[i + 1] += start[i];
    }
    let mut fill = start.clone();
    let mut list = vec![E::default(); start[n] as usize];
    for (i, row) in rows().enumerate() {
        for e in row {
            let j = partner(e) as usize;
            list[fill[i] as usize] = *e;
            fill[i] += 1;
            list[fill[j] as usize] = mirror(i as u32, e);
            fill[j] += 1;
        }
    }
    row_slices(&mut list, &start)
        .par_iter_mut()
        .with_min_len(PAR_MIN)
        .for_each(|row| row.sort_unstable_by_key(|e| partner(e)));
    (start, list)
}

/// What a refresh of the lists did.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Refresh {
    /// Nothing: the lists are still good.
    None,
    /// The lists around the bubbles that moved were renewed.
    Local,
    /// Every list was rebuilt.
    Full,
}

/// Neighbour lists in CSR form over pairs closer than `RANGE * (r_i + r_j) * (1 + skin)`,
/// rebuilt only when some bubble has moved far enough to change them (a Verlet list).
pub(super) struct Neighbours<const D: usize> {
    start: Vec<u32>,
    list: Vec<u32>,
    anchor: Vec<[f64; D]>,
    anchor_radius: Vec<f64>,
}

/// The caller's Delaunay triangulation of a point set, as flat simplices of `D + 1` indices
/// (packing comes before delaunay in the module chain, so the mesher passes it in), and how
/// the packer uses it: the force acts between its neighbours only, whose lists are rebuilt once
/// two bubbles' moves sum to `skin` radii, and population control inserts a bubble at the
/// centre of every empty circumsphere of radius over `empty_sphere` h.
#[derive(Clone, Copy)]
pub struct Triangulate<'a, const D: usize> {
    /// The triangulation: points in, flat simplices out.
    pub triangulate: &'a (dyn Fn(&[[f64; D]]) -> Vec<u32> + Sync),
    /// [`DELAUNAY_SKIN`] by default.
    pub skin: f64,
    /// [`EMPTY_SPHERE`](super::tunables::EMPTY_SPHERE) by default.
    pub empty_sphere: f64,
}

impl<'a, const D: usize> Triangulate<'a, D> {
    /// The triangulation `f` with the tuned skin and empty-sphere rule.
    pub fn new(f: &'a (dyn Fn(&[[f64; D]]) -> Vec<u32> + Sync)) -> Self {
        Triangulate {
            triangulate: f,
            skin: DELAUNAY_SKIN,
            empty_sphere: super::tunables::EMPTY_SPHERE,
        }
    }
}

impl<const D: usize> Neighbours<D> {
    /// The lists of the bubbles where they are now.
    pub(super) fn build(b: &Bubbles<D>) -> Self {
        let tree = KdTree::new(&b.pos);
        // each bubble finds the partners no larger than itself; the larger one of a pair always
        // reaches the smaller, since RANGE (r_i + r_j) <= 2 RANGE r_i when r_j <= r_i
        let (count, list) = mirrored_rows(
            b.len(),
            |i, row| {
                let ri = b.radius[i];
                tree.within(&b.pos[i], 2.0 * RANGE * ri * (1.0 + SKIN), |j, d2| {
                    let j = j as usize;
                    if j == i {
                        return;
                    }
                    let rj = b.radius[j];
                    let smaller = rj < ri || (rj == ri && j > i);
                    let reach = RANGE * (ri + rj) * (1.0 + SKIN);
                    if smaller && d2 < reach * reach {
                        row.push(j as u32);
                    }
                });
            },
            |&j| j,
            |i, _| i,
        );
        Neighbours {
            start: count,
            list,
            anchor: b.pos.clone(),
            anchor_radius: b.radius.clone(),
        }
    }

    /// The lists of the edges of the caller's triangulation of the bubbles where they are now,
    /// or of the range rule without one.
    pub(super) fn build_with(b: &Bubbles<D>, tri: Option<&Triangulate<'_, D>>) -> Self {
        let Some(tri) = tri else {
            return Neighbours::build(b);
        };
        let (start, list) = edge_rows::<D>(&(tri.triangulate)(&b.pos), b.len());
        Neighbours {
            start,
            list,
            anchor: b.pos.clone(),
            anchor_radius: b.radius.clone(),
        }
    }

    /// The neighbours of bubble `i`, in increasing order.
    pub(super) fn of(&self, i: usize) -> &[u32] {
        &self.list[self.start[i] as usize..self.start[i + 1] as usize]
    }

    /// Rebuilds the lists when some bubble has moved so far since the last build that a pair
    /// within the force's range might be missing. Lists from the caller's triangulation are
    /// renewed once two bubbles' moves since their lists were made sum to more than half
    /// [`DELAUNAY_SKIN`] (`tri.skin`) times their radii, as a Delaunay neighbourhood changes
    /// with any move and the skin only bounds how stale it may be; only around the bubbles
    /// that moved more than half the skin times their own radius, unless too many did
    /// ([`Neighbours::repair`]): every bubble had been re-triangulated for the moves of a few.
    pub(super) fn refresh_with(
        &mut self,
        b: &Bubbles<D>,
        tri: Option<&Triangulate<'_, D>>,
    ) -> Refresh {
        let Some(t) = tri else {
            let s = self.stale(b);
            if s {
                *self = Neighbours::build(b);
                return Refresh::Full;
            }
            return Refresh::None;
        };
        // renewed once two bubbles' moves sum to more than half the skin times their radii,
        // around those that moved more than half the skin times their own, so that every other
        // pair keeps within it. Half: a list renewed only when its own bubble moves lives
        // longer than under rebuilds of all, which renewed every list whenever one pair used
        // the skin; at the whole skin the graded cube's q fell (0.902 against 0.906, 23 tets
        // under 10 degrees against 11)
        let each = 0.5 * t.skin;
        let (e1, e2) = (0..b.len())
            .into_par_iter()
            .with_min_len(PAR_MIN)
            .map(|i| {
                let moved = crate::geometry::dist2(b.pos[i], self.anchor[i]).sqrt();
                (moved - each * self.anchor_radius[i], f64::NEG_INFINITY)
            })
            .reduce(|| (f64::NEG_INFINITY, f64::NEG_INFINITY), top_two);
        if e1 + e2 <= 0.0 {
            return Refresh::None;
        }
        let moved: Vec<u32> = (0..b.len() as u32)
            .into_par_iter()
            .with_min_len(PAR_MIN)
            .filter(|&i| {
                let i = i as usize;
                let r = each * self.anchor_radius[i];
                crate::geometry::dist2(b.pos[i], self.anchor[i]) > r * r
            })
            .collect();
        if moved.is_empty() {
            return Refresh::None;
        }
        let limit = (LOCAL_REPAIR * b.len() as f64) as usize;
        if self.repair(b, t, &moved, limit) {
            return Refresh::Local;
        }
        *self = Neighbours::build_with(b, tri);
        Refresh::Full
    }

    /// Re-triangulates only around the bubbles `moved`: their lists and those of their
    /// neighbours (the set A) are replaced by the edges at A of the caller's triangulation of A
    /// and two more rings of neighbours (R), the rest kept; false, with nothing changed, when R
    /// would hold more than `limit` bubbles or the caller returns no simplex
    /// for it. A tet at a bubble of A has its
    /// circumsphere within about 1.6 h of it, inside the two rings, so the local Delaunay
    /// neighbours of A are the global ones; the hull of R, where the local triangulation is
    /// wrong, only joins bubbles outside A.
    fn repair(
        &mut self,
        b: &Bubbles<D>,
        t: &Triangulate<'_, D>,
        moved: &[u32],
        limit: usize,
    ) -> bool {
        let n = b.len();
        // ring[i]: 1 for A, 2 and 3 for the rings around it, 0 outside R
        let mut ring = vec![0u8; n];
        let mut region: Vec<u32> = Vec::new();
        for &i in moved {
            if ring[i as usize] == 0 {
                ring[i as usize] = 1;
                region.push(i);
            }
        }
        for k in 0..region.len() {
            for &j in self.of(region[k] as usize) {
                if ring[j as usize] == 0 {
                    ring[j as usize] = 1;
                    region.push(j);
                }
            }
        }
        let mut from = 0;
        for level in 2..=3u8 {
            let to = region.len();
            for k in from..to {
                for &j in self.of(region[k] as usize) {
                    if ring[j as usize] == 0 {
                        ring[j as usize] = level;
                        region.push(j);
                    }
                }
            }
            if region.len() > limit {
                return false;
            }
            from = to;
        }
        region.sort_unstable();
        let pts: Vec<[f64; D]> = region.iter().map(|&i| b.pos[i as usize]).collect();
        let simplices = (t.triangulate)(&pts);
        if simplices.is_empty() {
            // the caller could not triangulate the region (too few or flat): all of them then
            return false;
        }
        let (ls, ll) = edge_rows::<D>(&simplices, pts.len());
        // the new pairs with at least one end in A, each once from the side of A
        let mut pairs: Vec<(u32, u32)> = Vec::new();
        for (u, &gi) in region.iter().enumerate() {
            if ring[gi as usize] != 1 {
                continue;
            }
            for &v in &ll[ls[u] as usize..ls[u + 1] as usize] {
                let gj = region[v as usize];
                pairs.push((gi, gj));
                if ring[gj as usize] != 1 {
                    pairs.push((gj, gi));
                }
            }
        }
        pairs.sort_unstable();
        let mut start = Vec::with_capacity(n + 1);
        let mut list = Vec::with_capacity(self.list.len() + pairs.len() / 4);
        start.push(0u32);
        let mut p = 0;
        for i in 0..n {
            let lo = p;
            while p < pairs.len() && pairs[p].0 as usize == i {
                p += 1;
            }
            let new = pairs[lo..p].iter().map(|q| q.1);
            if ring[i] == 1 {
                list.extend(new);
            } else if lo == p {
                list.extend(self.of(i).iter().filter(|&&j| ring[j as usize] != 1));
            } else {
                let mut row: Vec<u32> = self
                    .of(i)
                    .iter()
                    .copied()
                    .filter(|&j| ring[j as usize] != 1)
                    .chain(new)
                    .collect();
                row.sort_unstable();
                list.extend(row);
            }
            start.push(list.len() as u32);
        }
        self.start = start;
        self.list = list;
        for (i, r) in ring.iter().enumerate() {
            if *r == 1 {
                self.anchor[i] = b.pos[i];
                self.anchor_radius[i] = b.radius[i];
            }
        }
        true
    }

    /// A pair left out was farther than RANGE (r_i + r_j)(1 + SKIN) at the build; it can come
    /// within the force's range RANGE (r_i' + r_j') only when the two moves plus RANGE times
    /// the two radii's growth, a_i + a_j, use up the skin RANGE SKIN (r_i + r_j). With
    /// e_i = a_i - RANGE SKIN r_i that is e_i + e_j > 0, so the lists are complete while the
    /// two largest e sum to at most 0: one fast bubble may use more than its share while all
    /// others keep within theirs. Radii change as bubbles move through a graded field, and a
    /// test on the move alone would rely on the grading to keep the lists complete. The old
    /// rule (every a_i under half its share) rebuilt graded_1e5 18 times in 90 steps, a third
    /// of the relaxation's time; this one 7 times.
    fn stale(&self, b: &Bubbles<D>) -> bool {
        let (e1, e2) = (0..b.len())
            .into_par_iter()
            .with_min_len(PAR_MIN)
            .map(|i| {
                let moved = crate::geometry::dist2(b.pos[i], self.anchor[i]).sqrt();
                let r0 = self.anchor_radius[i];
                let grown = (b.radius[i] - r0).max(0.0);
                (moved + RANGE * grown - SKIN * RANGE * r0, f64::NEG_INFINITY)
            })
            .reduce(|| (f64::NEG_INFINITY, f64::NEG_INFINITY), top_two);
        e1 + e2 > 0.0
    }
}

/// Each pair of symmetric rows once, for forces found once a pair (eq. 2 is antisymmetric):
/// `pairs` lists (i, j), i < j, row by row; `id[e]` is the pair of the row entry `e` (an index
/// into the lists), seen from i or from j.
pub(super) struct PairMap {
    pub pairs: Vec<(u32, u32)>,
    pub id: Vec<u32>,
}

impl<const D: usize> Neighbours<D> {
    /// The positions in the lists of bubble `i`'s row.
    pub(super) fn row(&self, i: usize) -> std::ops::Range<usize> {
        self.start[i] as usize..self.start[i + 1] as usize
    }

    /// The rows' pairs; None when some row holds a partner whose own row does not hold it
    /// back (the rows are not symmetric). Each row is filled in its own slice, in parallel.
    pub(super) fn pair_map(&self) -> Option<PairMap> {
        let n = self.start.len() - 1;
        // a row is sorted, so its partners above i are its tail, from first_above[i]
        let first_above: Vec<u32> = (0..n)
            .into_par_iter()
            .with_min_len(PAR_MIN)
            .map(|i| self.of(i).partition_point(|&j| (j as usize) < i) as u32)
            .collect();
        let mut base = vec![0u32; n + 1];
        for i in 0..n {
            base[i + 1] = base[i] + (self.start[i + 1] - self.start[i]) - first_above[i];
        }
        let mut id = vec![0u32; self.list.len()];
        let mut pairs = vec![(0u32, 0u32); base[n] as usize];
        let symmetric = row_slices(&mut id, &self.start)
            .into_par_iter()
            .zip(row_slices(&mut pairs, &base))
            .enumerate()
            .with_min_len(PAR_MIN)
            .all(|(i, (ids, prs))| {
                let fa = first_above[i] as usize;
                let row = self.of(i);
                for (k, &j) in row[fa..].iter().enumerate() {
                    ids[fa + k] = base[i] + k as u32;
                    prs[k] = (i as u32, j);
                }
                row[..fa].iter().zip(ids.iter_mut()).all(|(&j, slot)| {
                    let j = j as usize;
                    match self.of(j)[first_above[j] as usize..].binary_search(&(i as u32)) {
                        Ok(at) => {
                            *slot = base[j] + at as u32;
                            true
                        }
                        Err(_) => false,
                    }
                })
            });
        symmetric.then_some(PairMap { pairs, id })
    }
}

/// The edges of flat simplices of `D + 1` indices over `n` points as CSR rows, each sorted
/// and without repeats (an index of `n` or more, or a repeated one, makes no edge): one
/// counting pass and one flat array, not a vector per point.
fn edge_rows<const D: usize>(simplices: &[u32], n: usize) -> (Vec<u32>, Vec<u32>) {
    let mut count = vec![0u32; n + 1];
    let valid = |i: u32, j: u32| (i as usize) < n && (j as usize) < n && i != j;
    for s in simplices.chunks_exact(D + 1) {
        for a in 0..=D {
            for c in a + 1..=D {
                if valid(s[a], s[c]) {
                    count[s[a] as usize + 1] += 1;
                    count[s[c] as usize + 1] += 1;
                }
            }
        }
    }
    for i in 0..n {
        count[i + 1] += count[i];
    }
    let mut fill: Vec<u32> = count[..n].to_vec();
    let mut raw = vec![0u32; count[n] as usize];
    for s in simplices.chunks_exact(D + 1) {
        for a in 0..=D {
            for c in a + 1..=D {
                let (i, j) = (s[a], s[c]);
                if valid(i, j) {
                    raw[fill[i as usize] as usize] = j;
                    fill[i as usize] += 1;
                    raw[fill[j as usize] as usize] = i;
                    fill[j as usize] += 1;
                }
            }
        }
    }
    let kept: Vec<u32> = row_slices(&mut raw, &count)
        .par_iter_mut()
        .with_min_len(PAR_MIN)
        .map(|r| {
            r.sort_unstable();
            let mut k = 0;
            for t in 0..r.len() {
                if t == 0 || r[t] != r[k - 1] {
                    r[k] = r[t];
                    k += 1;
                }
            }
            k as u32
        })
        .collect();
    let mut start = Vec::with_capacity(n + 1);
    start.push(0u32);
    let mut w = 0usize;
    for i in 0..n {
        let lo = count[i] as usize;
        raw.copy_within(lo..lo + kept[i] as usize, w);
        w += kept[i] as usize;
        start.push(w as u32);
    }
    raw.truncate(w);
    (start, raw)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::packing::{Constraint, SplitMix64};

    /// Bowyer-Watson, quadratic: the Delaunay triangles of points in general position.
    fn delaunay_2d(p: &[[f64; 2]]) -> Vec<u32> {
        let n = p.len() as u32;
        let mut pts = p.to_vec();
        pts.extend([[-1e3, -1e3], [1e3, -1e3], [0.0, 1e3]]);
        let in_circle = |t: [u32; 3], q: [f64; 2]| {
            let [a, b, c] = t.map(|v| {
                let v = pts[v as usize];
                [v[0] - q[0], v[1] - q[1]]
            });
            let l = |v: [f64; 2]| v[0] * v[0] + v[1] * v[1];
            let det = (a[0] * b[1] - a[1] * b[0]) * l(c)
                + (b[0] * c[1] - b[1] * c[0]) * l(a)
                + (c[0] * a[1] - c[1] * a[0]) * l(b);
            det > 0.0
        };
        let mut tris = vec![[n, n + 1, n + 2]];
        for i in 0..n {
            let q = pts[i as usize];
            let (bad, good): (Vec<[u32; 3]>, Vec<[u32; 3]>) =
                tris.iter().partition(|t| in_circle(**t, q));
            let mut edges: Vec<[u32; 2]> = Vec::new();
            for t in &bad {
                for k in 0..3 {
                    edges.push([t[k], t[(k + 1) % 3]]);
                }
            }
            tris = good;
            for e in &edges {
                if !edges.contains(&[e[1], e[0]]) {
                    tris.push([e[0], e[1], i]);
                }
            }
        }
        tris.into_iter()
            .filter(|t| t.iter().all(|&v| v < n))
            .flatten()
            .collect()
    }

    /// After three bubbles of a jittered grid move, the repaired lists of the moved bubbles
    /// and their neighbours are those of a fresh triangulation, and every list stays symmetric.
    #[test]
    fn repair_renews_the_moved_lists_as_a_rebuild_would() {
        let mut rng = SplitMix64::new(7);
        let mut b = Bubbles::<2>::default();
        for i in 0..20 {
            for j in 0..20 {
                let p = [
                    i as f64 + 0.3 * rng.next_f64(),
                    j as f64 + 0.3 * rng.next_f64(),
                ];
                b.push(p, 0.5, Constraint::Interior);
            }
        }
        let f: &(dyn Fn(&[[f64; 2]]) -> Vec<u32> + Sync) = &delaunay_2d;
        let tri = Triangulate::new(f);
        let mut nb = Neighbours::build_with(&b, Some(&tri));
        let moved = [87u32, 210, 211];
        let before = b.clone();
        for &i in &moved {
            b.pos[i as usize][0] += 0.45;
            b.pos[i as usize][1] -= 0.3;
        }
        assert!(
            !nb.repair(&b, &tri, &moved, 50),
            "a region over the limit is refused"
        );
        assert!(nb.repair(&b, &tri, &moved, b.len()));
        let fresh = Neighbours::build_with(&b, Some(&tri));
        let mut renewed: Vec<u32> = moved.to_vec();
        for &i in &moved {
            renewed.extend_from_slice(fresh.of(i as usize));
        }
        for &i in &renewed {
            assert_eq!(nb.of(i as usize), fresh.of(i as usize), "bubble {i}");
        }
        let stale = Neighbours::build_with(&before, Some(&tri));
        assert!(
            renewed
                .iter()
                .any(|&i| stale.of(i as usize) != fresh.of(i as usize)),
            "the moves change some list"
        );
        for i in 0..b.len() {
            for &j in nb.of(i) {
                assert!(nb.of(j as usize).contains(&(i as u32)), "{i} - {j}");
            }
        }
    }

    /// The range lists of bubbles of many sizes, built in blocks on many threads, are exactly
    /// the pairs closer than RANGE (r_i + r_j) (1 + SKIN), in increasing order.
    #[test]
    fn the_range_lists_are_every_pair_in_reach() {
        let mut rng = SplitMix64::new(11);
        let mut b = Bubbles::<2>::default();
        for _ in 0..3000 {
            let p = [rng.next_f64(), rng.next_f64()];
            // radii over a factor 8, as a graded field gives
            let r = 0.004 * (1.0 + 7.0 * rng.next_f64() * p[0]);
            b.push(p, r, Constraint::Interior);
        }
        let nb = Neighbours::build(&b);
        for i in 0..b.len() {
            let want: Vec<u32> = (0..b.len() as u32)
                .filter(|&j| {
                    let reach = RANGE * (b.radius[i] + b.radius[j as usize]) * (1.0 + SKIN);
                    j as usize != i
                        && crate::geometry::dist2(b.pos[i], b.pos[j as usize]) < reach * reach
                })
                .collect();
            assert_eq!(nb.of(i), &want[..], "bubble {i}");
        }
        assert!(nb.list.len() > 20 * b.len(), "{} pairs", nb.list.len());
    }

    #[test]
    fn top_two_is_the_two_largest_in_any_order() {
        let v = [0.5, -2.0, 3.0, 3.0, 1.0, -7.0];
        let none = (f64::NEG_INFINITY, f64::NEG_INFINITY);
        let fwd = v
            .iter()
            .fold(none, |a, &x| top_two(a, (x, f64::NEG_INFINITY)));
        let back = v
            .iter()
            .rev()
            .fold(none, |a, &x| top_two(a, (x, f64::NEG_INFINITY)));
        assert_eq!(fwd, (3.0, 3.0));
        assert_eq!(back, fwd);
        let split = top_two(top_two((1.0, 0.5), (3.0, -2.0)), (3.0, -7.0));
        assert_eq!(split, (3.0, 3.0));
    }
}
