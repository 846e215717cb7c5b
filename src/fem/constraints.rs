//! Supports as a per-node change of unknowns u = u0 + Σ q_k v_k: a free node keeps the axes, a
//! roller node keeps the directions tangent to its boundary (its normal is eliminated, so rollers
//! work on boundary pieces in any direction), a fixed or prescribed node keeps nothing. The
//! structural check of rigid-body motion (the motions the supports leave free) lives here too.

// Small fixed-size matrix kernels read best with explicit indices.
#![allow(clippy::needless_range_loop)]

use super::{BcKind, BoundaryCondition};
use crate::error::Error;
use crate::mesh::dim::{jacobi, Dim, Space};
use crate::mesh::topology::NodeElements;
use crate::mesh::Mesh;

/// Below this ratio of the eigenvalues of Σ d dᵀ, the constrained directions of a node are
/// taken as one (the averaged normal of a polyline that bends by less than about 5 degrees);
/// above it, the node is held in both directions (a corner between two rollers).
const PARALLEL_RATIO: f64 = 2.0e-3;

/// The unknowns of one node after its constraints.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NodeDofs<const D: usize = 2> {
    /// The prescribed part of the displacement.
    pub u0: [f64; D],
    /// Free directions (unit vectors), `n_free` of them.
    pub dirs: [[f64; D]; D],
    /// Number of free directions: D (free), fewer (roller) or 0 (held).
    pub n_free: u8,
    /// Global index of the first free unknown of this node.
    pub first: u32,
}

/// Linear constraints `d · u = g` gathered on one node.
#[derive(Clone, Debug)]
pub struct NodeConstraints<const D: usize = 2> {
    rows: Vec<([f64; D], f64)>,
}

impl<const D: usize> Default for NodeConstraints<D> {
    fn default() -> Self {
        NodeConstraints { rows: Vec::new() }
    }
}

impl<const D: usize> NodeConstraints<D>
where
    Space<D>: Dim<D>,
{
    /// Adds the constraint `d · u = g` (`d` need not be unit).
    pub fn push(&mut self, d: [f64; D], g: f64) {
        let l = Space::<D>::norm(&d);
        if l > 0.0 {
            self.rows.push((d.map(|c| c / l), g / l));
        }
    }

    /// Reduces the constraints to the node's prescribed part and free directions (the
    /// least-squares solution when constraints disagree, e.g. two prescribed values at a corner).
    pub fn reduce(&self) -> NodeDofs<D> {
        if self.rows.is_empty() {
            let mut dirs = [[0.0; D]; D];
            for k in 0..D {
                dirs[k][k] = 1.0;
            }
            return NodeDofs {
                u0: [0.0; D],
                dirs,
                n_free: D as u8,
                first: 0,
            };
        }
        let (u0, dirs, n_free) = Space::<D>::split_constraints(&self.rows, PARALLEL_RATIO);
        NodeDofs {
            u0,
            dirs,
            n_free,
            first: 0,
        }
    }
}

/// The unknowns of every node under the supports of `bcs` (fixed, roller, prescribed
/// displacement), numbered node by node, and their count; fails when the supports leave a
/// rigid-body motion free ([`check_rigid_body`]).
pub fn supports<const D: usize>(
    mesh: &Mesh<D>,
    bcs: &[BoundaryCondition<D>],
) -> Result<(Vec<NodeDofs<D>>, usize), Error>
where
    Space<D>: Dim<D>,
{
    let n_nodes = mesh.nodes.len();
    let mut cons = vec![NodeConstraints::<D>::default(); n_nodes];
    let mut supported = Vec::new();
    for bc in bcs {
        let facets = || {
            mesh.boundary_elements()
                .zip(&mesh.boundary_markers)
                .filter(|(_, &m)| m == bc.marker)
                .map(|(f, _)| f)
        };
        match &bc.kind {
            BcKind::Fixed => {
                for f in facets() {
                    for &v in f {
                        for k in 0..D {
                            let mut d = [0.0; D];
                            d[k] = 1.0;
                            cons[v as usize].push(d, 0.0);
                        }
                    }
                }
            }
            BcKind::Roller => {
                for f in facets() {
                    let x: [[f64; D]; D] = std::array::from_fn(|i| mesh.nodes[f[i] as usize]);
                    let n = Space::<D>::facet_normal(&x);
                    for &v in f {
                        cons[v as usize].push(n, 0.0);
                    }
                }
            }
            BcKind::Displacement(comp) => {
                for f in facets() {
                    for &v in f {
                        let v = v as usize;
                        for (k, g) in comp.iter().enumerate() {
                            if let Some(g) = g {
                                let mut d = [0.0; D];
                                d[k] = 1.0;
                                cons[v].push(d, g(mesh.nodes[v]));
                            }
                        }
                    }
                }
            }
            BcKind::Traction(_) | BcKind::Pressure(_) => continue,
        }
        if !supported.contains(&bc.marker) {
            supported.push(bc.marker);
        }
    }
    let mut used = vec![false; n_nodes];
    for &v in &mesh.elements {
        used[v as usize] = true;
    }
    let mut dofs: Vec<NodeDofs<D>> = cons.iter().map(|c| c.reduce()).collect();
    let mut n_dofs = 0u32;
    for (v, d) in dofs.iter_mut().enumerate() {
        if !used[v] {
            // A node no element uses carries no stiffness: it keeps its prescribed part only.
            d.n_free = 0;
        }
        d.first = n_dofs;
        n_dofs += d.n_free as u32;
    }
    check_rigid_body(mesh, &dofs, &supported)?;
    Ok((dofs, n_dofs as usize))
}

/// The pieces of the mesh, connected through facets (two pieces that share only a vertex or
/// an edge form a hinge), each as its sorted nodes, in the order of their first element.
fn pieces<const D: usize>(mesh: &Mesh<D>) -> Vec<Vec<usize>> {
    let n_el = mesh.n_elements();
    let adj = NodeElements::new(mesh);
    let mut parent: Vec<u32> = (0..n_el as u32).collect();
    fn find(p: &mut [u32], mut x: u32) -> u32 {
        while p[x as usize] != x {
            p[x as usize] = p[p[x as usize] as usize];
            x = p[x as usize];
        }
        x
    }
    for (e, t) in mesh.elements().enumerate() {
        for o in 0..=D {
            // The facet opposite vertex o: every other vertex.
            let facet = || {
                t.iter()
                    .enumerate()
                    .filter(move |&(i, _)| i != o)
                    .map(|(_, &v)| v)
            };
            let Some(first) = facet().next() else {
                continue;
            };
            for &f in adj.of(first as usize) {
                let other = mesh.element(f as usize);
                if f as usize != e && facet().all(|v| other.contains(&v)) {
                    let (r, s) = (find(&mut parent, e as u32), find(&mut parent, f));
                    if r != s {
                        parent[r.max(s) as usize] = r.min(s);
                    }
                }
            }
        }
    }
    let mut pieces: std::collections::BTreeMap<u32, Vec<usize>> = Default::default();
    for (e, t) in mesh.elements().enumerate() {
        let r = find(&mut parent, e as u32);
        pieces
            .entry(r)
            .or_default()
            .extend(t.iter().map(|&v| v as usize));
    }
    pieces
        .into_values()
        .map(|mut members| {
            members.sort_unstable();
            members.dedup();
            members
        })
        .collect()
}

/// Checks that the held directions of every piece of the mesh stop its rigid-body motions
/// (3 in 2D, 6 in 3D), and names the free motion otherwise. Pieces are connected through
/// facets: two pieces that share only a vertex form a hinge, so each needs supports of its own.
pub fn check_rigid_body<const D: usize>(
    mesh: &Mesh<D>,
    dofs: &[NodeDofs<D>],
    supported_markers: &[i32],
) -> Result<(), Error>
where
    Space<D>: Dim<D>,
{
    let nodes = &mesh.nodes;
    let modes = Space::<D>::RIGID_MODES;
    for members in pieces(mesh) {
        let (mut lo, mut hi) = ([f64::INFINITY; D], [f64::NEG_INFINITY; D]);
        for &v in &members {
            for k in 0..D {
                lo[k] = lo[k].min(nodes[v][k]);
                hi[k] = hi[k].max(nodes[v][k]);
            }
        }
        let centre: [f64; D] = std::array::from_fn(|k| 0.5 * (lo[k] + hi[k]));
        let mut scale = hi[0] - lo[0];
        for k in 1..D {
            scale = scale.max(hi[k] - lo[k]);
        }
        let scale = scale.max(f64::MIN_POSITIVE);
        // Each held direction d at x removes the motion component d · (t + ω × x).
        let mut g = vec![0.0f64; modes * modes];
        let mut row = vec![0.0f64; modes];
        for &v in &members {
            let dv = &dofs[v];
            let x: [f64; D] = std::array::from_fn(|k| (nodes[v][k] - centre[k]) / scale);
            for d in Space::<D>::held_directions(&dv.dirs, dv.n_free) {
                Space::<D>::rigid_row(&d, &x, &mut row);
                for i in 0..modes {
                    for j in 0..modes {
                        g[i * modes + j] += row[i] * row[j];
                    }
                }
            }
        }
        let (vals, vecs) = jacobi(g, modes);
        let (imin, imax) = (0..modes).fold((0, 0), |(a, b), i| {
            (
                if vals[i] < vals[a] { i } else { a },
                if vals[i] > vals[b] { i } else { b },
            )
        });
        if vals[imin] <= 1e-9 * vals[imax].max(1e-300) {
            let mut m: Vec<f64> = (0..modes).map(|k| vecs[k * modes + imin]).collect();
            // The eigenvector's sign is arbitrary: fix it so that messages are reproducible.
            let big = (0..modes).fold(0, |b, i| {
                if m[i].abs() > m[b].abs() + 1e-12 {
                    i
                } else {
                    b
                }
            });
            if m[big] < 0.0 {
                m.iter_mut().for_each(|x| *x = -*x);
            }
            let motion = Space::<D>::describe_rigid_motion(&m, &centre, scale);
            let supports = if supported_markers.is_empty() {
                "no supports".to_string()
            } else {
                let list: Vec<String> = supported_markers.iter().map(|m| m.to_string()).collect();
                format!("the supports on markers {}", list.join(", "))
            };
            return Err(Error::input(format!(
                "rigid-body motion is free: {supports} leave {motion} unconstrained; add supports"
            )));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn roller_and_corner_reduction() {
        let mut c = NodeConstraints::default();
        c.push([1.0, 1.0], 0.0);
        let d = c.reduce();
        assert_eq!(d.n_free, 1);
        assert!((d.dirs[0][0] + d.dirs[0][1]).abs() < 1e-15);
        c.push([1.0, -1.0], 0.0);
        assert_eq!(c.reduce().n_free, 0);
        let mut p = NodeConstraints::default();
        p.push([1.0, 0.0], 0.5);
        p.push([0.0, 1.0], -0.25);
        let d = p.reduce();
        assert_eq!(d.n_free, 0);
        assert!((d.u0[0] - 0.5).abs() < 1e-15 && (d.u0[1] + 0.25).abs() < 1e-15);
    }

    #[test]
    fn one_held_point_leaves_rotation_free() {
        let mesh = Mesh {
            nodes: vec![[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]],
            elements: vec![0, 1, 2],
            ..Default::default()
        };
        let held = NodeDofs {
            u0: [0.0; 2],
            dirs: [[0.0; 2]; 2],
            n_free: 0,
            first: 0,
        };
        let free = NodeDofs {
            u0: [0.0; 2],
            dirs: [[1.0, 0.0], [0.0, 1.0]],
            n_free: 2,
            first: 0,
        };
        let err = check_rigid_body(&mesh, &[held, free, free], &[1]).unwrap_err();
        assert_eq!(
            err.to_string(),
            "rigid-body motion is free: the supports on markers 1 leave a rotation about (0.000000, 0.000000) \
             unconstrained; add supports"
        );
        // Two held points stop everything.
        check_rigid_body(&mesh, &[held, held, free], &[1]).unwrap();
    }

    #[test]
    fn three_d_pieces_need_three_held_points() {
        // Two tetrahedra sharing the face 1-2-3.
        let mesh = Mesh::<3> {
            nodes: vec![
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [0.0, 1.0, 0.0],
                [0.0, 0.0, 1.0],
                [1.0, 1.0, 1.0],
            ],
            elements: vec![0, 1, 2, 3, 1, 2, 4, 3],
            ..Default::default()
        };
        let free = NodeConstraints::<3>::default().reduce();
        assert_eq!(free.n_free, 3);
        let mut c = NodeConstraints::<3>::default();
        for d in [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]] {
            c.push(d, 0.0);
        }
        let held = c.reduce();
        assert_eq!(held.n_free, 0);
        let one = [held, free, free, free, free];
        let err = check_rigid_body(&mesh, &one, &[1]).unwrap_err().to_string();
        assert!(
            err.starts_with("rigid-body motion is free: the supports on markers 1 leave a rotation about the axis"),
            "{err}"
        );
        assert!(check_rigid_body(&mesh, &[free; 5], &[]).is_err());
        check_rigid_body(&mesh, &[held, held, held, free, free], &[1]).unwrap();
    }
}
