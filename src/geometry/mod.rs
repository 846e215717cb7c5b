//! The geometry every later stage stands on: the domain, a polygon with holes (2D) with a marker
//! on every boundary edge, validated with exact predicates; loop primitives; a kd-tree; and the
//! Delaunay triangulation of a point set. 3D domains are described by their planar faces.

mod domain;
mod domain3;
mod extrude;
mod facet3;
pub mod kdtree;
pub mod merge3;
mod near3;
mod polygon;
pub mod predicates;
mod query3;
mod segtree;
mod surface3;
mod triangulation;
mod tribvh;

pub use domain::{Domain2, Segment};
pub use domain3::{Domain3, Facet3, FeatureEdge, PlaneFrame, PLANARITY_TOLERANCE};
pub use extrude::{marked_loops, MarkedLoops};
pub use merge3::PolyFacet;
pub use polygon::{bbox, closest_on_segment, dist2, point_in_loop, signed_area};
pub use triangulation::{
    coordinate_problem, delaunay_triangles, first_coordinate_problem, indexed, IndexedPoint,
};
