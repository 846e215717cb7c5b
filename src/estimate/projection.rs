//! The global L2 projection of eq. 10-11 with P = N: M σ̄* = ∫ Nᵀ σ_h, M the consistent scalar
//! mass matrix (A/12)(1 + δ_ab) per element, solved once for the three stress components.

// Small fixed-size matrix kernels read best with explicit indices.
#![allow(clippy::needless_range_loop)]

use crate::error::Error;
use crate::fem::linsolve::{solve_spd, SpdError};
use crate::mesh::Mesh;
use faer::sparse::Triplet;

pub(super) fn recover(mesh: &Mesh<2>, stress: &[[f64; 3]]) -> Result<Vec<[f64; 3]>, Error> {
    let n = mesh.nodes.len();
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
    let mut triplets = Vec::with_capacity(6 * mesh.n_elements());
    let mut rhs = vec![0.0f64; 3 * m];
    for (e, t) in mesh.elements().enumerate() {
        let a = mesh.signed_area(e);
        for i in 0..3 {
            let r = index[t[i] as usize];
            for k in 0..3 {
                rhs[k * m + r as usize] += a / 3.0 * stress[e][k];
            }
            for j in 0..3 {
                let c = index[t[j] as usize];
                if r >= c {
                    triplets.push(Triplet::new(r, c, if i == j { a / 6.0 } else { a / 12.0 }));
                }
            }
        }
    }
    solve_spd(m, &triplets, &mut rhs, 3).map_err(|e| match e {
        SpdError::NonPositivePivot(i) => Error::internal(format!(
            "L2 projection: mass matrix not positive at pivot {i}"
        )),
        SpdError::Other(s) => Error::internal(format!("L2 projection: {s}")),
    })?;
    Ok((0..n)
        .map(|v| match index[v] {
            u32::MAX => [0.0; 3],
            r => [
                rhs[r as usize],
                rhs[m + r as usize],
                rhs[2 * m + r as usize],
            ],
        })
        .collect())
}
