//! The 3D mesher's last stages on grid-made test inputs (tests/common3d): the conforming
//! tetrahedralization of the bubbles with the packed surface as the boundary, sliver removal,
//! and the mesh's files.

mod common3d;

use bubblemesh::delaunay::d3::min_dihedral;
use bubblemesh::geometry::Domain3;
use bubblemesh::io::{self, MeshData};
use bubblemesh::mesh::quality::element_signed_measure;
use bubblemesh::mesher::{tetrahedralize_bubbles, SliverMethod, TetOptions, TetReport};
use bubblemesh::{app, Mesh3};
use common3d::Case;

fn mesh_of(case: &Case, method: SliverMethod) -> (Mesh3, TetReport) {
    let opts = TetOptions {
        method,
        ..TetOptions::default()
    };
    tetrahedralize_bubbles(
        &case.domain,
        &case.bubbles,
        &case.triangles,
        &case.markers,
        &opts,
    )
    .unwrap()
}

fn tet(m: &Mesh3, k: usize) -> [[f64; 3]; 4] {
    std::array::from_fn(|i| m.nodes[m.elements[4 * k + i] as usize])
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

/// The area of facet `f` (its loops' vector areas along the normal; holes count negative).
fn facet_area(d: &Domain3, f: usize) -> f64 {
    let n = d.facets[f].normal;
    d.facets[f]
        .loops
        .iter()
        .map(|l| {
            let mut a = [0.0; 3];
            for i in 0..l.len() {
                let p = d.vertices[l[i] as usize];
                let q = d.vertices[l[(i + 1) % l.len()] as usize];
                let c = cross(p, q);
                a = [a[0] + c[0], a[1] + c[1], a[2] + c[2]];
            }
            0.5 * dot(a, n)
        })
        .sum()
}

/// The properties every 3D mesh must have; returns the smallest dihedral angle.
fn check(case: &Case, m: &Mesh3, r: &TetReport) -> f64 {
    let d = &case.domain;
    // A convex domain's surface is its hull: the in-plane Delaunay facets are tet faces.
    // Elsewhere a few Steiner points may be needed.
    let convex = d.facets.len() == 6;
    assert!(
        r.steiner_points == 0 || (!convex && r.steiner_points * 20 < case.triangles.len()),
        "{} Steiner points for {} triangles",
        r.steiner_points,
        case.triangles.len()
    );
    conforms(&case.domain, m)
}

/// A mesh of `d`: positive tets of its volume to 1e-9, no node outside, every facet covered by
/// outward boundary triangles with its marker (markers one per facet), the boundary the tets'
/// free faces; returns the smallest dihedral angle.
fn conforms(d: &Domain3, m: &Mesh3) -> f64 {
    assert!(m.element_tags.iter().all(|&t| t == 1));
    // Positive tets that fill the domain exactly.
    let mut vol = 0.0;
    let mut worst = 180.0f64;
    for k in 0..m.n_elements() {
        let p = tet(m, k);
        let v = element_signed_measure(&p);
        assert!(v > 0.0, "tet {k} is not positive: {v}");
        vol += v;
        worst = worst.min(min_dihedral([&p[0], &p[1], &p[2], &p[3]]));
    }
    let rel = (vol - d.volume()).abs() / d.volume();
    assert!(rel < 1e-9, "volume {vol} against {} ({rel:e})", d.volume());
    // No node outside.
    for (i, p) in m.nodes.iter().enumerate() {
        assert!(
            d.contains(*p) || d.boundary_distance(*p, 1.0) < 1e-9,
            "node {i} {p:?} is outside"
        );
    }
    // Every facet covered exactly by outward triangles in its plane with its marker.
    assert_eq!(m.boundary_markers.len(), m.n_boundary());
    for f in 0..d.facets.len() {
        let fr = d.facet_frame(f);
        let mut area = 0.0;
        for (b, &mk) in m.boundary_markers.iter().enumerate() {
            if mk != d.facets[f].marker {
                continue;
            }
            let t: [[f64; 3]; 3] = std::array::from_fn(|i| m.nodes[m.boundary[3 * b + i] as usize]);
            for p in &t {
                let off = dot(sub(*p, fr.origin), fr.normal).abs();
                assert!(
                    off < 1e-9,
                    "facet {f}: a boundary triangle {off} off its plane"
                );
            }
            let n = cross(sub(t[1], t[0]), sub(t[2], t[0]));
            let a = 0.5 * dot(n, fr.normal);
            assert!(a > 0.0, "facet {f}: boundary triangle {b} faces inward");
            area += a;
        }
        let want = facet_area(d, f);
        assert!(
            (area - want).abs() < 1e-9 * want,
            "facet {f}: triangles cover {area}, the facet {want}"
        );
    }
    // Every boundary triangle is a face of a tet, and the surface is all the tets' free faces.
    let mut faces = std::collections::BTreeMap::new();
    for k in 0..m.n_elements() {
        let e = &m.elements[4 * k..4 * k + 4];
        for i in 0..4 {
            let mut f = [e[(i + 1) % 4], e[(i + 2) % 4], e[(i + 3) % 4]];
            f.sort_unstable();
            *faces.entry(f).or_insert(0) += 1;
        }
    }
    let free: Vec<[u32; 3]> = faces
        .iter()
        .filter(|(_, &c)| c == 1)
        .map(|(f, _)| *f)
        .collect();
    let mut bnd: Vec<[u32; 3]> = m
        .boundary
        .chunks(3)
        .map(|c| {
            let mut f = [c[0], c[1], c[2]];
            f.sort_unstable();
            f
        })
        .collect();
    bnd.sort_unstable();
    assert_eq!(
        free, bnd,
        "the boundary triangles are not the mesh's free faces"
    );
    assert!(faces.values().all(|&c| c <= 2));
    worst
}

#[test]
fn cube_conforms_and_has_no_sliver() {
    let case = common3d::cube(10);
    let (m, r) = mesh_of(&case, SliverMethod::FlipsPerturb);
    let worst = check(&case, &m, &r);
    // Measured 38.0 (the perturbation's threshold).
    assert!(worst > 35.0, "smallest dihedral {worst}");
    assert_eq!(r.slivers_after.below_20, 0);
    assert!(
        r.slivers_before.below_10 > 0,
        "the jittered lattice has slivers to remove"
    );
}

#[test]
fn l_with_hole_conforms() {
    let case = common3d::l_with_hole();
    let (m, r) = mesh_of(&case, SliverMethod::FlipsPerturb);
    let worst = check(&case, &m, &r);
    println!(
        "smallest dihedral {worst:.2}, {} Steiner points",
        r.steiner_points
    );
    // Measured 38.5 (two Steiner points by the re-entrant edge, moving along it; 32.7 when
    // they were held fixed).
    assert!(worst > 30.0, "smallest dihedral {worst}");
}

#[test]
fn tilted_box_conforms() {
    let case = common3d::tilted_box();
    let (m, r) = mesh_of(&case, SliverMethod::FlipsPerturb);
    let worst = check(&case, &m, &r);
    println!(
        "smallest dihedral {worst:.2}, {} Steiner points",
        r.steiner_points
    );
    // Measured 38.0.
    assert!(worst > 35.0, "smallest dihedral {worst}");
}

#[test]
fn every_method_conforms_and_perturbation_does_best() {
    let case = common3d::cube(10);
    let mut worst = Vec::new();
    for method in [
        SliverMethod::None,
        SliverMethod::Flips,
        SliverMethod::Perturb,
        SliverMethod::FlipsPerturb,
    ] {
        let (m, r) = mesh_of(&case, method);
        let w = check(&case, &m, &r);
        let q = bubblemesh::mesh::quality::element_qs(&m);
        let mean_q = q.iter().sum::<f64>() / q.len() as f64;
        println!(
            "{method:?}: min dihedral {w:.2}, under 10 {}, under 20 {}, mean q {mean_q:.4}, \
             {} flips, {} moves, {:.3} s",
            r.slivers_after.below_10,
            r.slivers_after.below_20,
            r.flips,
            r.moves,
            r.seconds_tetrahedralize + r.seconds_cleanup
        );
        worst.push(w);
    }
    assert!(worst[1] >= worst[0] && worst[3] >= worst[1] && worst[2] >= worst[0]);
}

#[test]
fn same_mesh_on_one_and_two_threads() {
    let case = common3d::l_with_hole();
    let run = |n: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap()
            .install(|| mesh_of(&case, SliverMethod::FlipsPerturb).0)
    };
    let (a, b) = (run(1), run(2));
    assert_eq!(a.elements, b.elements);
    assert_eq!(a.boundary, b.boundary);
    let bits = |m: &Mesh3| -> Vec<u64> { m.nodes.iter().flatten().map(|x| x.to_bits()).collect() };
    assert_eq!(bits(&a), bits(&b));
}

#[test]
fn every_format_writes_and_reads_back() {
    let case = common3d::tilted_box();
    let (m, _) = mesh_of(&case, SliverMethod::FlipsPerturb);
    let dir = std::env::temp_dir().join(format!("bubblemesh-mesh3d-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for ext in ["msh", "vtu", "mesh", "node"] {
        let path = dir.join(format!("m.{ext}"));
        app::write_mesh(&path, &m, &MeshData::none()).unwrap();
        let (r, _) = io::read_mesh::<3>(&path).unwrap();
        assert_eq!(r.n_elements(), m.n_elements(), "{ext}");
        assert_eq!(r.nodes.len(), m.nodes.len(), "{ext}");
        for (a, b) in r.nodes.iter().zip(&m.nodes) {
            assert!((0..3).all(|k| (a[k] - b[k]).abs() < 1e-9), "{ext}");
        }
        if ext == "msh" || ext == "mesh" {
            assert_eq!(r.boundary_markers, m.boundary_markers, "{ext}");
        }
    }
    let v22 = dir.join("m22.msh");
    let legacy = io::WriteOptions {
        msh_version: io::MshVersion::V22,
    };
    app::write_mesh_with(&v22, &m, &MeshData::none(), legacy).unwrap();
    let (r, _) = io::read_mesh::<3>(&v22).unwrap();
    assert_eq!(r.elements, m.elements, "msh 2.2");
    assert_eq!(r.boundary_markers, m.boundary_markers, "msh 2.2");
    let svg = dir.join("m.svg");
    app::write_mesh(&svg, &m, &MeshData::none()).unwrap();
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.starts_with("<svg") && text.contains("each face shaded by q"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn relax_histograms_draw_both_meshes() {
    let case = common3d::cube(6);
    let (a, _) = mesh_of(&case, SliverMethod::FlipsPerturb);
    let (b, _) = mesh_of(&case, SliverMethod::None);
    let svg = bubblemesh::report::svg_relax_histograms(&a, &b);
    assert!(svg.starts_with("<svg") && svg.ends_with("</svg>\n"));
    assert!(svg.contains(&format!("relaxed, {} tetrahedra", a.n_elements())));
    assert!(svg.contains(&format!("no relaxation, {} tetrahedra", b.n_elements())));
    assert!(svg.contains("tau (edge-length ratio)") && svg.contains("q (radius ratio)"));
}

/// A 1 x 0.6 plate extruded by 0.25 with a V notch of `deg` degrees cut 0.3 deep into its side
/// y = 0 (benches/compare3d.py's notch cases, without the hole), meshed whole at uniform h.
fn notch(deg: f64, h: f64) -> (Domain3, bubblemesh::mesher::MeshOutput<3>) {
    let w = 0.3 * (deg.to_radians() / 2.0).tan();
    let outer = vec![
        [0.0, 0.0],
        [0.5 - w, 0.0],
        [0.5, 0.3],
        [0.5 + w, 0.0],
        [1.0, 0.0],
        [1.0, 0.6],
        [0.0, 0.6],
    ];
    let d = Domain3::extrude(outer, None, vec![], None, 0.25, None, None).unwrap();
    let size = bubblemesh::size::SizeField::uniform(h).unwrap();
    let params = bubblemesh::packing::PackingParams::default();
    let out = bubblemesh::mesher::mesh_3d(&d, &size, &params, |_: &str| {}).unwrap();
    (d, out)
}

#[test]
fn sharp_notches_mesh_conforming() {
    // Measured (h = 0.05): 5 degrees 36.0 (26 Steiner points), 10 degrees 37.8 (2), 30
    // degrees 37.9 (11); a
    // 9.5-degree notch had failed after 10^6 Steiner points before the facets were mirrored.
    for (deg, bound) in [(5.0, 20.0), (10.0, 30.0), (30.0, 30.0)] {
        let (d, out) = notch(deg, 0.05);
        let edge = (0..d.edges.len())
            .find(|&e| d.edge_dihedral(e) > 180.0 + 90.0 + 45.0)
            .expect("the notch's tip is a sharp re-entrant edge");
        assert!((d.edge_dihedral(edge) - (360.0 - deg)).abs() < 1e-9);
        let worst = conforms(&d, &out.mesh);
        let r = out.report3.unwrap();
        println!(
            "{deg} degrees: {} tets, smallest dihedral {worst:.2}, {} Steiner points",
            out.mesh.n_elements(),
            r.tet.steiner_points
        );
        assert!(worst > bound, "{deg} degrees: smallest dihedral {worst}");
    }
}

#[test]
fn the_cube_at_h_01_has_mean_q_over_090() {
    // the target on the referee's cube; measured 0.915 (0.899 before the surface
    // layer's smoothing and the flips at 40 degrees)
    let d = Domain3::cuboid([0.0; 3], [1.0; 3]).unwrap();
    let size = bubblemesh::size::SizeField::uniform(0.1).unwrap();
    let params = bubblemesh::packing::PackingParams::default();
    let out = bubblemesh::mesher::mesh_3d(&d, &size, &params, |_: &str| {}).unwrap();
    let worst = conforms(&d, &out.mesh);
    let q = bubblemesh::mesh::quality::element_qs(&out.mesh);
    let mean = q.iter().sum::<f64>() / q.len() as f64;
    println!("mean q {mean:.4}, smallest dihedral {worst:.2}");
    assert!((0.905..0.95).contains(&mean), "mean q {mean}");
    assert!(worst > 30.0, "smallest dihedral {worst}");
}

#[test]
fn a_recovery_out_of_budget_fails_in_one_line() {
    // the L with a hole needs Steiner points by its re-entrant edge; none are allowed
    let case = common3d::l_with_hole();
    let opts = TetOptions {
        max_steiner: 0,
        ..TetOptions::default()
    };
    let e = tetrahedralize_bubbles(
        &case.domain,
        &case.bubbles,
        &case.triangles,
        &case.markers,
        &opts,
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("3D boundary recovery failed: ")
            && e.contains("surface pieces missing after 0 Steiner points in 0 rounds, near (")
            && e.contains("degrees inside)")
            && !e.contains('\n'),
        "{e}"
    );
}
