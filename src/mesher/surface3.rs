//! The surface bubbles of the 3D mesher (the paper's section 2, steps 1-3): bubbles on every
//! feature edge first, placed in 1D from h and shared by the edge's two facets, then each planar
//! facet packed by the 2D mesher in its own plane with those bubbles as its fixed outline, and
//! lifted back to space: a closed triangulation of the boundary that the interior is built on.

use super::d2::mesh_2d;
use crate::geometry::{Domain2, Domain3};
use crate::packing::tunables::{EDGE_STEP, MIN_EDGE_STEP};
use crate::packing::{Bubbles, Constraint, PackingParams, PackingReport};
use crate::size::SizeField;
use crate::{Error, Result};
use rayon::prelude::*;
use std::collections::BTreeMap;
use std::sync::Arc;
use std::time::Instant;

/// The packed surface: its bubbles and their triangulation.
#[derive(Clone, Debug, Default)]
pub struct SurfaceMesh {
    /// The domain's vertices first (`Fixed`, bubble i is vertex i), then the curve bubbles
    /// (`Edge(e)`, e indexing `domain.edges`, edge by edge from `ends[0]` to `ends[1]`), then
    /// each facet's inner bubbles (`Face(f)`), facet by facet, then the mirror images across
    /// notches (`NOTCH_GAP`).
    pub bubbles: Bubbles<3>,
    /// Triangles over the bubble indices, outward (the right-hand normal points out of the
    /// domain), facet by facet.
    pub triangles: Vec<[u32; 3]>,
    /// The marker of each triangle's facet.
    pub markers: Vec<i32>,
    /// The facet (index into `domain.facets`) of each triangle.
    pub facet_of: Vec<u32>,
}

/// What packing the surface did.
#[derive(Clone, Debug, Default)]
pub struct SurfaceReport {
    /// Corner bubbles (the domain's vertices).
    pub corners: usize,
    /// Bubbles on the feature edges, corners excluded.
    pub curve: usize,
    /// Bubbles inside the facets.
    pub face: usize,
    /// Surface triangles.
    pub triangles: usize,
    /// The facets' packing reports summed (counts and seconds added; `stable` and `converged`
    /// true when every facet's is; `final_velocity` the largest).
    pub packing: PackingReport,
    /// Wall seconds of the whole surface, curves and facets.
    pub seconds: f64,
    /// Smallest radius ratio q = 2 r_in / r_circ of the surface triangles.
    pub q_min: f64,
    /// Mean q of the surface triangles.
    pub q_mean: f64,
    /// The fraction of the surface's edges whose length is within [0.7, 1.4] h(midpoint).
    pub edges_in_band: f64,
    /// Facet bubbles mirrored across sharp re-entrant edges (`NOTCH_GAP`).
    pub mirrored: usize,
}

/// A re-entrant feature edge whose gap (360 degrees less the dihedral angle inside) is under
/// this many degrees is a notch: its two facets' bubbles face each other across the gap, and
/// the conforming recovery's midpoint splits, which need an empty sphere through each surface
/// triangle, refine towards the edge without end (a 9.5-degree notch spent 10^6 Steiner
/// points; 20 and 28 degrees recovered). Within a band of the edge, the second facet's
/// bubbles are replaced by the mirror images of the first's across the bisector plane, both
/// facets re-triangulated by constrained Delaunay: the sphere through a triangle and its mirror
/// image is then empty on the gap's side, the 3D analogue of the 2D concentric corner bubbles.
pub const NOTCH_GAP: f64 = 60.0;

/// The mirrored band reaches this many h from the notch's edge, and at least NOTCH_REACH / sin
/// (gap) h: where the facets are closer than about h across the gap.
const NOTCH_BAND: f64 = 2.5;
const NOTCH_REACH: f64 = 1.5;

/// Packs the surface of `domain` under `size`: the curve bubbles of every feature edge, then
/// every facet in parallel (the results gathered in facet order, so the output does not depend
/// on the thread count). `progress` hears the phases.
pub fn pack_surface(
    domain: &Domain3,
    size: &SizeField,
    params: &PackingParams,
    progress: &mut dyn FnMut(&str),
) -> Result<(SurfaceMesh, SurfaceReport)> {
    let t = Instant::now();
    progress("surface: curve bubbles");
    let mut b = Bubbles::<3>::default();
    for (i, v) in domain.vertices.iter().enumerate() {
        let h = size
            .h_checked(v)
            .map_err(|e| e.context(format!("vertex {i}")))?;
        b.push(*v, 0.5 * h, Constraint::Fixed);
    }
    // each edge's bubbles, from ends[0] to ends[1], corners excluded
    let mut curve: Vec<std::ops::Range<u32>> = Vec::with_capacity(domain.edges.len());
    let mut edge_of = BTreeMap::new();
    for (e, edge) in domain.edges.iter().enumerate() {
        let [a, z] = edge.ends.map(|v| domain.vertices[v as usize]);
        let pts = curve_points(a, z, size, params.max_bubbles).map_err(|err| {
            err.context(format!(
                "edge {e} (vertices {}-{})",
                edge.ends[0], edge.ends[1]
            ))
        })?;
        let start = b.len() as u32;
        for p in pts {
            b.push(p, 0.5 * size.h_checked(&p)?, Constraint::Edge(e as u32));
        }
        curve.push(start..b.len() as u32);
        edge_of.insert(edge.ends, e);
    }
    let n_curve = b.len() - domain.vertices.len();
    if b.len() > params.max_bubbles {
        return Err(Error::input(format!(
            "size: h asks for more than packing.max_bubbles = {} bubbles on the feature edges",
            params.max_bubbles
        )));
    }

    // every facet's loops through its corners and curve bubbles, as bubble indices
    let mut loops: Vec<Vec<Vec<u32>>> = Vec::with_capacity(domain.facets.len());
    for (f, facet) in domain.facets.iter().enumerate() {
        let mut facet_loops = Vec::with_capacity(facet.loops.len());
        for l in &facet.loops {
            let mut out = Vec::new();
            for i in 0..l.len() {
                let (p, q) = (l[i], l[(i + 1) % l.len()]);
                out.push(p);
                let Some(&e) = edge_of.get(&[p.min(q), p.max(q)]) else {
                    return Err(Error::input(format!(
                        "facet {f}: its edge {p}-{q} is no feature edge of the domain"
                    )));
                };
                let r = curve[e].clone();
                if p < q {
                    out.extend(r);
                } else {
                    out.extend(r.rev());
                }
            }
            facet_loops.push(out);
        }
        loops.push(facet_loops);
    }

    progress(&format!("surface: packing {} facets", domain.facets.len()));
    let base = Arc::new(size.clone());
    let facet_params = PackingParams {
        // the 3D field is what was asked: the 2D feature sizes would read the subdivided
        // outline's short segments as small features
        features: false,
        edge_bubbles: false,
        // each facet's own field, not the one the caller estimated
        estimated_bubbles: None,
        trace: false,
        ..params.clone()
    };
    let facets: Vec<Result<FacetMesh>> = (0..domain.facets.len())
        .into_par_iter()
        .map(|f| pack_facet(domain, f, &loops[f], &b.pos, &base, &facet_params))
        .collect();

    let mut mesh = SurfaceMesh::default();
    let mut report = SurfaceReport {
        corners: domain.vertices.len(),
        curve: n_curve,
        ..Default::default()
    };
    report.packing.stable = true;
    report.packing.converged = true;
    for (f, fm) in facets.into_iter().enumerate() {
        let fm = fm?;
        let boundary: Vec<u32> = loops[f].concat();
        let first = b.len() as u32;
        for p in &fm.inner {
            let h = size.h_checked(p)?;
            b.push(*p, 0.5 * h, Constraint::Face(f as u32));
        }
        let nb = boundary.len() as u32;
        let to_global = |v: u32| match v < nb {
            true => boundary[v as usize],
            false => first + v - nb,
        };
        for t in &fm.triangles {
            mesh.triangles.push(t.map(to_global));
            mesh.markers.push(domain.facets[f].marker);
            mesh.facet_of.push(f as u32);
        }
        add_report(&mut report.packing, &fm.packing);
    }
    mesh.bubbles = b;
    report.mirrored = mirror_notches(domain, &mut mesh, &loops, size)?;
    report.face = mesh.bubbles.len() - report.corners - report.curve;
    report.triangles = mesh.triangles.len();
    let (q_min, q_mean) = quality(&mesh);
    report.q_min = q_min;
    report.q_mean = q_mean;
    report.edges_in_band = edges_in_band(&mesh, size);
    report.seconds = t.elapsed().as_secs_f64();
    Ok((mesh, report))
}

/// Mirrors the facet bubbles across every notch (see [`NOTCH_GAP`]) and re-triangulates the
/// two facets of each; returns the bubbles mirrored. A facet already mirrored onto by one notch
/// keeps its bubbles for the next (its first notch wins).
fn mirror_notches(
    domain: &Domain3,
    mesh: &mut SurfaceMesh,
    loops: &[Vec<Vec<u32>>],
    size: &SizeField,
) -> Result<usize> {
    let mut touched = vec![false; domain.facets.len()];
    let mut mirrored = 0;
    for e in 0..domain.edges.len() {
        let gap = 360.0 - domain.edge_dihedral(e);
        if !(gap < NOTCH_GAP) {
            continue;
        }
        let [fa, fb] = domain.edges[e].facets.map(|f| f as usize);
        if touched[fa] || touched[fb] {
            continue;
        }
        touched[fa] = true;
        touched[fb] = true;
        let [a, z] = domain.edges[e].ends.map(|v| domain.vertices[v as usize]);
        let mid = std::array::from_fn(|k| 0.5 * (a[k] + z[k]));
        let h = [a, mid, z]
            .iter()
            .map(|p| size.h_checked(p))
            .collect::<Result<Vec<f64>>>()?
            .into_iter()
            .fold(0.0f64, f64::max);
        let band = h * NOTCH_BAND.max(NOTCH_REACH / gap.to_radians().sin());
        let (na, nb) = (domain.facets[fa].normal, domain.facets[fb].normal);
        let d = sub3(na, nb);
        let l = dot3(d, d).sqrt();
        let m = d.map(|x| x / l);
        let reflect = |p: [f64; 3]| {
            let s = 2.0 * dot3(sub3(p, a), m);
            std::array::from_fn(|k| p[k] - s * m[k])
        };
        let frame_b = domain.facet_frame(fb);
        let b_loops: Vec<Vec<[f64; 2]>> = domain.facets[fb]
            .loops
            .iter()
            .map(|l| {
                l.iter()
                    .map(|&v| frame_b.to_plane(domain.vertices[v as usize]))
                    .collect()
            })
            .collect();
        let bub = &mesh.bubbles;
        let on = |i: usize, f: usize| bub.constraint[i] == Constraint::Face(f as u32);
        let near = |p: [f64; 3]| segment_distance(p, a, z);
        let remove: Vec<bool> = (0..bub.len())
            .map(|i| on(i, fb) && near(bub.pos[i]) < band + 0.5 * h)
            .collect();
        let mut images = Vec::new();
        for i in 0..bub.len() {
            if !on(i, fa) || !(near(bub.pos[i]) < band) {
                continue;
            }
            let q = reflect(bub.pos[i]);
            let hq = size.h_checked(&q)?;
            // inside facet B, clear of its other edges
            let q2 = frame_b.to_plane(q);
            let mut inside = false;
            let mut clear = f64::INFINITY;
            for lp in &b_loops {
                inside ^= crate::geometry::point_in_loop(q2, lp);
                for k in 0..lp.len() {
                    let (u, w) = (lp[k], lp[(k + 1) % lp.len()]);
                    let c = crate::geometry::closest_on_segment(u, w, q2);
                    clear = clear.min(crate::geometry::dist2(q2, c).sqrt());
                }
            }
            if inside && clear > 0.4 * hq {
                images.push((q, 0.5 * hq));
            }
        }
        // drop the removed bubbles, renumber, then add the images
        let mut new_index = vec![u32::MAX; bub.len()];
        let mut kept = Bubbles::<3>::default();
        for i in 0..bub.len() {
            if !remove[i] {
                new_index[i] = kept.len() as u32;
                kept.push(bub.pos[i], bub.radius[i], bub.constraint[i]);
            }
        }
        mirrored += images.len();
        for (q, r) in images {
            kept.push(q, r, Constraint::Face(fb as u32));
        }
        mesh.bubbles = kept;
        let mut tris = Vec::with_capacity(mesh.triangles.len());
        let mut markers = Vec::with_capacity(mesh.triangles.len());
        let mut facet_of = Vec::with_capacity(mesh.triangles.len());
        for f in 0..domain.facets.len() {
            let new: Vec<[u32; 3]> = if f == fa || f == fb {
                retriangulate(domain, f, &loops[f], &mesh.bubbles)?
            } else {
                (0..mesh.triangles.len())
                    .filter(|&k| mesh.facet_of[k] as usize == f)
                    .map(|k| mesh.triangles[k].map(|v| new_index[v as usize]))
                    .collect()
            };
            for t in new {
                tris.push(t);
                markers.push(domain.facets[f].marker);
                facet_of.push(f as u32);
            }
        }
        mesh.triangles = tris;
        mesh.markers = markers;
        mesh.facet_of = facet_of;
    }
    Ok(mirrored)
}

/// Facet `f`'s constrained Delaunay triangulation of its loops' bubbles (`loops`, the corners
/// and curve bubbles, which keep their indices) and its inner bubbles, outward.
fn retriangulate(
    domain: &Domain3,
    f: usize,
    loops: &[Vec<u32>],
    bubbles: &Bubbles<3>,
) -> Result<Vec<[u32; 3]>> {
    let frame = domain.facet_frame(f);
    let mut global: Vec<u32> = Vec::new();
    let mut cons = Vec::new();
    for l in loops {
        let start = global.len() as u32;
        for k in 0..l.len() as u32 {
            cons.push([start + k, start + (k + 1) % l.len() as u32]);
        }
        global.extend_from_slice(l);
    }
    global.extend(
        (0..bubbles.len() as u32)
            .filter(|&i| bubbles.constraint[i as usize] == Constraint::Face(f as u32)),
    );
    let pts: Vec<[f64; 2]> = global
        .iter()
        .map(|&i| frame.to_plane(bubbles.pos[i as usize]))
        .collect();
    let tris = crate::delaunay::d2::constrained_delaunay_inside(&pts, &cons).map_err(|e| {
        e.context(format!(
            "facet {f}: its triangulation after mirroring a notch"
        ))
    })?;
    // counter-clockwise in the facet's frame is outward (u x v is the outward normal)
    Ok(tris
        .into_iter()
        .map(|t| t.map(|v| global[v as usize]))
        .collect())
}

fn sub3(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn dot3(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// The distance from `p` to the segment a-z.
fn segment_distance(p: [f64; 3], a: [f64; 3], z: [f64; 3]) -> f64 {
    let (t, w) = (sub3(z, a), sub3(p, a));
    let u = (dot3(w, t) / dot3(t, t)).clamp(0.0, 1.0);
    let c = sub3(p, std::array::from_fn(|k| a[k] + u * t[k]));
    dot3(c, c).sqrt()
}

/// One facet's packing: the bubbles inside it (in space) and its triangles over local indices,
/// the loops' bubbles first (in loop order), then the inner ones.
struct FacetMesh {
    inner: Vec<[f64; 3]>,
    triangles: Vec<[u32; 3]>,
    packing: PackingReport,
}

/// Packs facet `f` by the 2D mesher in its plane: the loops through its corners and curve
/// bubbles (`loops`, indices into `pos`) are the polygon, every vertex of it a fixed bubble.
fn pack_facet(
    domain: &Domain3,
    f: usize,
    loops: &[Vec<u32>],
    pos: &[[f64; 3]],
    base: &Arc<SizeField>,
    params: &PackingParams,
) -> Result<FacetMesh> {
    let frame = domain.facet_frame(f);
    let marker = domain.facets[f].marker;
    let plane: Vec<Vec<[f64; 2]>> = loops
        .iter()
        .map(|l| l.iter().map(|&i| frame.to_plane(pos[i as usize])).collect())
        .collect();
    let markers = loops.iter().map(|l| vec![marker; l.len()]).collect();
    let names: Vec<String> = (0..loops.len())
        .map(|k| format!("facet {f} loop {k}"))
        .collect();
    let d2 = Domain2::from_named_loops(plane, markers, &names)?;
    let size = SizeField::on_plane(base.clone(), frame);
    let out =
        mesh_2d(&d2, &size, params, |_: &str| {}).map_err(|e| e.context(format!("facet {f}")))?;
    let nb = d2.vertices.len();
    let nodes = &out.mesh.nodes;
    // the mesher keeps its corner bubbles first and in order (they are fixed, never dropped)
    if nodes.len() < nb || nodes[..nb] != d2.vertices[..] {
        return Err(Error::internal(format!(
            "facet {f}: the 2D mesh does not start with its outline's vertices"
        )));
    }
    let inner = nodes[nb..].iter().map(|&q| frame.to_space(q)).collect();
    let triangles = out
        .mesh
        .elements
        .chunks_exact(3)
        .map(|t| [t[0], t[1], t[2]])
        .collect();
    Ok(FacetMesh {
        inner,
        triangles,
        packing: out.packing,
    })
}

/// The points between `a` and `b` at equal steps of the integral of 1/h along the segment
/// (trapezoids of a fraction [`EDGE_STEP`] of the local h): n = max(1, round(∫ ds / h))
/// intervals. This 1D placement is exact, so no dynamics follow. Measured where h varies along
/// the edges, each interval against h at its middle: 0.95-1.09 on the unit cube with
/// h = 0.02 + 0.18 x + 0.02 (y + z), 0.995-1.075 with h = 0.01 + 0.3 x^2 (|grad h| up to 0.6),
/// 0.93-1.00 on lblock's graded L; the facets' packing needs no more from its outline.
fn curve_points(
    a: [f64; 3],
    b: [f64; 3],
    size: &SizeField,
    max_bubbles: usize,
) -> Result<Vec<[f64; 3]>> {
    let d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
    let at = |t: f64| [a[0] + t * d[0], a[1] + t * d[1], a[2] + t * d[2]];
    let mut table = vec![(0.0, 0.0)];
    let (mut t, mut inv) = (0.0, 1.0 / size.h_checked(&a)?);
    while t < 1.0 {
        let dt = (EDGE_STEP / (inv * len)).min(1.0 - t).max(MIN_EDGE_STEP);
        let t2 = (t + dt).min(1.0);
        let inv2 = 1.0 / size.h_checked(&if t2 == 1.0 { b } else { at(t2) })?;
        let acc = table.last().unwrap().1 + 0.5 * (inv + inv2) * (t2 - t) * len;
        table.push((t2, acc));
        (t, inv) = (t2, inv2);
        if table.len() > 4 * max_bubbles {
            return Err(Error::input(format!(
                "size: h asks for more than packing.max_bubbles = {max_bubbles} bubbles along one edge"
            )));
        }
    }
    let total = table.last().unwrap().1;
    let n = total.round().max(1.0) as usize;
    let mut out = Vec::with_capacity(n - 1);
    let mut k = 0;
    for m in 1..n {
        let target = total * m as f64 / n as f64;
        while table[k + 1].1 < target {
            k += 1;
        }
        let (t0, s0) = table[k];
        let (t1, s1) = table[k + 1];
        out.push(at(t0 + (t1 - t0) * (target - s0) / (s1 - s0)));
    }
    Ok(out)
}

/// Adds one facet's packing report to the sum.
fn add_report(sum: &mut PackingReport, r: &PackingReport) {
    sum.seeded += r.seeded;
    sum.bubbles += r.bubbles;
    sum.inserted += r.inserted;
    sum.deleted += r.deleted;
    sum.steps += r.steps;
    sum.passes += r.passes;
    sum.controls += r.controls;
    sum.stable &= r.stable;
    sum.last_inserted += r.last_inserted;
    sum.last_deleted += r.last_deleted;
    sum.last_swaps += r.last_swaps;
    sum.final_velocity = sum.final_velocity.max(r.final_velocity);
    sum.converged &= r.converged;
    sum.seconds_seed += r.seconds_seed;
    sum.seconds_relax += r.seconds_relax;
}

/// q = 2 r_in / r_circ = 16 A^2 / (perimeter la lb lc) of a triangle in space (0 when flat).
fn triangle_q(a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> f64 {
    let sub = |p: [f64; 3], q: [f64; 3]| [p[0] - q[0], p[1] - q[1], p[2] - q[2]];
    let len = |p: [f64; 3]| (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
    let (u, v) = (sub(b, a), sub(c, a));
    let n = [
        u[1] * v[2] - u[2] * v[1],
        u[2] * v[0] - u[0] * v[2],
        u[0] * v[1] - u[1] * v[0],
    ];
    let area2 = len(n);
    let (la, lb, lc) = (len(sub(c, b)), len(v), len(u));
    if area2 == 0.0 {
        return 0.0;
    }
    4.0 * area2 * area2 / ((la + lb + lc) * la * lb * lc)
}

/// The smallest and the mean q of the surface triangles.
fn quality(m: &SurfaceMesh) -> (f64, f64) {
    let p = &m.bubbles.pos;
    let q: Vec<f64> = m
        .triangles
        .iter()
        .map(|t| triangle_q(p[t[0] as usize], p[t[1] as usize], p[t[2] as usize]))
        .collect();
    let min = q.iter().copied().fold(f64::INFINITY, f64::min);
    (min, q.iter().sum::<f64>() / q.len().max(1) as f64)
}

/// The fraction of the distinct surface edges of length within [0.7, 1.4] h at the midpoint.
fn edges_in_band(m: &SurfaceMesh, size: &SizeField) -> f64 {
    let mut edges: Vec<[u32; 2]> = m
        .triangles
        .iter()
        .flat_map(|t| (0..3).map(move |k| [t[k], t[(k + 1) % 3]]))
        .filter(|e| e[0] < e[1])
        .collect();
    edges.sort_unstable();
    let p = &m.bubbles.pos;
    let inside = edges
        .iter()
        .filter(|e| {
            let (a, b) = (p[e[0] as usize], p[e[1] as usize]);
            let mid = [0, 1, 2].map(|k| 0.5 * (a[k] + b[k]));
            let l = [0, 1, 2].map(|k| b[k] - a[k]);
            let r = (l[0] * l[0] + l[1] * l[1] + l[2] * l[2]).sqrt() / size.h(&mid);
            (0.7..=1.4).contains(&r)
        })
        .count();
    inside as f64 / edges.len().max(1) as f64
}
