//! The Delaunay triangulation of a point set, by spade, with each point keeping its index. It
//! sits in geometry as a geometric primitive: `size` locates points and grades sizes on it, and
//! the mesher's constrained kernels (`delaunay`), which come later in the chain geometry -> size
//! -> packing -> delaunay and so cannot serve `size`, build on the same indexed points.

/// A point that keeps its index through spade. Spade's plain bulk loading reorders the
/// vertices, so each carries its own number; its order-keeping ("stable") loaders re-insert the
/// vertices that the bulk pass skipped (cocircular ones: lattices, quadtree corners) in the
/// order of a randomly seeded hash set, which changed the triangulation from run to run.
#[derive(Clone, Copy, Debug)]
pub struct IndexedPoint {
    /// The position.
    pub p: [f64; 2],
    /// The index in the caller's point list.
    pub index: u32,
}

impl spade::HasPosition for IndexedPoint {
    type Scalar = f64;
    fn position(&self) -> spade::Point2<f64> {
        spade::Point2::new(self.p[0], self.p[1])
    }
}

/// Why spade cannot take coordinate `x`, or None when it can: it refuses non-zero magnitudes
/// below 2^-142 and above 2^201, where its exact predicates would underflow or overflow.
pub fn coordinate_problem(x: f64) -> Option<&'static str> {
    match spade::validate_coordinate(x) {
        Ok(()) => None,
        Err(_) if !x.is_finite() => Some("is not finite"),
        Err(_) => Some("is out of range (0, or a magnitude from 1.8e-43 to 3.2e60)"),
    }
}

/// The first coordinate among `pts` that spade cannot take: the point's index, the value and
/// why.
pub fn first_coordinate_problem<const D: usize>(
    pts: &[[f64; D]],
) -> Option<(usize, f64, &'static str)> {
    pts.iter().enumerate().find_map(|(i, p)| {
        p.iter()
            .find_map(|&x| coordinate_problem(x).map(|why| (i, x, why)))
    })
}

/// The Delaunay triangulation of finite points by spade's (deterministic) bulk loading:
/// counter-clockwise triangles of point indices, and the number of distinct points it kept.
pub fn delaunay_triangles(pts: &[[f64; 2]]) -> (Vec<[u32; 3]>, usize) {
    use spade::{DelaunayTriangulation, Triangulation};
    let verts = indexed(pts);
    match DelaunayTriangulation::<IndexedPoint>::bulk_load(verts) {
        Ok(dt) => (
            dt.inner_faces()
                .map(|f| f.vertices().map(|v| v.data().index))
                .collect(),
            dt.num_vertices(),
        ),
        Err(_) => (Vec::new(), 0),
    }
}

/// `pts` as [`IndexedPoint`]s.
pub fn indexed(pts: &[[f64; 2]]) -> Vec<IndexedPoint> {
    pts.iter()
        .enumerate()
        .map(|(i, &p)| IndexedPoint { p, index: i as u32 })
        .collect()
}
