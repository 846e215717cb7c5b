//! Boundary conformity of the 3D kernel on a cube, an L-block and a square frame with a hole
//! (genus 1). The solids are unions of unit voxels; their surfaces are the voxel faces between
//! solid and empty, two triangles per square, marker = outward direction (1..6), over all
//! voxel corners on the surface. Grid points on flat faces are exactly coplanar and cospherical:
//! the hardest input for recovery.

use bubblemesh::delaunay::d3::{conforming_tetrahedralization, Conforming, ConformingOptions};
use std::collections::{BTreeMap, HashMap};

fn lcg(s: &mut u64) -> f64 {
    *s = s
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    (*s >> 11) as f64 / (1u64 << 53) as f64
}

struct Solid {
    points: Vec<[f64; 3]>,
    surface: Vec<[u32; 3]>,
    markers: Vec<i32>,
    volume: f64,
    euler: i64,
}

/// The voxel solid `inside(i, j, k)` on `[0, n)^3`, scaled by `h`, with `interior` random points
/// strictly inside voxels (at least 0.2 h from every voxel face) and, if `grid`, all interior
/// voxel corners as points too.
fn voxels(
    n: [i32; 3],
    h: f64,
    inside: &dyn Fn(i32, i32, i32) -> bool,
    interior: usize,
    grid: bool,
    euler: i64,
) -> Solid {
    let solid = |i: i32, j: i32, k: i32| {
        i >= 0 && j >= 0 && k >= 0 && i < n[0] && j < n[1] && k < n[2] && inside(i, j, k)
    };
    let mut ids: BTreeMap<[i32; 3], u32> = BTreeMap::new();
    let mut points = Vec::new();
    let mut id = |c: [i32; 3], points: &mut Vec<[f64; 3]>| {
        *ids.entry(c).or_insert_with(|| {
            points.push([c[0] as f64 * h, c[1] as f64 * h, c[2] as f64 * h]);
            (points.len() - 1) as u32
        })
    };
    let mut surface = Vec::new();
    let mut markers = Vec::new();
    let mut vol = 0.0;
    for i in 0..n[0] {
        for j in 0..n[1] {
            for k in 0..n[2] {
                if !solid(i, j, k) {
                    continue;
                }
                vol += h * h * h;
                // (neighbour offset, marker, corners counter-clockwise seen from outside)
                let faces: [([i32; 3], i32, [[i32; 3]; 4]); 6] = [
                    ([-1, 0, 0], 1, [[0, 0, 0], [0, 0, 1], [0, 1, 1], [0, 1, 0]]),
                    ([1, 0, 0], 2, [[1, 0, 0], [1, 1, 0], [1, 1, 1], [1, 0, 1]]),
                    ([0, -1, 0], 3, [[0, 0, 0], [1, 0, 0], [1, 0, 1], [0, 0, 1]]),
                    ([0, 1, 0], 4, [[0, 1, 0], [0, 1, 1], [1, 1, 1], [1, 1, 0]]),
                    ([0, 0, -1], 5, [[0, 0, 0], [0, 1, 0], [1, 1, 0], [1, 0, 0]]),
                    ([0, 0, 1], 6, [[0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]]),
                ];
                for (d, m, q) in faces {
                    if solid(i + d[0], j + d[1], k + d[2]) {
                        continue;
                    }
                    let c: Vec<u32> = q
                        .iter()
                        .map(|o| id([i + o[0], j + o[1], k + o[2]], &mut points))
                        .collect();
                    surface.push([c[0], c[1], c[2]]);
                    surface.push([c[0], c[2], c[3]]);
                    markers.extend([m, m]);
                }
            }
        }
    }
    if grid {
        for i in 0..=n[0] {
            for j in 0..=n[1] {
                for k in 0..=n[2] {
                    let all =
                        (0..8).all(|b| solid(i - (b & 1), j - ((b >> 1) & 1), k - ((b >> 2) & 1)));
                    if all {
                        id([i, j, k], &mut points);
                    }
                }
            }
        }
    }
    let mut s = 42u64;
    let mut added = 0;
    while added < interior {
        let c = [
            lcg(&mut s) * n[0] as f64,
            lcg(&mut s) * n[1] as f64,
            lcg(&mut s) * n[2] as f64,
        ];
        let v = c.map(|x| x.floor() as i32);
        let off_faces = c
            .iter()
            .all(|x| (x - x.floor()) > 0.2 && (x - x.floor()) < 0.8);
        if solid(v[0], v[1], v[2]) && off_faces {
            points.push(c.map(|x| x * h));
            added += 1;
        }
    }
    Solid {
        points,
        surface,
        markers,
        volume: vol,
        euler,
    }
}

fn vol6(p: &[[f64; 3]], w: &[u32; 4]) -> f64 {
    let [a, b, c, d] = w.map(|v| p[v as usize]);
    let u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    let v = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
    let x = [d[0] - a[0], d[1] - a[1], d[2] - a[2]];
    u[0] * (v[1] * x[2] - v[2] * x[1]) - u[1] * (v[0] * x[2] - v[2] * x[0])
        + u[2] * (v[0] * x[1] - v[1] * x[0])
}

fn normal_marker(p: &[[f64; 3]], t: &[u32; 3]) -> i32 {
    let [a, b, c] = t.map(|v| p[v as usize]);
    let u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    let v = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
    let n = [
        u[1] * v[2] - u[2] * v[1],
        u[2] * v[0] - u[0] * v[2],
        u[0] * v[1] - u[1] * v[0],
    ];
    let k = (0..3)
        .max_by(|&i, &j| n[i].abs().total_cmp(&n[j].abs()))
        .unwrap();
    (2 * k + 1) as i32 + (n[k] > 0.0) as i32
}

/// Checks conformity and topology; returns the result for reporting.
fn check(name: &str, s: &Solid, opts: &ConformingOptions) -> Conforming {
    let c = conforming_tetrahedralization(&s.points, &s.surface, &s.markers, opts).unwrap();
    assert!(
        c.complete,
        "{name}: not complete, {} faces missing",
        c.missing_faces
    );
    assert_eq!(c.points.len(), s.points.len() + c.steiner_points);
    assert_eq!(&c.points[..s.points.len()], &s.points[..]);
    // Positive tets filling the solid's volume.
    let mut vol = 0.0;
    for w in &c.tets {
        let v = vol6(&c.points, w);
        assert!(v > 0.0, "{name}: tet {w:?} not positive");
        vol += v / 6.0;
    }
    assert!(
        (vol - s.volume).abs() < 1e-9 * s.volume,
        "{name}: volume {vol} vs {}",
        s.volume
    );
    // The faces used by one tet only are exactly the boundary, with the same orientation.
    let mut faces: HashMap<[u32; 3], (usize, [u32; 3])> = HashMap::new();
    let fv = [[1, 2, 3], [0, 3, 2], [0, 1, 3], [0, 2, 1]];
    let mut edges = Vec::new();
    for w in &c.tets {
        for f in &fv {
            let o = [w[f[0]], w[f[1]], w[f[2]]];
            let mut k = o;
            k.sort_unstable();
            let e = faces.entry(k).or_insert((0, o));
            e.0 += 1;
        }
        for i in 0..4 {
            for j in i + 1..4 {
                edges.push((w[i].min(w[j]), w[i].max(w[j])));
            }
        }
    }
    assert!(
        faces.values().all(|e| e.0 <= 2),
        "{name}: non-manifold face"
    );
    let mut hull: Vec<[u32; 3]> = faces.iter().filter(|e| e.1 .0 == 1).map(|e| *e.0).collect();
    hull.sort_unstable();
    let mut bnd: Vec<[u32; 3]> = c
        .boundary
        .iter()
        .map(|t| {
            let mut k = *t;
            k.sort_unstable();
            let o = faces[&k].1;
            // Same cyclic order as the tet's outward face.
            assert!(
                (0..3).any(|r| [o[r], o[(r + 1) % 3], o[(r + 2) % 3]] == *t),
                "{name}: boundary not outward"
            );
            k
        })
        .collect();
    bnd.sort_unstable();
    assert_eq!(
        hull, bnd,
        "{name}: boundary differs from the faces of the tets"
    );
    for (t, m) in c.boundary.iter().zip(&c.boundary_markers) {
        assert_eq!(
            normal_marker(&c.points, t),
            *m,
            "{name}: marker does not match the face"
        );
    }
    // Euler characteristic of the solid: 1 for a ball, 0 for a solid torus.
    edges.sort_unstable();
    edges.dedup();
    let mut used: Vec<u32> = c.tets.iter().flatten().copied().collect();
    used.sort_unstable();
    used.dedup();
    let chi = used.len() as i64 - edges.len() as i64 + faces.len() as i64 - c.tets.len() as i64;
    assert_eq!(chi, s.euler, "{name}: Euler characteristic");
    println!(
        "{name}: points {} surface triangles {} -> boundary {} steiner {} tets {} | dihedral<10: {} -> {}, <20: {} -> {}, min {:.2} -> {:.2} deg, flips {}",
        s.points.len(),
        s.surface.len(),
        c.boundary.len(),
        c.steiner_points,
        c.tets.len(),
        c.slivers_before.below_10,
        c.slivers_after.below_10,
        c.slivers_before.below_20,
        c.slivers_after.below_20,
        c.slivers_before.min_angle,
        c.slivers_after.min_angle,
        c.flips
    );
    c
}

fn cube(interior: usize, grid: bool) -> Solid {
    voxels([4, 4, 4], 0.25, &|_, _, _| true, interior, grid, 1)
}

fn lblock(interior: usize, grid: bool) -> Solid {
    // An L in the xy plane, extruded along z.
    voxels([6, 6, 3], 1.0, &|i, j, _| i < 3 || j < 3, interior, grid, 1)
}

fn frame(interior: usize, grid: bool) -> Solid {
    // A square box with a square hole through it along z: genus 1.
    voxels(
        [6, 6, 2],
        1.0,
        &|i, j, _| !(2..4).contains(&i) || !(2..4).contains(&j),
        interior,
        grid,
        0,
    )
}

#[test]
fn cube_conforms() {
    let o = ConformingOptions::default();
    check("cube", &cube(0, false), &o);
    check("cube+grid", &cube(0, true), &o);
    check("cube+random", &cube(300, false), &o);
}

#[test]
fn lblock_conforms() {
    let o = ConformingOptions::default();
    check("L-block+grid", &lblock(0, true), &o);
    check("L-block+random", &lblock(500, false), &o);
}

#[test]
fn frame_conforms() {
    let o = ConformingOptions::default();
    check("frame", &frame(0, false), &o);
    check("frame+grid", &frame(0, true), &o);
    check("frame+random", &frame(500, false), &o);
}

#[test]
fn without_sliver_removal_still_conforms() {
    let o = ConformingOptions::default().with_sliver_removal(false);
    let c = check("frame+random, no flips", &frame(500, false), &o);
    assert_eq!(c.flips, 0);
    assert_eq!(c.slivers_before, c.slivers_after);
}

#[test]
fn deterministic() {
    let o = ConformingOptions::default();
    let s = lblock(300, false);
    let a = conforming_tetrahedralization(&s.points, &s.surface, &s.markers, &o).unwrap();
    let b = conforming_tetrahedralization(&s.points, &s.surface, &s.markers, &o).unwrap();
    assert_eq!(a, b);
}

#[test]
fn open_surface_is_an_error() {
    let s = cube(0, false);
    let r = conforming_tetrahedralization(
        &s.points,
        &s.surface[1..],
        &s.markers[1..],
        &ConformingOptions::default(),
    );
    assert!(matches!(
        r,
        Err(bubblemesh::delaunay::d3::D3Error::OpenSurface { .. })
    ));
}

/// Bubble-like input: a cube whose faces carry a grid of spacing h and whose inside holds a
/// body-centred lattice of spacing h jittered by 0.15 h (well-spaced points, as bubble packing
/// gives). Reports the slivers before and after flips.
#[test]
fn well_spaced_cube_slivers() {
    let k = 8;
    let mut s = voxels([k, k, k], 1.0, &|_, _, _| true, 0, false, 1);
    let mut r = 3u64;
    for i in 0..k {
        for j in 0..k {
            for l in 0..k {
                let mut jit = || 0.15 * (2.0 * lcg(&mut r) - 1.0);
                s.points.push([
                    i as f64 + 0.5 + jit(),
                    j as f64 + 0.5 + jit(),
                    l as f64 + 0.5 + jit(),
                ]);
                if i > 0 && j > 0 && l > 0 {
                    s.points
                        .push([i as f64 + jit(), j as f64 + jit(), l as f64 + jit()]);
                }
            }
        }
    }
    let c = check("well-spaced cube", &s, &ConformingOptions::default());
    assert!(c.slivers_after.below_10 <= c.slivers_before.below_10);
    assert!(c.slivers_after.min_angle >= c.slivers_before.min_angle);
}

/// The frame turned by an arbitrary rotation: coordinates and midpoints are no longer exact, so
/// the facets' points are only nearly coplanar.
#[test]
fn rotated_frame_conforms() {
    let mut s = frame(400, false);
    let (a, b) = (0.3f64, 0.7f64);
    let rot = |p: [f64; 3]| {
        let (x, y, z) = (p[0], p[1], p[2]);
        let (x, y) = (a.cos() * x - a.sin() * y, a.sin() * x + a.cos() * y);
        let (y, z) = (b.cos() * y - b.sin() * z, b.sin() * y + b.cos() * z);
        [x, y, z]
    };
    s.points = s.points.into_iter().map(rot).collect();
    let c = conforming_tetrahedralization(
        &s.points,
        &s.surface,
        &s.markers,
        &ConformingOptions::default(),
    )
    .unwrap();
    assert!(c.complete, "{} faces missing", c.missing_faces);
    let vol: f64 = c.tets.iter().map(|w| vol6(&c.points, w) / 6.0).sum();
    assert!(c.tets.iter().all(|w| vol6(&c.points, w) > 0.0));
    assert!(
        (vol - s.volume).abs() < 1e-9 * s.volume,
        "volume {vol} vs {}",
        s.volume
    );
    println!(
        "rotated frame: steiner {} tets {} boundary {}",
        c.steiner_points,
        c.tets.len(),
        c.boundary.len()
    );
}

/// A box with a closed void inside (two surface shells): the parity flood fill must leave the
/// void empty. Euler characteristic of a ball with a hole: 2.
#[test]
fn hollow_box_conforms() {
    let s = voxels(
        [5, 5, 5],
        1.0,
        &|i, j, k| !(i == 2 && j == 2 && k == 2),
        300,
        false,
        2,
    );
    let c = check("hollow box", &s, &ConformingOptions::default());
    assert!(c.complete);
}

/// A solid large enough for the kernel's parallel rounds (35^3 grid points, a last round of
/// 37.5k): complete recovery, and the same bytes on 1 and 2 threads.
#[test]
fn large_grid_cube_conforms_whatever_the_thread_count() {
    let s = voxels([34, 34, 34], 1.0 / 34.0, &|_, _, _| true, 0, true, 1);
    assert!(s.points.len() * 7 / 8 >= 1 << 15);
    let o = ConformingOptions::default();
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| check("cube 34^3 grid", &s, &o))
    };
    let one = run(1);
    assert_eq!(one, run(2));
}
