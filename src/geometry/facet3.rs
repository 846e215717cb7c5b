//! One facet of a 3D domain checked and triangulated: its loops (enough distinct vertices, a
//! non-zero area, planar within the tolerance), then the 2D polygon it projects to (exactly:
//! a coordinate is dropped, never rounded) validated as a `Domain2`, its holes turned against
//! its outline, and a constrained Delaunay triangulation of it over its own vertices.

use super::domain::Domain2;
use super::polygon::signed_area;
use super::triangulation::IndexedPoint;
use crate::{Error, Result};

/// A facet as checked: loops with holes against the outline, the outline's unit normal (its
/// right-hand one) and its triangles over its own vertices, oriented like the outline.
pub(crate) struct Checked {
    pub(crate) loops: Vec<Vec<u32>>,
    pub(crate) normal: [f64; 3],
    pub(crate) triangles: Vec<[u32; 3]>,
}

/// The coordinate axis a facet of normal `n` is projected along (its largest component), and
/// the in-plane axes, cyclic so the projection keeps the orientation when `n[axis] > 0`.
pub(crate) fn projection_axes(n: [f64; 3]) -> [usize; 3] {
    let ax = (0..3)
        .max_by(|&a, &b| n[a].abs().total_cmp(&n[b].abs()).then(b.cmp(&a)))
        .unwrap_or(2);
    [ax, (ax + 1) % 3, (ax + 2) % 3]
}

/// Checks facet `f` (its loops of indices into `vertices`) and triangulates it; `tol` is the
/// largest distance of a vertex from the facet's plane.
pub(crate) fn check_facet(
    vertices: &[[f64; 3]],
    f: usize,
    mut loops: Vec<Vec<u32>>,
    tol: f64,
) -> Result<Checked> {
    if loops.is_empty() {
        return Err(Error::input(format!("facet {f}: no loop")));
    }
    let mut seen: Vec<(u32, usize)> = Vec::new();
    for (l, lp) in loops.iter().enumerate() {
        if lp.len() < 3 {
            return Err(Error::input(format!(
                "facet {f}: loop {l} has {} vertices; a loop needs at least 3",
                lp.len()
            )));
        }
        for &v in lp {
            if v as usize >= vertices.len() {
                return Err(Error::input(format!(
                    "facet {f}: vertex {v} does not exist (the surface has {} vertices)",
                    vertices.len()
                )));
            }
            seen.push((v, l));
        }
    }
    seen.sort_unstable();
    if let Some(w) = seen.windows(2).find(|w| w[0].0 == w[1].0) {
        let (v, a, b) = (w[0].0, w[0].1, w[1].1);
        return Err(Error::input(if a == b {
            format!("facet {f}: vertex {v} appears twice in loop {a} (a degenerate facet)")
        } else {
            format!("facet {f}: vertex {v} is on loops {a} and {b}")
        }));
    }
    let n = newell(vertices, &loops[0]);
    let len = norm(n);
    let pts = loops[0].iter().map(|&v| vertices[v as usize]);
    let (lo, hi) = pts.fold(
        ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]),
        |(mut lo, mut hi), p| {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
            (lo, hi)
        },
    );
    let diam = norm(sub(hi, lo));
    // an area below 1e-14 of the facet's squared diameter is rounding on collinear points
    if !(len > 1e-14 * diam * diam) {
        return Err(Error::input(format!("facet {f} is degenerate (zero area)")));
    }
    let unit = n.map(|x| x / len);
    let ol = &loops[0];
    let mut c = [0.0; 3];
    for &v in ol {
        for k in 0..3 {
            c[k] += vertices[v as usize][k] / ol.len() as f64;
        }
    }
    for lp in &loops {
        for &v in lp {
            let d = dot(sub(vertices[v as usize], c), unit);
            if d.abs() > tol {
                return Err(Error::input(format!(
                    "facet {f} is not planar: vertex {v} lies {:.3e} off its plane (tolerance {tol:.1e})",
                    d.abs()
                )));
            }
        }
    }
    if loops.len() == 1 && loops[0].len() == 3 {
        // a triangle of distinct corners and non-zero area is a simple polygon, its own
        // triangulation: no 2D domain or constrained triangulation (an STL of 2e5 facets
        // took 4.9 s with them)
        let t = [loops[0][0], loops[0][1], loops[0][2]];
        return Ok(Checked {
            loops,
            normal: unit,
            triangles: vec![t],
        });
    }
    let [ax, i, j] = projection_axes(unit);
    let flat = |lp: &[u32]| -> Vec<[f64; 2]> {
        lp.iter()
            .map(|&v| [vertices[v as usize][i], vertices[v as usize][j]])
            .collect()
    };
    let flats: Vec<Vec<[f64; 2]>> = loops.iter().map(|l| flat(l)).collect();
    let names: Vec<String> = (0..loops.len())
        .map(|l| {
            if l == 0 {
                format!("facet {f} outline")
            } else {
                format!("facet {f} hole {}", l - 1)
            }
        })
        .collect();
    let marks = flats.iter().map(|l| vec![0; l.len()]).collect();
    Domain2::from_named_loops(flats.clone(), marks, &names)?;
    let outline_ccw = signed_area(&flats[0]) > 0.0;
    for (l, lp) in loops.iter_mut().enumerate().skip(1) {
        if (signed_area(&flats[l]) > 0.0) == outline_ccw {
            lp.reverse();
        }
    }
    let mut triangles = triangulate(vertices, &loops, i, j)?;
    if unit[ax] < 0.0 {
        for t in &mut triangles {
            t.swap(1, 2);
        }
    }
    Ok(Checked {
        loops,
        normal: unit,
        triangles,
    })
}

/// The constrained Delaunay triangulation of the loops projected on axes `i`, `j`, keeping the
/// triangles the loops enclose by parity (a flood from the hull toggling at every loop edge);
/// counter-clockwise in the projection, over the loops' own vertex indices.
fn triangulate(
    vertices: &[[f64; 3]],
    loops: &[Vec<u32>],
    i: usize,
    j: usize,
) -> Result<Vec<[u32; 3]>> {
    use spade::{ConstrainedDelaunayTriangulation, Triangulation};
    let ids: Vec<u32> = loops.iter().flatten().copied().collect();
    let pts: Vec<IndexedPoint> = ids
        .iter()
        .map(|&v| IndexedPoint {
            p: [vertices[v as usize][i], vertices[v as usize][j]],
            index: v,
        })
        .collect();
    let internal = |e: &dyn std::fmt::Debug| Error::internal(format!("facet triangulation: {e:?}"));
    let mut cdt = ConstrainedDelaunayTriangulation::<IndexedPoint>::bulk_load(pts)
        .map_err(|e| internal(&e))?;
    let mut handle = std::collections::BTreeMap::new();
    for v in cdt.vertices() {
        handle.insert(v.data().index, v.fix());
    }
    for lp in loops {
        for k in 0..lp.len() {
            let (a, b) = (handle[&lp[k]], handle[&lp[(k + 1) % lp.len()]]);
            if cdt.try_add_constraint(a, b).is_empty() {
                return Err(internal(&"a loop edge crosses another"));
            }
        }
    }
    let nf = cdt.num_all_faces();
    let mut side = vec![0u8; nf];
    let mut stack = Vec::new();
    for f in cdt.inner_faces() {
        for e in f.adjacent_edges() {
            if e.rev().face().is_outer() && side[f.fix().index()] == 0 {
                side[f.fix().index()] = 1 + cdt.is_constraint_edge(e.as_undirected().fix()) as u8;
                stack.push(f);
            }
        }
    }
    while let Some(f) = stack.pop() {
        let here = side[f.fix().index()] == 2;
        for e in f.adjacent_edges() {
            if let Some(g) = e.rev().face().as_inner() {
                let slot = &mut side[g.fix().index()];
                if *slot == 0 {
                    *slot = 1 + (here ^ cdt.is_constraint_edge(e.as_undirected().fix())) as u8;
                    stack.push(g);
                }
            }
        }
    }
    Ok(cdt
        .inner_faces()
        .filter(|f| side[f.fix().index()] == 2)
        .map(|f| f.vertices().map(|v| v.data().index))
        .collect())
}

/// Newell's vector area of a loop: its direction is the right-hand normal, its length the area.
pub(crate) fn newell(v: &[[f64; 3]], l: &[u32]) -> [f64; 3] {
    let mut n = [0.0; 3];
    let o = v[l[0] as usize];
    for i in 1..l.len().saturating_sub(1) {
        let c = cross(sub(v[l[i] as usize], o), sub(v[l[i + 1] as usize], o));
        for k in 0..3 {
            n[k] += 0.5 * c[k];
        }
    }
    n
}

pub(crate) fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
pub(crate) fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
pub(crate) fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
pub(crate) fn norm(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}
