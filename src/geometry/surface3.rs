//! The checks of a closed facet surface as a whole, each exact where it decides: every edge in
//! exactly two facets that run it opposite ways (closed, manifold, orientable), no two vertices
//! at one point, no two facets that meet other than along their shared edges and corners
//! (triangle pairs found through a box tree, tested with orient3d), and one shell.

use super::domain3::FeatureEdge;
use super::predicates::{orient2d, orient3d, segments_intersect};
use super::tribvh::{box_of, BoxTree};
use crate::{Error, Result};
use std::collections::BTreeMap;

/// Each undirected edge with the facets that run it and whether each runs it from the smaller
/// end to the larger.
type EdgeUses = BTreeMap<[u32; 2], Vec<(u32, bool)>>;

fn edge_uses(loops: &[Vec<Vec<u32>>]) -> EdgeUses {
    let mut by_edge: EdgeUses = BTreeMap::new();
    for (f, ls) in loops.iter().enumerate() {
        for l in ls {
            for i in 0..l.len() {
                let (a, b) = (l[i], l[(i + 1) % l.len()]);
                by_edge
                    .entry([a.min(b), a.max(b)])
                    .or_default()
                    .push((f as u32, a < b));
            }
        }
    }
    by_edge
}

/// Every facet edge with the two facets that share it, checked: an edge of one facet (an open
/// surface), of more than two (non-manifold), or run the same way by both facets (they cannot
/// be oriented consistently) is an error naming it.
pub(crate) fn feature_edges(loops: &[Vec<Vec<u32>>]) -> Result<Vec<FeatureEdge>> {
    edge_uses(loops)
        .into_iter()
        .map(|(ends, fs)| match fs.as_slice() {
            [(f, df), (g, dg)] if f != g => {
                if df == dg {
                    return Err(Error::input(format!(
                        "facets {f} and {g} run edge {}-{} the same way: the surface cannot be oriented consistently",
                        ends[0], ends[1]
                    )));
                }
                Ok(FeatureEdge {
                    ends,
                    facets: [*f.min(g), *f.max(g)],
                })
            }
            [(f, _)] => Err(Error::input(format!(
                "facet {f}: edge {}-{} belongs to no other facet (the surface is open)",
                ends[0], ends[1]
            ))),
            [(f, _), (g, _)] => Err(Error::input(format!(
                "facet {f}: edge {}-{} is used twice by it (facet {g})",
                ends[0], ends[1]
            ))),
            _ => Err(Error::input(format!(
                "edge {}-{} is shared by {} facets (non-manifold)",
                ends[0],
                ends[1],
                fs.len()
            ))),
        })
        .collect()
}

/// Which facets (whole: every loop) to turn so that each edge is run opposite ways by its two
/// facets, spreading each shell's first facet's orientation across shared edges; for inputs
/// whose facets have no orientation of their own (TetGen's polygons). Where that fails, the
/// conflict is left for [`feature_edges`] to name.
pub(crate) fn orientation_flips(loops: &[Vec<Vec<u32>>]) -> Vec<bool> {
    let uses = edge_uses(loops);
    let mut nbrs: Vec<Vec<(u32, bool)>> = vec![Vec::new(); loops.len()];
    for fs in uses.values() {
        if let [(f, df), (g, dg)] = fs.as_slice() {
            // same: the two run it the same way, so exactly one of them must turn
            nbrs[*f as usize].push((*g, df == dg));
            nbrs[*g as usize].push((*f, df == dg));
        }
    }
    let mut flip: Vec<Option<bool>> = vec![None; loops.len()];
    for s in 0..loops.len() {
        if flip[s].is_some() {
            continue;
        }
        flip[s] = Some(false);
        let mut stack = vec![s];
        while let Some(f) = stack.pop() {
            let ff = flip[f] == Some(true);
            for &(g, same) in &nbrs[f] {
                if flip[g as usize].is_none() {
                    flip[g as usize] = Some(ff ^ same);
                    stack.push(g as usize);
                }
            }
        }
    }
    flip.into_iter().map(|f| f == Some(true)).collect()
}

/// No two of the `used` vertices at one point.
pub(crate) fn check_distinct(vertices: &[[f64; 3]], used: &[u32]) -> Result<()> {
    let mut order = used.to_vec();
    order.sort_by(|&a, &b| {
        let (p, q) = (vertices[a as usize], vertices[b as usize]);
        p[0].total_cmp(&q[0])
            .then(p[1].total_cmp(&q[1]))
            .then(p[2].total_cmp(&q[2]))
            .then(a.cmp(&b))
    });
    for w in order.windows(2) {
        let (p, q) = (vertices[w[0] as usize], vertices[w[1] as usize]);
        if p.map(|x| x + 0.0) == q.map(|x| x + 0.0) {
            return Err(Error::input(format!(
                "vertices {} and {} coincide at ({}, {}, {})",
                w[0].min(w[1]),
                w[0].max(w[1]),
                p[0],
                p[1],
                p[2]
            )));
        }
    }
    Ok(())
}

/// Every vertex manifold: the facet corners at it joined across their shared edges form one
/// fan. Two shells touching at a vertex, or a surface pinched there, leave several fans, which
/// the edge checks cannot see (each edge still has its two facets). Run after
/// [`feature_edges`], so that each edge end names exactly two corners.
pub(crate) fn check_manifold_vertices(
    vertices: &[[f64; 3]],
    loops: &[Vec<Vec<u32>>],
) -> Result<()> {
    // a corner: (vertex, facet), with its two edges' far ends
    let mut corners: Vec<(u32, u32, [u32; 2])> = Vec::new();
    for (f, ls) in loops.iter().enumerate() {
        for l in ls {
            for i in 0..l.len() {
                let prev = l[(i + l.len() - 1) % l.len()];
                corners.push((l[i], f as u32, [prev, l[(i + 1) % l.len()]]));
            }
        }
    }
    // the corners at each vertex in order, then each edge end (vertex, far end) with its corners
    corners.sort_unstable();
    let mut ends: Vec<(u32, u32, u32)> = corners
        .iter()
        .enumerate()
        .flat_map(|(k, c)| c.2.map(|w| (c.0, w, k as u32)))
        .collect();
    ends.sort_unstable();
    let mut parent: Vec<u32> = (0..corners.len() as u32).collect();
    fn find(p: &mut [u32], mut a: u32) -> u32 {
        while p[a as usize] != a {
            p[a as usize] = p[p[a as usize] as usize];
            a = p[a as usize];
        }
        a
    }
    for w in ends.windows(2) {
        if (w[0].0, w[0].1) == (w[1].0, w[1].1) {
            let (a, b) = (find(&mut parent, w[0].2), find(&mut parent, w[1].2));
            parent[a.max(b) as usize] = a.min(b);
        }
    }
    let mut start = 0;
    while start < corners.len() {
        let v = corners[start].0;
        let stop = start + corners[start..].iter().take_while(|c| c.0 == v).count();
        let mut fans: Vec<u32> = (start..stop).map(|k| find(&mut parent, k as u32)).collect();
        fans.sort_unstable();
        fans.dedup();
        if fans.len() > 1 {
            let p = vertices[v as usize];
            let other = (start..stop)
                .find(|&k| find(&mut parent, k as u32) == fans[1])
                .map_or(0, |k| corners[k].1);
            return Err(Error::input(format!(
                "vertex {v} at ({}, {}, {}) is non-manifold: {} separate fans of facets meet there (facets {} and {} are not joined around it)",
                p[0],
                p[1],
                p[2],
                fans.len(),
                corners[fans[0] as usize].1,
                other
            )));
        }
        start = stop;
    }
    Ok(())
}

/// One shell: every facet reached from facet 0 across shared edges.
pub(crate) fn check_one_shell(n_facets: usize, edges: &[FeatureEdge]) -> Result<()> {
    let mut parent: Vec<u32> = (0..n_facets as u32).collect();
    fn find(p: &mut [u32], mut a: u32) -> u32 {
        while p[a as usize] != a {
            p[a as usize] = p[p[a as usize] as usize];
            a = p[a as usize];
        }
        a
    }
    for e in edges {
        let (a, b) = (
            find(&mut parent, e.facets[0]),
            find(&mut parent, e.facets[1]),
        );
        parent[a.max(b) as usize] = a.min(b);
    }
    let roots: Vec<u32> = (0..n_facets as u32)
        .filter(|&f| find(&mut parent, f) == f)
        .collect();
    if roots.len() > 1 {
        return Err(Error::input(format!(
            "the surface has {} disjoint shells (facet {} is not connected to facet 0); one closed surface is expected",
            roots.len(),
            roots[1]
        )));
    }
    Ok(())
}

/// The first pair of facets (by triangle order) whose triangles meet other than along what they
/// share, with a point near the contact.
pub(crate) fn first_intersection(
    vertices: &[[f64; 3]],
    triangles: &[[u32; 3]],
    facet_of: &[u32],
) -> Option<(u32, u32, [f64; 3])> {
    let at = |t: &[u32; 3]| t.map(|v| vertices[v as usize]);
    let tree = BoxTree::new(triangles.iter().map(|t| box_of(&at(t))).collect());
    for (i, ti) in triangles.iter().enumerate() {
        let mut hit: Option<usize> = None;
        tree.overlapping(tree.item_box(i), |j| {
            let j = j as usize;
            if j > i
                && facet_of[j] != facet_of[i]
                && hit.is_none_or(|h| j < h)
                && triangles_meet(vertices, ti, &triangles[j])
            {
                hit = Some(j);
            }
        });
        if let Some(j) = hit {
            let p = at(&triangles[j]);
            let c = std::array::from_fn(|k| (p[0][k] + p[1][k] + p[2][k]) / 3.0);
            let (f, g) = (facet_of[i], facet_of[j]);
            return Some((f.min(g), f.max(g), c));
        }
    }
    None
}

fn sign(x: f64) -> i8 {
    (x > 0.0) as i8 - (x < 0.0) as i8
}

/// The in-plane axes of triangle (a, b, c) along which its projection is not degenerate.
fn plane_axes(a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> Option<(usize, usize)> {
    let n = super::facet3::cross(super::facet3::sub(b, a), super::facet3::sub(c, a));
    let [_, i, j] = super::facet3::projection_axes(n);
    let mut order = [(i, j), (1, 2), (2, 0), (0, 1)];
    order.sort_by_key(|&(p, q)| (p, q) != (i, j));
    order
        .into_iter()
        .find(|&(i, j)| orient2d([a[i], a[j]], [b[i], b[j]], [c[i], c[j]]) != 0.0)
}

/// True when the closed point `p` lies in the closed triangle, all in the plane axes (i, j).
fn in_triangle_2d(p: [f64; 2], t: [[f64; 2]; 3]) -> bool {
    let s = [
        sign(orient2d(t[0], t[1], p)),
        sign(orient2d(t[1], t[2], p)),
        sign(orient2d(t[2], t[0], p)),
    ];
    !(s.contains(&1) && s.contains(&-1))
}

/// True when the closed segment p-q meets the closed triangle (a, b, c), exactly.
fn segment_meets_triangle(p: [f64; 3], q: [f64; 3], a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> bool {
    let (sp, sq) = (sign(orient3d(a, b, c, p)), sign(orient3d(a, b, c, q)));
    if sp * sq > 0 {
        return false;
    }
    if sp == 0 && sq == 0 {
        let Some((i, j)) = plane_axes(a, b, c) else {
            return false;
        };
        let f = |x: [f64; 3]| [x[i], x[j]];
        let t = [f(a), f(b), f(c)];
        return in_triangle_2d(f(p), t)
            || in_triangle_2d(f(q), t)
            || (0..3).any(|k| segments_intersect(f(p), f(q), t[k], t[(k + 1) % 3]));
    }
    let s = [
        sign(orient3d(p, q, a, b)),
        sign(orient3d(p, q, b, c)),
        sign(orient3d(p, q, c, a)),
    ];
    !(s.contains(&1) && s.contains(&-1))
}

/// True when the segment from the shared corner `v` towards `a` enters triangle (v, c, d)
/// beyond `v`: `a` in its plane and inside its angle at `v`.
fn enters_beyond(v: [f64; 3], a: [f64; 3], c: [f64; 3], d: [f64; 3]) -> bool {
    if orient3d(v, c, d, a) != 0.0 {
        return false;
    }
    let Some((i, j)) = plane_axes(v, c, d) else {
        return false;
    };
    let f = |x: [f64; 3]| [x[i], x[j]];
    let o = sign(orient2d(f(v), f(c), f(d)));
    sign(orient2d(f(v), f(c), f(a))) * o >= 0 && sign(orient2d(f(v), f(a), f(d))) * o >= 0
}

/// True when two triangles of different facets meet other than in the corners (and the edge)
/// they share: two convex sets meeting in more than their shared part have a boundary point of
/// the meeting off it, on an edge of one of them.
fn triangles_meet(v: &[[f64; 3]], s: &[u32; 3], t: &[u32; 3]) -> bool {
    let at = |i: u32| v[i as usize];
    // shared corners first, in s's order; then each triangle's others
    let (mut shared, mut ns) = ([0u32; 3], 0);
    for &x in s {
        if t.contains(&x) {
            shared[ns] = x;
            ns += 1;
        }
    }
    let others = |tri: &[u32; 3]| {
        let mut o = [0u32; 3];
        let mut k = 0;
        for &x in tri {
            if !shared[..ns].contains(&x) {
                o[k] = x;
                k += 1;
            }
        }
        o
    };
    let (os, ot) = (others(s), others(t));
    match ns {
        0 => (0..3).any(|k| {
            segment_meets_triangle(at(s[k]), at(s[(k + 1) % 3]), at(t[0]), at(t[1]), at(t[2]))
                || segment_meets_triangle(
                    at(t[k]),
                    at(t[(k + 1) % 3]),
                    at(s[0]),
                    at(s[1]),
                    at(s[2]),
                )
        }),
        1 => {
            let x = at(shared[0]);
            let (a, b, c, d) = (at(os[0]), at(os[1]), at(ot[0]), at(ot[1]));
            segment_meets_triangle(a, b, x, c, d)
                || segment_meets_triangle(c, d, x, a, b)
                || enters_beyond(x, a, c, d)
                || enters_beyond(x, b, c, d)
                || enters_beyond(x, c, a, b)
                || enters_beyond(x, d, a, b)
        }
        2 => {
            let (u, w, a, b) = (at(shared[0]), at(shared[1]), at(os[0]), at(ot[0]));
            if orient3d(u, w, a, b) != 0.0 {
                return false;
            }
            let Some((i, j)) = plane_axes(u, w, a) else {
                return false;
            };
            let f = |x: [f64; 3]| [x[i], x[j]];
            sign(orient2d(f(u), f(w), f(a))) == sign(orient2d(f(u), f(w), f(b)))
        }
        _ => true,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn triangle_contacts() {
        let v = vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
            [0.2, 0.2, -1.0],
            [0.2, 0.2, 1.0],
            [1.0, 1.0, 0.0],
            [0.3, 0.3, 0.0],
            [0.6, -0.2, 0.0],
        ];
        // a fold of two faces of a tetrahedron along their edge: legal
        assert!(!triangles_meet(&v, &[0, 1, 2], &[0, 1, 3]));
        // sharing a corner only
        assert!(!triangles_meet(&v, &[0, 1, 2], &[0, 3, 5]));
        // a stick through the triangle
        assert!(triangles_meet(&v, &[0, 1, 2], &[4, 5, 3]));
        // coplanar neighbours across the edge 1-2: legal; overlapping on one side: not
        assert!(!triangles_meet(&v, &[0, 1, 2], &[1, 6, 2]));
        assert!(triangles_meet(&v, &[0, 1, 2], &[1, 2, 7]));
        // coplanar, one corner shared, the other reaching into it
        assert!(triangles_meet(&v, &[0, 1, 2], &[0, 8, 7]));
        // coplanar, one corner shared, each outside the other's angle there
        assert!(!triangles_meet(&v, &[0, 1, 2], &[0, 4, 8]));
    }
}
