//! 2D Delaunay and constrained Delaunay triangulations, through spade (exact predicates,
//! bulk loading in spatial order). Returns plain index triangles, counter-clockwise.

use crate::{Error, Result};
use spade::{ConstrainedDelaunayTriangulation, DelaunayTriangulation, Point2, Triangulation};

fn points(pts: &[[f64; 2]]) -> Result<Vec<Point2<f64>>> {
    pts.iter()
        .enumerate()
        .map(|(i, p)| {
            if p[0].is_finite() && p[1].is_finite() {
                Ok(Point2::new(p[0], p[1]))
            } else {
                Err(Error::input(format!(
                    "point {i} has a non-finite coordinate"
                )))
            }
        })
        .collect()
}

/// The constrained Delaunay triangulation of `pts` over their convex hull, with every segment
/// of `constraints` an edge. Points must be distinct and constraints must not cross.
pub fn constrained_delaunay(pts: &[[f64; 2]], constraints: &[[u32; 2]]) -> Result<Vec<[u32; 3]>> {
    let edges = constraints
        .iter()
        .map(|e| [e[0] as usize, e[1] as usize])
        .collect();
    let mut conflict = None;
    let cdt = ConstrainedDelaunayTriangulation::<Point2<f64>>::try_bulk_load_cdt(
        points(pts)?,
        edges,
        |e| {
            conflict.get_or_insert(e);
        },
    )
    .map_err(|e| Error::internal(format!("constrained Delaunay: {e:?}")))?;
    if cdt.num_vertices() != pts.len() {
        return Err(Error::internal("constrained Delaunay: two points coincide"));
    }
    if let Some(e) = conflict {
        return Err(Error::internal(format!(
            "constrained Delaunay: constraint {}-{} crosses another",
            e[0], e[1]
        )));
    }
    Ok(cdt
        .inner_faces()
        .map(|f| f.vertices().map(|v| v.fix().index() as u32))
        .collect())
}

/// The Delaunay triangulation of `pts` over their convex hull (like `triangle` on a .node
/// file). Duplicate points are an error that names them.
pub fn delaunay(pts: &[[f64; 2]]) -> Result<Vec<[u32; 3]>> {
    let dt = DelaunayTriangulation::<Point2<f64>>::bulk_load_stable(points(pts)?)
        .map_err(|e| Error::input(format!("Delaunay: {e:?}")))?;
    if dt.num_vertices() != pts.len() {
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
    }
    Ok(dt
        .inner_faces()
        .map(|f| f.vertices().map(|v| v.fix().index() as u32))
        .collect())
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
    fn duplicates_are_named() {
        let p = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 0.0]];
        assert_eq!(
            delaunay(&p).unwrap_err().to_string(),
            "points 1 and 3 coincide"
        );
    }
}
