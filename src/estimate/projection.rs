//! The global L2 projection of eq. 10-11 with P = N: M σ̄* = ∫ Nᵀ σ_h, M the consistent scalar
//! mass matrix |e| (1 + δ_ab) / ((d + 1)(d + 2)) per element ((A/12)(1 + δ_ab) in 2D), solved
//! once for all the stress components.

// Small fixed-size matrix kernels read best with explicit indices.
#![allow(clippy::needless_range_loop)]

use crate::error::Error;
use crate::fem::element::Voigt;
use crate::fem::linsolve::{solve_spd, SpdError};
use crate::mesh::dim::{Dim, Space};
use crate::mesh::Mesh;
use faer::sparse::Triplet;

pub(super) fn recover<const D: usize>(
    mesh: &Mesh<D>,
    stress: &[Voigt<D>],
) -> Result<Vec<Voigt<D>>, Error>
where
    Space<D>: Dim<D>,
{
    let n = mesh.nodes.len();
    let nodes = Space::<D>::NODES_PER_ELEMENT;
    let voigt = Space::<D>::VOIGT;
    // Nodes no element uses would make M singular: number only the used ones.
    let mut index = vec![u32::MAX; n];
    let mut m = 0u32;
    for &v in &mesh.elements {
        if index[v as usize] == u32::MAX {
            index[v as usize] = m;
            m += 1;
        }
    }
    let m = m as usize;
    let mut triplets = Vec::with_capacity(nodes * (nodes + 1) / 2 * mesh.n_elements());
    let mut rhs = vec![0.0f64; voigt * m];
    for (e, t) in mesh.elements().enumerate() {
        let a = Space::<D>::measure(mesh, e);
        for i in 0..nodes {
            let r = index[t[i] as usize];
            for k in 0..voigt {
                rhs[k * m + r as usize] += a / nodes as f64 * stress[e][k];
            }
            for j in 0..nodes {
                let c = index[t[j] as usize];
                if r >= c {
                    let mass = if i == j {
                        a / Space::<D>::MASS_DIAGONAL
                    } else {
                        a / Space::<D>::MASS_OFF_DIAGONAL
                    };
                    triplets.push(Triplet::new(r, c, mass));
                }
            }
        }
    }
    solve_spd(m, &triplets, &mut rhs, voigt).map_err(|source| {
        let message = match source {
            SpdError::NonPositivePivot { index } => {
                format!("L2 projection: mass matrix not positive at pivot {index}")
            }
            _ => format!("L2 projection: {source}"),
        };
        Error::LinearSolve {
            message,
            input: false,
            source,
        }
    })?;
    Ok((0..n)
        .map(|v| {
            let mut s = Voigt::<D>::default();
            if index[v] != u32::MAX {
                for k in 0..voigt {
                    s[k] = rhs[k * m + index[v] as usize];
                }
            }
            s
        })
        .collect())
}
