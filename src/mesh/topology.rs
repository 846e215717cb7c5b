//! Mesh adjacency: the elements around each node (for patches and nodal averages), the element
//! behind each boundary facet (for outward normals) and the topological boundary (facets of a
//! single element), all built in O(n) from a `Mesh<D>` of triangles or tetrahedra.

use super::Mesh;
use std::collections::HashMap;

/// Elements around each node, in compressed rows: the elements of node `v` are
/// `elements[offsets[v]..offsets[v + 1]]`, in increasing order.
#[derive(Clone, Debug)]
pub struct NodeElements {
    /// Row offsets, one more than the number of nodes.
    pub offsets: Vec<usize>,
    /// Element indices.
    pub elements: Vec<u32>,
}

impl NodeElements {
    /// Builds the node → elements map of a mesh.
    pub fn new<const D: usize>(mesh: &Mesh<D>) -> Self {
        Self::from_elements(mesh.nodes.len(), &mesh.elements, D + 1)
    }

    /// The node → elements map of `n` nodes and the elements listed flat in `elements`,
    /// `per_element` nodes each (a mesher's working triangulation as well as a [`Mesh`]).
    pub fn from_elements(n: usize, elements: &[u32], per_element: usize) -> Self {
        let mut offsets = vec![0usize; n + 1];
        for &v in elements {
            offsets[v as usize + 1] += 1;
        }
        for i in 0..n {
            offsets[i + 1] += offsets[i];
        }
        let mut fill = offsets.clone();
        let mut list = vec![0u32; elements.len()];
        for (e, t) in elements.chunks_exact(per_element).enumerate() {
            for &v in t {
                list[fill[v as usize]] = e as u32;
                fill[v as usize] += 1;
            }
        }
        NodeElements {
            offsets,
            elements: list,
        }
    }

    /// The elements around node `v`.
    pub fn of(&self, v: usize) -> &[u32] {
        &self.elements[self.offsets[v]..self.offsets[v + 1]]
    }
}

/// The facet of element `t` opposite its vertex `o`, as a sorted key.
fn facet_key<const D: usize>(t: &[u32], o: usize) -> [u32; D] {
    let mut k = [0u32; D];
    let mut n = 0;
    for (i, &v) in t.iter().enumerate() {
        if i != o {
            k[n] = v;
            n += 1;
        }
    }
    k.sort_unstable();
    k
}

/// For each boundary facet of `mesh.boundary`, the vertex of its element opposite to it (the
/// facet lies on the element's side facing away from that vertex), or `None` when no element
/// has that facet.
pub fn boundary_opposite_vertices<const D: usize>(mesh: &Mesh<D>) -> Vec<Option<u32>> {
    let mut index: HashMap<[u32; D], usize> = HashMap::with_capacity(mesh.n_boundary());
    for (b, e) in mesh.boundary_elements().enumerate() {
        let mut k = [0u32; D];
        k.copy_from_slice(e);
        k.sort_unstable();
        index.insert(k, b);
    }
    let mut out = vec![None; mesh.n_boundary()];
    for t in mesh.elements() {
        for o in 0..=D {
            if let Some(&bi) = index.get(&facet_key::<D>(t, o)) {
                out[bi] = Some(t[o]);
            }
        }
    }
    out
}

/// True for each node on the topological boundary (a facet belonging to one element only).
pub fn boundary_nodes<const D: usize>(mesh: &Mesh<D>) -> Vec<bool> {
    let mut count: HashMap<[u32; D], u32> = HashMap::with_capacity(mesh.elements.len());
    for t in mesh.elements() {
        for o in 0..=D {
            *count.entry(facet_key::<D>(t, o)).or_insert(0) += 1;
        }
    }
    let mut on = vec![false; mesh.nodes.len()];
    for (facet, c) in count {
        if c == 1 {
            for v in facet {
                on[v as usize] = true;
            }
        }
    }
    on
}
