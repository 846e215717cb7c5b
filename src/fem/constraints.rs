//! Supports as a per-node change of unknowns u = u0 + Σ q_k v_k: a free node keeps (e_x, e_y), a
//! roller node keeps only its tangent t (its normal n is eliminated, so rollers work on boundary
//! pieces in any direction), a fixed or prescribed node keeps nothing. The structural check of
//! rigid-body motion (translations and the rotation left free by the supports) lives here too.

// Small fixed-size matrix kernels read best with explicit indices.
#![allow(clippy::needless_range_loop)]

use super::topology::NodeElements;
use crate::error::Error;
use crate::mesh::Mesh;

/// Below this ratio of the two eigenvalues of Σ d dᵀ, the constrained directions of a node are
/// taken as one (the averaged normal of a polyline that bends by less than about 5 degrees);
/// above it, the node is held in both directions (a corner between two rollers).
const PARALLEL_RATIO: f64 = 2.0e-3;

/// The unknowns of one node after its constraints.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NodeDofs {
    /// The prescribed part of the displacement.
    pub u0: [f64; 2],
    /// Free directions (unit vectors), `n_free` of them.
    pub dirs: [[f64; 2]; 2],
    /// Number of free directions: 2 (free), 1 (roller) or 0 (held).
    pub n_free: u8,
    /// Global index of the first free unknown of this node.
    pub first: u32,
}

/// Linear constraints `d · u = g` gathered on one node.
#[derive(Clone, Debug, Default)]
pub struct NodeConstraints {
    rows: Vec<([f64; 2], f64)>,
}

impl NodeConstraints {
    /// Adds the constraint `d · u = g` (`d` need not be unit).
    pub fn push(&mut self, d: [f64; 2], g: f64) {
        let l = d[0].hypot(d[1]);
        if l > 0.0 {
            self.rows.push(([d[0] / l, d[1] / l], g / l));
        }
    }

    /// Reduces the constraints to the node's prescribed part and free directions (the
    /// least-squares solution when constraints disagree, e.g. two prescribed values at a corner).
    pub fn reduce(&self) -> NodeDofs {
        let free = NodeDofs {
            u0: [0.0; 2],
            dirs: [[1.0, 0.0], [0.0, 1.0]],
            n_free: 2,
            first: 0,
        };
        if self.rows.is_empty() {
            return free;
        }
        let (mut a, mut b, mut c, mut r) = (0.0, 0.0, 0.0, [0.0; 2]);
        for (d, g) in &self.rows {
            a += d[0] * d[0];
            b += d[0] * d[1];
            c += d[1] * d[1];
            r[0] += d[0] * g;
            r[1] += d[1] * g;
        }
        let (l_max, l_min, n) = sym2_eigen(a, b, c);
        if l_min > PARALLEL_RATIO * l_max {
            let det = a * c - b * b;
            let u0 = [(c * r[0] - b * r[1]) / det, (a * r[1] - b * r[0]) / det];
            NodeDofs {
                u0,
                dirs: [[0.0; 2]; 2],
                n_free: 0,
                first: 0,
            }
        } else {
            let g = (n[0] * r[0] + n[1] * r[1]) / l_max;
            NodeDofs {
                u0: [g * n[0], g * n[1]],
                dirs: [[-n[1], n[0]], [0.0; 2]],
                n_free: 1,
                first: 0,
            }
        }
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

/// Checks that the held directions of every piece of the mesh stop its three rigid-body
/// motions, and names the free motion otherwise. Pieces are connected through edges: two
/// pieces that share only a vertex form a hinge, so each needs supports of its own.
pub fn check_rigid_body(
    mesh: &Mesh<2>,
    dofs: &[NodeDofs],
    supported_markers: &[i32],
) -> Result<(), Error> {
    let nodes = &mesh.nodes;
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
        for i in 0..3 {
            let (a, b) = (t[i], t[(i + 1) % 3]);
            for &f in adj.of(a as usize) {
                if f as usize != e && mesh.element(f as usize).contains(&b) {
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
    for members in pieces.values_mut() {
        members.sort_unstable();
        members.dedup();
    }
    for members in pieces.values() {
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for &v in members {
            for k in 0..2 {
                lo[k] = lo[k].min(nodes[v][k]);
                hi[k] = hi[k].max(nodes[v][k]);
            }
        }
        let centre = [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])];
        let scale = (hi[0] - lo[0]).max(hi[1] - lo[1]).max(f64::MIN_POSITIVE);
        // Each held direction d at x removes the motion component d · (t + ω (−y, x)).
        let mut g = [[0.0f64; 3]; 3];
        for &v in members {
            let dv = &dofs[v];
            let held: Vec<[f64; 2]> = match dv.n_free {
                2 => vec![],
                1 => vec![[dv.dirs[0][1], -dv.dirs[0][0]]],
                _ => vec![[1.0, 0.0], [0.0, 1.0]],
            };
            let x = (nodes[v][0] - centre[0]) / scale;
            let y = (nodes[v][1] - centre[1]) / scale;
            for d in held {
                let row = [d[0], d[1], -d[0] * y + d[1] * x];
                for i in 0..3 {
                    for j in 0..3 {
                        g[i][j] += row[i] * row[j];
                    }
                }
            }
        }
        let (vals, vecs) = jacobi3(g);
        let (imin, imax) = (0..3).fold((0, 0), |(a, b), i| {
            (
                if vals[i] < vals[a] { i } else { a },
                if vals[i] > vals[b] { i } else { b },
            )
        });
        if vals[imin] <= 1e-9 * vals[imax].max(1e-300) {
            let mut m = [vecs[0][imin], vecs[1][imin], vecs[2][imin]];
            // The eigenvector's sign is arbitrary: fix it so that messages are reproducible.
            let big = (0..3).fold(0, |b, i| {
                if m[i].abs() > m[b].abs() + 1e-12 {
                    i
                } else {
                    b
                }
            });
            if m[big] < 0.0 {
                m = m.map(|x| -x);
            }
            let motion = if m[2].abs() > 1e-3 {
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
            };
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

/// Eigenvalues and eigenvectors (columns) of a symmetric 3×3 matrix by cyclic Jacobi rotations.
fn jacobi3(mut a: [[f64; 3]; 3]) -> ([f64; 3], [[f64; 3]; 3]) {
    let mut v = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    for _ in 0..50 {
        let off = a[0][1].abs() + a[0][2].abs() + a[1][2].abs();
        if off <= 1e-300 {
            break;
        }
        for (p, q) in [(0, 1), (0, 2), (1, 2)] {
            if a[p][q].abs() <= 1e-300 {
                continue;
            }
            let theta = 0.5 * (a[q][q] - a[p][p]) / a[p][q];
            let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
            let t = if theta == 0.0 { 1.0 } else { t };
            let c = 1.0 / (t * t + 1.0).sqrt();
            let s = t * c;
            for k in 0..3 {
                let (akp, akq) = (a[k][p], a[k][q]);
                a[k][p] = c * akp - s * akq;
                a[k][q] = s * akp + c * akq;
            }
            for k in 0..3 {
                let (apk, aqk) = (a[p][k], a[q][k]);
                a[p][k] = c * apk - s * aqk;
                a[q][k] = s * apk + c * aqk;
            }
            for row in &mut v {
                let (vp, vq) = (row[p], row[q]);
                row[p] = c * vp - s * vq;
                row[q] = s * vp + c * vq;
            }
        }
    }
    ([a[0][0], a[1][1], a[2][2]], v)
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
    fn jacobi_diagonalises() {
        let (vals, v) = jacobi3([[2.0, 1.0, 0.0], [1.0, 2.0, 0.0], [0.0, 0.0, 0.0]]);
        let mut s = vals;
        s.sort_by(f64::total_cmp);
        assert!((s[0]).abs() < 1e-12 && (s[1] - 1.0).abs() < 1e-12 && (s[2] - 3.0).abs() < 1e-12);
        // The eigenvectors (columns) are orthonormal.
        for a in 0..3 {
            for b in 0..3 {
                let d: f64 = (0..3).map(|k| v[k][a] * v[k][b]).sum();
                assert!((d - if a == b { 1.0 } else { 0.0 }).abs() < 1e-12);
            }
        }
    }
}
