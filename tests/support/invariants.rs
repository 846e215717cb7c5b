//! The invariants every mesh of a domain must keep, computed here independently of the mesher
//! (only the exact predicates are shared): conforming to the boundary with each boundary
//! piece's marker, the domain's measure, no inverted or flat element, no node outside, every
//! input vertex a node. The property tests (tests/prop_*.rs) run them on random inputs.

#![allow(dead_code)]

use bubblemesh::geometry::predicates::{orient2d, orient3d};
use bubblemesh::geometry::{Domain2, Domain3};
use bubblemesh::{Mesh2, Mesh3};
use std::collections::HashMap;

/// Relative tolerance on measures (area, volume, lengths covered).
pub const MEASURE_TOL: f64 = 1e-9;

/// The signed area of a closed polygon (shoelace), positive counter-clockwise.
pub fn polygon_area(p: &[[f64; 2]]) -> f64 {
    let n = p.len();
    0.5 * (0..n)
        .map(|i| {
            let (a, b) = (p[i], p[(i + 1) % n]);
            a[0] * b[1] - a[1] * b[0]
        })
        .sum::<f64>()
}

fn close(got: f64, want: f64, what: &str) -> Result<(), String> {
    if (got - want).abs() <= MEASURE_TOL * want.abs() {
        Ok(())
    } else {
        Err(format!(
            "{what}: {got} against {want} (relative {:.2e})",
            (got - want).abs() / want.abs()
        ))
    }
}

/// A 2D mesh of `domain`, whose exact area is `area` (from the generator's own polygons).
pub fn check_2d(domain: &Domain2, mesh: &Mesh2, area: f64) -> Result<(), String> {
    // The library's own check first: arrays, exact counter-clockwise triangles (so none flat),
    // conforming and manifold, the boundary elements exactly the free edges, directed.
    mesh.sanity_check()?;
    let mut total = 0.0;
    for t in mesh.elements() {
        let [a, b, c] = [t[0], t[1], t[2]].map(|v| mesh.nodes[v as usize]);
        if orient2d(a, b, c) <= 0.0 {
            return Err(format!("triangle {t:?} is not positive"));
        }
        total += 0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]));
    }
    close(total, area, "area")?;
    inside_with_every_vertex(&mesh.nodes, &domain.vertices, |p| {
        domain.contains(p) || domain.boundary_distance(p, 1.0) < 1e-12
    })?;
    // Each boundary edge lies on one input segment and carries its marker; together they
    // cover every segment's length.
    let mut covered = vec![0.0; domain.segments.len()];
    for (k, e) in mesh.boundary_elements().enumerate() {
        let (p, q) = (mesh.nodes[e[0] as usize], mesh.nodes[e[1] as usize]);
        let on = domain.segments.iter().position(|s| {
            let len = dist2(s.a, s.b);
            let off = |x: [f64; 2]| orient2d(s.a, s.b, x).abs() / len;
            let t = |x: [f64; 2]| {
                ((x[0] - s.a[0]) * (s.b[0] - s.a[0]) + (x[1] - s.a[1]) * (s.b[1] - s.a[1]))
                    / (len * len)
            };
            let inside = |x: [f64; 2]| (-1e-12..=1.0 + 1e-12).contains(&t(x));
            off(p) < 1e-12 * len && off(q) < 1e-12 * len && inside(p) && inside(q)
        });
        let Some(s) = on else {
            return Err(format!(
                "boundary edge {k} {p:?}-{q:?} lies on no input segment"
            ));
        };
        if mesh.boundary_markers[k] != domain.segments[s].marker {
            return Err(format!(
                "boundary edge {k} on segment {s} has marker {} instead of {}",
                mesh.boundary_markers[k], domain.segments[s].marker
            ));
        }
        covered[s] += dist2(p, q);
    }
    for (s, seg) in domain.segments.iter().enumerate() {
        close(
            covered[s],
            dist2(seg.a, seg.b),
            &format!("segment {s} covered"),
        )?;
    }
    Ok(())
}

/// Every node inside (or on the boundary, by `inside`), and every input vertex a node, exactly.
fn inside_with_every_vertex<const D: usize>(
    nodes: &[[f64; D]],
    vertices: &[[f64; D]],
    inside: impl Fn([f64; D]) -> bool,
) -> Result<(), String> {
    if let Some(i) = nodes.iter().position(|p| !inside(*p)) {
        return Err(format!("node {i} {:?} is outside the domain", nodes[i]));
    }
    let bits: std::collections::HashSet<[u64; D]> =
        nodes.iter().map(|p| p.map(f64::to_bits)).collect();
    match vertices
        .iter()
        .find(|v| !bits.contains(&v.map(f64::to_bits)))
    {
        Some(v) => Err(format!("input vertex {v:?} is no mesh node")),
        None => Ok(()),
    }
}

fn dist2(a: [f64; 2], b: [f64; 2]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// A 3D mesh of `domain`, whose exact volume is `volume` and whose facets have the exact areas
/// `facet_areas`, (marker, area) pairs (both from the generator's own solid); facet markers
/// must be distinct, so that a marker names its facet.
pub fn check_3d(
    domain: &Domain3,
    mesh: &Mesh3,
    volume: f64,
    facet_areas: &[(i32, f64)],
) -> Result<(), String> {
    let n = mesh.nodes.len();
    if !mesh.elements.len().is_multiple_of(4) || !mesh.boundary.len().is_multiple_of(3) {
        return Err("element or boundary arrays are not whole simplices".into());
    }
    if mesh.boundary_markers.len() != mesh.n_boundary() {
        return Err("one boundary marker per boundary triangle".into());
    }
    if let Some(v) = mesh
        .elements
        .iter()
        .chain(&mesh.boundary)
        .find(|&&v| v as usize >= n)
    {
        return Err(format!("node index {v} out of range ({n} nodes)"));
    }
    // Positive tets, exactly (orient3d < 0 is a positive volume by the kernel's convention);
    // their volumes sum to the solid's.
    let mut total = 0.0;
    let mut used = vec![false; n];
    for (k, t) in mesh.elements.chunks(4).enumerate() {
        let p = [0, 1, 2, 3].map(|i| mesh.nodes[t[i] as usize]);
        if orient3d(p[0], p[1], p[2], p[3]) >= 0.0 {
            return Err(format!("tet {k} {t:?} is inverted or flat"));
        }
        total += dot(cross(sub(p[1], p[0]), sub(p[2], p[0])), sub(p[3], p[0])) / 6.0;
        for &v in t {
            used[v as usize] = true;
        }
    }
    close(total, volume, "volume")?;
    if let Some(v) = used.iter().position(|u| !u) {
        return Err(format!("node {v} is in no tet"));
    }
    inside_with_every_vertex(&mesh.nodes, &domain.vertices, |p| {
        domain.contains(p) || domain.boundary_distance(p, 1.0) < 1e-12
    })?;
    // Conforming and manifold: each face of a tet, as an oriented triangle, is in at most one
    // tet; a face seen once is a boundary triangle of the same orientation, and every
    // boundary triangle is such a face.
    let key = |f: [u32; 3]| {
        let mut s = f;
        s.sort_unstable();
        s
    };
    let mut faces: HashMap<[u32; 3], Vec<[u32; 3]>> = HashMap::new();
    for t in mesh.elements.chunks(4) {
        // Outward faces of a positive tet (a, b, c, d): b c d, a d c, a b d, a c b.
        for f in [
            [t[1], t[2], t[3]],
            [t[0], t[3], t[2]],
            [t[0], t[1], t[3]],
            [t[0], t[2], t[1]],
        ] {
            faces.entry(key(f)).or_default().push(f);
        }
    }
    let mut free: HashMap<[u32; 3], [u32; 3]> = HashMap::new();
    for (k, fs) in &faces {
        match fs.len() {
            1 => {
                free.insert(*k, fs[0]);
            }
            2 if !same_turn(fs[0], fs[1]) => {}
            c => return Err(format!("face {k:?} is in {c} tets the same way or more")),
        }
    }
    if free.len() != mesh.n_boundary() {
        return Err(format!(
            "{} free faces against {} boundary triangles",
            free.len(),
            mesh.n_boundary()
        ));
    }
    let mut areas = vec![0.0; domain.facets.len()];
    for (b, t) in mesh.boundary.chunks(3).enumerate() {
        let t = [t[0], t[1], t[2]];
        match free.get(&key(t)) {
            Some(f) if same_turn(*f, t) => {}
            Some(_) => return Err(format!("boundary triangle {b} {t:?} faces inward")),
            None => return Err(format!("boundary triangle {b} {t:?} is no free face")),
        }
        let marker = mesh.boundary_markers[b];
        let Some(f) = domain.facets.iter().position(|f| f.marker == marker) else {
            return Err(format!(
                "boundary triangle {b} has marker {marker}, no facet's"
            ));
        };
        let fr = domain.facet_frame(f);
        let p = t.map(|v| mesh.nodes[v as usize]);
        for x in &p {
            let off = dot(sub(*x, fr.origin), fr.normal).abs();
            if off > 1e-9 {
                return Err(format!(
                    "boundary triangle {b} (marker {marker}) is {off:.1e} off its facet's plane"
                ));
            }
        }
        let a = 0.5 * dot(cross(sub(p[1], p[0]), sub(p[2], p[0])), fr.normal);
        if a <= 0.0 {
            return Err(format!(
                "boundary triangle {b} turns against its facet's normal"
            ));
        }
        areas[f] += a;
    }
    if facet_areas.len() != domain.facets.len() {
        return Err(format!(
            "{} facets, {} expected",
            domain.facets.len(),
            facet_areas.len()
        ));
    }
    for &(marker, want) in facet_areas {
        let Some(f) = domain.facets.iter().position(|f| f.marker == marker) else {
            return Err(format!("no facet has marker {marker}"));
        };
        close(
            areas[f],
            want,
            &format!("facet {f} (marker {marker}) covered"),
        )?;
    }
    Ok(())
}

/// True when two triangles of the same three vertices turn the same way.
fn same_turn(a: [u32; 3], b: [u32; 3]) -> bool {
    (0..3).any(|r| [a[r], a[(r + 1) % 3], a[(r + 2) % 3]] == b)
}
