//! File formats: mesh writers picked by extension (`.msh`, `.vtu`, `.mesh`, `.node`/`.ele`;
//! the `.svg` picture is `report`'s, written by `app`), mesh readers (`.msh`, `.vtu`, `.mesh`, `.node`/`.ele`), geometry inputs (`.poly`,
//! OFF, STL), and [`write_atomic`], which every writer uses so that no partial file is left, not
//! even when the run is interrupted ([`exit_interrupted`]).

mod atomic;
mod lines;
pub mod medit;
pub mod msh;
mod msh_binary;
pub mod surface;
pub mod triangle;
mod vtk_binary;
pub mod vtu;

use std::collections::HashMap;
use std::path::Path;

use crate::error::{Error, Result};
use crate::mesh::Mesh;

pub use atomic::{exit_interrupted, write_atomic};
pub use msh::MshVersion;
pub use surface::{read_off, read_poly3, read_stl, Facet, Poly3File, SurfaceFile};
pub use triangle::{read_node, read_poly, NodePoints, PolyFile};

/// A named array of values attached to the nodes or the elements of a mesh.
#[derive(Clone, Debug, PartialEq)]
pub struct DataArray {
    /// The name (`size`, `displacement`, `stress`, ...).
    pub name: String,
    /// Values per node or element (1 for a scalar, 2 or 3 for a vector, ...).
    pub components: usize,
    /// `components` values per item, item after item.
    pub values: Vec<f64>,
}

impl DataArray {
    /// A scalar array.
    pub fn scalar(name: impl Into<String>, values: Vec<f64>) -> Self {
        DataArray {
            name: name.into(),
            components: 1,
            values,
        }
    }

    /// An array of `components` values per item.
    pub fn new(name: impl Into<String>, components: usize, values: Vec<f64>) -> Self {
        DataArray {
            name: name.into(),
            components,
            values,
        }
    }

    /// Number of items (nodes or elements) the array covers.
    pub fn len(&self) -> usize {
        self.values.len() / self.components.max(1)
    }

    /// True when the array holds no items.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The values of item `i`.
    pub fn item(&self, i: usize) -> &[f64] {
        &self.values[i * self.components..(i + 1) * self.components]
    }
}

/// Data written beside a mesh: arrays over its nodes and over its (domain) elements.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MeshData {
    /// One value tuple per node.
    pub point_data: Vec<DataArray>,
    /// One value tuple per domain element (triangle or tetrahedron).
    pub cell_data: Vec<DataArray>,
}

impl MeshData {
    /// No data.
    pub fn none() -> Self {
        Self::default()
    }

    /// The point array called `name`, if any.
    pub fn point(&self, name: &str) -> Option<&DataArray> {
        self.point_data.iter().find(|a| a.name == name)
    }

    /// The cell array called `name`, if any.
    pub fn cell(&self, name: &str) -> Option<&DataArray> {
        self.cell_data.iter().find(|a| a.name == name)
    }

    /// Checks that every array covers exactly the mesh's nodes or elements.
    pub fn check<const D: usize>(&self, mesh: &Mesh<D>) -> Result<()> {
        for (arrays, n, what) in [
            (&self.point_data, mesh.nodes.len(), "nodes"),
            (&self.cell_data, mesh.n_elements(), "elements"),
        ] {
            for a in arrays {
                if a.components == 0 || a.values.len() != n * a.components {
                    return Err(Error::internal(format!(
                        "data array '{}' has {} values for {n} {what} of {} components",
                        a.name,
                        a.values.len(),
                        a.components
                    )));
                }
            }
        }
        Ok(())
    }
}

/// Format options of [`write_mesh_with`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct WriteOptions {
    /// The `.msh` version (4.1 unless asked).
    pub msh_version: MshVersion,
}

/// Writes `text` (an SVG picture, a JSON report) to `path` atomically.
pub fn write_text(path: &Path, text: &str) -> Result<()> {
    write_atomic(path, |w| w.write_all(text.as_bytes()))
}

/// The lower-case extension of `path`, or "".
pub fn extension(path: &Path) -> String {
    path.extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default()
}

/// Writes `mesh` (2D or 3D) with its data in the format that the extension of `path` names:
/// `.msh` (Gmsh 4.1 ASCII), `.vtu`, `.mesh` (Medit), `.node` (with `.ele` and `.poly`/`.face`
/// beside it).
pub fn write_mesh<const D: usize>(path: &Path, mesh: &Mesh<D>, data: &MeshData) -> Result<()> {
    write_mesh_with(path, mesh, data, WriteOptions::default())
}

/// Checks, before any work is done, that `path` names a format [`write_mesh`] writes.
pub fn check_output_path(path: &Path) -> Result<()> {
    match extension(path).as_str() {
        "msh" | "vtu" | "mesh" | "node" | "ele" => Ok(()),
        _ => Err(unknown_format(path, MESH_FORMATS)),
    }
}

/// [`write_mesh`] with format options.
pub fn write_mesh_with<const D: usize>(
    path: &Path,
    mesh: &Mesh<D>,
    data: &MeshData,
    options: WriteOptions,
) -> Result<()> {
    assert!(D == 2 || D == 3, "meshes are 2D or 3D");
    data.check(mesh)?;
    match extension(path).as_str() {
        "msh" => msh::write_msh(path, mesh, data, options.msh_version),
        "vtu" => vtu::write_vtu(path, mesh, data),
        "mesh" => medit::write_medit(path, mesh),
        "node" | "ele" => triangle::write_triangle(&path.with_extension("node"), mesh),
        _ => Err(unknown_format(path, MESH_FORMATS)),
    }
}

/// The mesh formats [`write_mesh`] writes, as an error message lists them.
pub const MESH_FORMATS: &str = ".msh, .vtu, .mesh or .node";

/// The error for an output path whose extension names no format the caller writes; `formats`
/// lists those it does.
pub fn unknown_format(path: &Path, formats: &str) -> Error {
    let ext = extension(path);
    let ext = if ext.is_empty() {
        "no extension".to_string()
    } else {
        format!("'.{ext}'")
    };
    Error::input(format!(
        "{}: unknown mesh format ({ext}); use {formats}",
        path.display()
    ))
}

/// A mesh read from a file whose dimension was not known beforehand.
#[derive(Clone, Debug, PartialEq)]
pub enum AnyMesh {
    /// Triangles.
    Two(Mesh<2>),
    /// Tetrahedra.
    Three(Mesh<3>),
}

/// Reads a mesh and its data (`.msh` 4.1 or 2.2 ASCII, `.vtu` ASCII, `.mesh`, `.node`/`.ele`),
/// 3D when the file holds tetrahedra and 2D otherwise.
pub fn read_mesh_any(path: &Path) -> Result<(AnyMesh, MeshData)> {
    let raw = read_raw(path)?;
    if raw.cells.iter().any(|c| c.nodes_per == 4) {
        let (m, d) = raw.into_mesh::<3>(path)?;
        Ok((AnyMesh::Three(m), d))
    } else {
        let (m, d) = raw.into_mesh::<2>(path)?;
        Ok((AnyMesh::Two(m), d))
    }
}

/// Reads a mesh of dimension `D` and its data; an error if the file holds the other dimension.
pub fn read_mesh<const D: usize>(path: &Path) -> Result<(Mesh<D>, MeshData)> {
    assert!(D == 2 || D == 3, "meshes are 2D or 3D");
    read_raw(path)?.into_mesh::<D>(path)
}

fn read_raw(path: &Path) -> Result<RawMesh> {
    match extension(path).as_str() {
        "msh" => msh::read_msh_raw(path),
        "vtu" => vtu::read_vtu_raw(path),
        "mesh" => medit::read_medit_raw(path),
        "node" | "ele" => triangle::read_triangle_raw(&path.with_extension("node")),
        e => Err(Error::input(format!(
            "{}: cannot read this mesh format ({}); use .msh, .vtu, .mesh or .node",
            path.display(),
            if e.is_empty() {
                "no extension".into()
            } else {
                format!("'.{e}'")
            }
        ))),
    }
}

fn read_text(path: &Path) -> Result<String> {
    std::fs::read_to_string(path).map_err(|e| Error::io(path, e))
}

/// A block of simplices (or points) of one size, as a file gives them.
#[derive(Clone, Debug, Default)]
struct RawCells {
    /// Nodes per cell: 1 point, 2 line, 3 triangle, 4 tetrahedron.
    nodes_per: usize,
    /// 0-based node indices.
    conn: Vec<u32>,
    /// Marker / physical tag per cell.
    tags: Vec<i32>,
    /// The file's own id of each cell (for `$ElementData`), when it has one.
    ids: Vec<u64>,
}

/// What the readers share before the dimension is fixed.
#[derive(Clone, Debug, Default)]
struct RawMesh {
    points: Vec<[f64; 3]>,
    cells: Vec<RawCells>,
    point_data: Vec<DataArray>,
    /// Cell data over all cells in block order (VTU), or keyed by cell id (Gmsh).
    cell_data: Vec<DataArray>,
    cell_data_ids: Option<Vec<Vec<u64>>>,
}

impl RawMesh {
    /// Appends a cell of `nodes.len()` nodes to the block of its kind (a new block the first
    /// time that kind is met), with its tag and the file's id.
    fn push_cell(&mut self, nodes: &[u32], tag: i32, id: u64) {
        let k = nodes.len();
        let pos = match self.cells.iter().position(|c| c.nodes_per == k) {
            Some(p) => p,
            None => {
                self.cells.push(RawCells {
                    nodes_per: k,
                    ..RawCells::default()
                });
                self.cells.len() - 1
            }
        };
        let block = &mut self.cells[pos];
        block.conn.extend_from_slice(nodes);
        block.tags.push(tag);
        block.ids.push(id);
    }

    /// Stores one `$NodeData` or `$ElementData` section of a Gmsh file: `c` components per row,
    /// the rows' node or element ids in `ids`, the values in `rows`; `nodes` (node data only)
    /// holds the node index of each row. A later step of the same field replaces the earlier
    /// one.
    fn store_gmsh_data(
        &mut self,
        name: String,
        c: usize,
        ids: Vec<u64>,
        rows: Vec<f64>,
        nodes: Option<Vec<u32>>,
    ) {
        if let Some(nodes) = nodes {
            let mut values = vec![f64::NAN; self.points.len() * c];
            for (i, &n) in nodes.iter().enumerate() {
                let n = n as usize;
                values[n * c..(n + 1) * c].copy_from_slice(&rows[i * c..(i + 1) * c]);
            }
            self.point_data.retain(|a| a.name != name);
            self.point_data.push(DataArray::new(name, c, values));
        } else {
            let cell_ids = self.cell_data_ids.get_or_insert_with(Vec::new);
            if let Some(k) = self.cell_data.iter().position(|a| a.name == name) {
                self.cell_data.remove(k);
                cell_ids.remove(k);
            }
            self.cell_data.push(DataArray::new(name, c, rows));
            cell_ids.push(ids);
        }
    }

    fn into_mesh<const D: usize>(self, path: &Path) -> Result<(Mesh<D>, MeshData)> {
        let name = path.display();
        self.check_dimension::<D>(&name)?;
        let mut mesh = Mesh::<D> {
            nodes: self
                .points
                .iter()
                .map(|p| std::array::from_fn(|k| p[k]))
                .collect(),
            ..Mesh::default()
        };
        let (domain_rows, id_to_element) = self.fill_cells(&mut mesh, &name)?;
        let ne = mesh.element_tags.len();
        let cell_data = self
            .cell_data
            .into_iter()
            .enumerate()
            .map(|(k, a)| {
                let ids = self.cell_data_ids.as_ref().map(|ids| &ids[k][..]);
                on_elements(a, ne, ids, &domain_rows, &id_to_element)
            })
            .collect();
        let data = MeshData {
            point_data: self.point_data,
            cell_data,
        };
        Ok((mesh, data))
    }

    /// A 2D mesh has no tetrahedra and lies in the plane z = 0; a 3D mesh has tetrahedra.
    fn check_dimension<const D: usize>(&self, name: &dyn std::fmt::Display) -> Result<()> {
        if D == 2 {
            if self.cells.iter().any(|c| c.nodes_per == 4) {
                return Err(Error::input(format!(
                    "{name}: the file holds tetrahedra where a 2D mesh was expected"
                )));
            }
            let scale = self
                .points
                .iter()
                .flat_map(|p| [p[0].abs(), p[1].abs()])
                .fold(1.0f64, f64::max);
            if let Some(i) = self.points.iter().position(|p| p[2].abs() > 1e-12 * scale) {
                return Err(Error::input(format!(
                    "{name}: node {} has z = {}: a 2D mesh must lie in the plane z = 0",
                    i + 1,
                    self.points[i][2]
                )));
            }
        } else if !self.cells.iter().any(|c| c.nodes_per == 4) {
            return Err(Error::input(format!(
                "{name}: the file holds no tetrahedra where a 3D mesh was expected"
            )));
        }
        Ok(())
    }

    /// Puts the cells of D + 1 nodes into `mesh` as elements and those of D nodes as boundary
    /// faces; returns which rows of all cells are elements, and the element of each file id,
    /// for cell data given per cell or by id.
    fn fill_cells<const D: usize>(
        &self,
        mesh: &mut Mesh<D>,
        name: &dyn std::fmt::Display,
    ) -> Result<(Vec<usize>, HashMap<u64, usize>)> {
        let n = self.points.len();
        let mut domain_rows = Vec::new();
        let mut id_to_element = HashMap::new();
        let mut row = 0usize;
        for block in &self.cells {
            if let Some(&v) = block.conn.iter().find(|&&v| v as usize >= n) {
                return Err(Error::input(format!(
                    "{name}: a cell refers to node {}, but the file has {n} nodes",
                    v + 1
                )));
            }
            let count = block.tags.len();
            if block.nodes_per == D + 1 {
                for c in 0..count {
                    let e = mesh.element_tags.len();
                    if let Some(&id) = block.ids.get(c) {
                        id_to_element.insert(id, e);
                    }
                    domain_rows.push(row + c);
                    mesh.element_tags.push(block.tags[c]);
                }
                mesh.elements.extend_from_slice(&block.conn);
            } else if block.nodes_per == D {
                mesh.boundary.extend_from_slice(&block.conn);
                mesh.boundary_markers.extend_from_slice(&block.tags);
            }
            row += count;
        }
        Ok((domain_rows, id_to_element))
    }
}

/// A cell-data array moved onto the `ne` elements (NaN where an element has no value): by the
/// file ids `ids` of its items when given, else by the rows of the elements among all cells.
fn on_elements(
    a: DataArray,
    ne: usize,
    ids: Option<&[u64]>,
    domain_rows: &[usize],
    id_to_element: &HashMap<u64, usize>,
) -> DataArray {
    let c = a.components;
    let mut values = vec![f64::NAN; ne * c];
    match ids {
        Some(ids) => {
            for (i, id) in ids.iter().enumerate() {
                if let Some(&e) = id_to_element.get(id) {
                    values[e * c..(e + 1) * c].copy_from_slice(a.item(i));
                }
            }
        }
        None => {
            for (e, &r) in domain_rows.iter().enumerate() {
                if r < a.len() {
                    values[e * c..(e + 1) * c].copy_from_slice(a.item(r));
                }
            }
        }
    }
    DataArray {
        name: a.name,
        components: c,
        values,
    }
}

/// The coordinates of a node padded to 3D.
fn xyz<const D: usize>(p: &[f64; D]) -> [f64; 3] {
    let mut out = [0.0; 3];
    out[..D].copy_from_slice(p);
    out
}

/// The sorted distinct values of `tags`.
fn distinct(tags: &[i32]) -> Vec<i32> {
    let mut v = tags.to_vec();
    v.sort_unstable();
    v.dedup();
    v
}
