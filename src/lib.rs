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
//! # The stages
//! The modules follow the data, each using only those before it:
//!
//! | stage | what it does |
//! |---|---|
//! | [`geometry`] | domains (polygons with holes; polyhedra of planar facets), validation, inside tests, exact predicates |
//! | [`size`] | the size field h(x): uniform, expression, background mesh, grading, small features |
//! | [`packing`] | bubbles: seeding, the force law, RK4 relaxation, population control (Fig. 2) |
//! | [`delaunay`] | the kernels: spade's constrained triangulation (2D), exact tetrahedralization (3D) |
//! | [`mesh`] | `Mesh<D>`, its adjacency, quality measures, what differs between 2D and 3D |
//! | [`mesher`] | the pipeline from a domain and a size field to a mesh: pack (surfaces facet by facet in 3D), join, smooth, remove slivers |
//! | [`fem`] | linear elasticity: elements, supports and loads, assembly, the sparse solve |
//! | [`estimate`] | stress recovery (SPR, L2) and the element energy-norm errors, eta |
//! | [`adapt`] | the refinement index, the new sizes (eq. 15-16) and the adaptive loop |
//! | [`app`] | problem files to results: the commands' work, files and pictures |
//!
//! Beside the chain: [`io`] (file formats) and [`report`] (pictures, plots), used by `app`
//! alone, and [`error`], the one error type. The problem-file format, the commands and the
//! quality measures are documented for users in `docs/problem-files.md`, `docs/commands.md`
//! and `docs/quality.md`.
//!
//! # Entry points
//! From a problem file: [`mesh_problem`], [`solve_problem`], [`adapt_problem`] (values), or
//! [`app::adapt_to_dir`] (the `adapt` command's files). From a domain and a size field:
//! [`mesh_2d`], [`mesh_3d`].
//!
//! ```
//! use bubblemesh::{geometry::Domain2, packing::PackingParams, size::{Expr, SizeField}};
//! let square = vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
//! let domain = Domain2::from_loops(vec![square], vec![vec![1, 2, 3, 4]]).unwrap();
//! let size = SizeField::expr(Expr::parse("0.05 + 0.1 * x").unwrap());
//! let out = bubblemesh::mesh_2d(&domain, &size, &PackingParams::default(), |_| {}).unwrap();
//! assert!((out.mesh.measure() - 1.0).abs() < 1e-9);
//! assert!(out.mesh.boundary_markers.contains(&4));
//! ```
//!
//! In 3D, a box (face markers 1-6) meshed at h = 0.3:
//! ```
//! use bubblemesh::{geometry::Domain3, packing::PackingParams, size::SizeField};
//! let domain = Domain3::cuboid([0.0; 3], [1.0, 1.0, 0.5]).unwrap();
//! let size = SizeField::uniform(0.3).unwrap();
//! let out = bubblemesh::mesh_3d(&domain, &size, &PackingParams::default(), |_| {}).unwrap();
//! assert!((out.mesh.measure() - 0.5).abs() < 1e-9);
//! assert!((1..=6).all(|m| out.mesh.boundary_markers.contains(&m)));
//! ```
//!
//! A problem file meshed, solved and estimated:
//! ```
//! use bubblemesh::{estimate::Recovery, Problem};
//! let text = r#"
//! dimension = 2
//! [geometry]
//! outer = [[0, 0], [2, 0], [2, 1], [0, 1]]
//! [size]
//! h = 0.2
//! [[bc]]
//! marker = 4
//! kind = "fixed"
//! [[bc]]
//! marker = 2
//! kind = "traction"
//! value = [0.0, -1.0]
//! "#;
//! let problem = Problem::parse(text, "beam.toml".as_ref())?;
//! let meshed = bubblemesh::mesh_problem(&problem, |_| {})?;
//! assert!((meshed.mesh.measure() - 2.0).abs() < 1e-9);
//! let solved = bubblemesh::solve_problem(&problem, &meshed.mesh, Recovery::Spr)?;
//! assert!(solved.estimate.eta > 0.0 && solved.estimate.eta < 1.0);
//! # Ok::<(), bubblemesh::Error>(())
//! ```
#![forbid(unsafe_code)]
#![warn(missing_docs)]

// The test helpers of tests/support/ name the crate `bubblemesh::`, inside it too.
extern crate self as bubblemesh;

pub mod adapt;
pub mod app;
pub mod delaunay;
pub mod error;
pub mod estimate;
pub mod fem;
pub mod geometry;
pub mod io;
pub mod mesh;
pub mod mesher;
pub mod packing;
pub mod report;
pub mod size;

pub use app::demos;
pub use app::{adapt_problem, mesh_problem, solution_data, solve_problem, Problem, Solved};
pub use error::{Error, Result};
pub use mesh::{Mesh, Mesh2, Mesh3};
pub use mesher::{mesh_2d, mesh_3d, triangulate_bubbles, MeshOutput};
