//! The `.svg` output of `mesh -o`: the picture of `report::svg_mesh_quality` (the mesh, or the
//! 3D boundary surface, shaded by q with a colour bar and a caption), written atomically.

use std::path::Path;

use super::write_text;
use crate::error::Result;
use crate::mesh::Mesh;
use crate::report::svg_mesh_quality;

/// Writes the picture of `mesh` shaded by element quality q.
pub fn write_svg<const D: usize>(path: &Path, mesh: &Mesh<D>) -> Result<()> {
    write_text(path, &svg_mesh_quality(mesh))
}
