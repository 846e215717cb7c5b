//! Adjacency the solver and the estimators need: elements around each node (for patches and
//! nodal averages), the element behind each boundary edge (for outward normals) and the
//! topological boundary (edges with a single element), all built in O(n) from `Mesh<2>`.

use crate::mesh::Mesh;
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
    /// Builds the node → elements map of a triangle mesh.
    pub fn new(mesh: &Mesh<2>) -> Self {
        let n = mesh.nodes.len();
        let mut offsets = vec![0usize; n + 1];
        for &v in &mesh.elements {
            offsets[v as usize + 1] += 1;
        }
        for i in 0..n {
            offsets[i + 1] += offsets[i];
        }
        let mut fill = offsets.clone();
        let mut elements = vec![0u32; mesh.elements.len()];
        for (e, t) in mesh.elements().enumerate() {
            for &v in t {
                elements[fill[v as usize]] = e as u32;
                fill[v as usize] += 1;
            }
        }
        NodeElements { offsets, elements }
    }

    /// The elements around node `v`.
    pub fn of(&self, v: usize) -> &[u32] {
        &self.elements[self.offsets[v]..self.offsets[v + 1]]
    }
}

fn key(a: u32, b: u32) -> (u32, u32) {
    if a < b {
        (a, b)
    } else {
        (b, a)
    }
}

/// For each boundary edge of `mesh.boundary`, the vertex of its element opposite to it (the edge
/// lies on the element's side facing that vertex), or `None` when no element has that edge.
pub fn boundary_opposite_vertices(mesh: &Mesh<2>) -> Vec<Option<u32>> {
    let mut index: HashMap<(u32, u32), usize> = HashMap::with_capacity(mesh.n_boundary());
    for (b, e) in mesh.boundary_elements().enumerate() {
        index.insert(key(e[0], e[1]), b);
    }
    let mut out = vec![None; mesh.n_boundary()];
    for t in mesh.elements() {
        for i in 0..3 {
            let (a, b, c) = (t[i], t[(i + 1) % 3], t[(i + 2) % 3]);
            if let Some(&bi) = index.get(&key(a, b)) {
                out[bi] = Some(c);
            }
        }
    }
    out
}

/// True for each node on the topological boundary (an edge belonging to one element only).
pub fn boundary_nodes(mesh: &Mesh<2>) -> Vec<bool> {
    let mut count: HashMap<(u32, u32), u32> = HashMap::with_capacity(mesh.elements.len());
    for t in mesh.elements() {
        for i in 0..3 {
            *count.entry(key(t[i], t[(i + 1) % 3])).or_insert(0) += 1;
        }
    }
    let mut on = vec![false; mesh.nodes.len()];
    for ((a, b), c) in count {
        if c == 1 {
            on[a as usize] = true;
            on[b as usize] = true;
        }
    }
    on
}
