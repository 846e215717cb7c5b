//! The simplex mesh that 2D and 3D share: nodes, linear elements (triangles or tetrahedra,
//! positively oriented) and the boundary elements (edges or triangles) tagged with their marker.
//! `quality` measures it with the definitions of docs/quality.md.

mod check;
pub mod dim;
pub mod quality;
pub mod topology;

/// A linear simplex mesh in `D` dimensions.
///
/// Elements have `D + 1` nodes and boundary elements `D` nodes, stored flat (structure of
/// arrays) so that the hot loops of assembly and quality run over contiguous memory.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh<const D: usize> {
    /// Node coordinates.
    pub nodes: Vec<[f64; D]>,
    /// `D + 1` node indices per element, counter-clockwise (2D) or of positive volume (3D).
    pub elements: Vec<u32>,
    /// Physical tag of each element (1 unless the problem says more).
    pub element_tags: Vec<i32>,
    /// `D` node indices per boundary element (an edge in 2D, a triangle in 3D).
    pub boundary: Vec<u32>,
    /// Marker of each boundary element (the input segment's or facet's marker).
    pub boundary_markers: Vec<i32>,
}

/// A triangle mesh.
pub type Mesh2 = Mesh<2>;
/// A tetrahedral mesh.
pub type Mesh3 = Mesh<3>;

impl<const D: usize> Mesh<D> {
    /// Nodes per element.
    pub const NODES_PER_ELEMENT: usize = D + 1;

    /// Number of elements.
    pub fn n_elements(&self) -> usize {
        self.elements.len() / (D + 1)
    }

    /// Number of boundary elements.
    pub fn n_boundary(&self) -> usize {
        self.boundary.len() / D
    }

    /// The node indices of element `e`.
    pub fn element(&self, e: usize) -> &[u32] {
        &self.elements[e * (D + 1)..(e + 1) * (D + 1)]
    }

    /// The elements' node indices, one slice per element.
    pub fn elements(&self) -> std::slice::ChunksExact<'_, u32> {
        self.elements.chunks_exact(D + 1)
    }

    /// The node indices of boundary element `b`.
    pub fn boundary_element(&self, b: usize) -> &[u32] {
        &self.boundary[b * D..(b + 1) * D]
    }

    /// The boundary elements' node indices, one slice per boundary element.
    pub fn boundary_elements(&self) -> std::slice::ChunksExact<'_, u32> {
        self.boundary.chunks_exact(D)
    }

    /// The coordinates of the nodes of element `e`.
    pub fn element_coords(&self, e: usize) -> Vec<[f64; D]> {
        self.element(e)
            .iter()
            .map(|&v| self.nodes[v as usize])
            .collect()
    }
}

impl Mesh<2> {
    /// Signed area of triangle `e` (positive when counter-clockwise).
    pub fn signed_area(&self, e: usize) -> f64 {
        let t = self.element(e);
        let [a, b, c] = [t[0], t[1], t[2]].map(|v| self.nodes[v as usize]);
        0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]))
    }

    /// Total area of the mesh.
    pub fn measure(&self) -> f64 {
        (0..self.n_elements()).map(|e| self.signed_area(e)).sum()
    }
}

impl Mesh<3> {
    /// Signed volume of tetrahedron `e` (positive by the right-hand rule).
    pub fn signed_volume(&self, e: usize) -> f64 {
        let t = self.element(e);
        let [a, b, c, d] = [t[0], t[1], t[2], t[3]].map(|v| self.nodes[v as usize]);
        let u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        let v = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
        let w = [d[0] - a[0], d[1] - a[1], d[2] - a[2]];
        (u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0])
            + u[2] * (v[0] * w[1] - v[1] * w[0]))
            / 6.0
    }

    /// Total volume of the mesh.
    pub fn measure(&self) -> f64 {
        (0..self.n_elements()).map(|e| self.signed_volume(e)).sum()
    }
}
