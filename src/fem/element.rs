//! The element formulas behind the solver: the [`Element`] trait (what the solver and the
//! estimator ask of an element) and its linear triangle [`T3`]: constitutive matrix D,
//! strain-displacement matrix B, element stiffness t·A·BᵀDB and the constant element stress
//! σ = D B u (eq. 4-5 of the paper). Stress and strain are in Voigt order (xx, yy, xy) with
//! engineering shear strain γxy.

// Small fixed-size matrix kernels read best with explicit indices.
#![allow(clippy::needless_range_loop)]

use super::{Field, Material, PlaneModel};
use crate::mesh::dim::{Array, Dim, Space};

/// The linear element of dimension `D`: T3 for `D = 2`, T4 (`fem::tet4`) for `D = 3`.
pub trait HasElement<const D: usize>: Dim<D>
where
    Space<D>: Dim<D>,
{
    /// The element.
    type Element: Element<D>;
}

impl HasElement<2> for Space<2> {
    type Element = T3;
}

impl HasElement<3> for Space<3> {
    type Element = super::tet4::T4;
}

/// The Voigt stress of dimension `D`.
pub type Voigt<const D: usize> = <Space<D> as Dim<D>>::Voigt;

/// What the solver and the estimator need of an element: its unknowns' arrays, the material's
/// matrices in its Voigt order, the stiffness, the stress of given nodal displacements, and the
/// consistent loads of a body force and of a boundary facet's traction. Node coordinates come
/// as slices of the element's `D + 1` (facet: `D`) points, in the mesh's order.
pub trait Element<const D: usize>: Send + Sync + 'static
where
    Space<D>: Dim<D>,
{
    /// A vector over the element's unknowns (node-major: u1x, u1y, u2x, ...): `[f64; D (D + 1)]`.
    type Vector: Array;
    /// The element stiffness, `[[f64; D (D + 1)]; D (D + 1)]`.
    type Matrix: Copy + Default + Send + Sync + AsRef<[Self::Vector]> + AsMut<[Self::Vector]>;
    /// Indices over the element's unknowns, `[u32; D (D + 1)]`.
    type Indices: Copy + Default + Send + Sync + AsRef<[u32]> + AsMut<[u32]>;
    /// A matrix over Voigt components (D and its inverse).
    type VoigtMatrix: Copy + Send + Sync + AsRef<[Voigt<D>]>;

    /// The elasticity matrix D (σ = D ε).
    fn elasticity_matrix(m: &Material) -> Self::VoigtMatrix;
    /// The compliance D⁻¹ (ε = D⁻¹ σ), for energy norms written in stresses (eq. 8-9).
    fn compliance_matrix(m: &Material) -> Self::VoigtMatrix;
    /// The thickness that stiffness, loads and energies scale with (1 in 3D).
    fn thickness(m: &Material) -> f64 {
        m.thickness
    }
    /// The von Mises stress of an element stress (in 2D with the plane model's σzz).
    fn von_mises(s: &Voigt<D>, m: &Material) -> f64;
    /// The element stiffness of the element with nodes `x`, thickness included.
    fn stiffness(x: &[[f64; D]], d: &Self::VoigtMatrix, thickness: f64) -> Self::Matrix;
    /// The (constant) stress D B u of nodal displacements `u`.
    fn stress(x: &[[f64; D]], u: &[[f64; D]], d: &Self::VoigtMatrix) -> Voigt<D>;
    /// The consistent load of the body force `body` on the element of measure `measure`.
    fn body_load(
        x: &[[f64; D]],
        measure: f64,
        thickness: f64,
        body: &[Field<D>; D],
    ) -> Self::Vector;
    /// The consistent load of the boundary facet `x` (measure `measure`, outward unit normal
    /// `normal`) under `load(point, normal)`, handed out as `add(facet node, component, value)`
    /// one quadrature point at a time (the order the nodal forces are summed in).
    fn facet_load(
        x: &[[f64; D]; D],
        measure: f64,
        normal: &[f64; D],
        thickness: f64,
        load: &dyn Fn([f64; D], [f64; D]) -> [f64; D],
        add: &mut dyn FnMut(usize, usize, f64),
    );
}

/// sᵀ C s for a symmetric C over Voigt components (an energy density, up to the factor 1/2).
pub fn voigt_quadratic_form<const D: usize, M: AsRef<[Voigt<D>]>>(c: &M, s: &Voigt<D>) -> f64
where
    Space<D>: Dim<D>,
{
    let c = c.as_ref();
    let n = <Space<D> as Dim<D>>::VOIGT;
    let mut q = 0.0;
    for i in 0..n {
        for j in 0..n {
            q += s[i] * c[i][j] * s[j];
        }
    }
    q
}

/// The linear triangle: three nodes, six unknowns, constant strain.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct T3;

impl Element<2> for T3 {
    type Vector = [f64; 6];
    type Matrix = [[f64; 6]; 6];
    type Indices = [u32; 6];
    type VoigtMatrix = [[f64; 3]; 3];

    fn elasticity_matrix(m: &Material) -> [[f64; 3]; 3] {
        elasticity_matrix(m)
    }

    fn compliance_matrix(m: &Material) -> [[f64; 3]; 3] {
        compliance_matrix(m)
    }

    fn von_mises(s: &[f64; 3], m: &Material) -> f64 {
        super::von_mises(*s, m)
    }

    fn stiffness(x: &[[f64; 2]], d: &[[f64; 3]; 3], thickness: f64) -> [[f64; 6]; 6] {
        stiffness(&[x[0], x[1], x[2]], d, thickness)
    }

    fn stress(x: &[[f64; 2]], u: &[[f64; 2]], d: &[[f64; 3]; 3]) -> [f64; 3] {
        apply(d, &strain(&[x[0], x[1], x[2]], &[u[0], u[1], u[2]]))
    }

    /// The edge-midpoint rule (exact for quadratic integrands).
    fn body_load(x: &[[f64; 2]], area: f64, t: f64, b: &[Field<2>; 2]) -> [f64; 6] {
        let mut fe = [0.0f64; 6];
        for (i, j) in [(0, 1), (1, 2), (2, 0)] {
            let xm = [0.5 * (x[i][0] + x[j][0]), 0.5 * (x[i][1] + x[j][1])];
            let bv = [b[0](xm), b[1](xm)];
            for k in 0..2 {
                let w = t * area / 3.0 * 0.5 * bv[k];
                fe[2 * i + k] += w;
                fe[2 * j + k] += w;
            }
        }
        fe
    }

    /// The two-point Gauss rule: exact for loads linear along the edge.
    fn facet_load(
        x: &[[f64; 2]; 2],
        len: f64,
        nrm: &[f64; 2],
        t: f64,
        load: &dyn Fn([f64; 2], [f64; 2]) -> [f64; 2],
        add: &mut dyn FnMut(usize, usize, f64),
    ) {
        let (p, q) = (x[0], x[1]);
        let g = 0.5 / 3f64.sqrt();
        for s in [0.5 - g, 0.5 + g] {
            let x = [p[0] + s * (q[0] - p[0]), p[1] + s * (q[1] - p[1])];
            let f = load(x, *nrm);
            let w = 0.5 * len * t;
            for k in 0..2 {
                add(0, k, w * (1.0 - s) * f[k]);
                add(1, k, w * s * f[k]);
            }
        }
    }
}

/// The 3×3 elasticity matrix D of the material (σ = D ε, ε = (εxx, εyy, γxy)).
pub fn elasticity_matrix(m: &Material) -> [[f64; 3]; 3] {
    let (e, nu) = (m.young, m.poisson);
    match m.model {
        PlaneModel::PlaneStress => {
            let c = e / (1.0 - nu * nu);
            [
                [c, c * nu, 0.0],
                [c * nu, c, 0.0],
                [0.0, 0.0, c * 0.5 * (1.0 - nu)],
            ]
        }
        PlaneModel::PlaneStrain => {
            let c = e / ((1.0 + nu) * (1.0 - 2.0 * nu));
            [
                [c * (1.0 - nu), c * nu, 0.0],
                [c * nu, c * (1.0 - nu), 0.0],
                [0.0, 0.0, c * 0.5 * (1.0 - 2.0 * nu)],
            ]
        }
    }
}

/// The compliance D⁻¹ (ε = D⁻¹ σ), used for energy norms written in stresses (eq. 8-9).
pub fn compliance_matrix(m: &Material) -> [[f64; 3]; 3] {
    let d = elasticity_matrix(m);
    // D has the block form [[a, b, 0], [b, a, 0], [0, 0, g]], so its inverse is explicit.
    let (a, b, g) = (d[0][0], d[0][1], d[2][2]);
    let det = a * a - b * b;
    [
        [a / det, -b / det, 0.0],
        [-b / det, a / det, 0.0],
        [0.0, 0.0, 1.0 / g],
    ]
}

/// Shape-function gradients of a triangle: `(area, [dN/dx; 3], [dN/dy; 3])`.
/// The area is signed (positive when counter-clockwise).
pub fn gradients(x: &[[f64; 2]; 3]) -> (f64, [f64; 3], [f64; 3]) {
    let two_a =
        (x[1][0] - x[0][0]) * (x[2][1] - x[0][1]) - (x[2][0] - x[0][0]) * (x[1][1] - x[0][1]);
    let mut bx = [0.0; 3];
    let mut by = [0.0; 3];
    for i in 0..3 {
        let (j, k) = ((i + 1) % 3, (i + 2) % 3);
        bx[i] = (x[j][1] - x[k][1]) / two_a;
        by[i] = (x[k][0] - x[j][0]) / two_a;
    }
    (0.5 * two_a, bx, by)
}

/// The element stiffness matrix (6×6, dofs ordered u1x, u1y, u2x, ...) with thickness included.
pub fn stiffness(x: &[[f64; 2]; 3], d: &[[f64; 3]; 3], thickness: f64) -> [[f64; 6]; 6] {
    let (area, bx, by) = gradients(x);
    // Columns of B for node a: (bx, 0, by) for ux and (0, by, bx) for uy; DB is formed once.
    let mut b = [[0.0; 6]; 3];
    for a in 0..3 {
        b[0][2 * a] = bx[a];
        b[1][2 * a + 1] = by[a];
        b[2][2 * a] = by[a];
        b[2][2 * a + 1] = bx[a];
    }
    let mut db = [[0.0; 6]; 3];
    for i in 0..3 {
        for j in 0..6 {
            db[i][j] = d[i][0] * b[0][j] + d[i][1] * b[1][j] + d[i][2] * b[2][j];
        }
    }
    let w = thickness * area;
    let mut k = [[0.0; 6]; 6];
    for i in 0..6 {
        for j in 0..6 {
            k[i][j] = w * (b[0][i] * db[0][j] + b[1][i] * db[1][j] + b[2][i] * db[2][j]);
        }
    }
    k
}

/// The constant strain (εxx, εyy, γxy) of a triangle with nodal displacements `u`.
pub fn strain(x: &[[f64; 2]; 3], u: &[[f64; 2]; 3]) -> [f64; 3] {
    let (_, bx, by) = gradients(x);
    let mut e = [0.0; 3];
    for a in 0..3 {
        e[0] += bx[a] * u[a][0];
        e[1] += by[a] * u[a][1];
        e[2] += by[a] * u[a][0] + bx[a] * u[a][1];
    }
    e
}

/// D·ε.
pub fn apply(d: &[[f64; 3]; 3], e: &[f64; 3]) -> [f64; 3] {
    [
        d[0][0] * e[0] + d[0][1] * e[1] + d[0][2] * e[2],
        d[1][0] * e[0] + d[1][1] * e[1] + d[1][2] * e[2],
        d[2][0] * e[0] + d[2][1] * e[1] + d[2][2] * e[2],
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stiffness_annihilates_rigid_motions() {
        let m = Material {
            young: 210.0,
            poisson: 0.3,
            model: PlaneModel::PlaneStrain,
            thickness: 2.0,
        };
        let x = [[0.1, 0.2], [1.3, -0.1], [0.4, 0.9]];
        let k = stiffness(&x, &elasticity_matrix(&m), m.thickness);
        for mode in [[1.0, 0.0], [0.0, 1.0]]
            .iter()
            .map(|t| x.map(|_| *t))
            .chain([x.map(|p| [-p[1], p[0]])])
        {
            let u: Vec<f64> = mode.iter().flatten().copied().collect();
            for row in &k {
                let r: f64 = row.iter().zip(&u).map(|(a, b)| a * b).sum();
                assert!(r.abs() < 1e-12 * 210.0, "{r}");
            }
        }
        let c = compliance_matrix(&m);
        let d = elasticity_matrix(&m);
        for i in 0..3 {
            for j in 0..3 {
                let p: f64 = (0..3).map(|l| d[i][l] * c[l][j]).sum();
                assert!((p - if i == j { 1.0 } else { 0.0 }).abs() < 1e-14);
            }
        }
    }
}
