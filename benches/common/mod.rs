//! Point sets and surfaces for the 3D kernel's benchmark (`benches/delaunay3d.rs`) and its
//! timing example (`examples/d3_timing.rs`), which include this file by path.

#![allow(dead_code)]

use std::collections::BTreeMap;

/// A 64-bit LCG in [0, 1): the same points on every machine.
pub fn lcg(s: &mut u64) -> f64 {
    *s = s
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    (*s >> 11) as f64 / (1u64 << 53) as f64
}

/// `n` random points in the unit cube.
pub fn random(n: usize) -> Vec<[f64; 3]> {
    let mut s = 12345u64;
    (0..n)
        .map(|_| [lcg(&mut s), lcg(&mut s), lcg(&mut s)])
        .collect()
}

/// The `k^3` integer points of a grid: every cube's corners cospherical.
pub fn grid(k: usize) -> Vec<[f64; 3]> {
    let mut p = Vec::with_capacity(k * k * k);
    for i in 0..k {
        for j in 0..k {
            for l in 0..k {
                p.push([i as f64, j as f64, l as f64]);
            }
        }
    }
    p
}

/// `n` points of a Fibonacci lattice on the unit sphere: all on the hull, all nearly
/// cospherical.
pub fn sphere(n: usize) -> Vec<[f64; 3]> {
    let g = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    (0..n)
        .map(|i| {
            let z = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
            let r = (1.0 - z * z).sqrt();
            [r * (g * i as f64).cos(), r * (g * i as f64).sin(), z]
        })
        .collect()
}

/// The unit cube's surface with a k x k grid of squares per face, two triangles each, oriented
/// counter-clockwise seen from outside; its points first.
pub fn cube_surface(k: u32) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    let mut pts = Vec::new();
    let mut index = BTreeMap::new();
    let mut id = |c: [u32; 3], pts: &mut Vec<[f64; 3]>| {
        *index.entry(c).or_insert_with(|| {
            pts.push(c.map(|x| x as f64 / k as f64));
            (pts.len() - 1) as u32
        })
    };
    let mut tris = Vec::new();
    for axis in 0..3 {
        for side in 0..2u32 {
            for i in 0..k {
                for j in 0..k {
                    let corner = |a: u32, b: u32| {
                        let mut c = [0; 3];
                        c[axis] = side * k;
                        c[(axis + 1) % 3] = a;
                        c[(axis + 2) % 3] = b;
                        c
                    };
                    let q = [
                        corner(i, j),
                        corner(i + 1, j),
                        corner(i + 1, j + 1),
                        corner(i, j + 1),
                    ];
                    let v: Vec<u32> = q.iter().map(|&c| id(c, &mut pts)).collect();
                    if side == 1 {
                        tris.push([v[0], v[1], v[2]]);
                        tris.push([v[0], v[2], v[3]]);
                    } else {
                        tris.push([v[0], v[2], v[1]]);
                        tris.push([v[0], v[3], v[2]]);
                    }
                }
            }
        }
    }
    (pts, tris)
}

/// `n` random points at least 0.05 inside the unit cube.
pub fn random_interior(n: usize) -> Vec<[f64; 3]> {
    let mut s = 7u64;
    (0..n)
        .map(|_| [0, 1, 2].map(|_| 0.05 + 0.9 * lcg(&mut s)))
        .collect()
}

/// A body-centred lattice of spacing 1/k inside the unit cube, each point jittered by up to
/// 0.15/k: what packed bubbles look like.
pub fn bcc_interior(k: u32) -> Vec<[f64; 3]> {
    let mut s = 5u64;
    let h = 1.0 / k as f64;
    let mut pts = Vec::new();
    for i in 0..k {
        for j in 0..k {
            for l in 0..k {
                let mut jit = || 0.15 * h * (2.0 * lcg(&mut s) - 1.0);
                pts.push([
                    (i as f64 + 0.5) * h + jit(),
                    (j as f64 + 0.5) * h + jit(),
                    (l as f64 + 0.5) * h + jit(),
                ]);
                if i > 0 && j > 0 && l > 0 {
                    pts.push([
                        i as f64 * h + jit(),
                        j as f64 * h + jit(),
                        l as f64 * h + jit(),
                    ]);
                }
            }
        }
    }
    pts
}
