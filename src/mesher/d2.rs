//! The 2D mesher: bubbles on the corners and edges, then inside (packing::seed), relaxed with
//! population control (packing::pack), joined by spade's constrained Delaunay triangulation
//! with the boundary segments enforced (delaunay::d2), then density-weighted ODT smoothing.

use super::{drop_unused_nodes, MeshOutput};
use crate::geometry::{self, Domain2};
use crate::mesh::topology::NodeElements;
use crate::packing::{self, Bubbles, PackingParams, PackingReport};
use crate::size::SizeField;
use crate::{delaunay, Error, Mesh2, Result};
use std::time::Instant;

/// The 2D mesher: seed bubbles (corners, edges, interior), relax them with population control
/// (the paper's Fig. 2), and join their centres by the constrained Delaunay triangulation with
/// the boundary segments enforced; triangles outside the domain or in holes are dropped and each
/// boundary edge carries its segment's marker. `progress` hears each phase by name.
pub fn mesh_2d(
    domain: &Domain2,
    size: &SizeField,
    params: &PackingParams,
    mut progress: impl FnMut(&str),
) -> Result<MeshOutput<2>> {
    let t = Instant::now();
    // Where the geometry has features smaller than h, the size follows them (size::features);
    // elsewhere the field is used as it is.
    // Boundary samples are a small share of the bubbles they call for: at most an eighth.
    let featured = match params.features {
        true => size.with_features_2d(domain, params.grading, params.max_bubbles / 8)?,
        false => None,
    };
    let size = featured.as_ref().unwrap_or(size);
    progress("seeding bubbles");
    let mut bubbles = packing::seed(domain, size, params)?;
    let mut report = PackingReport {
        seconds_seed: t.elapsed().as_secs_f64(),
        ..Default::default()
    };
    packing::pack(
        &mut bubbles,
        domain,
        size,
        params,
        &mut report,
        &mut progress,
    )?;
    progress("triangulating");
    let t = Instant::now();
    packing::remove_coincident(&mut bubbles);
    let mut mesh = triangulate_bubbles(domain, &bubbles)?;
    if params.relax {
        for _ in 0..params.smoothing {
            if !smooth_odt(domain, size, &mut bubbles, &mesh) {
                break;
            }
            mesh = triangulate_bubbles(domain, &bubbles)?;
        }
    }
    Ok(MeshOutput {
        mesh,
        packing: report,
        seconds_triangulate: t.elapsed().as_secs_f64(),
    })
}

/// Joins bubble centres by the constrained Delaunay triangulation of the domain.
pub fn triangulate_bubbles(domain: &Domain2, bubbles: &Bubbles<2>) -> Result<Mesh2> {
    let chains = packing::segment_chains(domain, bubbles);
    let mut constraints = Vec::new();
    for c in &chains {
        for w in c.windows(2) {
            constraints.push([w[0], w[1]]);
        }
    }
    let pts = &bubbles.pos;
    let tris = delaunay::d2::constrained_delaunay_inside(pts, &constraints)?;
    let mut elements = Vec::with_capacity(tris.len() * 3);
    let mut directed = std::collections::HashSet::new();
    for t in tris {
        let [a, b, c] = t.map(|v| pts[v as usize]);
        let t = if geometry::predicates::orient2d(a, b, c) > 0.0 {
            t
        } else {
            [t[0], t[2], t[1]]
        };
        for k in 0..3 {
            directed.insert((t[k], t[(k + 1) % 3]));
        }
        elements.extend_from_slice(&t);
    }
    let mut boundary = Vec::new();
    let mut boundary_markers = Vec::new();
    for (k, c) in chains.iter().enumerate() {
        for w in c.windows(2) {
            let (p, q) = if directed.contains(&(w[0], w[1])) {
                (w[0], w[1])
            } else {
                (w[1], w[0])
            };
            if !directed.contains(&(p, q)) {
                return Err(Error::internal(format!(
                    "boundary edge {p}-{q} of segment {k} is in no triangle"
                )));
            }
            boundary.extend([p, q]);
            boundary_markers.push(domain.segments[k].marker);
        }
    }
    let n_el = elements.len() / 3;
    let mut mesh = Mesh2 {
        nodes: pts.clone(),
        elements,
        element_tags: vec![1; n_el],
        boundary,
        boundary_markers,
    };
    drop_unused_nodes(&mut mesh);
    Ok(mesh)
}

/// One sweep of density-weighted optimal Delaunay smoothing (Chen and Xu's ODT): each interior
/// bubble moves to the mean of the circumcentres of its triangles, weighted by area / h^2, when
/// the move keeps its star valid and inside. It evens out what relaxation leaves near corners
/// and seams. Returns false when no bubble moved. Needs the mesh's nodes to be the bubbles.
fn smooth_odt(domain: &Domain2, size: &SizeField, bubbles: &mut Bubbles<2>, mesh: &Mesh2) -> bool {
    use rayon::prelude::*;
    if mesh.nodes.len() != bubbles.len() {
        return false;
    }
    let n = bubbles.len();
    let stars = NodeElements::new(mesh);
    let pos = &bubbles.pos;
    let moved: Vec<Option<[f64; 2]>> = (0..n)
        .into_par_iter()
        .map(|i| {
            if bubbles.constraint[i] != packing::Constraint::Interior {
                return None;
            }
            let tris = stars.of(i);
            let (mut sx, mut sy, mut sw) = (0.0, 0.0, 0.0);
            for &e in tris {
                let t = mesh.element(e as usize);
                let [a, b, c] = [t[0], t[1], t[2]].map(|v| pos[v as usize]);
                let (bx, by, cx, cy) = (b[0] - a[0], b[1] - a[1], c[0] - a[0], c[1] - a[1]);
                let d = 2.0 * (bx * cy - by * cx);
                if d <= 0.0 {
                    return None;
                }
                let (b2, c2) = (bx * bx + by * by, cx * cx + cy * cy);
                let cc = [
                    a[0] + (cy * b2 - by * c2) / d,
                    a[1] + (bx * c2 - cx * b2) / d,
                ];
                let g = [(a[0] + b[0] + c[0]) / 3.0, (a[1] + b[1] + c[1]) / 3.0];
                let h = size.h(&g);
                let w = 0.5 * d / (h * h);
                sx += w * cc[0];
                sy += w * cc[1];
                sw += w;
            }
            let x = [sx / sw, sy / sw];
            if !x[0].is_finite() || !x[1].is_finite() || !domain.contains(x) {
                return None;
            }
            // the star must stay valid: every triangle keeps its orientation
            for &e in tris {
                let t = mesh.element(e as usize);
                let p: Vec<[f64; 2]> = t
                    .iter()
                    .map(|&v| if v as usize == i { x } else { pos[v as usize] })
                    .collect();
                if geometry::predicates::orient2d(p[0], p[1], p[2]) <= 0.0 {
                    return None;
                }
            }
            Some(x)
        })
        .collect();
    let mut any = false;
    for (i, m) in moved.into_iter().enumerate() {
        if let Some(x) = m {
            if bubbles.pos[i] != x {
                bubbles.pos[i] = x;
                any = true;
            }
        }
    }
    any
}
