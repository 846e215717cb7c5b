//! Conforming to a closed triangulated surface: recover every surface triangle as a union of tet
//! faces by Steiner points on the surface (conforming Delaunay: missing edges are split at their
//! midpoints, then missing triangles at the midpoint of their longest edge, so the pieces keep
//! a bounded shape as in Rivara's bisection), then keep the tets inside the surface (flood fill
//! with parity from the ghost tets) and optionally remove slivers by local flips.
//!
//! Limits: the midpoint strategy terminates on surfaces without sharp dihedral angles between
//! facets and with points spaced like bubble packings; otherwise the Steiner budget stops it
//! and `complete` is false. A midpoint of a non-axis-aligned edge is rounded, so a Steiner point
//! may lie off its facet's plane by about one unit in the last place.

use std::collections::{HashMap, HashSet};

use super::predicates::orient;
use super::sliver::{min_dihedral, sliver_counts, SliverCounts};
use super::tet_store::{face_key, FACE, INF};
use super::{build, Built, D3Error, Delaunay3, Inserted};

/// Options of [`conforming_tetrahedralization`], builder style.
#[derive(Clone, Debug, PartialEq)]
pub struct ConformingOptions {
    /// At most this many Steiner points are added (default 1 000 000).
    pub max_steiner: usize,
    /// Remove slivers by 2-3 flips and edge removal after recovery (default true).
    pub remove_slivers: bool,
    /// Tets whose smallest dihedral angle is below this many degrees are flip candidates
    /// (default 20).
    pub sliver_angle: f64,
    /// At most this many sweeps of flips over all candidates (default 8).
    pub max_flip_passes: usize,
    /// At most this many refinement rounds of the recovery, each a pass over the whole
    /// tetrahedralization (default 64; the bubble packings of tests/mesh3d need 0-4).
    pub max_rounds: usize,
}

impl Default for ConformingOptions {
    fn default() -> Self {
        ConformingOptions {
            max_steiner: 1_000_000,
            remove_slivers: true,
            sliver_angle: 20.0,
            max_flip_passes: 8,
            max_rounds: 64,
        }
    }
}

impl ConformingOptions {
    /// The defaults.
    pub fn new() -> Self {
        Self::default()
    }
    /// Set the Steiner point budget.
    pub fn with_max_steiner(mut self, n: usize) -> Self {
        self.max_steiner = n;
        self
    }
    /// Switch sliver removal on or off.
    pub fn with_sliver_removal(mut self, on: bool) -> Self {
        self.remove_slivers = on;
        self
    }
}

/// A tetrahedralization of the inside of a closed surface whose faces cover the surface.
#[derive(Clone, Debug, PartialEq)]
pub struct Conforming {
    /// The input points first (unchanged), then the Steiner points.
    pub points: Vec<[f64; 3]>,
    /// The tets inside the surface, positively oriented.
    pub tets: Vec<[u32; 4]>,
    /// The surface as covered by tet faces, each piece oriented outwards (normal by the
    /// right-hand rule pointing out of the domain).
    pub boundary: Vec<[u32; 3]>,
    /// The marker of each boundary triangle (that of the input triangle it is a piece of).
    pub boundary_markers: Vec<i32>,
    /// Number of Steiner points added (all on the surface).
    pub steiner_points: usize,
    /// Every surface triangle recovered within the budget.
    pub complete: bool,
    /// Boundary pieces that are not tet faces (0 when complete).
    pub missing_faces: usize,
    /// The centroid of the first surface piece still missing (in the surface's order), when
    /// the recovery stopped before it was complete.
    pub missing_at: Option<[f64; 3]>,
    /// Refinement rounds run (each a pass over the tetrahedralization).
    pub rounds: usize,
    /// `[duplicate, kept]` pairs of merged input points.
    pub duplicates: Vec<[u32; 2]>,
    /// Small dihedral angles among the inside tets before sliver removal.
    pub slivers_before: SliverCounts,
    /// The same after sliver removal (equal to `slivers_before` when it is off).
    pub slivers_after: SliverCounts,
    /// Flips performed by sliver removal.
    pub flips: usize,
}

#[inline]
fn ekey(a: u32, b: u32) -> u64 {
    let (x, y) = if a < b { (a, b) } else { (b, a) };
    (u64::from(x) << 32) | u64::from(y)
}

/// The surface being refined: triangles over kernel vertices, with an edge index.
struct Surface {
    tris: Vec<[u32; 3]>,
    markers: Vec<i32>,
    by_edge: HashMap<u64, Vec<u32>>,
}

impl Surface {
    fn new(tris: Vec<[u32; 3]>, markers: Vec<i32>) -> Self {
        let mut s = Surface {
            tris: Vec::new(),
            markers: Vec::new(),
            by_edge: HashMap::new(),
        };
        for (t, m) in tris.into_iter().zip(markers) {
            s.push(t, m);
        }
        s
    }

    fn push(&mut self, t: [u32; 3], m: i32) {
        let k = self.tris.len() as u32;
        self.tris.push(t);
        self.markers.push(m);
        for i in 0..3 {
            self.by_edge
                .entry(ekey(t[i], t[(i + 1) % 3]))
                .or_default()
                .push(k);
        }
    }

    fn unlink(&mut self, a: u32, b: u32, k: u32) {
        if let Some(v) = self.by_edge.get_mut(&ekey(a, b)) {
            v.retain(|&x| x != k);
        }
    }

    /// Split edge (a, b) at vertex m in every triangle that has it; returns the triangles
    /// touched.
    fn split(&mut self, a: u32, b: u32, m: u32) -> Vec<u32> {
        let mut list = self.by_edge.remove(&ekey(a, b)).unwrap_or_default();
        list.sort_unstable();
        let mut touched = Vec::new();
        for k in list {
            let t = self.tris[k as usize];
            let i = (0..3)
                .find(|&i| ekey(t[i], t[(i + 1) % 3]) == ekey(a, b))
                .expect("edge index out of date");
            let (u, v, w) = (t[i], t[(i + 1) % 3], t[(i + 2) % 3]);
            self.unlink(v, w, k);
            self.tris[k as usize] = [u, m, w];
            self.by_edge.entry(ekey(u, m)).or_default().push(k);
            self.by_edge.entry(ekey(m, w)).or_default().push(k);
            let marker = self.markers[k as usize];
            touched.push(k);
            touched.push(self.tris.len() as u32);
            self.push([m, v, w], marker);
        }
        touched
    }
}

/// Edges and faces of the finite tets, for membership tests only (never iterated, so hash
/// order cannot reach the output).
fn edge_face_sets(dt: &Delaunay3) -> (HashSet<u64>, HashSet<[u32; 3]>) {
    let mut edges = HashSet::new();
    let mut faces = HashSet::new();
    for (_, w) in dt.tets() {
        if w.contains(&INF) {
            continue;
        }
        for i in 0..4 {
            for j in i + 1..4 {
                edges.insert(ekey(w[i], w[j]));
            }
            faces.insert(face_key(&w, i));
        }
    }
    (edges, faces)
}

fn sorted3(t: &[u32; 3]) -> [u32; 3] {
    let mut k = *t;
    k.sort_unstable();
    k
}

/// A conforming Delaunay tetrahedralization of the inside of a closed surface.
///
/// `surface` is a closed triangulated surface over `points` (indices into it), consistently
/// oriented; `markers` gives one marker per triangle (or is empty: all 0). Points not on the
/// surface are inserted too; those outside the surface end up in no tet. Steiner points are
/// added on the surface only, splitting its triangles; `boundary` covers the input surface
/// exactly and each piece keeps the marker of its triangle.
///
/// ```
/// use bubblemesh::delaunay::d3::{conforming_tetrahedralization, ConformingOptions};
/// let p: Vec<[f64; 3]> = (0..8)
///     .map(|i| [(i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64])
///     .collect();
/// // The unit cube, two outward triangles per face.
/// let s = [[0, 2, 3], [0, 3, 1], [4, 5, 7], [4, 7, 6], [0, 1, 5], [0, 5, 4],
///          [2, 6, 7], [2, 7, 3], [0, 4, 6], [0, 6, 2], [1, 3, 7], [1, 7, 5]];
/// let c = conforming_tetrahedralization(&p, &s, &[], &ConformingOptions::default()).unwrap();
/// assert!(c.complete);
/// assert_eq!(c.boundary.len(), 12 + 2 * c.steiner_points);
/// ```
///
/// # Runtime
/// The tetrahedralization, plus O(T) per refinement round (a few rounds for well-spaced points).
pub fn conforming_tetrahedralization(
    points: &[[f64; 3]],
    surface: &[[u32; 3]],
    markers: &[i32],
    opts: &ConformingOptions,
) -> Result<Conforming, D3Error> {
    check_surface(points.len(), surface, markers)?;
    let b = build(points)?;
    let mut surf = kernel_surface(&b, surface, markers)?;
    let mut dt = b.kernel;
    let (steiner, rounds, complete) = recover_surface(&mut dt, &mut surf, opts);
    let missing_at = (!complete).then(|| first_missing(&dt, &surf)).flatten();
    let surf_faces: HashSet<[u32; 3]> = surf.tris.iter().map(sorted3).collect();
    let mut inside = classify_inside(&dt, &surf_faces);
    let slivers_before = sliver_counts(dt.points(), &inside_tets(&dt, &inside));
    let mut flips = 0;
    if opts.remove_slivers {
        flips = remove_slivers(&mut dt, &mut inside, &surf_faces, opts);
    }
    let kept = inside_tets(&dt, &inside);
    let slivers_after = sliver_counts(dt.points(), &kept);

    // Output numbering: input points keep their index, Steiner points follow in order.
    let n = points.len();
    let out_index = |v: u32| -> u32 {
        if (v as usize) < n {
            b.input[v as usize]
        } else {
            v
        }
    };
    let mut out_points = points.to_vec();
    out_points.extend_from_slice(&dt.points()[n..]);
    let (boundary, missing_faces) = outward_boundary(&surf.tris, &kept, &surf_faces, out_index);
    let tets = kept.iter().map(|w| w.map(out_index)).collect();
    Ok(Conforming {
        points: out_points,
        tets,
        boundary,
        boundary_markers: surf.markers,
        steiner_points: steiner,
        complete: complete && missing_faces == 0,
        missing_faces,
        missing_at,
        rounds,
        duplicates: b.duplicates,
        slivers_before,
        slivers_after,
        flips,
    })
}

/// The surface's own errors, on input indices so that they name the user's vertices: a marker
/// count that differs, a vertex that does not exist, an edge not shared by an even number.
fn check_surface(points: usize, surface: &[[u32; 3]], markers: &[i32]) -> Result<(), D3Error> {
    if !markers.is_empty() && markers.len() != surface.len() {
        return Err(D3Error::MarkerCount {
            markers: markers.len(),
            triangles: surface.len(),
        });
    }
    for (triangle, t) in surface.iter().enumerate() {
        for &vertex in t {
            if vertex as usize >= points {
                return Err(D3Error::BadSurfaceIndex {
                    triangle,
                    vertex,
                    points,
                });
            }
        }
    }
    let mut edges: Vec<(u32, u32)> = surface
        .iter()
        .flat_map(|t| (0..3).map(move |i| (t[i].min(t[(i + 1) % 3]), t[i].max(t[(i + 1) % 3]))))
        .collect();
    edges.sort_unstable();
    let mut i = 0;
    while i < edges.len() {
        let j = (i..edges.len())
            .find(|&j| edges[j] != edges[i])
            .unwrap_or(edges.len());
        if (j - i) % 2 == 1 {
            return Err(D3Error::OpenSurface {
                a: edges[i].0,
                b: edges[i].1,
                count: j - i,
            });
        }
        i = j;
    }
    Ok(())
}

/// The surface over the kernel's vertices (merged duplicates included), with its markers (all 0
/// when none are given); an error if merging makes a triangle degenerate.
fn kernel_surface(b: &Built, surface: &[[u32; 3]], markers: &[i32]) -> Result<Surface, D3Error> {
    let mut tris = Vec::with_capacity(surface.len());
    for (k, t) in surface.iter().enumerate() {
        let w = t.map(|v| b.vertex_of_input[v as usize]);
        if w[0] == w[1] || w[1] == w[2] || w[0] == w[2] {
            return Err(D3Error::DegenerateTriangle(k));
        }
        tris.push(w);
    }
    let marks = if markers.is_empty() {
        vec![0; surface.len()]
    } else {
        markers.to_vec()
    };
    Ok(Surface::new(tris, marks))
}

/// Recovery rounds until every surface triangle is a union of tet faces, or `max_steiner`
/// points are spent, or `max_rounds` rounds have run, or a round adds no point (every split
/// it wants is of an edge too short to halve): every way out is bounded, so a surface the
/// midpoint strategy cannot follow (a sharp reflex edge) fails in bounded time instead of
/// refining towards it for ever. Returns the Steiner points added, the rounds, and whether the
/// surface was recovered.
fn recover_surface(
    dt: &mut Delaunay3,
    surf: &mut Surface,
    opts: &ConformingOptions,
) -> (usize, usize, bool) {
    let mut steiner = 0usize;
    let mut rounds = 0usize;
    loop {
        let to_split = edges_to_split(dt, surf);
        if to_split.is_empty() {
            return (steiner, rounds, true);
        }
        if steiner >= opts.max_steiner || rounds >= opts.max_rounds {
            return (steiner, rounds, false);
        }
        rounds += 1;
        let before = steiner;
        for (a, c) in to_split {
            if steiner >= opts.max_steiner {
                break;
            }
            steiner += split_edge(dt, surf, a, c);
        }
        if steiner == before {
            return (steiner, rounds, false);
        }
    }
}

/// The centroid of the first surface piece that is no tet face.
fn first_missing(dt: &Delaunay3, surf: &Surface) -> Option<[f64; 3]> {
    let (_, dfaces) = edge_face_sets(dt);
    let p = dt.points();
    surf.tris
        .iter()
        .find(|t| !dfaces.contains(&sorted3(t)))
        .map(|t| {
            let [a, b, c] = t.map(|v| p[v as usize]);
            std::array::from_fn(|k| (a[k] + b[k] + c[k]) / 3.0)
        })
}

/// The surface edges to split in this round: the edges missing from the tetrahedralization, or
/// when there are none (a face cannot appear before its edges), the longest edge of each missing
/// triangle.
fn edges_to_split(dt: &Delaunay3, surf: &Surface) -> Vec<(u32, u32)> {
    let (dedges, dfaces) = edge_face_sets(dt);
    let mut missing_edges = Vec::new();
    let mut seen = HashSet::new();
    for t in &surf.tris {
        for i in 0..3 {
            let k = ekey(t[i], t[(i + 1) % 3]);
            if !dedges.contains(&k) && seen.insert(k) {
                missing_edges.push((t[i], t[(i + 1) % 3]));
            }
        }
    }
    if !missing_edges.is_empty() {
        return missing_edges;
    }
    let mut to_split = Vec::new();
    let mut busy = HashSet::new();
    for t in &surf.tris {
        if dfaces.contains(&sorted3(t)) {
            continue;
        }
        let (a, c) = longest_edge(dt.points(), t);
        if busy.insert(ekey(a, c)) {
            to_split.push((a, c));
        }
    }
    to_split
}

/// Split surface edge (a, c) at its midpoint, inserted into the kernel: 1 for a new Steiner
/// point, 0 when the midpoint was a vertex already or the edge is left alone (no longer on the
/// surface, or too short to halve).
fn split_edge(dt: &mut Delaunay3, surf: &mut Surface, a: u32, c: u32) -> usize {
    if surf.by_edge.get(&ekey(a, c)).is_none_or(|v| v.is_empty()) {
        return 0;
    }
    let (pa, pc) = (dt.points()[a as usize], dt.points()[c as usize]);
    let m = [
        0.5 * (pa[0] + pc[0]),
        0.5 * (pa[1] + pc[1]),
        0.5 * (pa[2] + pc[2]),
    ];
    if m == pa || m == pc {
        // The edge is as short as floating point allows: give up on it.
        return 0;
    }
    let id = dt.push_point(m);
    let (v, added) = match dt.insert(id) {
        Inserted::New => (id, 1),
        Inserted::Duplicate(v) => (v, 0),
    };
    surf.split(a, c, v);
    added
}

/// Inside or outside, per tet slot: the parity of surface crossings on a flood fill from the
/// ghost tets.
fn classify_inside(dt: &Delaunay3, surf_faces: &HashSet<[u32; 3]>) -> Vec<bool> {
    let slots = dt.st.slots();
    let mut side = vec![u8::MAX; slots];
    let mut stack = Vec::new();
    for t in dt.st.live() {
        if dt.st.inf_pos(t).is_some() {
            side[t as usize] = 0;
            stack.push(t);
        }
    }
    while let Some(t) = stack.pop() {
        let w = dt.st.tet(t);
        for f in 0..4 {
            let u = dt.st.adj(t, f) >> 2;
            if side[u as usize] != u8::MAX {
                continue;
            }
            let k = face_key(&w, f);
            let cross = k[2] != INF && surf_faces.contains(&k);
            side[u as usize] = side[t as usize] ^ cross as u8;
            stack.push(u);
        }
    }
    side.iter().map(|&s| s == 1).collect()
}

/// The live tets marked inside, in slot order.
fn inside_tets(dt: &Delaunay3, inside: &[bool]) -> Vec<[u32; 4]> {
    dt.st
        .live()
        .filter(|&t| inside[t as usize])
        .map(|t| dt.st.tet(t))
        .collect()
}

/// The surface pieces as faces of the `kept` tets, oriented outwards and renumbered by
/// `out_index`, and the number of pieces that are no tet face (kept as given).
fn outward_boundary(
    tris: &[[u32; 3]],
    kept: &[[u32; 4]],
    surf_faces: &HashSet<[u32; 3]>,
    out_index: impl Fn(u32) -> u32,
) -> (Vec<[u32; 3]>, usize) {
    let mut outward: HashMap<[u32; 3], [u32; 3]> = HashMap::new();
    for w in kept {
        for (f, fv) in FACE.iter().enumerate() {
            let k = face_key(w, f);
            if surf_faces.contains(&k) {
                outward.entry(k).or_insert([w[fv[0]], w[fv[1]], w[fv[2]]]);
            }
        }
    }
    let mut missing_faces = 0;
    let boundary = tris
        .iter()
        .map(|t| {
            let o = match outward.get(&sorted3(t)) {
                Some(o) => *o,
                None => {
                    missing_faces += 1;
                    *t
                }
            };
            o.map(&out_index)
        })
        .collect();
    (boundary, missing_faces)
}

fn longest_edge(p: &[[f64; 3]], t: &[u32; 3]) -> (u32, u32) {
    let d2 = |a: u32, b: u32| {
        let (x, y) = (p[a as usize], p[b as usize]);
        (0..3).map(|k| (x[k] - y[k]) * (x[k] - y[k])).sum::<f64>()
    };
    let mut best = (t[0], t[1]);
    let mut bl = d2(t[0], t[1]);
    for i in 1..3 {
        let (a, b) = (t[i], t[(i + 1) % 3]);
        let l = d2(a, b);
        if l > bl {
            bl = l;
            best = (a, b);
        }
    }
    best
}

/// Replace the tets `old` by tets with vertices `new`, which must fill the same region: the
/// faces on the outside of `old` are glued to the new tets with the same vertex sets, and the
/// new tets to each other. All new tets are inside.
fn replace(dt: &mut Delaunay3, inside: &mut Vec<bool>, old: &[u32], new: &[[u32; 4]]) {
    let st = &mut dt.st;
    let mut outer: Vec<([u32; 3], u32)> = Vec::new();
    for &t in old {
        let w = st.tet(t);
        for f in 0..4 {
            let a = st.adj(t, f);
            if !old.contains(&(a >> 2)) {
                outer.push((face_key(&w, f), a));
            }
        }
    }
    for &t in old {
        st.kill(t);
    }
    let ids: Vec<u32> = new.iter().map(|&w| st.alloc(w)).collect();
    if inside.len() < st.slots() {
        inside.resize(st.slots(), false);
    }
    let mut open: Vec<([u32; 3], u32)> = Vec::new();
    for (i, &t) in ids.iter().enumerate() {
        inside[t as usize] = true;
        for f in 0..4 {
            let k = face_key(&new[i], f);
            let e = 4 * t + f as u32;
            if let Some(j) = outer.iter().position(|o| o.0 == k) {
                st.link(e, outer[j].1);
                outer.swap_remove(j);
            } else if let Some(j) = open.iter().position(|o| o.0 == k) {
                st.link(e, open[j].1);
                open.swap_remove(j);
            } else {
                open.push((k, e));
            }
        }
    }
    debug_assert!(
        outer.is_empty() && open.is_empty(),
        "replace: regions differ"
    );
}

fn quality(p: &[[f64; 3]], tets: &[[u32; 4]]) -> f64 {
    tets.iter()
        .map(|w| min_dihedral(w.map(|v| &p[v as usize])))
        .fold(180.0, f64::min)
}

fn volume6(p: &[[f64; 3]], w: &[u32; 4]) -> f64 {
    let [a, b, c, d] = w.map(|v| p[v as usize]);
    let u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    let v = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
    let x = [d[0] - a[0], d[1] - a[1], d[2] - a[2]];
    u[0] * (v[1] * x[2] - v[2] * x[1]) - u[1] * (v[0] * x[2] - v[2] * x[0])
        + u[2] * (v[0] * x[1] - v[1] * x[0])
}

/// Tets for the ring polygon triangle (x, y, z) joined to both ends of the removed edge, or
/// None if a or b is not strictly on its own side.
fn pair(p: &[[f64; 3]], x: u32, y: u32, z: u32, a: u32, b: u32) -> Option<[[u32; 4]; 2]> {
    let q = |v: u32| &p[v as usize];
    let oa = orient(q(x), q(y), q(z), q(a));
    let ob = orient(q(x), q(y), q(z), q(b));
    match (oa, ob) {
        (1, -1) => Some([[x, y, z, a], [y, x, z, b]]),
        (-1, 1) => Some([[y, x, z, a], [x, y, z, b]]),
        _ => None,
    }
}

/// Candidate re-tetrahedralizations around tet `t`: 2-3 flips of its faces and removals of
/// its edges (fans of the ring polygon). Returns the best one that raises the smallest
/// dihedral angle of the tets it replaces.
fn best_flip(
    dt: &Delaunay3,
    inside: &[bool],
    surf: &HashSet<[u32; 3]>,
    t: u32,
) -> Option<(Vec<u32>, Vec<[u32; 4]>)> {
    let p = dt.points();
    let st = &dt.st;
    let w = st.tet(t);
    let mut best: Option<(f64, Vec<u32>, Vec<[u32; 4]>)> = None;
    let mut consider = |old: Vec<u32>, new: Vec<[u32; 4]>| {
        let ow: Vec<[u32; 4]> = old.iter().map(|&u| st.tet(u)).collect();
        let before = quality(p, &ow);
        let after = quality(p, &new);
        if after <= before + 1e-9 {
            return;
        }
        let vo: f64 = ow.iter().map(|x| volume6(p, x)).sum();
        let vn: f64 = new.iter().map(|x| volume6(p, x)).sum();
        if (vo - vn).abs() > 1e-9 * vo.abs() {
            return;
        }
        if best.as_ref().is_none_or(|b| after > b.0) {
            best = Some((after, old, new));
        }
    };
    // 2-3 flips across each non-surface face shared with an inside tet.
    for f in 0..4 {
        let a = st.adj(t, f);
        let u = a >> 2;
        if !inside[u as usize] || surf.contains(&face_key(&w, f)) {
            continue;
        }
        let d = w[f];
        let e = st.tet(u)[(a & 3) as usize];
        let fv = FACE[f];
        let (x, y, z) = (w[fv[0]], w[fv[1]], w[fv[2]]);
        // Valid exactly when segment de crosses the inside of triangle xyz: then the three
        // tets on its edges have one and the same nonzero orientation.
        let mut cand = [[x, y, d, e], [y, z, d, e], [z, x, d, e]];
        let q = |v: u32| &p[v as usize];
        let s: Vec<i32> = cand
            .iter()
            .map(|c| orient(q(c[0]), q(c[1]), q(c[2]), q(c[3])))
            .collect();
        if s[0] != 0 && s[0] == s[1] && s[1] == s[2] {
            if s[0] < 0 {
                cand.iter_mut().for_each(|c| c.swap(0, 1));
            }
            consider(vec![t, u], cand.to_vec());
        }
    }
    // Edge removal: the ring of tets around each edge of t.
    for i in 0..4 {
        for j in i + 1..4 {
            let (ea, eb) = (w[i], w[j]);
            let Some((ring_t, ring_v)) = ring(dt, inside, surf, t, ea, eb) else {
                continue;
            };
            let m = ring_v.len();
            for apex in 0..m {
                let mut new = Vec::with_capacity(2 * (m - 2));
                let mut ok = true;
                for k in 1..m - 1 {
                    let (x, y, z) = (
                        ring_v[apex],
                        ring_v[(apex + k) % m],
                        ring_v[(apex + k + 1) % m],
                    );
                    match pair(p, x, y, z, ea, eb) {
                        Some(pr) => new.extend_from_slice(&pr),
                        None => {
                            ok = false;
                            break;
                        }
                    }
                }
                if ok {
                    consider(ring_t.clone(), new);
                }
                if m == 3 {
                    break;
                }
            }
        }
    }
    best.map(|(_, o, n)| (o, n))
}

/// The tets around edge (a, b) starting from `t`, and the ring of their other vertices in
/// order; None if the ring leaves the inside, crosses the surface, or has more than 7 tets.
fn ring(
    dt: &Delaunay3,
    inside: &[bool],
    surf: &HashSet<[u32; 3]>,
    t: u32,
    a: u32,
    b: u32,
) -> Option<(Vec<u32>, Vec<u32>)> {
    let st = &dt.st;
    let w = st.tet(t);
    let mut skip = *w.iter().find(|&&v| v != a && v != b)?;
    let mut cur = t;
    let mut tets = vec![t];
    let mut verts = Vec::new();
    loop {
        let cw = st.tet(cur);
        let fpos = cw.iter().position(|&v| v == skip)?;
        let x = *cw.iter().find(|&&v| v != a && v != b && v != skip)?;
        let mut k = [a, b, x];
        k.sort_unstable();
        if surf.contains(&k) {
            return None;
        }
        verts.push(x);
        let next = st.adj(cur, fpos) >> 2;
        if next == t {
            break;
        }
        if !inside[next as usize] || tets.len() >= 7 {
            return None;
        }
        tets.push(next);
        cur = next;
        skip = x;
    }
    (tets.len() >= 3).then_some((tets, verts))
}

/// Sweeps over the inside tets with a small dihedral angle, applying the best improving flip
/// around each; stops when a sweep changes nothing or after `max_flip_passes`. Returns the
/// number of flips.
fn remove_slivers(
    dt: &mut Delaunay3,
    inside: &mut Vec<bool>,
    surf: &HashSet<[u32; 3]>,
    opts: &ConformingOptions,
) -> usize {
    let mut flips = 0;
    for _ in 0..opts.max_flip_passes {
        let mut changed = 0;
        let cands: Vec<u32> = dt
            .st
            .live()
            .filter(|&t| inside[t as usize])
            .filter(|&t| {
                let w = dt.st.tet(t);
                min_dihedral(w.map(|v| &dt.points()[v as usize])) < opts.sliver_angle
            })
            .collect();
        for t in cands {
            if dt.st.is_dead(t) || !inside[t as usize] {
                continue;
            }
            let w = dt.st.tet(t);
            if min_dihedral(w.map(|v| &dt.points()[v as usize])) >= opts.sliver_angle {
                continue;
            }
            if let Some((old, new)) = best_flip(dt, inside, surf, t) {
                for &u in &old {
                    inside[u as usize] = false;
                }
                replace(dt, inside, &old, &new);
                changed += 1;
            }
        }
        flips += changed;
        if changed == 0 {
            break;
        }
    }
    flips
}
