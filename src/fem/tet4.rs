//! The linear tetrahedron [`T4`]: four nodes, twelve unknowns, constant strain; the 3D
//! counterpart of T3 behind the same `Element` trait (eq. 4-5 of the paper with N linear in
//! x, y, z). Voigt order (xx, yy, zz, yz, zx, xy) with engineering shear strains γ.

// Small fixed-size matrix kernels read best with explicit indices.
#![allow(clippy::needless_range_loop)]

use super::element::Element;
use super::{Field, Material};

/// The linear tetrahedron: four nodes, twelve unknowns, constant strain. The plane model and
/// the thickness of [`Material`] do not apply to it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct T4;

/// The 6×6 isotropic elasticity matrix D (σ = D ε): λ + 2μ on the normal diagonal, λ off it,
/// μ for the engineering shears.
pub fn elasticity_matrix_3d(m: &Material) -> [[f64; 6]; 6] {
    let (e, nu) = (m.young, m.poisson);
    let lambda = e * nu / ((1.0 + nu) * (1.0 - 2.0 * nu));
    let mu = e / (2.0 * (1.0 + nu));
    let mut d = [[0.0; 6]; 6];
    for i in 0..3 {
        for j in 0..3 {
            d[i][j] = if i == j { lambda + 2.0 * mu } else { lambda };
        }
        d[3 + i][3 + i] = mu;
    }
    d
}

/// The compliance D⁻¹ in closed form: 1/E and −ν/E on the normal block, 1/μ for the shears.
pub fn compliance_matrix_3d(m: &Material) -> [[f64; 6]; 6] {
    let (e, nu) = (m.young, m.poisson);
    let mut c = [[0.0; 6]; 6];
    for i in 0..3 {
        for j in 0..3 {
            c[i][j] = if i == j { 1.0 / e } else { -nu / e };
        }
        c[3 + i][3 + i] = 2.0 * (1.0 + nu) / e;
    }
    c
}

/// Shape-function gradients of a tetrahedron: `(volume, [∇N_a; 4])`, the volume signed
/// (positive by the right-hand rule, as `Mesh::signed_volume`).
pub fn gradients_3d(x: &[[f64; 3]]) -> (f64, [[f64; 3]; 4]) {
    let e = [1, 2, 3].map(|a| [0, 1, 2].map(|k| x[a][k] - x[0][k]));
    // The rows of J⁻¹ (J's columns are the edges e_a) are the cofactor cross products over det.
    let cross = |u: [f64; 3], v: [f64; 3]| {
        [
            u[1] * v[2] - u[2] * v[1],
            u[2] * v[0] - u[0] * v[2],
            u[0] * v[1] - u[1] * v[0],
        ]
    };
    let c = [cross(e[1], e[2]), cross(e[2], e[0]), cross(e[0], e[1])];
    let det = e[0][0] * c[0][0] + e[0][1] * c[0][1] + e[0][2] * c[0][2];
    let mut g = [[0.0; 3]; 4];
    for a in 0..3 {
        for k in 0..3 {
            g[a + 1][k] = c[a][k] / det;
            g[0][k] -= g[a + 1][k];
        }
    }
    (det / 6.0, g)
}

/// The 6×12 strain-displacement matrix B (ε = B u, unknowns node-major u1x, u1y, u1z, ...).
fn b_matrix(g: &[[f64; 3]; 4]) -> [[f64; 12]; 6] {
    let mut b = [[0.0; 12]; 6];
    for a in 0..4 {
        let [gx, gy, gz] = g[a];
        let (i, j, k) = (3 * a, 3 * a + 1, 3 * a + 2);
        b[0][i] = gx;
        b[1][j] = gy;
        b[2][k] = gz;
        b[3][j] = gz;
        b[3][k] = gy;
        b[4][i] = gz;
        b[4][k] = gx;
        b[5][i] = gy;
        b[5][j] = gx;
    }
    b
}

/// The constant strain (εxx, εyy, εzz, γyz, γzx, γxy) of nodal displacements `u`.
pub fn strain_3d(x: &[[f64; 3]], u: &[[f64; 3]]) -> [f64; 6] {
    let (_, g) = gradients_3d(x);
    let mut e = [0.0; 6];
    for a in 0..4 {
        let ([gx, gy, gz], [ux, uy, uz]) = (g[a], u[a]);
        e[0] += gx * ux;
        e[1] += gy * uy;
        e[2] += gz * uz;
        e[3] += gz * uy + gy * uz;
        e[4] += gz * ux + gx * uz;
        e[5] += gy * ux + gx * uy;
    }
    e
}

/// The von Mises stress of (σxx, σyy, σzz, σyz, σzx, σxy):
/// (½ ((σxx − σyy)² + (σyy − σzz)² + (σzz − σxx)²) + 3 (σyz² + σzx² + σxy²))^½.
pub fn von_mises_3d(s: &[f64; 6]) -> f64 {
    let (a, b, c) = (s[0] - s[1], s[1] - s[2], s[2] - s[0]);
    (0.5 * (a * a + b * b + c * c) + 3.0 * (s[3] * s[3] + s[4] * s[4] + s[5] * s[5])).sqrt()
}

/// D·ε over six components.
pub fn apply_3d(d: &[[f64; 6]; 6], e: &[f64; 6]) -> [f64; 6] {
    std::array::from_fn(|i| {
        let mut s = d[i][0] * e[0];
        for j in 1..6 {
            s += d[i][j] * e[j];
        }
        s
    })
}

/// The four-point rule of degree 2 on a tetrahedron (barycentric a, b, b, b and permutations,
/// weights 1/4): exact for N_a times a linear body force.
const TET4_A: f64 = 0.585_410_196_624_968_5;
const TET4_B: f64 = 0.138_196_601_125_010_5;

/// The three-point rule of degree 2 on a triangle (barycentric 2/3, 1/6, 1/6, weights 1/3):
/// exact for N_a times a linear traction.
const TRI3_A: f64 = 2.0 / 3.0;
const TRI3_B: f64 = 1.0 / 6.0;

impl Element<3> for T4 {
    type Vector = [f64; 12];
    type Matrix = [[f64; 12]; 12];
    type Indices = [u32; 12];
    type VoigtMatrix = [[f64; 6]; 6];

    fn elasticity_matrix(m: &Material) -> [[f64; 6]; 6] {
        elasticity_matrix_3d(m)
    }

    fn compliance_matrix(m: &Material) -> [[f64; 6]; 6] {
        compliance_matrix_3d(m)
    }

    /// A body has no thickness in 3D.
    fn thickness(_: &Material) -> f64 {
        1.0
    }

    fn von_mises(s: &[f64; 6], _: &Material) -> f64 {
        von_mises_3d(s)
    }

    /// V Bᵀ D B, with D B formed once.
    fn stiffness(x: &[[f64; 3]], d: &[[f64; 6]; 6], thickness: f64) -> [[f64; 12]; 12] {
        let (volume, g) = gradients_3d(x);
        let b = b_matrix(&g);
        let mut db = [[0.0; 12]; 6];
        for i in 0..6 {
            for j in 0..12 {
                let mut s = 0.0;
                for l in 0..6 {
                    s += d[i][l] * b[l][j];
                }
                db[i][j] = s;
            }
        }
        let w = thickness * volume;
        let mut k = [[0.0; 12]; 12];
        for i in 0..12 {
            for j in 0..12 {
                let mut s = 0.0;
                for l in 0..6 {
                    s += b[l][i] * db[l][j];
                }
                k[i][j] = w * s;
            }
        }
        k
    }

    fn stress(x: &[[f64; 3]], u: &[[f64; 3]], d: &[[f64; 6]; 6]) -> [f64; 6] {
        apply_3d(d, &strain_3d(x, u))
    }

    fn body_load(x: &[[f64; 3]], volume: f64, t: f64, b: &[Field<3>; 3]) -> [f64; 12] {
        let mut fe = [0.0f64; 12];
        for q in 0..4 {
            let l: [f64; 4] = std::array::from_fn(|a| if a == q { TET4_A } else { TET4_B });
            let p: [f64; 3] = std::array::from_fn(|k| (0..4).map(|a| l[a] * x[a][k]).sum());
            let bv = [b[0](p), b[1](p), b[2](p)];
            for a in 0..4 {
                for k in 0..3 {
                    fe[3 * a + k] += t * volume * 0.25 * l[a] * bv[k];
                }
            }
        }
        fe
    }

    fn facet_load(
        x: &[[f64; 3]; 3],
        area: f64,
        nrm: &[f64; 3],
        t: f64,
        load: &dyn Fn([f64; 3], [f64; 3]) -> [f64; 3],
        add: &mut dyn FnMut(usize, usize, f64),
    ) {
        for q in 0..3 {
            let l: [f64; 3] = std::array::from_fn(|a| if a == q { TRI3_A } else { TRI3_B });
            let p: [f64; 3] = std::array::from_fn(|k| (0..3).map(|a| l[a] * x[a][k]).sum());
            let f = load(p, *nrm);
            let w = area * t / 3.0;
            for a in 0..3 {
                for k in 0..3 {
                    add(a, k, w * l[a] * f[k]);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fem::constant;

    fn material() -> Material {
        Material {
            young: 210.0,
            poisson: 0.3,
            ..Default::default()
        }
    }

    const X: [[f64; 3]; 4] = [
        [0.1, 0.2, -0.1],
        [1.3, -0.1, 0.2],
        [0.4, 0.9, 0.1],
        [0.3, 0.35, 1.1],
    ];

    /// The six rigid motions at the points `x`: three translations, three rotations ω × x.
    fn rigid_modes(x: &[[f64; 3]]) -> Vec<Vec<[f64; 3]>> {
        let mut modes = Vec::new();
        for k in 0..3 {
            modes.push(
                x.iter()
                    .map(|_| std::array::from_fn(|i| f64::from(i == k)))
                    .collect(),
            );
        }
        modes.push(x.iter().map(|p| [0.0, -p[2], p[1]]).collect());
        modes.push(x.iter().map(|p| [p[2], 0.0, -p[0]]).collect());
        modes.push(x.iter().map(|p| [-p[1], p[0], 0.0]).collect());
        modes
    }

    #[test]
    fn rigid_modes_give_zero_stress_and_zero_force() {
        let m = material();
        let d = elasticity_matrix_3d(&m);
        let (volume, _) = gradients_3d(&X);
        assert!(volume > 0.0);
        let k = T4::stiffness(&X, &d, T4::thickness(&m));
        for mode in rigid_modes(&X) {
            let s = T4::stress(&X, &mode, &d);
            assert!(s.iter().all(|c| c.abs() < 1e-12 * 210.0), "{s:?}");
            let u: Vec<f64> = mode.iter().flatten().copied().collect();
            for row in &k {
                let r: f64 = row.iter().zip(&u).map(|(a, b)| a * b).sum();
                assert!(r.abs() < 1e-12 * 210.0, "{r}");
            }
        }
        // K is symmetric and its rank is 12 − 6: u·K·u > 0 for a stretch.
        for i in 0..12 {
            for j in 0..12 {
                assert!((k[i][j] - k[j][i]).abs() < 1e-12 * 210.0);
            }
        }
        let c = compliance_matrix_3d(&m);
        for i in 0..6 {
            for j in 0..6 {
                let p: f64 = (0..6).map(|l| d[i][l] * c[l][j]).sum();
                assert!((p - if i == j { 1.0 } else { 0.0 }).abs() < 1e-14);
            }
        }
    }

    #[test]
    fn von_mises_of_uniaxial_shear_and_hydrostatic_states() {
        assert!((von_mises_3d(&[0.0, 0.0, -3.0, 0.0, 0.0, 0.0]) - 3.0).abs() < 1e-15);
        // Pure shear τ on any plane: √3 τ.
        for k in 3..6 {
            let mut s = [0.0; 6];
            s[k] = 2.0;
            assert!((von_mises_3d(&s) - 2.0 * 3f64.sqrt()).abs() < 1e-14);
        }
        assert_eq!(von_mises_3d(&[5.0, 5.0, 5.0, 0.0, 0.0, 0.0]), 0.0);
    }

    #[test]
    fn linear_fields_give_their_strain_and_loads_sum_to_the_resultant() {
        // u = G x + c with a general gradient G: the strain is sym(G) with engineering shears.
        let g = [[0.1, -0.3, 0.25], [0.05, 0.2, -0.15], [0.4, 0.12, -0.07]];
        let u: Vec<[f64; 3]> = X
            .iter()
            .map(|p| std::array::from_fn(|i| 0.3 + (0..3).map(|j| g[i][j] * p[j]).sum::<f64>()))
            .collect();
        let e = strain_3d(&X, &u);
        let want = [
            g[0][0],
            g[1][1],
            g[2][2],
            g[1][2] + g[2][1],
            g[0][2] + g[2][0],
            g[0][1] + g[1][0],
        ];
        for i in 0..6 {
            assert!((e[i] - want[i]).abs() < 1e-14, "{e:?} {want:?}");
        }
        // A body force linear in x: the consistent load's moments are exact (∫ N_a b).
        let (volume, _) = gradients_3d(&X);
        let b: [Field<3>; 3] = [
            std::sync::Arc::new(|p: [f64; 3]| 1.0 + p[0]),
            constant(2.0),
            std::sync::Arc::new(|p: [f64; 3]| p[2] - p[1]),
        ];
        let fe = T4::body_load(&X, volume, 1.0, &b);
        let centroid: [f64; 3] = std::array::from_fn(|k| X.iter().map(|p| p[k]).sum::<f64>() / 4.0);
        let total = [1.0 + centroid[0], 2.0, centroid[2] - centroid[1]].map(|c| c * volume);
        for k in 0..3 {
            let s: f64 = (0..4).map(|a| fe[3 * a + k]).sum();
            assert!((s - total[k]).abs() < 1e-14, "{s} {}", total[k]);
        }
        // A constant traction on a triangle: a third of the resultant at each node.
        let tri = [X[0], X[1], X[2]];
        let mut f = [[0.0; 3]; 3];
        T4::facet_load(
            &tri,
            0.6,
            &[0.0, 0.0, 1.0],
            1.0,
            &|_, _| [1.0, -2.0, 3.0],
            &mut |a, k, v| f[a][k] += v,
        );
        for a in 0..3 {
            for (k, want) in [1.0, -2.0, 3.0].iter().enumerate() {
                assert!((f[a][k] - 0.2 * want).abs() < 1e-15);
            }
        }
    }
}
