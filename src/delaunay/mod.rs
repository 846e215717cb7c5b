//! The Delaunay step: `d2` wraps spade's constrained Delaunay triangulation for the 2D mesher;
//! `d3` is bubblemesh's own exact Bowyer-Watson tetrahedralization with boundary recovery.

pub mod d2;
pub mod d3;
