//! The mesher stage: from a domain and a size field to a conforming mesh. It runs the packer
//! (seed, relax, population control: the paper's Fig. 2), joins the bubble centres by the
//! constrained Delaunay step of the dimension, smooths, and cleans up. `d2` is the 2D pipeline;
//! the 3D one starts with `surface3` (the surface bubbles, facet by facet) and goes on with
//! octree seeding and the conforming tetrahedralization.

mod d2;
mod d3;
mod improve;
mod improve_node;
mod improve_split;
mod surface3;

pub use d2::{mesh_2d, triangulate_bubbles};
pub use d3::{mesh_3d, tetrahedralize_bubbles, SliverMethod, TetOptions, TetReport};
pub use surface3::{pack_surface, SurfaceMesh, SurfaceReport};

use crate::mesh::Mesh;
use crate::packing::PackingReport;

/// A mesh and what making it took.
#[derive(Clone, Debug)]
pub struct MeshOutput<const D: usize> {
    /// The mesh.
    pub mesh: Mesh<D>,
    /// Seconds spent preparing the size field before the mesher ran (the element estimate and
    /// the grading of a problem's field; 0 when the caller gave a field ready to use).
    pub seconds_size: f64,
    /// The packing's report.
    pub packing: PackingReport,
    /// Seconds spent in the Delaunay step (and the domain filter).
    pub seconds_triangulate: f64,
    /// The 3D pipeline's phases and its tetrahedralization (None in 2D).
    pub report3: Option<Report3>,
}

/// What the 3D pipeline reports beyond the packing.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Report3 {
    /// Seconds packing the surface bubbles (feature edges and facets).
    pub seconds_surface: f64,
    /// Seconds seeding and relaxing the interior bubbles (the packing report's seed and relax
    /// seconds are its parts, not added again).
    pub seconds_interior: f64,
    /// Surface bubbles (corners, edges, facets).
    pub surface_bubbles: usize,
    /// Surface triangles of the packed boundary.
    pub surface_triangles: usize,
    /// The tetrahedralization: Steiner points, slivers, flips, moves, its seconds.
    pub tet: TetReport,
}

impl<const D: usize> MeshOutput<D> {
    /// Seconds of computation in all: the size field's preparation, seeding, relaxation,
    /// triangulation (in 3D: surface and interior packing, tetrahedralization and clean-up).
    pub fn seconds(&self) -> f64 {
        let packing = match self.report3 {
            Some(r) => r.seconds_surface + r.seconds_interior,
            None => self.packing.seconds_seed + self.packing.seconds_relax,
        };
        self.seconds_size + packing + self.seconds_triangulate
    }
}

/// Removes the nodes no element uses, renumbering the rest in order.
pub(crate) fn drop_unused_nodes<const D: usize>(mesh: &mut Mesh<D>) {
    let mut used = vec![false; mesh.nodes.len()];
    for &v in &mesh.elements {
        used[v as usize] = true;
    }
    if used.iter().all(|u| *u) {
        return;
    }
    let mut map = vec![u32::MAX; used.len()];
    let mut k = 0u32;
    let mut nodes = Vec::with_capacity(used.len());
    for (i, u) in used.iter().enumerate() {
        if *u {
            map[i] = k;
            nodes.push(mesh.nodes[i]);
            k += 1;
        }
    }
    mesh.nodes = nodes;
    for v in mesh.elements.iter_mut().chain(mesh.boundary.iter_mut()) {
        *v = map[*v as usize];
    }
}
