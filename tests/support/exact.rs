//! Closed-form elasticity solutions and the exact energy-norm error ‖u − u_h‖ of eq. 8 by
//! quadrature, to measure convergence rates and estimator effectivities: a smooth manufactured
//! field and the Szabo–Babuska L-shape (Williams mode I eigenfunction at a 270° re-entrant corner)
//! in 2D, a smooth manufactured field on tetrahedra in 3D.
//! A test helper, written against `bubblemesh::` paths so that the integration tests, the
//! benches and the crate's own unit tests (through `extern crate self as bubblemesh`) share it.

// Small fixed-size matrix kernels read best with explicit indices.
#![allow(clippy::needless_range_loop)]

use bubblemesh::fem::{
    element, BcKind, BoundaryCondition, Field, Material, PlaneModel, Problem, Problem2, Solution,
};
use bubblemesh::mesh::Mesh;
use rayon::prelude::*;
use std::f64::consts::PI;
use std::sync::Arc;

/// An exact solution of plane elasticity.
pub trait ExactSolution: Send + Sync {
    /// Displacement at `x`.
    fn displacement(&self, x: [f64; 2]) -> [f64; 2];
    /// Stress (σxx, σyy, σxy) at `x`.
    fn stress(&self, x: [f64; 2]) -> [f64; 3];
    /// The body force that balances the stress: b = −div σ.
    fn body_force(&self, _x: [f64; 2]) -> [f64; 2] {
        [0.0, 0.0]
    }
    /// A point where the stress is singular (quadrature refines towards it).
    fn singular_point(&self) -> Option<[f64; 2]> {
        None
    }
}

/// The traction σ n on a boundary piece of fixed outward normal `n`, as fields for `BcKind`.
pub fn traction(exact: Arc<dyn ExactSolution>, n: [f64; 2]) -> [Field; 2] {
    let e2 = exact.clone();
    [
        Arc::new(move |x| {
            let s = exact.stress(x);
            s[0] * n[0] + s[2] * n[1]
        }),
        Arc::new(move |x| {
            let s = e2.stress(x);
            s[2] * n[0] + s[1] * n[1]
        }),
    ]
}

/// Both displacement components of the exact solution, as a `BcKind::Displacement` value.
pub fn displacement(exact: Arc<dyn ExactSolution>) -> [Option<Field>; 2] {
    let e2 = exact.clone();
    [
        Some(Arc::new(move |x| exact.displacement(x)[0])),
        Some(Arc::new(move |x| e2.displacement(x)[1])),
    ]
}

/// The body force of the exact solution as fields.
pub fn body_force(exact: Arc<dyn ExactSolution>) -> [Field; 2] {
    let e2 = exact.clone();
    [
        Arc::new(move |x| exact.body_force(x)[0]),
        Arc::new(move |x| e2.body_force(x)[1]),
    ]
}

/// A problem whose solution is `exact`: prescribed exact displacement on the markers in
/// `supports`, exact tractions on the `(marker, outward normal)` pieces, and the body force.
pub fn problem(
    exact: Arc<dyn ExactSolution>,
    material: Material,
    supports: &[i32],
    loaded: &[(i32, [f64; 2])],
) -> Problem2 {
    let mut bcs: Vec<BoundaryCondition> = supports
        .iter()
        .map(|&marker| BoundaryCondition {
            marker,
            kind: BcKind::Displacement(displacement(exact.clone())),
        })
        .collect();
    bcs.extend(loaded.iter().map(|&(marker, n)| BoundaryCondition {
        marker,
        kind: BcKind::Traction(traction(exact.clone(), n)),
    }));
    Problem2 {
        material,
        bcs,
        body_force: Some(body_force(exact)),
    }
}

/// Exact errors of a finite-element solution.
#[derive(Clone, Debug)]
pub struct ExactError {
    /// ‖u − u_h‖ per element (energy norm, thickness included).
    pub element_errors: Vec<f64>,
    /// ‖u − u_h‖ over the mesh.
    pub error_norm: f64,
    /// ‖u‖ of the exact solution over the mesh.
    pub energy_norm: f64,
}

impl ExactError {
    /// The relative error ‖u − u_h‖ / ‖u‖.
    pub fn relative(&self) -> f64 {
        self.error_norm / self.energy_norm
    }
}

/// Dunavant's 7-point rule (degree 5): barycentric points and weights summing to 1.
const RULE7: [([f64; 3], f64); 7] = {
    const A1: f64 = 0.059_715_871_789_770;
    const B1: f64 = 0.470_142_064_105_115;
    const W1: f64 = 0.132_394_152_788_506;
    const A2: f64 = 0.797_426_985_353_087;
    const B2: f64 = 0.101_286_507_323_456;
    const W2: f64 = 0.125_939_180_544_827;
    [
        ([1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0], 0.225),
        ([A1, B1, B1], W1),
        ([B1, A1, B1], W1),
        ([B1, B1, A1], W1),
        ([A2, B2, B2], W2),
        ([B2, A2, B2], W2),
        ([B2, B2, A2], W2),
    ]
};

/// ∫ f over the triangle `x` by the 7-point rule, subdividing towards `singular` (down to
/// `depth` levels) when the triangle touches it, so that r^(2λ−2) integrands converge.
pub fn integrate(
    x: [[f64; 2]; 3],
    f: &dyn Fn([f64; 2]) -> f64,
    singular: Option<[f64; 2]>,
    depth: u32,
) -> f64 {
    let area = 0.5
        * ((x[1][0] - x[0][0]) * (x[2][1] - x[0][1]) - (x[2][0] - x[0][0]) * (x[1][1] - x[0][1]));
    if let (Some(s), true) = (singular, depth > 0) {
        if touches(&x, s) {
            let m = |a: usize, b: usize| [0.5 * (x[a][0] + x[b][0]), 0.5 * (x[a][1] + x[b][1])];
            let (m01, m12, m20) = (m(0, 1), m(1, 2), m(2, 0));
            return [
                [x[0], m01, m20],
                [m01, x[1], m12],
                [m20, m12, x[2]],
                [m01, m12, m20],
            ]
            .into_iter()
            .map(|c| integrate(c, f, singular, depth - 1))
            .sum();
        }
    }
    RULE7
        .iter()
        .map(|(l, w)| {
            let p = [
                l[0] * x[0][0] + l[1] * x[1][0] + l[2] * x[2][0],
                l[0] * x[0][1] + l[1] * x[1][1] + l[2] * x[2][1],
            ];
            w * f(p)
        })
        .sum::<f64>()
        * area
}

fn touches(x: &[[f64; 2]; 3], s: [f64; 2]) -> bool {
    let size = (x[1][0] - x[0][0]).abs()
        + (x[1][1] - x[0][1]).abs()
        + (x[2][0] - x[0][0]).abs()
        + (x[2][1] - x[0][1]).abs();
    let tol = -1e-9 * size * size;
    (0..3).all(|i| {
        let (a, b) = (x[i], x[(i + 1) % 3]);
        (b[0] - a[0]) * (s[1] - a[1]) - (b[1] - a[1]) * (s[0] - a[0]) >= tol
    })
}

/// The exact energy-norm error of `solution` (eq. 8) and the exact energy norm, element by
/// element, by quadrature refined towards the solution's singular point.
pub fn energy_error(
    mesh: &Mesh<2>,
    material: &Material,
    solution: &Solution,
    exact: &dyn ExactSolution,
) -> ExactError {
    let c = element::compliance_matrix(material);
    let t = material.thickness;
    let sing = exact.singular_point();
    let (errs, norms): (Vec<f64>, Vec<f64>) = (0..mesh.n_elements())
        .into_par_iter()
        .map(|e| {
            let tri = mesh.element(e);
            let x = [0, 1, 2].map(|a| mesh.nodes[tri[a] as usize]);
            let sh = solution.stress[e];
            let err = integrate(
                x,
                &|p| {
                    let s = exact.stress(p);
                    element::voigt_quadratic_form::<2, _>(
                        &c,
                        &[s[0] - sh[0], s[1] - sh[1], s[2] - sh[2]],
                    )
                },
                sing,
                24,
            );
            let nrm = integrate(
                x,
                &|p| element::voigt_quadratic_form::<2, _>(&c, &exact.stress(p)),
                sing,
                24,
            );
            ((t * err.max(0.0)).sqrt(), t * nrm)
        })
        .unzip();
    ExactError {
        error_norm: errs.iter().map(|e| e * e).sum::<f64>().sqrt(),
        energy_norm: norms.iter().sum::<f64>().sqrt(),
        element_errors: errs,
    }
}

/// A smooth manufactured field u = (α sin(a₁x + b₁y), β cos(a₂x + b₂y)) with its body force.
#[derive(Clone, Copy, Debug)]
pub struct Manufactured {
    d: [[f64; 3]; 3],
    /// Amplitudes (α, β).
    pub amplitude: [f64; 2],
    /// Wave vectors (a₁, b₁) and (a₂, b₂).
    pub wave: [[f64; 2]; 2],
}

impl Manufactured {
    /// The field for `material` with a default choice of waves (about one wavelength on a unit square).
    pub fn new(material: &Material) -> Self {
        Manufactured {
            d: element::elasticity_matrix(material),
            amplitude: [1.0e-2, 0.7e-2],
            wave: [[2.0, 1.0], [1.0, 3.0]],
        }
    }

    // (φ_x, φ_y, ψ_x, ψ_y) and second derivatives (φ_xx, φ_xy, φ_yy, ψ_xx, ψ_xy, ψ_yy).
    fn derivatives(&self, x: [f64; 2]) -> ([f64; 4], [f64; 6]) {
        let ([a1, b1], [a2, b2]) = (self.wave[0], self.wave[1]);
        let (al, be) = (self.amplitude[0], self.amplitude[1]);
        let (s1, c1) = (a1 * x[0] + b1 * x[1]).sin_cos();
        let (s2, c2) = (a2 * x[0] + b2 * x[1]).sin_cos();
        (
            [al * a1 * c1, al * b1 * c1, -be * a2 * s2, -be * b2 * s2],
            [
                -al * a1 * a1 * s1,
                -al * a1 * b1 * s1,
                -al * b1 * b1 * s1,
                -be * a2 * a2 * c2,
                -be * a2 * b2 * c2,
                -be * b2 * b2 * c2,
            ],
        )
    }
}

impl ExactSolution for Manufactured {
    fn displacement(&self, x: [f64; 2]) -> [f64; 2] {
        let ([a1, b1], [a2, b2]) = (self.wave[0], self.wave[1]);
        [
            self.amplitude[0] * (a1 * x[0] + b1 * x[1]).sin(),
            self.amplitude[1] * (a2 * x[0] + b2 * x[1]).cos(),
        ]
    }

    fn stress(&self, x: [f64; 2]) -> [f64; 3] {
        let (g, _) = self.derivatives(x);
        element::apply(&self.d, &[g[0], g[3], g[1] + g[2]])
    }

    fn body_force(&self, x: [f64; 2]) -> [f64; 2] {
        let (_, h) = self.derivatives(x);
        let (d11, d12, d22, g) = (self.d[0][0], self.d[0][1], self.d[1][1], self.d[2][2]);
        let [pxx, pxy, pyy, qxx, qxy, qyy] = h;
        [
            -(d11 * pxx + d12 * qxy + g * (pyy + qxy)),
            -(g * (pxy + qxx) + d12 * pxy + d22 * qyy),
        ]
    }
}

/// The Williams mode I eigenfunction at a 270° re-entrant corner: the Szabo–Babuska L-shape
/// benchmark, u ~ r^λ with λ = 0.544483737 (the root of sin(2λα) + λ sin(2α) = 0, α = 3π/4), so
/// the energy error of uniform meshes falls like N^(−λ/2) ≈ N^(−0.272).
#[derive(Clone, Copy, Debug)]
pub struct LShapeMode1 {
    /// The corner.
    pub corner: [f64; 2],
    /// Direction of the bisector of the material wedge (radians); the free faces lie at ±3π/4 from it.
    pub bisector: f64,
    /// Amplitude A₁ of the stresses.
    pub amplitude: f64,
    kappa: f64,
    shear: f64,
}

impl LShapeMode1 {
    /// The exponent λ of mode I.
    pub const LAMBDA: f64 = 0.544_483_736_782_464;
    /// Q₁ = −cos((λ−1)α) / cos((λ+1)α).
    pub fn q() -> f64 {
        let a = 0.75 * PI;
        -((Self::LAMBDA - 1.0) * a).cos() / ((Self::LAMBDA + 1.0) * a).cos()
    }

    /// The solution for the L-shape of `testmesh::lshape` (corner at the origin, material
    /// in 0 ≤ θ ≤ 3π/2), with A₁ = 1.
    pub fn new(material: &Material) -> Self {
        let nu = material.poisson;
        let kappa = match material.model {
            PlaneModel::PlaneStress => (3.0 - nu) / (1.0 + nu),
            PlaneModel::PlaneStrain => 3.0 - 4.0 * nu,
        };
        LShapeMode1 {
            corner: [0.0, 0.0],
            bisector: 0.75 * PI,
            amplitude: 1.0,
            kappa,
            shear: material.young / (2.0 * (1.0 + nu)),
        }
    }

    /// The same solution at another 270° corner: `corner`, and the direction `bisector`
    /// (radians) of the material wedge's bisector. For the L of the lshape2d demo (corner (40, 40),
    /// the square (40, 80)² removed) the bisector is 5π/4.
    pub fn at(material: &Material, corner: [f64; 2], bisector: f64) -> Self {
        LShapeMode1 {
            corner,
            bisector,
            ..Self::new(material)
        }
    }

    // Local polar coordinates about the corner, angle measured from the bisector.
    fn polar(&self, x: [f64; 2]) -> (f64, f64) {
        let (dx, dy) = (x[0] - self.corner[0], x[1] - self.corner[1]);
        let (s, c) = self.bisector.sin_cos();
        let (xl, yl) = (c * dx + s * dy, -s * dx + c * dy);
        (xl.hypot(yl), yl.atan2(xl))
    }
}

impl ExactSolution for LShapeMode1 {
    fn displacement(&self, x: [f64; 2]) -> [f64; 2] {
        let (r, th) = self.polar(x);
        let (l, q, k) = (Self::LAMBDA, Self::q(), self.kappa);
        let f = self.amplitude / (2.0 * self.shear) * r.powf(l);
        let ux = f * ((k - q * (l + 1.0)) * (l * th).cos() - l * ((l - 2.0) * th).cos());
        let uy = f * ((k + q * (l + 1.0)) * (l * th).sin() + l * ((l - 2.0) * th).sin());
        let (s, c) = self.bisector.sin_cos();
        [c * ux - s * uy, s * ux + c * uy]
    }

    fn stress(&self, x: [f64; 2]) -> [f64; 3] {
        let (r, th) = self.polar(x);
        let (l, q) = (Self::LAMBDA, Self::q());
        let f = self.amplitude * l * r.powf(l - 1.0);
        let (c1, c3) = (((l - 1.0) * th).cos(), ((l - 3.0) * th).cos());
        let sxx = f * ((2.0 - q * (l + 1.0)) * c1 - (l - 1.0) * c3);
        let syy = f * ((2.0 + q * (l + 1.0)) * c1 + (l - 1.0) * c3);
        let sxy = f * ((l - 1.0) * ((l - 3.0) * th).sin() + q * (l + 1.0) * ((l - 1.0) * th).sin());
        // σ = R σ' Rᵀ.
        let (s, c) = self.bisector.sin_cos();
        [
            c * c * sxx - 2.0 * s * c * sxy + s * s * syy,
            s * s * sxx + 2.0 * s * c * sxy + c * c * syy,
            s * c * (sxx - syy) + (c * c - s * s) * sxy,
        ]
    }

    fn singular_point(&self) -> Option<[f64; 2]> {
        Some(self.corner)
    }
}

/// A smooth manufactured field in 3D, u_i = A_i sin(k_i · x + φ_i), with its stress
/// (Voigt order xx, yy, zz, yz, zx, xy) and the body force b = −div σ =
/// −((λ + μ) ∇(div u) + μ Δu) that makes it exact for an isotropic material.
#[derive(Clone, Copy, Debug)]
pub struct Manufactured3 {
    lambda: f64,
    mu: f64,
    /// Amplitudes A_i.
    pub amplitude: [f64; 3],
    /// Wave vectors k_i.
    pub wave: [[f64; 3]; 3],
    /// Phases φ_i.
    pub phase: [f64; 3],
}

impl Manufactured3 {
    /// The field for `material` with about one wavelength on a unit cube.
    pub fn new(material: &Material) -> Self {
        let (e, nu) = (material.young, material.poisson);
        Manufactured3 {
            lambda: e * nu / ((1.0 + nu) * (1.0 - 2.0 * nu)),
            mu: e / (2.0 * (1.0 + nu)),
            amplitude: [1.0e-2, 0.8e-2, 0.6e-2],
            wave: [[2.0, 1.0, 0.5], [0.5, 2.5, 1.0], [1.0, 0.5, 2.0]],
            phase: [0.3, -0.2, 0.7],
        }
    }

    fn angle(&self, i: usize, x: [f64; 3]) -> f64 {
        let k = self.wave[i];
        k[0] * x[0] + k[1] * x[1] + k[2] * x[2] + self.phase[i]
    }

    /// Displacement at `x`.
    pub fn displacement(&self, x: [f64; 3]) -> [f64; 3] {
        std::array::from_fn(|i| self.amplitude[i] * self.angle(i, x).sin())
    }

    /// The displacement gradient ∂u_i/∂x_j.
    pub fn gradient(&self, x: [f64; 3]) -> [[f64; 3]; 3] {
        std::array::from_fn(|i| {
            let c = self.amplitude[i] * self.angle(i, x).cos();
            self.wave[i].map(|k| k * c)
        })
    }

    /// Stress (σxx, σyy, σzz, σyz, σzx, σxy) at `x`.
    pub fn stress(&self, x: [f64; 3]) -> [f64; 6] {
        let g = self.gradient(x);
        let tr = g[0][0] + g[1][1] + g[2][2];
        let (l, m) = (self.lambda, self.mu);
        [
            l * tr + 2.0 * m * g[0][0],
            l * tr + 2.0 * m * g[1][1],
            l * tr + 2.0 * m * g[2][2],
            m * (g[1][2] + g[2][1]),
            m * (g[0][2] + g[2][0]),
            m * (g[0][1] + g[1][0]),
        ]
    }

    /// The body force b = −div σ.
    pub fn body_force(&self, x: [f64; 3]) -> [f64; 3] {
        // ∂_j ∂_l u_i = −A_i k_ij k_il sin θ_i.
        let s: [f64; 3] = std::array::from_fn(|i| self.amplitude[i] * self.angle(i, x).sin());
        std::array::from_fn(|j| {
            let grad_div: f64 = (0..3)
                .map(|i| -s[i] * self.wave[i][i] * self.wave[i][j])
                .sum();
            let k = self.wave[j];
            let lap = -s[j] * (k[0] * k[0] + k[1] * k[1] + k[2] * k[2]);
            -((self.lambda + self.mu) * grad_div + self.mu * lap)
        })
    }

    /// The traction σ n on a boundary piece of outward unit normal `n`.
    pub fn traction(&self, x: [f64; 3], n: [f64; 3]) -> [f64; 3] {
        voigt_times_normal(&self.stress(x), &n)
    }
}

/// σ n for a Voigt stress (xx, yy, zz, yz, zx, xy).
pub fn voigt_times_normal(s: &[f64; 6], n: &[f64; 3]) -> [f64; 3] {
    [
        s[0] * n[0] + s[5] * n[1] + s[4] * n[2],
        s[5] * n[0] + s[1] * n[1] + s[3] * n[2],
        s[4] * n[0] + s[3] * n[1] + s[2] * n[2],
    ]
}

/// A 3D problem whose solution is `exact`: its displacement on the markers `supports`, its
/// tractions on the `(marker, outward unit normal)` pieces, and its body force.
pub fn problem3(
    exact: Manufactured3,
    material: Material,
    supports: &[i32],
    loaded: &[(i32, [f64; 3])],
) -> Problem<3> {
    let mut bcs: Vec<BoundaryCondition<3>> = supports
        .iter()
        .map(|&marker| BoundaryCondition {
            marker,
            kind: BcKind::Displacement(std::array::from_fn(|i| {
                let f: Field<3> = Arc::new(move |x| exact.displacement(x)[i]);
                Some(f)
            })),
        })
        .collect();
    bcs.extend(loaded.iter().map(|&(marker, n)| BoundaryCondition {
        marker,
        kind: BcKind::Traction(std::array::from_fn(|i| {
            let f: Field<3> = Arc::new(move |x| exact.traction(x, n)[i]);
            f
        })),
    }));
    Problem {
        material,
        bcs,
        body_force: Some(std::array::from_fn(|i| {
            let f: Field<3> = Arc::new(move |x| exact.body_force(x)[i]);
            f
        })),
    }
}

/// Gauss–Legendre points and weights on [0, 1], four of them.
const GAUSS4: [(f64, f64); 4] = [
    (0.069_431_844_202_973_71, 0.173_927_422_568_726_9),
    (0.330_009_478_207_571_9, 0.326_072_577_431_273_1),
    (0.669_990_521_792_428_1, 0.326_072_577_431_273_1),
    (0.930_568_155_797_026_3, 0.173_927_422_568_726_9),
];

/// ∫ f over the tetrahedron `x` by the collapsed (Duffy) product of four-point Gauss rules:
/// ξ = u, η = (1 − u) v, ζ = (1 − u)(1 − v) w with Jacobian 6 V (1 − u)² (1 − v); 64 points,
/// exact for polynomials of degree 5.
pub fn integrate_tet(x: [[f64; 3]; 4], f: &dyn Fn([f64; 3]) -> f64) -> f64 {
    let e = [1, 2, 3].map(|a| [0, 1, 2].map(|k| x[a][k] - x[0][k]));
    let det = e[0][0] * (e[1][1] * e[2][2] - e[1][2] * e[2][1])
        - e[0][1] * (e[1][0] * e[2][2] - e[1][2] * e[2][0])
        + e[0][2] * (e[1][0] * e[2][1] - e[1][1] * e[2][0]);
    let mut sum = 0.0;
    for (u, wu) in GAUSS4 {
        for (v, wv) in GAUSS4 {
            for (w, ww) in GAUSS4 {
                let l = [u, (1.0 - u) * v, (1.0 - u) * (1.0 - v) * w];
                let p: [f64; 3] = std::array::from_fn(|k| {
                    x[0][k] + l[0] * e[0][k] + l[1] * e[1][k] + l[2] * e[2][k]
                });
                sum += wu * wv * ww * (1.0 - u) * (1.0 - u) * (1.0 - v) * f(p);
            }
        }
    }
    sum * det.abs()
}

/// The exact energy-norm error of a 3D solution (eq. 8) and the exact energy norm, element by
/// element.
pub fn energy_error3(
    mesh: &Mesh<3>,
    material: &Material,
    solution: &Solution<3>,
    exact: &Manufactured3,
) -> ExactError {
    let c = bubblemesh::fem::tet4::compliance_matrix_3d(material);
    let (errs, norms): (Vec<f64>, Vec<f64>) = (0..mesh.n_elements())
        .into_par_iter()
        .map(|e| {
            let t = mesh.element(e);
            let x = [0, 1, 2, 3].map(|a| mesh.nodes[t[a] as usize]);
            let sh = solution.stress[e];
            let err = integrate_tet(x, &|p| {
                let s = exact.stress(p);
                let d: [f64; 6] = std::array::from_fn(|k| s[k] - sh[k]);
                element::voigt_quadratic_form::<3, _>(&c, &d)
            });
            let nrm = integrate_tet(x, &|p| {
                element::voigt_quadratic_form::<3, _>(&c, &exact.stress(p))
            });
            (err.max(0.0).sqrt(), nrm)
        })
        .unzip();
    ExactError {
        error_norm: errs.iter().map(|e| e * e).sum::<f64>().sqrt(),
        energy_norm: norms.iter().sum::<f64>().sqrt(),
        element_errors: errs,
    }
}
