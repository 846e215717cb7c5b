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
    let lap = |what: &str, since: &mut Instant| {
        if params.trace {
            eprintln!("{what} in {:.4}s", since.elapsed().as_secs_f64());
        }
        *since = Instant::now();
    };
    let mut since = Instant::now();
    packing::remove_coincident(&mut bubbles);
    let (mut tri, chains) = join(domain, &bubbles)?;
    lap("constrained Delaunay triangulation", &mut since);
    if params.relax {
        let mut kind = tri.kinds(&bubbles);
        for _ in 0..params.smoothing {
            let h = node_sizes(size, &tri.pos);
            if !tri.odt_sweep(&kind, &h) {
                break;
            }
            tri.make_delaunay();
        }
        lap("ODT smoothing", &mut since);
        if params.improve {
            tri.improve(&mut kind, domain);
            lap("quality stage", &mut since);
        }
    }
    let mesh = to_mesh(domain, &tri, &chains)?;
    lap("mesh assembly", &mut since);
    Ok(MeshOutput {
        mesh,
        seconds_size: 0.0,
        packing: report,
        seconds_triangulate: t.elapsed().as_secs_f64(),
        report3: None,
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

#[cfg(test)]
mod tests {
    use super::super::improve::tri_q;
    use super::*;
    use crate::packing::PackingParams;
    use crate::size::Expr;

    fn worst(t: &Triangulation) -> f64 {
        t.tri
            .iter()
            .map(|c| {
                tri_q(
                    t.pos[c[0] as usize],
                    t.pos[c[1] as usize],
                    t.pos[c[2] as usize],
                )
            })
            .fold(f64::INFINITY, f64::min)
    }

    /// An L-shape graded towards its re-entrant corner, a plate with an octagonal hole under a
    /// steep field around it, a 25 degree wedge and the unit square at uniform h: corners, size
    /// transitions, fixed bubbles.
    fn cases() -> Vec<(Domain2, SizeField)> {
        let l = vec![vec![
            [0.0, 0.0],
            [1.0, 0.0],
            [1.0, 0.5],
            [0.5, 0.5],
            [0.5, 1.0],
            [0.0, 1.0],
        ]];
        let hole: Vec<[f64; 2]> = (0..8)
            .rev()
            .map(|k| {
                let a = k as f64 * std::f64::consts::PI / 4.0;
                [1.0 + 0.25 * a.cos(), 0.5 + 0.25 * a.sin()]
            })
            .collect();
        let plate = vec![vec![[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]], hole];
        let t = (25f64).to_radians();
        let wedge = vec![vec![[0.0, 0.0], [1.0, 0.0], [t.cos(), t.sin()]]];
        let square = vec![vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]];
        let markers = |l: &Vec<Vec<[f64; 2]>>| l.iter().map(|x| vec![1; x.len()]).collect();
        let expr = |s: &str| SizeField::expr(Expr::parse(s).unwrap());
        let params = PackingParams::for_dimension(2);
        let graded = |l: &Vec<Vec<[f64; 2]>>, f: SizeField| {
            let d = Domain2::from_loops(l.clone(), markers(l)).unwrap();
            let f = f
                .graded_2d(&d, params.grading, params.max_bubbles.saturating_mul(4))
                .unwrap();
            (d, f)
        };
        vec![
            graded(
                &l,
                expr("min(0.05, 0.006 + 0.15*sqrt((x-0.5)^2 + (y-0.5)^2))"),
            ),
            graded(
                &plate,
                expr("min(0.08, 0.01 + 0.25*abs(sqrt((x-1)^2 + (y-0.5)^2) - 0.25))"),
            ),
            graded(&wedge, SizeField::uniform(0.05).unwrap()),
            graded(&square, SizeField::uniform(0.02).unwrap()),
        ]
    }

    /// The stage on the smoothed triangulation, as `mesh_2d` runs it: the worst q never falls
    /// (and rises where it can), every triangle stays positive, the neighbours stay mutual,
    /// every boundary segment stays covered by edges with its marker, the area stays.
    #[test]
    fn the_quality_stage_keeps_conformity_and_never_lowers_the_worst_q() {
        let params = PackingParams::for_dimension(2);
        for (k, (d, size)) in cases().into_iter().enumerate() {
            let mut b = packing::seed(&d, &size, &params).unwrap();
            let mut report = PackingReport::default();
            packing::pack(&mut b, &d, &size, &params, &mut report, &mut |_| {}).unwrap();
            packing::remove_coincident(&mut b);
            let (mut tri, chains) = join(&d, &b).unwrap();
            // spade's triangulation is constrained Delaunay: Lawson finds nothing to flip
            assert_eq!(tri.clone().make_delaunay(), 0, "case {k}");
            let mut kind = tri.kinds(&b);
            for _ in 0..params.smoothing {
                tri.odt_sweep(&kind, &node_sizes(&size, &tri.pos));
                tri.make_delaunay();
            }
            let before = worst(&tri);
            let mut again = tri.clone();
            let mut kind2 = kind.clone();
            tri.improve(&mut kind, &d);
            let after = worst(&tri);
            assert!(after >= before, "case {k}: worst q {before} -> {after}");
            // the L-shape and the plate reach 0.8 (0.59 and 0.26 before the stage existed)
            if k < 2 {
                assert!(after > 0.8, "case {k}: worst q {after}");
            }
            // each corner of the square keeps a right isosceles triangle (0.828) unless a
            // split there opens a fan
            if k == 3 {
                assert!(after > 0.85, "case {k}: worst q {after}");
            }
            for (t, n) in tri.nbr.iter().enumerate() {
                for (j, &u) in n.iter().enumerate() {
                    if u != crate::delaunay::d2::NO_TRIANGLE {
                        let (a, c) = (tri.tri[t][(j + 1) % 3], tri.tri[t][(j + 2) % 3]);
                        let o = tri.tri[u as usize];
                        let i = (0..3)
                            .find(|&i| tri.nbr[u as usize][i] == t as u32)
                            .unwrap();
                        assert_eq!((o[(i + 1) % 3], o[(i + 2) % 3]), (c, a), "case {k}");
                    }
                }
            }
            let m = to_mesh(&d, &tri, &chains).unwrap();
            m.sanity_check().unwrap();
            assert!(
                ((m.measure() - d.area()) / d.area()).abs() < 1e-9,
                "case {k}"
            );
            // each boundary edge lies on the segment of its marker's chain, corners to corners
            let mut covered = vec![0.0; d.segments.len()];
            let mut e = 0;
            for (s, c) in chains.iter().enumerate() {
                let seg = &d.segments[s];
                let len = crate::geometry::dist2(seg.a, seg.b).sqrt();
                for _ in c.windows(2) {
                    let (p, q) = (
                        m.nodes[m.boundary[2 * e] as usize],
                        m.nodes[m.boundary[2 * e + 1] as usize],
                    );
                    for x in [p, q] {
                        let off = geometry::predicates::orient2d(seg.a, seg.b, x).abs() / len;
                        assert!(off < 1e-12 * len, "case {k}: node {x:?} off segment {s}");
                    }
                    assert_eq!(m.boundary_markers[e], seg.marker);
                    covered[s] += crate::geometry::dist2(p, q).sqrt();
                    e += 1;
                }
                assert!(
                    (covered[s] - len).abs() < 1e-9 * len,
                    "case {k}: segment {s}"
                );
            }
            // deterministic
            again.improve(&mut kind2, &d);
            assert_eq!((again.pos, again.tri), (tri.pos.clone(), tri.tri.clone()));
        }
    }
}
