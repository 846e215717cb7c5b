//! The 2D mesher: bubbles on the corners and edges, then inside (packing::seed), relaxed with
//! population control (packing::pack), joined by spade's constrained Delaunay triangulation
//! with the boundary segments enforced (delaunay::d2), then density-weighted ODT smoothing with
//! local re-Delaunay flips and the quality stage (mesher::improve) on the one triangulation.

use super::improve::Triangulation;
use super::{drop_unused_nodes, MeshOutput};
use crate::geometry::{self, Domain2};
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
    let (mut tri, chains) = join(domain, &bubbles)?;
    if params.relax {
        let mut kind = tri.kinds(&bubbles);
        for _ in 0..params.smoothing {
            let h = node_sizes(size, &tri.pos);
            if !tri.odt_sweep(&kind, &h) {
                break;
            }
            tri.make_delaunay();
        }
        tri.improve(&mut kind, domain);
    }
    let mesh = to_mesh(domain, &tri, &chains)?;
    Ok(MeshOutput {
        mesh,
        packing: report,
        seconds_triangulate: t.elapsed().as_secs_f64(),
    })
}

/// The size at each node, in parallel (a background field's look-up is the costly part).
fn node_sizes(size: &SizeField, pos: &[[f64; 2]]) -> Vec<f64> {
    use rayon::prelude::*;
    pos.par_iter().map(|p| size.h(p)).collect()
}

/// Joins bubble centres by the constrained Delaunay triangulation of the domain.
pub fn triangulate_bubbles(domain: &Domain2, bubbles: &Bubbles<2>) -> Result<Mesh2> {
    let (tri, chains) = join(domain, bubbles)?;
    to_mesh(domain, &tri, &chains)
}

/// The constrained Delaunay triangulation of the bubble centres with every boundary segment's
/// chain of bubbles enforced, the triangles inside the domain with their neighbours, and the
/// chains.
fn join(domain: &Domain2, bubbles: &Bubbles<2>) -> Result<(Triangulation, Vec<Vec<u32>>)> {
    let chains = packing::segment_chains(domain, bubbles);
    let mut constraints = Vec::new();
    for c in &chains {
        for w in c.windows(2) {
            constraints.push([w[0], w[1]]);
        }
    }
    let adj = delaunay::d2::constrained_delaunay_inside_adjacent(&bubbles.pos, &constraints)?;
    Ok((Triangulation::new(bubbles.pos.clone(), adj), chains))
}

/// The mesh of a triangulation: each chain edge a boundary edge directed as its triangle runs,
/// with its segment's marker.
fn to_mesh(domain: &Domain2, tri: &Triangulation, chains: &[Vec<u32>]) -> Result<Mesh2> {
    let mut elements = Vec::with_capacity(tri.tri.len() * 3);
    for t in &tri.tri {
        let [a, b, c] = t.map(|v| tri.pos[v as usize]);
        if geometry::predicates::orient2d(a, b, c) <= 0.0 {
            return Err(Error::internal(format!(
                "triangle {}-{}-{} is not counter-clockwise",
                t[0], t[1], t[2]
            )));
        }
        elements.extend_from_slice(t);
    }
    let stars = tri.stars();
    let mut boundary = Vec::new();
    let mut boundary_markers = Vec::new();
    for (k, c) in chains.iter().enumerate() {
        for w in c.windows(2) {
            let Some((p, q)) = tri.boundary_edge(stars.of(w[0] as usize), w[0], w[1]) else {
                return Err(Error::internal(format!(
                    "boundary edge {}-{} of segment {k} is in no triangle",
                    w[0], w[1]
                )));
            };
            boundary.extend([p, q]);
            boundary_markers.push(domain.segments[k].marker);
        }
    }
    let n_el = tri.tri.len();
    let mut mesh = Mesh2 {
        nodes: tri.pos.clone(),
        elements,
        element_tags: vec![1; n_el],
        boundary,
        boundary_markers,
    };
    drop_unused_nodes(&mut mesh);
    Ok(mesh)
}
