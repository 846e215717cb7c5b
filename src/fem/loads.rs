//! The right-hand side's boundary part: tractions and pressures on the boundary facets as
//! nodal forces in global axes (the ∫ Nᵀ t̄ of eq. 5), each facet's outward normal taken from
//! the element behind it.

use super::element::Element;
use super::{BcKind, Problem};
use crate::mesh::dim::{dot, Dim, Space};
use crate::mesh::topology;
use crate::mesh::Mesh;

/// A load on a boundary facet as a function of the point and the outward normal.
type FacetLoad<const D: usize> = Box<dyn Fn([f64; D], [f64; D]) -> [f64; D]>;

/// The nodal forces of the traction and pressure conditions of `problem`.
pub(super) fn nodal_forces<const D: usize, E: Element<D>>(
    mesh: &Mesh<D>,
    problem: &Problem<D>,
) -> Vec<[f64; D]>
where
    Space<D>: Dim<D>,
{
    let mut force = vec![[0.0f64; D]; mesh.nodes.len()];
    let t = E::thickness(&problem.material);
    let mut opposite = None;
    for bc in &problem.bcs {
        let load: FacetLoad<D> = match &bc.kind {
            BcKind::Traction(tr) => {
                let tr = tr.clone();
                Box::new(move |x, _| std::array::from_fn(|k| tr[k](x)))
            }
            BcKind::Pressure(p) => {
                let p = p.clone();
                Box::new(move |x, nrm| {
                    let pv = p(x);
                    nrm.map(|n| -pv * n)
                })
            }
            _ => continue,
        };
        let opp = opposite.get_or_insert_with(|| topology::boundary_opposite_vertices(mesh));
        for (b, (f, &m)) in mesh
            .boundary_elements()
            .zip(&mesh.boundary_markers)
            .enumerate()
        {
            if m != bc.marker {
                continue;
            }
            let x: [[f64; D]; D] = std::array::from_fn(|i| mesh.nodes[f[i] as usize]);
            let measure = Space::<D>::facet_measure(&x);
            let mut nrm = Space::<D>::facet_normal(&x).map(|c| c / measure);
            if let Some(o) = opp[b] {
                let w = mesh.nodes[o as usize];
                let towards: [f64; D] = std::array::from_fn(|k| w[k] - x[0][k]);
                if dot(&towards, &nrm) > 0.0 {
                    nrm = nrm.map(|c| -c);
                }
            }
            E::facet_load(&x, measure, &nrm, t, &load, &mut |i, k, value| {
                force[f[i] as usize][k] += value
            });
        }
    }
    force
}
