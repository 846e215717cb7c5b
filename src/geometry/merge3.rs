//! Facets from triangle soups (STL) and from TetGen's polygon facets. Adjacent triangles merge
//! where the referee merges them (normals parallel within 1e-9 in |cos|, the second triangle's
//! first corner within 1e-9 of the diameter from the first's plane) and also where f32
//! rounding moved the second's far corner off the plane by less than the planarity tolerance;
//! facets are numbered in the order of their first triangle; each merged facet's boundary edges chain into loops, the largest the
//! outline; corners that merging leaves in the middle of a straight edge go where both facets
//! along that edge agree.

use super::domain3::{bbox3, Domain3, PLANARITY_TOLERANCE};
use super::facet3::{cross, dot, newell, norm, projection_axes, sub};
use super::polygon::point_in_loop;
use super::predicates::orient2d;
use crate::{Error, Result};
use std::collections::{BTreeMap, BTreeSet};

/// The referee's coplanarity test: 1 - |cos| of the normals' angle, and the plane offset
/// relative to the surface's diameter.
const COPLANAR: f64 = 1e-9;

/// A TetGen facet: its polygons (vertex loops), the points inside its holes, its marker.
pub type PolyFacet = (Vec<Vec<u32>>, Vec<[f64; 3]>, i32);

fn find(p: &mut [u32], mut a: u32) -> u32 {
    while p[a as usize] != a {
        p[a as usize] = p[p[a as usize] as usize];
        a = p[a as usize];
    }
    a
}

/// True when a, b, c lie on one line, exactly (every coordinate projection collinear).
fn collinear(a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> bool {
    (0..3).all(|k| {
        let (i, j) = ((k + 1) % 3, (k + 2) % 3);
        orient2d([a[i], a[j]], [b[i], b[j]], [c[i], c[j]]) == 0.0
    })
}

impl Domain3 {
    /// The domain of a closed triangulated surface (an STL file, its equal corners welded):
    /// coplanar adjacent triangles merge into facets with holes, facet k taking marker k + 1.
    /// Errors name triangles by their index in the file.
    pub fn from_triangles(vertices: Vec<[f64; 3]>, triangles: &[[u32; 3]]) -> Result<Self> {
        let nv = vertices.len();
        for (t, tri) in triangles.iter().enumerate() {
            if let Some(&v) = tri.iter().find(|&&v| v as usize >= nv) {
                return Err(Error::input(format!(
                    "triangle {t}: vertex {v} does not exist"
                )));
            }
            let [a, b, c] = tri.map(|v| vertices[v as usize]);
            if collinear(a, b, c) {
                return Err(Error::input(format!(
                    "triangle {t} is degenerate (zero area)"
                )));
            }
        }
        let facet_of = merge_coplanar(&vertices, triangles);
        let nf = facet_of.iter().map(|&f| f as usize + 1).max().unwrap_or(0);
        // boundary edges of each facet: edges used once by its triangles
        let mut uses: BTreeMap<[u32; 2], Vec<(u32, bool)>> = BTreeMap::new();
        for (t, tri) in triangles.iter().enumerate() {
            for k in 0..3 {
                let (a, b) = (tri[k], tri[(k + 1) % 3]);
                uses.entry([a.min(b), a.max(b)])
                    .or_default()
                    .push((t as u32, a < b));
            }
        }
        let mut next: Vec<BTreeMap<u32, u32>> = vec![BTreeMap::new(); nf];
        for (e, ts) in &uses {
            if ts.len() > 2 {
                return Err(Error::input(format!(
                    "edge {}-{} is shared by {} triangles (non-manifold)",
                    e[0],
                    e[1],
                    ts.len()
                )));
            }
            let inner = ts.len() == 2 && facet_of[ts[0].0 as usize] == facet_of[ts[1].0 as usize];
            if inner {
                if ts[0].1 == ts[1].1 {
                    return Err(Error::input(format!(
                        "triangles {} and {} run edge {}-{} the same way: the surface cannot be oriented consistently",
                        ts[0].0, ts[1].0, e[0], e[1]
                    )));
                }
                continue;
            }
            for &(t, up) in ts {
                let f = facet_of[t as usize] as usize;
                let (a, b) = if up { (e[0], e[1]) } else { (e[1], e[0]) };
                if next[f].insert(a, b).is_some() {
                    return Err(Error::input(format!(
                        "facet {f}: its boundary passes vertex {a} twice"
                    )));
                }
            }
        }
        let mut first_tri = vec![u32::MAX; nf];
        for (t, &f) in facet_of.iter().enumerate().rev() {
            first_tri[f as usize] = t as u32;
        }
        let mut facets: Vec<Vec<Vec<u32>>> = Vec::with_capacity(nf);
        for (f, nx) in next.iter().enumerate() {
            let mut loops = Vec::new();
            let mut seen = BTreeSet::new();
            for &start in nx.keys() {
                if seen.contains(&start) {
                    continue;
                }
                let mut lp = Vec::new();
                let mut v = start;
                while seen.insert(v) {
                    lp.push(v);
                    v = nx[&v];
                }
                loops.push(lp);
            }
            let [a, b, c] = triangles[first_tri[f] as usize].map(|v| vertices[v as usize]);
            let n = cross(sub(b, a), sub(c, a));
            let area = |l: &Vec<u32>| dot(newell(&vertices, l), n).abs();
            loops.sort_by(|p, q| area(q).total_cmp(&area(p)));
            facets.push(loops);
        }
        drop_straight_corners(&vertices, &mut facets);
        let facets = facets
            .into_iter()
            .enumerate()
            .map(|(k, l)| (l, k as i32 + 1))
            .collect();
        Domain3::from_facets(vertices, facets)
    }

    /// The domain of TetGen facets: each a list of polygons (the largest is the outline; every
    /// other must hold one of the facet's hole points) and a marker. Polygons have no
    /// orientation in TetGen's format, so facets are turned to agree.
    pub fn from_poly_facets(vertices: Vec<[f64; 3]>, facets: Vec<PolyFacet>) -> Result<Self> {
        let mut out = Vec::with_capacity(facets.len());
        for (k, (polys, holes, marker)) in facets.into_iter().enumerate() {
            for (j, p) in polys.iter().enumerate() {
                if p.len() < 3 {
                    return Err(Error::input(format!(
                        "facet {k}: polygon {j} has {} vertices; segments inside a facet are not supported",
                        p.len()
                    )));
                }
                if let Some(&v) = p.iter().find(|&&v| v as usize >= vertices.len()) {
                    return Err(Error::input(format!(
                        "facet {k}: vertex {v} does not exist"
                    )));
                }
            }
            if polys.is_empty() {
                return Err(Error::input(format!("facet {k}: no polygon")));
            }
            let areas: Vec<[f64; 3]> = polys.iter().map(|p| newell(&vertices, p)).collect();
            let outline = (0..polys.len())
                .max_by(|&a, &b| norm(areas[a]).total_cmp(&norm(areas[b])).then(b.cmp(&a)))
                .unwrap_or(0);
            let [_, i, j] = projection_axes(areas[outline]);
            let flat = |p: &[u32]| -> Vec<[f64; 2]> {
                p.iter()
                    .map(|&v| [vertices[v as usize][i], vertices[v as usize][j]])
                    .collect()
            };
            let mut loops = vec![polys[outline].clone()];
            for (q, p) in polys.iter().enumerate() {
                if q == outline {
                    continue;
                }
                let fp = flat(p);
                if !holes.iter().any(|h| point_in_loop([h[i], h[j]], &fp)) {
                    return Err(Error::input(format!(
                        "facet {k}: polygon {q} holds no hole point; polygons inside a facet's outline must be holes"
                    )));
                }
                loops.push(p.clone());
            }
            out.push((loops, marker));
        }
        Domain3::from_unoriented_facets(vertices, out)
    }
}

/// The facet of each triangle: the referee's union of adjacent near-coplanar triangles,
/// numbered in the order of each facet's first triangle.
fn merge_coplanar(vertices: &[[f64; 3]], triangles: &[[u32; 3]]) -> Vec<u32> {
    let (lo, hi) = bbox3(vertices);
    let scale = norm(sub(hi, lo));
    let at = |t: usize, k: usize| vertices[triangles[t][k] as usize];
    let normals: Vec<[f64; 3]> = (0..triangles.len())
        .map(|t| {
            let n = cross(sub(at(t, 1), at(t, 0)), sub(at(t, 2), at(t, 0)));
            n.map(|x| x / norm(n))
        })
        .collect();
    let mut by_edge: BTreeMap<[u32; 2], Vec<u32>> = BTreeMap::new();
    for (t, tri) in triangles.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (tri[k], tri[(k + 1) % 3]);
            by_edge
                .entry([a.min(b), a.max(b)])
                .or_default()
                .push(t as u32);
        }
    }
    let mut parent: Vec<u32> = (0..triangles.len() as u32).collect();
    for ts in by_edge.values() {
        for (x, &a) in ts.iter().enumerate() {
            for &b in &ts[x + 1..] {
                let (a, b) = (a.min(b) as usize, a.max(b) as usize);
                let cos = dot(normals[a], normals[b]);
                let off = dot(normals[a], sub(at(b, 0), at(a, 0)));
                // the corner of b off the shared edge, from a's plane: f32 rounding on a
                // slanted face puts it up to 6e-8 of the diameter off (a rotated holed block
                // from Gmsh), where the referee's test on b's first corner splits the face
                let far = triangles[b]
                    .iter()
                    .find(|v| !triangles[a].contains(v))
                    .map_or(0.0, |&v| {
                        dot(normals[a], sub(vertices[v as usize], at(a, 0)))
                    });
                let parallel = (cos.abs() - 1.0).abs() < COPLANAR;
                if parallel
                    && (off.abs() < COPLANAR * scale || far.abs() < PLANARITY_TOLERANCE * scale)
                {
                    let (ra, rb) = (find(&mut parent, a as u32), find(&mut parent, b as u32));
                    parent[ra.max(rb) as usize] = ra.min(rb);
                }
            }
        }
    }
    let mut number = vec![u32::MAX; triangles.len()];
    let mut count = 0;
    (0..triangles.len() as u32)
        .map(|t| {
            let r = find(&mut parent, t) as usize;
            if number[r] == u32::MAX {
                number[r] = count;
                count += 1;
            }
            number[r]
        })
        .collect()
}

/// The distance of `v` from the line through `u` and `w`.
fn off_line(u: [f64; 3], v: [f64; 3], w: [f64; 3]) -> f64 {
    let d = sub(w, u);
    norm(cross(d, sub(v, u))) / norm(d)
}

/// Drops every corner with exactly two edges, on one straight line through it (within the
/// planarity tolerance): it lies in the
/// middle of one straight edge of the two facets along it, so both lose it together (the
/// edges stay shared by exactly two facets), unless a loop would keep fewer than 3 corners.
fn drop_straight_corners(vertices: &[[f64; 3]], facets: &mut [Vec<Vec<u32>>]) {
    let (lo, hi) = bbox3(vertices);
    // f32 rounding moves the points of a slanted straight edge off it as it moves them off
    // their facet's plane; the two facets along the edge bound how far (planarity tolerance)
    let tol = PLANARITY_TOLERANCE * norm(sub(hi, lo));
    let mut nbrs: BTreeMap<u32, BTreeSet<u32>> = BTreeMap::new();
    for l in facets.iter().flatten() {
        for i in 0..l.len() {
            let (a, b) = (l[i], l[(i + 1) % l.len()]);
            nbrs.entry(a).or_default().insert(b);
            nbrs.entry(b).or_default().insert(a);
        }
    }
    let at = |v: u32| vertices[v as usize];
    let mut drop: BTreeSet<u32> = nbrs
        .iter()
        .filter(|(&v, ns)| {
            let ns: Vec<u32> = ns.iter().copied().collect();
            ns.len() == 2
                && (collinear(at(ns[0]), at(v), at(ns[1]))
                    || off_line(at(ns[0]), at(v), at(ns[1])) <= tol)
                && dot(sub(at(ns[0]), at(v)), sub(at(ns[1]), at(v))) < 0.0
        })
        .map(|(&v, _)| v)
        .collect();
    loop {
        let before = drop.len();
        for l in facets.iter().flatten() {
            if l.iter().filter(|v| !drop.contains(v)).count() < 3 {
                for v in l {
                    drop.remove(v);
                }
            }
        }
        if drop.len() == before {
            break;
        }
    }
    for l in facets.iter_mut().flatten() {
        l.retain(|v| !drop.contains(v));
    }
}
