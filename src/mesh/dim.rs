//! How 2D and 3D differ, in one place: the [`Dim`] trait, implemented on the marker
//! [`Space<D>`], gives the counts (Voigt size, rigid-body modes, nodes per element), the element
//! measure, the boundary facet's normal and the exponents of the size update (eq. 15-16).

// Small fixed-size matrix kernels read best with explicit indices.
#![allow(clippy::needless_range_loop)]

use super::Mesh;
use std::fmt::Debug;
use std::ops::{Index, IndexMut};

/// The marker of the dimension `D`; [`Dim`] is implemented on `Space<2>` and `Space<3>`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Space<const D: usize>;

/// A fixed-size array of `f64` that generic code reads and writes by index: the Voigt stress
/// `[f64; 3]` / `[f64; 6]`, the affine basis `[f64; 3]` / `[f64; 4]`, an element vector.
pub trait Array:
    Copy
    + Default
    + Debug
    + PartialEq
    + Send
    + Sync
    + AsRef<[f64]>
    + AsMut<[f64]>
    + Index<usize, Output = f64>
    + IndexMut<usize>
    + 'static
{
}

impl<const N: usize> Array for [f64; N] where [f64; N]: Default {}

/// What the finite-element code needs to know about the dimension `D`: the one place to look
/// for how 2D and 3D differ. Everything after meshing (the solver's supports and rigid-body
/// check, the estimator, the size update) is written once over `D` and asks this trait; the
/// element formulas (stiffness, loads) are the element's own (`fem::element::Element`).
///
/// Stable Rust cannot compute `D + 1` or `D (D + 1) / 2` in a type, so the counts are
/// associated constants and the fixed-size arrays associated types.
pub trait Dim<const D: usize>: Copy + Send + Sync + 'static {
    /// Stress and strain components in Voigt order: 3 (xx, yy, xy) or 6 (xx, yy, zz, yz, zx, xy).
    const VOIGT: usize;
    /// The Voigt components in the order output files list them: sxx syy sxy (2D), sxx syy
    /// szz sxy syz sxz (3D).
    const OUTPUT_ORDER: &'static [usize];
    /// Rigid-body motions: 3 (two translations, one rotation) or 6.
    const RIGID_MODES: usize;
    /// How many rings of neighbours a boundary node searches for interior patch fits in the
    /// patch recovery: 1 in 2D (the patches that contain it); 2 in 3D, where the nodes on the
    /// edges and corners of a coarse mesh often have boundary neighbours only and their own
    /// patch (a few tetrahedra, centroids nearly coplanar) extrapolates wildly.
    const SPR_REACH: usize;
    /// Nodes of a linear element: 3 (triangle) or 4 (tetrahedron).
    const NODES_PER_ELEMENT: usize;
    /// The element measure's name in messages: "area" or "volume".
    const MEASURE: &'static str;
    /// How elements must be oriented, in messages: "counter-clockwise" or "positively oriented".
    const ORIENTATION: &'static str;
    /// A boundary facet's name in messages: "edge" or "face".
    const FACET: &'static str;
    /// The d of the size update: an element's measure scales like h^d, its energy error like
    /// h^(p + d/2), and the predicted element count is M' = Σ (h / h_new)^d.
    const SIZE_EXPONENT: f64;
    /// ∫ N_a N_b over an element is its measure over this when a = b (6 in 2D, 10 in 3D) ...
    const MASS_DIAGONAL: f64;
    /// ... and over this when a ≠ b (12, 20): |K| (1 + δ_ab) / ((d + 1)(d + 2)).
    const MASS_OFF_DIAGONAL: f64;

    /// A Voigt stress or strain, `[f64; VOIGT]`.
    type Voigt: Array;
    /// The affine basis (1, x, y[, z]) of a patch fit, `[f64; D + 1]`.
    type Affine: Array;
    /// The normal matrix of an affine fit, `[[f64; D + 1]; D + 1]`.
    type AffineMatrix: Copy + Default + Send + Sync + AsRef<[Self::Affine]> + AsMut<[Self::Affine]>;
    /// One point per node of an element, `[[f64; D]; D + 1]`.
    type ElementPoints: Copy + Default + Send + Sync + AsRef<[[f64; D]]> + AsMut<[[f64; D]]>;

    /// The values at the nodes of `element` (its coordinates, its displacements).
    fn element_points(values: &[[f64; D]], element: &[u32]) -> Self::ElementPoints {
        let mut x = Self::ElementPoints::default();
        for (a, &v) in element.iter().enumerate() {
            x.as_mut()[a] = values[v as usize];
        }
        x
    }

    /// The signed measure of element `e`: area (counter-clockwise positive) or volume
    /// (positive by the right-hand rule).
    fn measure(mesh: &Mesh<D>, e: usize) -> f64;

    /// The edge of the regular element of measure `measure`: what the mesher makes for a
    /// target edge length h.
    fn size_of_measure(measure: f64) -> f64;

    /// The length of a vector.
    fn norm(v: &[f64; D]) -> f64;

    /// The normal of a boundary facet (an edge, a triangle) scaled by its measure, on the right
    /// of its node order in 2D (the outward side of a counter-clockwise boundary).
    fn facet_normal(x: &[[f64; D]; D]) -> [f64; D];

    /// The measure of a boundary facet: the edge's length, the triangle's area.
    fn facet_measure(x: &[[f64; D]; D]) -> f64;

    /// The least-squares split of the constraints `d · u = g` (unit `d`) on one node into a
    /// prescribed part `u0` and free directions: `(u0, dirs, n_free)`. Directions whose
    /// share of Σ d dᵀ is below `parallel_ratio` of the largest count as one.
    fn split_constraints(
        rows: &[([f64; D], f64)],
        parallel_ratio: f64,
    ) -> ([f64; D], [[f64; D]; D], u8);

    /// The directions a node holds: the complement of its `n_free` free directions `dirs`.
    fn held_directions(dirs: &[[f64; D]; D], n_free: u8) -> Vec<[f64; D]>;

    /// The row of the rigid-body constraint that holding direction `d` at the (centred and
    /// scaled) point `x` imposes: d · (translation + rotation × x), one entry per mode.
    fn rigid_row(d: &[f64; D], x: &[f64; D], row: &mut [f64]);

    /// The rigid motion with mode coefficients `mode` (in the scaled frame of `centre` and
    /// `scale`) in words: "a translation along (...)" or "a rotation about ...".
    fn describe_rigid_motion(mode: &[f64], centre: &[f64; D], scale: f64) -> String;

    /// The determinant of an affine fit's normal matrix.
    fn affine_determinant(a: &Self::AffineMatrix) -> f64;

    /// The solution of `a x = r` by Cramer's rule, given `det = affine_determinant(a)`.
    fn affine_solve(a: &Self::AffineMatrix, det: f64, r: &Self::Affine) -> Self::Affine;
}

/// The first term, then the others added in order (so that 2D reads `a0 b0 + a1 b1` exactly).
pub fn dot<const D: usize>(a: &[f64; D], b: &[f64; D]) -> f64 {
    let mut s = a[0] * b[0];
    for k in 1..D {
        s += a[k] * b[k];
    }
    s
}

impl Dim<2> for Space<2> {
    const VOIGT: usize = 3;
    const OUTPUT_ORDER: &'static [usize] = &[0, 1, 2];
    const RIGID_MODES: usize = 3;
    const SPR_REACH: usize = 1;
    const NODES_PER_ELEMENT: usize = 3;
    const MEASURE: &'static str = "area";
    const ORIENTATION: &'static str = "counter-clockwise";
    const FACET: &'static str = "edge";
    const SIZE_EXPONENT: f64 = 2.0;
    const MASS_DIAGONAL: f64 = 6.0;
    const MASS_OFF_DIAGONAL: f64 = 12.0;

    type Voigt = [f64; 3];
    type Affine = [f64; 3];
    type AffineMatrix = [[f64; 3]; 3];
    type ElementPoints = [[f64; 2]; 3];

    fn measure(mesh: &Mesh<2>, e: usize) -> f64 {
        mesh.signed_area(e)
    }

    /// (4 A / √3)^½, the equilateral triangle's edge.
    fn size_of_measure(measure: f64) -> f64 {
        (4.0 * measure.abs() / 3f64.sqrt()).sqrt()
    }

    fn norm(v: &[f64; 2]) -> f64 {
        v[0].hypot(v[1])
    }

    fn facet_normal(x: &[[f64; 2]; 2]) -> [f64; 2] {
        let (p, q) = (x[0], x[1]);
        [q[1] - p[1], p[0] - q[0]]
    }

    fn facet_measure(x: &[[f64; 2]; 2]) -> f64 {
        let (p, q) = (x[0], x[1]);
        (q[0] - p[0]).hypot(q[1] - p[1])
    }

    fn split_constraints(
        rows: &[([f64; 2], f64)],
        parallel_ratio: f64,
    ) -> ([f64; 2], [[f64; 2]; 2], u8) {
        let (mut a, mut b, mut c, mut r) = (0.0, 0.0, 0.0, [0.0; 2]);
        for (d, g) in rows {
            a += d[0] * d[0];
            b += d[0] * d[1];
            c += d[1] * d[1];
            r[0] += d[0] * g;
            r[1] += d[1] * g;
        }
        let (l_max, l_min, n) = sym2_eigen(a, b, c);
        if l_min > parallel_ratio * l_max {
            let det = a * c - b * b;
            let u0 = [(c * r[0] - b * r[1]) / det, (a * r[1] - b * r[0]) / det];
            (u0, [[0.0; 2]; 2], 0)
        } else {
            let g = (n[0] * r[0] + n[1] * r[1]) / l_max;
            ([g * n[0], g * n[1]], [[-n[1], n[0]], [0.0; 2]], 1)
        }
    }

    fn held_directions(dirs: &[[f64; 2]; 2], n_free: u8) -> Vec<[f64; 2]> {
        match n_free {
            2 => vec![],
            1 => vec![[dirs[0][1], -dirs[0][0]]],
            _ => vec![[1.0, 0.0], [0.0, 1.0]],
        }
    }

    /// Modes (t_x, t_y, ω): d · (t + ω (−y, x)).
    fn rigid_row(d: &[f64; 2], x: &[f64; 2], row: &mut [f64]) {
        row[0] = d[0];
        row[1] = d[1];
        row[2] = -d[0] * x[1] + d[1] * x[0];
    }

    fn describe_rigid_motion(m: &[f64], centre: &[f64; 2], scale: f64) -> String {
        if m[2].abs() > 1e-3 {
            // u = (a − ω y, b + ω x) vanishes at x = −b/ω, y = a/ω.
            let cx = centre[0] - m[1] / m[2] * scale;
            let cy = centre[1] + m[0] / m[2] * scale;
            format!("a rotation about ({:.6}, {:.6})", cx + 0.0, cy + 0.0)
        } else {
            let l = m[0].hypot(m[1]);
            format!(
                "a translation along ({:.6}, {:.6})",
                m[0] / l + 0.0,
                m[1] / l + 0.0
            )
        }
    }

    fn affine_determinant(a: &[[f64; 3]; 3]) -> f64 {
        det3(a)
    }

    fn affine_solve(a: &[[f64; 3]; 3], det: f64, r: &[f64; 3]) -> [f64; 3] {
        let col = |k: usize| {
            let mut m = *a;
            for i in 0..3 {
                m[i][k] = r[i];
            }
            det3(&m)
        };
        [col(0) / det, col(1) / det, col(2) / det]
    }
}

impl Dim<3> for Space<3> {
    const VOIGT: usize = 6;
    const OUTPUT_ORDER: &'static [usize] = &[0, 1, 2, 5, 3, 4];
    const RIGID_MODES: usize = 6;
    const SPR_REACH: usize = 2;
    const NODES_PER_ELEMENT: usize = 4;
    const MEASURE: &'static str = "volume";
    const ORIENTATION: &'static str = "positively oriented";
    const FACET: &'static str = "face";
    const SIZE_EXPONENT: f64 = 3.0;
    const MASS_DIAGONAL: f64 = 10.0;
    const MASS_OFF_DIAGONAL: f64 = 20.0;

    type Voigt = [f64; 6];
    type Affine = [f64; 4];
    type AffineMatrix = [[f64; 4]; 4];
    type ElementPoints = [[f64; 3]; 4];

    fn measure(mesh: &Mesh<3>, e: usize) -> f64 {
        mesh.signed_volume(e)
    }

    /// (6 √2 V)^⅓, the regular tetrahedron's edge.
    fn size_of_measure(measure: f64) -> f64 {
        (6.0 * 2f64.sqrt() * measure.abs()).cbrt()
    }

    fn norm(v: &[f64; 3]) -> f64 {
        v[0].hypot(v[1]).hypot(v[2])
    }

    /// Half the cross product (b − a) × (c − a): outward for a boundary triangle numbered
    /// counter-clockwise seen from outside.
    fn facet_normal(x: &[[f64; 3]; 3]) -> [f64; 3] {
        let u = [0, 1, 2].map(|k| x[1][k] - x[0][k]);
        let v = [0, 1, 2].map(|k| x[2][k] - x[0][k]);
        [
            0.5 * (u[1] * v[2] - u[2] * v[1]),
            0.5 * (u[2] * v[0] - u[0] * v[2]),
            0.5 * (u[0] * v[1] - u[1] * v[0]),
        ]
    }

    fn facet_measure(x: &[[f64; 3]; 3]) -> f64 {
        Self::norm(&Self::facet_normal(x))
    }

    fn split_constraints(
        rows: &[([f64; 3], f64)],
        parallel_ratio: f64,
    ) -> ([f64; 3], [[f64; 3]; 3], u8) {
        let mut a = vec![0.0; 9];
        let mut r = [0.0; 3];
        for (d, g) in rows {
            for i in 0..3 {
                for j in 0..3 {
                    a[3 * i + j] += d[i] * d[j];
                }
                r[i] += d[i] * g;
            }
        }
        let (vals, vecs) = jacobi(a, 3);
        let mut order = [0, 1, 2];
        order.sort_by(|&i, &j| vals[j].total_cmp(&vals[i]));
        let l_max = vals[order[0]];
        let column = |i: usize| [vecs[i], vecs[3 + i], vecs[6 + i]];
        let (mut u0, mut dirs, mut n_free) = ([0.0; 3], [[0.0; 3]; 3], 0u8);
        for &i in &order {
            let n = column(i);
            if vals[i] > parallel_ratio * l_max {
                // A held direction: its share of the least-squares prescribed displacement.
                let g = dot(&n, &r) / vals[i];
                for k in 0..3 {
                    u0[k] += g * n[k];
                }
            } else {
                dirs[n_free as usize] = n;
                n_free += 1;
            }
        }
        (u0, dirs, n_free)
    }

    fn held_directions(dirs: &[[f64; 3]; 3], n_free: u8) -> Vec<[f64; 3]> {
        let axes = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        match n_free {
            3 => vec![],
            2 => {
                let (u, v) = (dirs[0], dirs[1]);
                let n = [
                    u[1] * v[2] - u[2] * v[1],
                    u[2] * v[0] - u[0] * v[2],
                    u[0] * v[1] - u[1] * v[0],
                ];
                let l = Self::norm(&n);
                vec![n.map(|c| c / l)]
            }
            1 => {
                // Two unit vectors orthogonal to the free direction t (Gram–Schmidt on the axis
                // least aligned with it).
                let t = dirs[0];
                let k = (0..3)
                    .min_by(|&i, &j| t[i].abs().total_cmp(&t[j].abs()))
                    .unwrap_or(0);
                let e = axes[k];
                let s = dot(&e, &t);
                let a = [0, 1, 2].map(|i| e[i] - s * t[i]);
                let la = Self::norm(&a);
                let a = a.map(|c| c / la);
                let b = [
                    t[1] * a[2] - t[2] * a[1],
                    t[2] * a[0] - t[0] * a[2],
                    t[0] * a[1] - t[1] * a[0],
                ];
                vec![a, b]
            }
            _ => axes.to_vec(),
        }
    }

    /// Modes (t_x, t_y, t_z, ω_x, ω_y, ω_z): d · (t + ω × x).
    fn rigid_row(d: &[f64; 3], x: &[f64; 3], row: &mut [f64]) {
        row[0] = d[0];
        row[1] = d[1];
        row[2] = d[2];
        // ω × x for ω = e_x, e_y, e_z: (0, −z, y), (z, 0, −x), (−y, x, 0).
        row[3] = -d[1] * x[2] + d[2] * x[1];
        row[4] = d[0] * x[2] - d[2] * x[0];
        row[5] = -d[0] * x[1] + d[1] * x[0];
    }

    fn describe_rigid_motion(m: &[f64], centre: &[f64; 3], scale: f64) -> String {
        let t = [m[0], m[1], m[2]];
        let w = [m[3], m[4], m[5]];
        let lw = Self::norm(&w);
        if lw > 1e-3 {
            // The axis: points where t + ω × x is parallel to ω, x = ω × t / |ω|².
            let c = [
                w[1] * t[2] - w[2] * t[1],
                w[2] * t[0] - w[0] * t[2],
                w[0] * t[1] - w[1] * t[0],
            ];
            let p = [0, 1, 2].map(|k| centre[k] + c[k] / (lw * lw) * scale + 0.0);
            let a = w.map(|c| c / lw + 0.0);
            format!(
                "a rotation about the axis ({:.6}, {:.6}, {:.6}) through ({:.6}, {:.6}, {:.6})",
                a[0], a[1], a[2], p[0], p[1], p[2]
            )
        } else {
            let l = Self::norm(&t);
            let a = t.map(|c| c / l + 0.0);
            format!(
                "a translation along ({:.6}, {:.6}, {:.6})",
                a[0], a[1], a[2]
            )
        }
    }

    fn affine_determinant(a: &[[f64; 4]; 4]) -> f64 {
        det4(a)
    }

    fn affine_solve(a: &[[f64; 4]; 4], det: f64, r: &[f64; 4]) -> [f64; 4] {
        std::array::from_fn(|k| {
            let mut m = *a;
            for i in 0..4 {
                m[i][k] = r[i];
            }
            det4(&m) / det
        })
    }
}

/// Eigen-decomposition of [[a, b], [b, c]]: (largest, smallest, unit eigenvector of the largest).
fn sym2_eigen(a: f64, b: f64, c: f64) -> (f64, f64, [f64; 2]) {
    let m = 0.5 * (a + c);
    let h = (0.25 * (a - c) * (a - c) + b * b).sqrt();
    let (l1, l2) = (m + h, m - h);
    let v = if b.abs() > 1e-300 {
        [b, l1 - a]
    } else if a >= c {
        [1.0, 0.0]
    } else {
        [0.0, 1.0]
    };
    let l = v[0].hypot(v[1]);
    (l1, l2, [v[0] / l, v[1] / l])
}

fn det3(m: &[[f64; 3]; 3]) -> f64 {
    m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
        - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
}

fn det4(m: &[[f64; 4]; 4]) -> f64 {
    let minor = |j: usize| {
        let cols: Vec<usize> = (0..4).filter(|&c| c != j).collect();
        det3(&[1, 2, 3].map(|i| [m[i][cols[0]], m[i][cols[1]], m[i][cols[2]]]))
    };
    m[0][0] * minor(0) - m[0][1] * minor(1) + m[0][2] * minor(2) - m[0][3] * minor(3)
}

/// Eigenvalues and eigenvectors (columns) of the symmetric `n × n` matrix `a` (row-major) by
/// cyclic Jacobi rotations over the pairs (0, 1), (0, 2), ..., (n − 2, n − 1).
pub fn jacobi(mut a: Vec<f64>, n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut v = vec![0.0; n * n];
    for i in 0..n {
        v[i * n + i] = 1.0;
    }
    for _ in 0..50 {
        let mut off = 0.0;
        for p in 0..n {
            for q in p + 1..n {
                off += a[p * n + q].abs();
            }
        }
        if off <= 1e-300 {
            break;
        }
        for p in 0..n {
            for q in p + 1..n {
                if a[p * n + q].abs() <= 1e-300 {
                    continue;
                }
                let theta = 0.5 * (a[q * n + q] - a[p * n + p]) / a[p * n + q];
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let t = if theta == 0.0 { 1.0 } else { t };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for k in 0..n {
                    let (akp, akq) = (a[k * n + p], a[k * n + q]);
                    a[k * n + p] = c * akp - s * akq;
                    a[k * n + q] = s * akp + c * akq;
                }
                for k in 0..n {
                    let (apk, aqk) = (a[p * n + k], a[q * n + k]);
                    a[p * n + k] = c * apk - s * aqk;
                    a[q * n + k] = s * apk + c * aqk;
                }
                for k in 0..n {
                    let (vp, vq) = (v[k * n + p], v[k * n + q]);
                    v[k * n + p] = c * vp - s * vq;
                    v[k * n + q] = s * vp + c * vq;
                }
            }
        }
    }
    ((0..n).map(|i| a[i * n + i]).collect(), v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jacobi_diagonalises() {
        let a = vec![2.0, 1.0, 0.0, 1.0, 2.0, 0.0, 0.0, 0.0, 0.0];
        let (vals, v) = jacobi(a, 3);
        let mut s = vals.clone();
        s.sort_by(f64::total_cmp);
        assert!((s[0]).abs() < 1e-12 && (s[1] - 1.0).abs() < 1e-12 && (s[2] - 3.0).abs() < 1e-12);
        // The eigenvectors (columns) are orthonormal.
        for a in 0..3 {
            for b in 0..3 {
                let d: f64 = (0..3).map(|k| v[3 * k + a] * v[3 * k + b]).sum();
                assert!((d - if a == b { 1.0 } else { 0.0 }).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn three_d_counts_measure_and_constraints() {
        let mesh = Mesh::<3> {
            nodes: vec![[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            elements: vec![0, 1, 2, 3],
            ..Default::default()
        };
        assert!((<Space<3> as Dim<3>>::measure(&mesh, 0) - 1.0 / 6.0).abs() < 1e-15);
        let h = <Space<3> as Dim<3>>::size_of_measure(2f64.sqrt() / 12.0);
        assert!((h - 1.0).abs() < 1e-12, "{h}");
        let h2 = <Space<2> as Dim<2>>::size_of_measure(3f64.sqrt() / 4.0);
        assert!((h2 - 1.0).abs() < 1e-12, "{h2}");
        // A roller (one held normal) leaves two free directions orthogonal to it.
        let n = [0.0, 0.6, 0.8];
        let (u0, dirs, n_free) = <Space<3> as Dim<3>>::split_constraints(&[(n, 0.5)], 2e-3);
        assert_eq!(n_free, 2);
        for k in 0..3 {
            assert!((u0[k] - 0.5 * n[k]).abs() < 1e-12);
        }
        for d in &dirs[..2] {
            assert!(dot(d, &n).abs() < 1e-12);
        }
        let held = <Space<3> as Dim<3>>::held_directions(&dirs, n_free);
        assert_eq!(held.len(), 1);
        assert!((dot(&held[0], &n).abs() - 1.0).abs() < 1e-12);
        // The rotation about the z axis through (1, 2, 0) is named so.
        let m = [2.0, -1.0, 0.0, 0.0, 0.0, 1.0];
        assert_eq!(
            <Space<3> as Dim<3>>::describe_rigid_motion(&m, &[0.0; 3], 1.0),
            "a rotation about the axis (0.000000, 0.000000, 1.000000) through (1.000000, 2.000000, 0.000000)"
        );
    }
}
