//! Assembly of K q = f on the free unknowns: element stiffnesses and body loads in parallel, the
//! prescribed displacements moved to the right-hand side (f − K u0), each node's change of
//! unknowns applied, and the lower triangle gathered in element order.

use super::constraints::NodeDofs;
use super::element::Element;
use super::Problem;
use crate::mesh::dim::{dot, Dim, Space};
use crate::mesh::Mesh;
use faer::sparse::Triplet;
use rayon::prelude::*;

/// One element's reduced stiffness and load on its free unknowns.
struct ElementContribution<const D: usize, E: Element<D>>
where
    Space<D>: Dim<D>,
{
    m: usize,
    dof: E::Indices,
    k: E::Matrix,
    f: E::Vector,
}

/// The stiffness (lower-triangle triplets) and right-hand side over the `n` free unknowns.
/// Element matrices are made in parallel, one slot per element, and gathered in element order
/// so that the thread count never changes a bit of the result.
pub(super) fn assemble<const D: usize, E: Element<D>>(
    mesh: &Mesh<D>,
    problem: &Problem<D>,
    d: &E::VoigtMatrix,
    dofs: &[NodeDofs<D>],
    force: &[[f64; D]],
    n: usize,
) -> (Vec<Triplet<u32, u32, f64>>, Vec<f64>)
where
    Space<D>: Dim<D>,
{
    let t = E::thickness(&problem.material);
    let body = problem.body_force.as_ref();
    let contributions: Vec<ElementContribution<D, E>> = (0..mesh.n_elements())
        .into_par_iter()
        .map(|e| element_contribution::<D, E>(mesh, e, d, t, body, dofs))
        .collect();
    let mut triplets = Vec::with_capacity(contributions.iter().map(|c| c.m * (c.m + 1) / 2).sum());
    let mut rhs = vec![0.0f64; n];
    for (v, dv) in dofs.iter().enumerate() {
        for k in 0..dv.n_free as usize {
            rhs[dv.first as usize + k] += dot(&dv.dirs[k], &force[v]);
        }
    }
    for c in &contributions {
        let (dof, k, f) = (c.dof.as_ref(), c.k.as_ref(), c.f.as_ref());
        for i in 0..c.m {
            rhs[dof[i] as usize] += f[i];
            for j in 0..c.m {
                if dof[i] >= dof[j] {
                    triplets.push(Triplet::new(dof[i], dof[j], k[i][j]));
                }
            }
        }
    }
    (triplets, rhs)
}

fn element_contribution<const D: usize, E: Element<D>>(
    mesh: &Mesh<D>,
    e: usize,
    d: &E::VoigtMatrix,
    t: f64,
    body: Option<&[super::Field<D>; D]>,
    dofs: &[NodeDofs<D>],
) -> ElementContribution<D, E>
where
    Space<D>: Dim<D>,
{
    let el = mesh.element(e);
    let x = Space::<D>::element_points(&mesh.nodes, el);
    let x = x.as_ref();
    let ke = E::stiffness(x, d, t);
    let ke = ke.as_ref();
    let mut fe = match body {
        Some(b) => E::body_load(x, Space::<D>::measure(mesh, e), t, b),
        None => E::Vector::default(),
    };
    let n = fe.as_ref().len();
    // The prescribed part moves to the right-hand side: f − K u0.
    let mut u0 = E::Vector::default();
    for (a, &v) in el.iter().enumerate() {
        for k in 0..D {
            u0[D * a + k] = dofs[v as usize].u0[k];
        }
    }
    for i in 0..n {
        fe[i] -= (0..n).map(|j| ke[i][j] * u0[j]).sum::<f64>();
    }
    // Columns of the local change of unknowns T (n × m): free directions of each node.
    let (mut col_node, mut col_dir) = (E::Indices::default(), E::Indices::default());
    let mut out = ElementContribution::<D, E> {
        m: 0,
        dof: E::Indices::default(),
        k: E::Matrix::default(),
        f: E::Vector::default(),
    };
    let mut m = 0;
    for (a, &v) in el.iter().enumerate() {
        let dv = &dofs[v as usize];
        for k in 0..dv.n_free as usize {
            col_node.as_mut()[m] = a as u32;
            col_dir.as_mut()[m] = k as u32;
            out.dof.as_mut()[m] = dv.first + k as u32;
            m += 1;
        }
    }
    let dir = |p: usize| {
        let (a, k) = (col_node.as_ref()[p] as usize, col_dir.as_ref()[p] as usize);
        (a, &dofs[el[a] as usize].dirs[k])
    };
    out.m = m;
    for p in 0..m {
        let (a, va) = dir(p);
        let fa: [f64; D] = std::array::from_fn(|i| fe[D * a + i]);
        out.f[p] = dot(va, &fa);
        for q in 0..m {
            let (b, vb) = dir(q);
            let mut s = 0.0;
            for i in 0..D {
                for j in 0..D {
                    s += va[i] * ke[D * a + i][D * b + j] * vb[j];
                }
            }
            out.k.as_mut()[p][q] = s;
        }
    }
    out
}

/// The nodal displacements u = u0 + Σ q_k v_k from the solved unknowns `q`.
pub(super) fn displacements<const D: usize>(dofs: &[NodeDofs<D>], q: &[f64]) -> Vec<[f64; D]> {
    dofs.iter()
        .map(|dv| {
            let mut u = dv.u0;
            for k in 0..dv.n_free as usize {
                let qk = q[dv.first as usize + k];
                for i in 0..D {
                    u[i] += qk * dv.dirs[k][i];
                }
            }
            u
        })
        .collect()
}
