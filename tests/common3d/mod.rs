//! Test inputs for the 3D mesher's last stages, standing in for the surface and interior
//! packers: domains made of grid cells (a cube, an extruded L with a square hole, a tilted box),
//! their surface triangulated on the grid with the bubbles' constraints set (corners fixed,
//! points on a feature edge Edge(e), points on a facet Face(f)), and a jittered BCC lattice
//! inside (the cells' inner corners and their centres).

#![allow(dead_code)]

use bubblemesh::geometry::Domain3;
use bubblemesh::packing::{Bubbles, Constraint, SplitMix64};
use std::collections::{BTreeMap, BTreeSet};

/// A test case: the domain, the bubbles, the outward surface triangles and their markers.
pub struct Case {
    pub domain: Domain3,
    pub bubbles: Bubbles<3>,
    pub triangles: Vec<[u32; 3]>,
    pub markers: Vec<i32>,
    pub h: f64,
}

/// A rigid motion applied to the grid's coordinates.
type Motion = fn([f64; 3]) -> [f64; 3];

fn identity(p: [f64; 3]) -> [f64; 3] {
    p
}

/// A rotation about the axis (1, 2, 3) by 0.7 rad, then a shift: nothing stays axis-aligned.
fn tilt(p: [f64; 3]) -> [f64; 3] {
    let l = 14f64.sqrt();
    let k = [1.0 / l, 2.0 / l, 3.0 / l];
    let (s, c) = 0.7f64.sin_cos();
    let d = k[0] * p[0] + k[1] * p[1] + k[2] * p[2];
    let x = [
        k[1] * p[2] - k[2] * p[1],
        k[2] * p[0] - k[0] * p[2],
        k[0] * p[1] - k[1] * p[0],
    ];
    std::array::from_fn(|i| p[i] * c + x[i] * s + k[i] * d * (1.0 - c) + [0.3, -0.2, 0.1][i])
}

const DIRS: [[i64; 3]; 6] = [
    [-1, 0, 0],
    [1, 0, 0],
    [0, -1, 0],
    [0, 1, 0],
    [0, 0, -1],
    [0, 0, 1],
];

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// The grid's cells `cells` (integer corners) at spacing `1 / s`, moved by `motion`, meshed
/// on `domain` (the same solid).
fn build(domain: Domain3, cells: &BTreeSet<[i64; 3]>, s: f64, motion: Motion, seed: u64) -> Case {
    let h = 1.0 / s;
    let at = |g: [i64; 3]| motion(g.map(|x| x as f64 / s));
    // Boundary quads: the cell faces with no cell beyond them.
    let mut quads: Vec<([[i64; 3]; 4], usize)> = Vec::new();
    for c in cells {
        for (d, dir) in DIRS.iter().enumerate() {
            let nb = [c[0] + dir[0], c[1] + dir[1], c[2] + dir[2]];
            if cells.contains(&nb) {
                continue;
            }
            let axis = d / 2;
            let (a1, a2) = ((axis + 1) % 3, (axis + 2) % 3);
            let mut base = *c;
            if d % 2 == 1 {
                base[axis] += 1;
            }
            let corner = |i: i64, j: i64| {
                let mut g = base;
                g[a1] += i;
                g[a2] += j;
                g
            };
            // Counter-clockwise about +axis; reversed for the -axis side.
            let mut q = [corner(0, 0), corner(1, 0), corner(1, 1), corner(0, 1)];
            if d % 2 == 0 {
                q.reverse();
            }
            quads.push((q, d));
        }
    }
    let mut normals: BTreeMap<[i64; 3], BTreeSet<usize>> = BTreeMap::new();
    let mut facet_at: BTreeMap<[i64; 3], usize> = BTreeMap::new();
    for (q, d) in &quads {
        let f = facet_of(&domain, &q.map(at));
        for g in q {
            normals.entry(*g).or_default().insert(*d);
            facet_at.insert(*g, f);
        }
    }
    // Surface points jittered as their constraint allows (a grid's cospherical ties would
    // leave the surface's diagonals to the kernel's symbolic perturbation, which a packing
    // never does).
    let mut rng = SplitMix64::new(seed);
    let mut bubbles = Bubbles::default();
    let mut id: BTreeMap<[i64; 3], u32> = BTreeMap::new();
    for (g, ds) in &normals {
        let p = at(*g);
        let c = constraint(&domain, p, ds.len(), facet_at[g]);
        let mut r = || 0.2 * h * (rng.next_f64() - 0.5);
        let p = match c {
            Constraint::Face(f) => {
                let fr = domain.facet_frame(f as usize);
                let (a, b) = (r(), r());
                std::array::from_fn(|k| p[k] + a * fr.u[k] + b * fr.v[k])
            }
            Constraint::Edge(e) => {
                let [a, b] = domain.edges[e as usize]
                    .ends
                    .map(|v| domain.vertices[v as usize]);
                let t = r() / dot(sub(b, a), sub(b, a)).sqrt();
                std::array::from_fn(|k| p[k] + t * (b[k] - a[k]))
            }
            _ => p,
        };
        id.insert(*g, bubbles.len() as u32);
        bubbles.push(p, 0.5 * h, c);
    }
    let mut triangles = Vec::new();
    let mut markers = Vec::new();
    for (q, _) in &quads {
        let v = q.map(|g| id[&g]);
        let f = facet_of(&domain, &q.map(at));
        // The in-plane Delaunay diagonal: v0-v2 when the angles at v1 and v3 sum under 180.
        let p = v.map(|i| bubbles.pos[i as usize]);
        let angle = |a: [f64; 3], o: [f64; 3], b: [f64; 3]| {
            let (x, y) = (sub(a, o), sub(b, o));
            (dot(x, y) / (dot(x, x) * dot(y, y)).sqrt()).acos()
        };
        let (t1, t2) = if angle(p[0], p[1], p[2]) + angle(p[2], p[3], p[0]) < std::f64::consts::PI {
            ([v[0], v[1], v[2]], [v[0], v[2], v[3]])
        } else {
            ([v[0], v[1], v[3]], [v[1], v[2], v[3]])
        };
        triangles.extend([t1, t2]);
        markers.extend([domain.facets[f].marker; 2]);
    }
    // A jittered BCC lattice: the cells' corners off the surface and the cells' centres.
    let mut jit = |p: [f64; 3]| p.map(|x| x + 0.3 * h * (rng.next_f64() - 0.5));
    let mut inner: BTreeSet<[i64; 3]> = BTreeSet::new();
    for c in cells {
        for k in 0..8 {
            let g = [c[0] + (k & 1), c[1] + ((k >> 1) & 1), c[2] + ((k >> 2) & 1)];
            if !normals.contains_key(&g) {
                inner.insert(g);
            }
        }
    }
    for g in &inner {
        bubbles.push(jit(at(*g)), 0.5 * h, Constraint::Interior);
    }
    for c in cells {
        let p = motion(c.map(|x| (x as f64 + 0.5) / s));
        bubbles.push(jit(p), 0.5 * h, Constraint::Interior);
    }
    Case {
        domain,
        bubbles,
        triangles,
        markers,
        h,
    }
}

/// The facet whose plane holds all of `pts` and whose normal agrees with theirs.
fn facet_of(domain: &Domain3, pts: &[[f64; 3]; 4]) -> usize {
    let n = {
        let (u, v) = (sub(pts[1], pts[0]), sub(pts[2], pts[0]));
        [
            u[1] * v[2] - u[2] * v[1],
            u[2] * v[0] - u[0] * v[2],
            u[0] * v[1] - u[1] * v[0],
        ]
    };
    (0..domain.facets.len())
        .find(|&f| {
            let fr = domain.facet_frame(f);
            dot(n, fr.normal) > 0.0
                && pts
                    .iter()
                    .all(|p| dot(sub(*p, fr.origin), fr.normal).abs() < 1e-9)
        })
        .expect("a boundary quad on no facet")
}

/// Fixed at a domain vertex, Edge(e) on a feature edge, Face(f) in a facet, by the number of
/// directions the surface takes at the point (`facet`: the facet of a quad it is a corner of).
fn constraint(domain: &Domain3, p: [f64; 3], directions: usize, facet: usize) -> Constraint {
    let on_plane = |f: usize| {
        let fr = domain.facet_frame(f);
        dot(sub(p, fr.origin), fr.normal).abs() < 1e-9
    };
    if directions >= 3 {
        assert!(
            domain
                .vertices
                .iter()
                .any(|v| sub(*v, p).iter().all(|x| x.abs() < 1e-9)),
            "a corner of the grid surface that is no vertex: {p:?}"
        );
        return Constraint::Fixed;
    }
    if directions == 2 {
        let e = domain
            .edges
            .iter()
            .position(|e| {
                let [a, b] = e.ends.map(|v| domain.vertices[v as usize]);
                let (ab, ap) = (sub(b, a), sub(p, a));
                let t = dot(ap, ab) / dot(ab, ab);
                let off = sub(ap, ab.map(|x| x * t));
                (0.0..=1.0).contains(&t)
                    && dot(off, off).sqrt() < 1e-9
                    && on_plane(e.facets[0] as usize)
                    && on_plane(e.facets[1] as usize)
            })
            .expect("a grid point on two planes but no feature edge");
        return Constraint::Edge(e as u32);
    }
    assert!(on_plane(facet));
    Constraint::Face(facet as u32)
}

/// The unit cube at h = 1/n.
pub fn cube(n: i64) -> Case {
    let mut cells = BTreeSet::new();
    for i in 0..n {
        for j in 0..n {
            for k in 0..n {
                cells.insert([i, j, k]);
            }
        }
    }
    let d = Domain3::cuboid([0.0; 3], [1.0; 3]).unwrap();
    build(d, &cells, n as f64, identity, 7)
}

/// An L (1 x 1 less its quarter [0.5, 1]^2) with a square hole [0.2, 0.4]^2, extruded to
/// z = 0.5, at h = 0.1.
pub fn l_with_hole() -> Case {
    let s = 10.0;
    let outline: [[i64; 2]; 6] = [[0, 0], [10, 0], [10, 5], [5, 5], [5, 10], [0, 10]];
    let hole_cw: [[i64; 2]; 4] = [[2, 2], [2, 4], [4, 4], [4, 2]];
    let top = 5i64;
    let mut cells = BTreeSet::new();
    for i in 0..10 {
        for j in 0..10 {
            let in_l = !(i >= 5 && j >= 5);
            let in_hole = (2..4).contains(&i) && (2..4).contains(&j);
            if in_l && !in_hole {
                for k in 0..top {
                    cells.insert([i, j, k]);
                }
            }
        }
    }
    let mut vertices = Vec::new();
    let mut ring = |pts: &[[i64; 2]]| -> (Vec<u32>, Vec<u32>) {
        let lo: Vec<u32> = pts
            .iter()
            .map(|p| {
                vertices.push([p[0] as f64 / s, p[1] as f64 / s, 0.0]);
                vertices.len() as u32 - 1
            })
            .collect();
        let hi: Vec<u32> = pts
            .iter()
            .map(|p| {
                vertices.push([p[0] as f64 / s, p[1] as f64 / s, top as f64 / s]);
                vertices.len() as u32 - 1
            })
            .collect();
        (lo, hi)
    };
    let (olo, ohi) = ring(&outline);
    let (hlo, hhi) = ring(&hole_cw);
    let rev = |v: &[u32]| v.iter().rev().copied().collect::<Vec<u32>>();
    let mut facets = vec![
        (vec![rev(&olo), rev(&hlo)], 1),
        (vec![ohi.clone(), hhi.clone()], 2),
    ];
    for (lo, hi, base) in [(&olo, &ohi, 10), (&hlo, &hhi, 20)] {
        for i in 0..lo.len() {
            let j = (i + 1) % lo.len();
            facets.push((vec![vec![lo[i], lo[j], hi[j], hi[i]]], base + i as i32));
        }
    }
    let d = Domain3::from_facets(vertices, facets).unwrap();
    build(d, &cells, s, identity, 11)
}

/// The box [0, 0.8] x [0, 0.6] x [0, 0.5] turned about a skew axis, at h = 0.1.
pub fn tilted_box() -> Case {
    let s = 10.0;
    let mut cells = BTreeSet::new();
    for i in 0..8 {
        for j in 0..6 {
            for k in 0..5 {
                cells.insert([i, j, k]);
            }
        }
    }
    let b = Domain3::cuboid([0.0; 3], [0.8, 0.6, 0.5]).unwrap();
    let vertices = b.vertices.iter().map(|p| tilt(*p)).collect();
    let facets = b
        .facets
        .iter()
        .map(|f| (f.loops.clone(), f.marker))
        .collect();
    let d = Domain3::from_facets(vertices, facets).unwrap();
    build(d, &cells, s, tilt, 13)
}
