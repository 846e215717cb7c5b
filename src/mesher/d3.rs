//! The 3D mesher's last stages (the paper's section 2, step 4 in 3D): the surface and interior
//! bubble centres are joined by the kernel's conforming tetrahedralization with the packed
//! surface triangulation as the boundary, the outside is dropped, and slivers are removed by
//! the kernel's flips and then by vertex perturbation (facet points in their plane, edge points
//! on their edge, corners fixed).

use super::surface3::pack_surface;
use super::{drop_unused_nodes, MeshOutput, Report3};
use crate::delaunay::d3::perturb::{perturb_slivers, Mobility, PerturbOptions};
use crate::delaunay::d3::smooth::{smooth_quality, SmoothOptions};
use crate::delaunay::d3::{self, ConformingOptions, SliverCounts};
use crate::geometry::Domain3;
use crate::packing::seed3d::pack_interior;
use crate::packing::{Bubbles, Constraint, PackingParams, PackingReport, Triangulate};
use crate::size::SizeField;
use crate::{Error, Mesh, Result};
use std::time::Instant;

/// The kernel's flips take the tets under this smallest dihedral angle. Referee mean q / smallest
/// dihedral on the cube at h = 0.1 with the quality smoothing (never lowering a star's worst q;
/// its floor of q 0.5 adds 0.0016 at 40): 20 0.9036 / 37.4, 30 0.9127 /
/// 38.0, 40 0.9135 / 38.0, 50 0.9118 / 38.0 (slower), 60 0.9100; flips at 40 without the
/// smoothing 0.9041: the two together lift the surface layer.
const FLIP_ANGLE: f64 = 40.0;

/// The mesher's Steiner budget is this plus the surface triangles' count.
const STEINER_BASE: usize = 1000;

/// How slivers are removed after the boundary is recovered. Measured by the referee on the
/// jittered-BCC unit cube of tests/common3d, h = 0.1 (12 000 tets) and h = 0.04 (188 000):
/// none leaves a smallest dihedral angle of 1.3 / 0.4 degrees (0.3 % of tets under 10);
/// flips alone 26.0 / 20.0, mean q 0.860 / 0.871; perturbation alone 35.9 / 32.0, slower (it
/// has all the slivers to move); flips then perturbation with smoothing, the default, see
/// `delaunay::d3::perturb::tunables`. Exudation (weights) is not tried: perturbation already
/// reaches the threshold it is given up to about 36 degrees.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SliverMethod {
    /// Not at all: the conforming Delaunay tetrahedralization as it is.
    None,
    /// The kernel's 2-3 flips and edge removals.
    Flips,
    /// Vertex perturbation alone.
    Perturb,
    /// Flips, then perturbation (the default, see [`TetOptions`]).
    FlipsPerturb,
}

/// Options of [`tetrahedralize_bubbles`].
#[derive(Clone, Debug, PartialEq)]
pub struct TetOptions {
    /// The sliver removal.
    pub method: SliverMethod,
    /// Tets under this smallest dihedral angle (degrees) are the flips' candidates.
    pub flip_angle: f64,
    /// The perturbation's settings.
    pub perturb: PerturbOptions,
    /// The quality smoothing before the perturbation.
    pub smooth: SmoothOptions,
    /// At most this many Steiner points.
    pub max_steiner: usize,
}

impl Default for TetOptions {
    fn default() -> Self {
        TetOptions {
            method: SliverMethod::FlipsPerturb,
            flip_angle: FLIP_ANGLE,
            perturb: PerturbOptions::default(),
            smooth: SmoothOptions::default(),
            max_steiner: 1_000_000,
        }
    }
}

/// What the tetrahedralization did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TetReport {
    /// Steiner points added on the surface to recover it (0 for a good packing).
    pub steiner_points: usize,
    /// Small dihedral angles among the inside tets before sliver removal.
    pub slivers_before: SliverCounts,
    /// The same after.
    pub slivers_after: SliverCounts,
    /// Flips done.
    pub flips: usize,
    /// Vertex moves kept by the quality smoothing and the sliver perturbation.
    pub moves: usize,
    /// Seconds of the tetrahedralization with recovery and the outside's removal.
    pub seconds_tetrahedralize: f64,
    /// Seconds of the sliver removal and the mesh's assembly.
    pub seconds_cleanup: f64,
}

/// The conforming tetrahedralization of the bubble centres with `triangles` (outward, over
/// bubble indices; one marker each) as the boundary, outside removed and slivers removed by
/// `opts.method`. Nodes are the bubbles used (in order) then the Steiner points; elements are
/// positive with tag 1; the boundary triangles are the surface's pieces with their markers.
///
/// # Errors
/// The kernel's input errors (an open surface, a bad index); an internal error when the surface
/// cannot be recovered within the Steiner budget.
///
/// # Runtime
/// The kernel's O(n log n), plus O(slivers) per perturbation sweep.
pub fn tetrahedralize_bubbles(
    domain: &Domain3,
    bubbles: &Bubbles<3>,
    triangles: &[[u32; 3]],
    markers: &[i32],
    opts: &TetOptions,
) -> Result<(Mesh<3>, TetReport)> {
    let t0 = Instant::now();
    let flips = matches!(
        opts.method,
        SliverMethod::Flips | SliverMethod::FlipsPerturb
    );
    let copts = ConformingOptions {
        max_steiner: opts.max_steiner,
        remove_slivers: flips,
        sliver_angle: opts.flip_angle,
        ..ConformingOptions::default()
    };
    let c = d3::conforming_tetrahedralization(&bubbles.pos, triangles, markers, &copts)?;
    if !c.complete {
        return Err(Error::internal(recovery_failure(domain, &c)));
    }
    let seconds_tetrahedralize = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let mut points = c.points;
    let mut moves = 0;
    if matches!(
        opts.method,
        SliverMethod::Perturb | SliverMethod::FlipsPerturb
    ) {
        let mut mobility = mobilities(domain, bubbles, points.len());
        steiner_mobilities(&mut mobility, &points, &c.boundary, bubbles.len());
        // q first (the surface layer the relaxation could not reach), then the slivers
        moves += smooth_quality(&mut points, &c.tets, &mobility, &opts.smooth);
        let n = bubbles.len();
        let mean_h = 2.0 * bubbles.radius.iter().sum::<f64>() / n.max(1) as f64;
        let h: Vec<f64> = (0..points.len())
            .map(|i| bubbles.radius.get(i).map_or(mean_h, |r| 2.0 * r))
            .collect();
        moves += perturb_slivers(&mut points, &c.tets, &mobility, &h, &opts.perturb).moves;
    }
    let slivers_after = d3::sliver_counts(&points, &c.tets);
    let mut mesh = Mesh {
        nodes: points,
        elements: c.tets.iter().flatten().copied().collect(),
        element_tags: vec![1; c.tets.len()],
        boundary: c.boundary.iter().flatten().copied().collect(),
        boundary_markers: c.boundary_markers,
    };
    drop_unused_nodes(&mut mesh);
    let report = TetReport {
        steiner_points: c.steiner_points,
        slivers_before: c.slivers_before,
        slivers_after,
        flips: c.flips,
        moves,
        seconds_tetrahedralize,
        seconds_cleanup: t1.elapsed().as_secs_f64(),
    };
    Ok((mesh, report))
}

/// The one line of a failed boundary recovery: how far it got, where it stopped, and the
/// feature edge there with its dihedral angle (the midpoint recovery cannot follow a sharp
/// re-entrant edge, where the facets' bubbles face each other across a thin gap).
fn recovery_failure(domain: &Domain3, c: &d3::Conforming) -> String {
    let mut line = format!(
        "3D boundary recovery failed: {} surface pieces missing after {} Steiner points in {} rounds",
        c.missing_faces, c.steiner_points, c.rounds
    );
    if let Some(p) = c.missing_at {
        line += &format!(", near ({:.6}, {:.6}, {:.6})", p[0], p[1], p[2]);
        if let Some((e, dist)) = domain.sharp_edge_near(p) {
            let [a, b] = domain.edges[e].ends;
            let [f, g] = domain.edges[e].facets;
            line += &format!(
                ", {dist:.3e} from the edge {a}-{b} of facets {f} and {g} (dihedral angle {:.1} degrees inside)",
                domain.edge_dihedral(e)
            );
        }
    }
    line
}

/// Steiner points (from `first` on) move in the plane of the boundary pieces around them when
/// these are all parallel, along the crease when they lie in two planes (a split feature edge),
/// and not at all otherwise: a notch's tip keeps no sliver pinned by a fixed Steiner point.
fn steiner_mobilities(
    mobility: &mut [Mobility],
    points: &[[f64; 3]],
    boundary: &[[u32; 3]],
    first: usize,
) {
    let n = points.len();
    if n <= first {
        return;
    }
    let mut normals: Vec<Vec<[f64; 3]>> = vec![Vec::new(); n - first];
    for t in boundary {
        let [a, b, c] = t.map(|v| points[v as usize]);
        let u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        let w = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
        let m = unit(cross(u, w));
        for &v in t {
            if v as usize >= first {
                normals[v as usize - first].push(m);
            }
        }
    }
    for (k, ns) in normals.iter().enumerate() {
        let Some(&n0) = ns.first() else {
            continue;
        };
        let parallel = |a: [f64; 3], b: [f64; 3]| dot(a, b) > 1.0 - 1e-9;
        let other: Vec<[f64; 3]> = ns.iter().copied().filter(|&m| !parallel(m, n0)).collect();
        mobility[first + k] = match other.first() {
            None => {
                // any unit vector off the normal, then the frame u, v = n x that
                let e = if n0[0].abs() < 0.9 {
                    [1.0, 0.0, 0.0]
                } else {
                    [0.0, 1.0, 0.0]
                };
                let u = unit(cross(n0, e));
                Mobility::Plane(u, cross(n0, u))
            }
            Some(&n1) if other.iter().all(|&m| parallel(m, n1)) => {
                Mobility::Line(unit(cross(n0, n1)))
            }
            Some(_) => Mobility::Fixed,
        };
    }
}

fn cross(u: [f64; 3], v: [f64; 3]) -> [f64; 3] {
    [
        u[1] * v[2] - u[2] * v[1],
        u[2] * v[0] - u[0] * v[2],
        u[0] * v[1] - u[1] * v[0],
    ]
}

fn dot(u: [f64; 3], v: [f64; 3]) -> f64 {
    u[0] * v[0] + u[1] * v[1] + u[2] * v[2]
}

fn unit(u: [f64; 3]) -> [f64; 3] {
    let l = dot(u, u).sqrt();
    u.map(|x| x / l)
}

/// What each point may do: bubbles by their constraint (a facet's plane, an edge's line, a
/// corner fixed), Steiner points fixed here ([`steiner_mobilities`] frees them).
fn mobilities(domain: &Domain3, bubbles: &Bubbles<3>, n: usize) -> Vec<Mobility> {
    let edge_dir = |e: u32| {
        let [a, b] = domain.edges[e as usize].ends;
        let (p, q) = (domain.vertices[a as usize], domain.vertices[b as usize]);
        let d = [q[0] - p[0], q[1] - p[1], q[2] - p[2]];
        let l = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        d.map(|x| x / l)
    };
    let frames: Vec<_> = (0..domain.facets.len())
        .map(|f| domain.facet_frame(f))
        .collect();
    (0..n)
        .map(|i| match bubbles.constraint.get(i) {
            Some(Constraint::Interior) => Mobility::Free,
            Some(Constraint::Face(f)) => {
                let fr = &frames[*f as usize];
                Mobility::Plane(fr.u, fr.v)
            }
            Some(Constraint::Edge(e)) => Mobility::Line(edge_dir(*e)),
            _ => Mobility::Fixed,
        })
        .collect()
}

/// The packed bubbles of a 3D domain: surface bubbles first (corners, edges, facets), then the
/// interior ones, with the surface triangulation over them.
struct Packed3 {
    bubbles: Bubbles<3>,
    triangles: Vec<[u32; 3]>,
    markers: Vec<i32>,
    /// The interior packing's report (relaxation steps, population control).
    packing: PackingReport,
    report: Report3,
}

/// The surface packing (feature edges, then each facet in its plane) and the interior packing
/// with the surface bubbles held.
fn pack_3d(
    domain: &Domain3,
    size: &SizeField,
    params: &PackingParams,
    progress: &mut impl FnMut(&str),
) -> Result<Packed3> {
    let t = Instant::now();
    let (surface, srep) = pack_surface(domain, size, params, progress)?;
    let seconds_surface = t.elapsed().as_secs_f64();
    // the force acts between Delaunay neighbours (every pair in range collapses a 3D packing,
    // see packing::tunables); the kernel serves the neighbours
    let delaunay = |p: &[[f64; 3]]| -> Vec<u32> {
        d3::tetrahedralize(p)
            .map(|t| t.tets.into_iter().flatten().collect())
            .unwrap_or_default()
    };
    let tri = Triangulate::new(&delaunay);
    let mut packing = PackingReport::default();
    let t = Instant::now();
    let bubbles = pack_interior(
        domain,
        &surface.bubbles,
        size,
        params,
        Some(&tri),
        &mut packing,
        progress,
    )?;
    let report = Report3 {
        seconds_surface,
        seconds_interior: t.elapsed().as_secs_f64(),
        surface_bubbles: srep.corners + srep.curve + srep.face,
        surface_triangles: surface.triangles.len(),
        ..Report3::default()
    };
    Ok(Packed3 {
        bubbles,
        triangles: surface.triangles,
        markers: surface.markers,
        packing,
        report,
    })
}

/// The 3D mesher: surface bubbles (corners, feature edges, facets), interior bubbles, relaxed,
/// then [`tetrahedralize_bubbles`]; without relaxation (`params.relax` false) the initial
/// bubbles' conforming Delaunay tetrahedralization as it is, the paper's baseline. `progress`
/// hears each phase by name.
///
/// # Errors
/// Bad size fields as input errors; a surface the kernel cannot recover within its Steiner
/// budget as an internal error.
pub fn mesh_3d(
    domain: &Domain3,
    size: &SizeField,
    params: &PackingParams,
    mut progress: impl FnMut(&str),
) -> Result<MeshOutput<3>> {
    // Where the geometry has features smaller than h, the size follows them (size::features3),
    // as mesh_2d does; boundary samples are at most an eighth of the bubbles allowed.
    let featured = match params.features {
        true => size.with_features_3d(domain, params.grading, params.max_bubbles / 8)?,
        false => None,
    };
    let size = featured.as_ref().unwrap_or(size);
    let packed = pack_3d(domain, size, params, &mut progress)?;
    progress("tetrahedralizing");
    let opts = TetOptions {
        method: if params.relax {
            SliverMethod::FlipsPerturb
        } else {
            SliverMethod::None
        },
        // the random trial moves follow `packing.seed`; the default seed 1 keeps the tuned
        // sequence
        perturb: PerturbOptions {
            seed: PerturbOptions::default()
                .seed
                .wrapping_add(params.seed.wrapping_sub(1)),
            ..PerturbOptions::default()
        },
        // a packing needs a few Steiner points at most (0 on the cube, 30 on the STL plate);
        // a budget of the surface's size stops a recovery that cannot converge in bounded time
        max_steiner: STEINER_BASE + packed.triangles.len(),
        ..TetOptions::default()
    };
    let (mesh, tet) = tetrahedralize_bubbles(
        domain,
        &packed.bubbles,
        &packed.triangles,
        &packed.markers,
        &opts,
    )?;
    let mut report3 = packed.report;
    report3.surface_bubbles = packed
        .bubbles
        .constraint
        .iter()
        .filter(|c| !matches!(c, Constraint::Interior))
        .count();
    report3.surface_triangles = packed.triangles.len();
    report3.tet = tet;
    Ok(MeshOutput {
        mesh,
        seconds_size: 0.0,
        packing: packed.packing,
        seconds_triangulate: tet.seconds_tetrahedralize + tet.seconds_cleanup,
        report3: Some(report3),
    })
}
