//! Dihedral angles and sliver counts (the quality measure of docs/quality.md: the smallest dihedral
//! angle, in degrees). The flips that remove slivers live in [`crate::delaunay::d3::recover`],
//! which owns the mesh they act on.

/// The six dihedral angles of tet `[a, b, c, d]`, in degrees, at edges ab, ac, ad, bc, bd, cd.
pub fn dihedral_angles(p: [&[f64; 3]; 4]) -> [f64; 6] {
    let sub = |a: &[f64; 3], b: &[f64; 3]| [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    let cross = |u: [f64; 3], v: [f64; 3]| {
        [
            u[1] * v[2] - u[2] * v[1],
            u[2] * v[0] - u[0] * v[2],
            u[0] * v[1] - u[1] * v[0],
        ]
    };
    // Outward normal (any length) of the face opposite each vertex.
    let nrm = |k: usize| {
        let f = super::tet_store::FACE[k];
        let (a, b, c) = (p[f[0]], p[f[1]], p[f[2]]);
        cross(sub(b, a), sub(c, a))
    };
    let n = [nrm(0), nrm(1), nrm(2), nrm(3)];
    let dot = |u: &[f64; 3], v: &[f64; 3]| u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
    let edges = [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)];
    let mut out = [0.0; 6];
    for (e, &(i, j)) in edges.iter().enumerate() {
        // The edge ij is shared by the faces opposite the two other vertices.
        let (k, l) = match (i, j) {
            (0, 1) => (2, 3),
            (0, 2) => (1, 3),
            (0, 3) => (1, 2),
            (1, 2) => (0, 3),
            (1, 3) => (0, 2),
            _ => (0, 1),
        };
        let d = (dot(&n[k], &n[k]) * dot(&n[l], &n[l])).sqrt();
        let c = if d > 0.0 { -dot(&n[k], &n[l]) / d } else { 1.0 };
        out[e] = c.clamp(-1.0, 1.0).acos().to_degrees();
    }
    out
}

/// The smallest dihedral angle of a tet, in degrees.
pub fn min_dihedral(p: [&[f64; 3]; 4]) -> f64 {
    dihedral_angles(p).into_iter().fold(180.0, f64::min)
}

/// How many tets have a small dihedral angle.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SliverCounts {
    /// Number of tets.
    pub tets: usize,
    /// Tets whose smallest dihedral angle is below 10 degrees.
    pub below_10: usize,
    /// Tets whose smallest dihedral angle is below 20 degrees.
    pub below_20: usize,
    /// The smallest dihedral angle of all, in degrees.
    pub min_angle: f64,
}

/// Counts of tets with a dihedral angle below 10 and 20 degrees.
pub fn sliver_counts(points: &[[f64; 3]], tets: &[[u32; 4]]) -> SliverCounts {
    let mut s = SliverCounts {
        tets: tets.len(),
        min_angle: 180.0,
        ..Default::default()
    };
    for t in tets {
        let a = min_dihedral(t.map(|v| &points[v as usize]));
        s.below_10 += (a < 10.0) as usize;
        s.below_20 += (a < 20.0) as usize;
        s.min_angle = s.min_angle.min(a);
    }
    s
}
