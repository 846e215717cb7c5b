//! bubblemesh: adaptive finite-element mesh generation by bubble packing.
//!
//! The method is Kim, Kim, Lee and Im, "Adaptive mesh generation by bubble packing method"
//! (2003): fill the domain with bubbles whose diameter is the local target edge length h(x),
//! relax them as a damped dynamic system under a short-range proximity force (eq. 1-2), add and
//! delete bubbles until each has a natural number of neighbours (population control), and join
//! the bubble centres by a constrained Delaunay triangulation (2D) or tetrahedralization (3D).
//! A linear-elasticity solve and the Zienkiewicz-Zhu estimator (eq. 9-16) then give the next
//! size field, and the loop repeats until the estimated error meets the target.
//!
//! The modules follow the data, each using only those before it:
//! `geometry` → `size` → `packing` → `delaunay` → `mesh` (with `quality`) → `fem` →
//! `estimate` → `adapt`, beside `io` (formats) and `report` (pictures, tables).
//!
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod adapt;
pub mod delaunay;
pub mod error;
pub mod estimate;
pub mod fem;
pub mod geometry;
pub mod io;
pub mod mesh;
pub mod packing;
pub mod report;
pub mod size;

pub use error::{Error, Result};
pub use mesh::{Mesh, Mesh2, Mesh3};
