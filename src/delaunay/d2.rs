//! 2D Delaunay and constrained Delaunay triangulations, through spade (exact predicates,
//! bulk loading in spatial order). Returns plain index triangles, counter-clockwise.

use crate::geometry::{delaunay_triangles, indexed, IndexedPoint};
use crate::{Error, Result};
use spade::{ConstrainedDelaunayTriangulation, Triangulation};

fn check_finite(pts: &[[f64; 2]]) -> Result<()> {
    match crate::geometry::first_coordinate_problem(pts) {
        Some((i, x, _)) if !x.is_finite() => Err(Error::input(format!(
            "point {i} has a non-finite coordinate"
        ))),
        Some((i, x, why)) => Err(Error::input(format!("point {i}: coordinate {x:e} {why}"))),
        None => Ok(()),
    }
}

/// The constrained Delaunay triangulation: the points bulk loaded, then the constraints added
/// in their order (spade's own constrained bulk loader re-inserts skipped points and edges in
/// a hash set's order, which differs from run to run). Two coincident points or crossing
/// constraints are internal errors (the mesher never makes them).
fn build(
    pts: &[[f64; 2]],
    constraints: &[[u32; 2]],
) -> Result<ConstrainedDelaunayTriangulation<IndexedPoint>> {
    check_finite(pts)?;
    let mut cdt = ConstrainedDelaunayTriangulation::<IndexedPoint>::bulk_load(indexed(pts))
        .map_err(|e| Error::internal(format!("constrained Delaunay: {e:?}")))?;
    if cdt.num_vertices() != pts.len() {
        return Err(Error::internal("constrained Delaunay: two points coincide"));
    }
    let mut handle = vec![None; pts.len()];
    for v in cdt.vertices() {
        handle[v.data().index as usize] = Some(v.fix());
    }
    for e in constraints {
        let (Some(a), Some(b)) = (handle[e[0] as usize], handle[e[1] as usize]) else {
            return Err(Error::internal(
                "constrained Delaunay: a constraint names no point",
            ));
        };
        if cdt.try_add_constraint(a, b).is_empty() {
            return Err(Error::internal(format!(
                "constrained Delaunay: constraint {}-{} crosses another",
                e[0], e[1]
            )));
        }
    }
    Ok(cdt)
}

/// The constrained Delaunay triangulation of `pts` over their convex hull, with every segment
/// of `constraints` an edge. Points must be distinct and constraints must not cross.
pub fn constrained_delaunay(pts: &[[f64; 2]], constraints: &[[u32; 2]]) -> Result<Vec<[u32; 3]>> {
    let cdt = build(pts, constraints)?;
    Ok(cdt
        .inner_faces()
        .map(|f| f.vertices().map(|v| v.data().index))
        .collect())
}

/// The triangles of the constrained Delaunay triangulation that the closed loops of
/// `constraints` enclose, by parity: a flood fill from the convex hull that toggles between
/// outside and inside at every constraint it crosses. Topological, so it cannot be fooled by a
/// sliver whose centroid rounds onto the boundary.
pub fn constrained_delaunay_inside(
    pts: &[[f64; 2]],
    constraints: &[[u32; 2]],
) -> Result<Vec<[u32; 3]>> {
    Ok(constrained_delaunay_inside_adjacent(pts, constraints)?.triangles)
}

/// Triangles with their neighbours: what local mesh operations (flips, smoothing) start from.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Adjacent {
    /// Counter-clockwise triangles of point indices.
    pub triangles: Vec<[u32; 3]>,
    /// `neighbours[t][k]`: the triangle across the edge opposite corner k of triangle t, or
    /// [`NO_TRIANGLE`] where that edge is on the boundary of the enclosed region.
    pub neighbours: Vec<[u32; 3]>,
}

/// The neighbour of a triangle across an edge of the region's boundary.
pub const NO_TRIANGLE: u32 = u32::MAX;

/// [`constrained_delaunay_inside`] with each triangle's neighbours, read off spade's faces, so
/// that callers need no edge map of their own (a hash set of directed edges had cost as much
/// as the triangulation).
pub fn constrained_delaunay_inside_adjacent(
    pts: &[[f64; 2]],
    constraints: &[[u32; 2]],
) -> Result<Adjacent> {
    let cdt = build(pts, constraints)?;
    let nf = cdt.num_all_faces();
    // 0 unknown, 1 outside, 2 inside; a flood from the hull toggling at constraints
    let mut side = vec![0u8; nf];
    let mut queue = Vec::new();
    for f in cdt.inner_faces() {
        for e in f.adjacent_edges() {
            if e.rev().face().is_outer() && side[f.fix().index()] == 0 {
                let c = cdt.is_constraint_edge(e.as_undirected().fix());
                side[f.fix().index()] = 1 + c as u8;
                queue.push(f);
            }
        }
    }
    // a stack, not a queue: any order gives the same parity, since every path from the hull
    // to a face crosses the loops the same number of times modulo two
    while let Some(f) = queue.pop() {
        let here = side[f.fix().index()] == 2;
        for e in f.adjacent_edges() {
            if let Some(g) = e.rev().face().as_inner() {
                let slot = &mut side[g.fix().index()];
                if *slot == 0 {
                    let inside = here ^ cdt.is_constraint_edge(e.as_undirected().fix());
                    *slot = 1 + inside as u8;
                    queue.push(g);
                }
            }
        }
    }
    let mut number = vec![NO_TRIANGLE; nf];
    let mut triangles = Vec::new();
    for f in cdt.inner_faces() {
        if side[f.fix().index()] == 2 {
            number[f.fix().index()] = triangles.len() as u32;
            triangles.push(f.vertices().map(|v| v.data().index));
        }
    }
    let mut neighbours = Vec::with_capacity(triangles.len());
    for f in cdt.inner_faces() {
        if side[f.fix().index()] == 2 {
            // spade's edge k runs from corner k to corner k + 1: it is opposite corner k + 2
            let e = f.adjacent_edges();
            let across = |k: usize| match e[k].rev().face().as_inner() {
                Some(g) => number[g.fix().index()],
                None => NO_TRIANGLE,
            };
            neighbours.push([across(1), across(2), across(0)]);
        }
    }
    Ok(Adjacent {
        triangles,
        neighbours,
    })
}

/// The Delaunay triangulation of `pts` over their convex hull (like `triangle` on a .node
/// file). Duplicate points are an error that names them.
pub fn delaunay(pts: &[[f64; 2]]) -> Result<Vec<[u32; 3]>> {
    check_finite(pts)?;
    let (tris, kept) = delaunay_triangles(pts);
    if kept != pts.len() {
        let mut order: Vec<usize> = (0..pts.len()).collect();
        order.sort_by(|&a, &b| pts[a].partial_cmp(&pts[b]).unwrap().then(a.cmp(&b)));
        for w in order.windows(2) {
            if pts[w[0]] == pts[w[1]] {
                return Err(Error::input(format!(
                    "points {} and {} coincide",
                    w[0], w[1]
                )));
            }
        }
        return Err(Error::input("Delaunay: the points are all on one line"));
    }
    Ok(tris)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn square_with_diagonal_constraint() {
        let p = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        for (c, other) in [([0u32, 2u32], [1u32, 3u32]), ([1, 3], [0, 2])] {
            let t = constrained_delaunay(&p, &[c]).unwrap();
            assert_eq!(t.len(), 2);
            let has = |a: u32, b: u32| t.iter().any(|t| t.contains(&a) && t.contains(&b));
            assert!(has(c[0], c[1]) && !has(other[0], other[1]));
        }
    }

    #[test]
    fn parity_keeps_what_the_loops_enclose() {
        // a square with a square hole, both as constraint loops
        let p = [
            [0.0, 0.0],
            [3.0, 0.0],
            [3.0, 3.0],
            [0.0, 3.0],
            [1.0, 1.0],
            [2.0, 1.0],
            [2.0, 2.0],
            [1.0, 2.0],
        ];
        let c = [
            [0, 1],
            [1, 2],
            [2, 3],
            [3, 0],
            [4, 5],
            [5, 6],
            [6, 7],
            [7, 4],
        ];
        let t = constrained_delaunay_inside(&p, &c).unwrap();
        let area: f64 = t
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|v| p[v as usize]);
                0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]))
            })
            .sum();
        assert!((area - 8.0).abs() < 1e-12, "{area}");
    }

    #[test]
    fn neighbours_share_the_edge_opposite_the_corner() {
        // a square's corners, constrained as a loop, around 25 jittered interior points
        let mut p = vec![[0.0, 0.0], [6.0, 0.0], [6.0, 6.0], [0.0, 6.0]];
        for i in 0..25 {
            let (x, y) = ((i % 5) as f64 + 1.0, (i / 5) as f64 + 1.0);
            p.push([x + 0.1 * (i as f64).sin(), y + 0.1 * (i as f64 * 1.7).cos()]);
        }
        let adj =
            constrained_delaunay_inside_adjacent(&p, &[[0, 1], [1, 2], [2, 3], [3, 0]]).unwrap();
        let mut boundary = 0;
        for (t, tri) in adj.triangles.iter().enumerate() {
            for k in 0..3 {
                let (a, b) = (tri[(k + 1) % 3], tri[(k + 2) % 3]);
                match adj.neighbours[t][k] {
                    NO_TRIANGLE => boundary += 1,
                    u => {
                        let o = adj.triangles[u as usize];
                        let j = (0..3).find(|&j| adj.neighbours[u as usize][j] == t as u32);
                        let j = j.expect("neighbours are mutual");
                        assert_eq!((o[(j + 1) % 3], o[(j + 2) % 3]), (b, a));
                    }
                }
            }
        }
        // Euler: 2n - 2 - (hull points) triangles, and the four sides on the boundary
        assert_eq!((adj.triangles.len(), boundary), (2 * 29 - 2 - 4, 4));
    }

    #[test]
    fn duplicates_are_named() {
        let p = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 0.0]];
        assert_eq!(
            delaunay(&p).unwrap_err().to_string(),
            "points 1 and 3 coincide"
        );
    }
}
