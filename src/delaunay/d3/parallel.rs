//! Parallel insertion of one BRIO round, after HXT's partitioned Bowyer-Watson (Marot, Pellerin
//! and Remacle 2019), made deterministic. The round's points, already in Hilbert order, are cut
//! into [`REGIONS`] runs of equal count; every vertex belongs to the run whose key range holds
//! its Hilbert key. A region inserts its points on its own, through its *own* tets, those whose
//! finite vertices are all its own; a point whose walk or cavity meets any other tet is
//! postponed, and the postponed points are inserted serially after the round.
//!
//! Why no two regions meet. An own tet of one region shares no face with an own tet of another
//! (a face has three vertices, at least two finite). So a region's cavity (own tets only) is
//! bounded by its own tets and by shared ones, which no cavity can remove and whose vertices
//! never change during the round; on a shared tet a region writes only the neighbour word of the
//! face its cavity meets, and never a flag. Its walk reads the neighbours of own tets only.
//! Own tets are created and deleted by their region alone.
//!
//! Why the result is the same on any number of threads. What a region reads is its own tets,
//! the vertices of shared tets, and the points; so each region's run is a function of the state
//! at the start of the round, and the state at its end is the union of the regions' writes. The
//! regions are fixed by the points, not by the threads, and rayon only decides which region
//! runs where and when.

use std::ops::Range;
use std::sync::atomic::Ordering::Relaxed;

use rayon::prelude::*;

use super::access::{Access, PadPoint, Postponed, Walk};
use super::cavity::Scratch;
use super::insert::{Delaunay3, Inserted};
use super::predicates::StaticFilter;
use super::sort;
use super::tet_store::{TetStore, INF};

/// Regions of a parallel pass: a fixed number, never the thread count, so that the output does
/// not depend on it. On 10^6 random points and two cores, 2 and 4 regions were fastest (1.54 s
/// and 1.56 s, against 1.72 s with 8 and 2.0 s with 16 or 32): more regions balance more cores,
/// but postpone more points (4.6 %, 9.0 %, 13 %, 25 % and 31 % of the last round's in pass 1).
pub(crate) const REGIONS: usize = 4;

/// Rounds with fewer points are inserted serially: their points are far apart, so too many
/// cavities would cross a region's border.
pub(crate) const MIN_ROUND: usize = 1 << 15;

/// Tet slots reserved per point of a region: a point adds about 6.75 tets on average; a region
/// that runs out postpones the rest of its points.
const SLOTS_PER_POINT: f64 = 7.25;

/// One region's share of the tetrahedralization.
struct Region<'a> {
    st: &'a TetStore,
    pad: &'a [PadPoint],
    region: u32,
    /// Slots freed by this region's cavities, reused first.
    free: Vec<u32>,
    /// The unused part of the region's pool of fresh slots.
    pool: Range<u32>,
}

impl Access for Region<'_> {
    #[inline(always)]
    fn mine(&self, w: &[u32; 4]) -> bool {
        w.iter().all(|&v| {
            v == INF
                || self
                    .pad
                    .get(v as usize)
                    .is_some_and(|p| p.region.load(Relaxed) == self.region)
        })
    }
    #[inline(always)]
    fn walk_class(&self, w: &[u32; 4]) -> Walk {
        // `w` may be a torn read of another region's tet, being rewritten: its words are then
        // that region's vertices, INF, or DEAD, and this says no to all of them.
        let mut infs = 0;
        let mut mine = false;
        let mut one = None;
        let mut same = true;
        for &v in w {
            if v == INF {
                infs += 1;
                continue;
            }
            let Some(p) = self.pad.get(v as usize) else {
                return Walk::Stop;
            };
            let r = p.region.load(Relaxed);
            mine |= r == self.region;
            same &= *one.get_or_insert(r) == r;
        }
        match (infs <= 1, mine, same) {
            (false, _, _) | (true, false, true) => Walk::Stop,
            (true, true, true) => Walk::Mine,
            (true, _, false) => Walk::Shared,
        }
    }
    #[inline(always)]
    fn room(&self, extra: usize) -> bool {
        self.free.len() + self.pool.len() >= extra
    }
    #[inline(always)]
    fn store(&self) -> &TetStore {
        self.st
    }
    #[inline(always)]
    fn pads(&self) -> &[PadPoint] {
        self.pad
    }
    #[inline(always)]
    fn set_mark(&mut self, v: u32, m: u32) {
        // Only vertices of own tets are marked, so only this region touches the word.
        self.pad[v as usize].mark.store(m, Relaxed);
    }
    #[inline(always)]
    fn flag_in(&mut self, t: u32) {
        self.st.shared_flag_in(t)
    }
    #[inline(always)]
    fn flag_out(&mut self, t: u32) {
        self.st.shared_flag_out(t)
    }
    #[inline(always)]
    fn unflag(&mut self, t: u32) {
        self.st.shared_unflag(t)
    }
    #[inline(always)]
    fn set(&mut self, t: u32, w: [u32; 4]) {
        self.st.shared_set(t, w)
    }
    #[inline(always)]
    fn set_mate(&mut self, e: u32, to: u32) {
        self.st.shared_set_mate(e, to)
    }
    #[inline(always)]
    fn alloc(&mut self, w: [u32; 4]) -> u32 {
        // `room` was checked for the whole cavity before its first allocation.
        let t = self
            .free
            .pop()
            .or_else(|| self.pool.next())
            .unwrap_or(u32::MAX);
        self.st.shared_set(t, w);
        t
    }
    #[inline(always)]
    fn kill(&mut self, t: u32) {
        self.st.shared_kill(t);
        self.free.push(t);
    }
}

/// What one region did.
#[derive(Default)]
struct Outcome {
    inserted: usize,
    postponed: Vec<u32>,
    duplicates: Vec<(u32, u32)>,
    free: Vec<u32>,
    pool: Range<u32>,
    last: Option<u32>,
    stats: [u64; 4],
}

/// The region of a Hilbert key: region `r` holds keys in `[cuts[r - 1], cuts[r])`.
#[inline]
fn region_of(cuts: &[u64], key: u64) -> u32 {
    cuts.partition_point(|&c| c <= key) as u32
}

/// Insert the points `round` (kernel indices, in Hilbert order, `keys[i]` the key of point `i`),
/// skipping those in `skip` (the first tet's); duplicates found are pushed as
/// `(point, vertex)`.
///
/// Up to three passes, each on a Hilbert curve of its own: the points postponed by one pass
/// crowd along its borders, which the next pass's curve puts inside regions. The few left go
/// in serially.
pub(crate) fn insert_round(
    d: &mut Delaunay3,
    round: Range<usize>,
    keys: &[u64],
    skip: &[u32],
    duplicates: &mut Vec<(u32, u32)>,
) {
    // Every vertex so far is a point before the round's end, or a vertex of the first tet.
    let known = skip
        .iter()
        .map(|&v| v as usize + 1)
        .fold(round.end, usize::max);
    let mut points: Vec<u32> = (round.start as u32..round.end as u32)
        .filter(|i| !skip.contains(i))
        .collect();
    for (pass, &shift) in SHIFTS.iter().enumerate() {
        if points.len() < MIN_PASS {
            break;
        }
        let shifted;
        let keys = if pass == 0 {
            &keys[..known]
        } else {
            shifted = sort::shifted_keys(&d.points()[..known], shift);
            points.par_sort_unstable_by_key(|&i| (shifted[i as usize], i));
            &shifted[..]
        };
        points = insert_pass(d, &points, keys, duplicates);
    }
    for qi in points {
        if let Inserted::Duplicate(v) = d.insert(qi) {
            duplicates.push((qi, v));
        }
    }
}

/// The passes of a round, each on its own Hilbert curve (see [`sort::shifted_keys`]; 0 is the
/// curve of the BRIO order), before the remaining points go in serially.
const SHIFTS: [f64; 3] = [0.0, 0.3, 0.65];

/// A pass over fewer points costs more in setup than it saves.
const MIN_PASS: usize = 1 << 13;

/// One parallel pass over `points` (ascending in `keys`, the keys of every vertex so far);
/// returns the points postponed.
fn insert_pass(
    d: &mut Delaunay3,
    points: &[u32],
    keys: &[u64],
    duplicates: &mut Vec<(u32, u32)>,
) -> Vec<u32> {
    let jobs = plan_regions(d, points, keys);
    let sf: StaticFilter = d.sf;
    let (st, pad) = (&d.st, &d.pad[..]);
    let outcomes: Vec<Outcome> = jobs
        .into_par_iter()
        .map(|job| run_region(job, st, pad, &sf))
        .collect();

    // Back to one thread, in region order: slots left over and counters.
    let mut postponed = Vec::new();
    for o in outcomes {
        d.st.free_extend(o.free);
        d.st.free_extend(o.pool);
        d.inserted += o.inserted;
        duplicates.extend(o.duplicates);
        for (a, b) in d.sc.stats.iter_mut().zip(o.stats) {
            *a += b;
        }
        if let Some(t) = o.last {
            d.sc.last = t;
        }
        postponed.extend(o.postponed);
    }
    postponed
}

/// One region's work in a pass: its points, the own tet its walks start from, and its pool of
/// fresh tet slots.
struct Job<'p> {
    region: u32,
    points: &'p [u32],
    start: Option<u32>,
    pool: Range<u32>,
}

/// Cut `points` into [`REGIONS`] runs of equal count, give every vertex so far the region of
/// its key, and make the regions' jobs. Each region starts from an own tet near its first point,
/// found serially; pools of fresh slots are reserved before the array is shared.
fn plan_regions<'p>(d: &mut Delaunay3, points: &'p [u32], keys: &[u64]) -> Vec<Job<'p>> {
    let key = |i: u32| keys[i as usize];
    let cuts: Vec<u64> = (1..REGIONS)
        .map(|r| key(points[r * points.len() / REGIONS]))
        .collect();
    d.pad[..keys.len()]
        .par_iter_mut()
        .zip(keys.par_iter())
        .with_min_len(1 << 14)
        .for_each(|(p, &k)| *p.region.get_mut() = region_of(&cuts, k));
    let mut bounds = vec![0];
    bounds.extend(
        cuts.iter()
            .map(|&c| points.partition_point(|&i| key(i) < c)),
    );
    bounds.push(points.len());

    let mut jobs = Vec::with_capacity(REGIONS);
    for r in 0..REGIONS {
        let points = &points[bounds[r]..bounds[r + 1]];
        if points.is_empty() {
            continue;
        }
        let start = start_tet(d, points[0], r as u32);
        let n = (points.len() as f64 * SLOTS_PER_POINT) as usize + 512;
        let base = d.st.append_dead(n);
        jobs.push(Job {
            region: r as u32,
            points,
            start,
            pool: base..base + n as u32,
        });
    }
    jobs
}

/// Insert one region's points through its own tets (on a thread of rayon's); a region that
/// found no own tet to start from postpones them all.
fn run_region(job: Job<'_>, st: &TetStore, pad: &[PadPoint], sf: &StaticFilter) -> Outcome {
    let Some(start) = job.start else {
        return Outcome {
            postponed: job.points.to_vec(),
            pool: job.pool,
            ..Outcome::default()
        };
    };
    let mut s = Region {
        st,
        pad,
        region: job.region,
        free: Vec::new(),
        pool: job.pool,
    };
    let mut sc = Scratch::new(start, 0x5EED ^ u64::from(job.region));
    let mut out = Outcome::default();
    for &qi in job.points {
        match sc.insert(&mut s, sf, qi) {
            Ok(Inserted::New) => out.inserted += 1,
            Ok(Inserted::Duplicate(v)) => out.duplicates.push((qi, v)),
            Err(Postponed) => out.postponed.push(qi),
        }
    }
    sc.stats[3] += out.postponed.len() as u64;
    out.free = s.free;
    out.pool = s.pool;
    out.last = Some(sc.last);
    out.stats = sc.stats;
    out
}

/// An own tet of `region` near point `qi`: a serial walk to the tet holding the point, then a
/// short breadth-first search from it. `None` if the search finds none (the region's points are
/// then all postponed).
fn start_tet(d: &mut Delaunay3, qi: u32, region: u32) -> Option<u32> {
    const SEARCH: usize = 256;
    let (s, sc, sf) = d.whole();
    let q = *s.p(qi);
    let t0 = sc.locate(&s, sf, &q).expect("a serial walk always ends");
    let own = |t: u32| {
        s.st.tet(t)
            .iter()
            .all(|&v| v == INF || s.pad[v as usize].region.load(Relaxed) == region)
    };
    let mut seen = vec![t0];
    let mut head = 0;
    while head < seen.len() && seen.len() < SEARCH {
        let t = seen[head];
        head += 1;
        if own(t) {
            return Some(t);
        }
        for a in s.st.adjs(t) {
            if !seen.contains(&(a >> 2)) {
                seen.push(a >> 2);
            }
        }
    }
    None
}
