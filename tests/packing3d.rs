//! The interior bubbles of the 3D mesher on the unit cube, around a held surface made here (a
//! structured grid on the faces at spacing h, or a greedy thinning of a fine grid for a graded
//! field; the real surface packer is another module's): every interior bubble inside and clear
//! of the boundary, neighbour counts and the bubble count in their measured bands, no collapse,
//! and the same bubbles whatever the thread count. `measure` (ignored) prints the figures of
//! the tunables' choices: `cargo test --release --test packing3d -- --ignored --nocapture`.

use bubblemesh::delaunay::d3::tetrahedralize;
use bubblemesh::geometry::kdtree::KdTree;
use bubblemesh::geometry::{Domain2, Domain3};
use bubblemesh::mesh::quality::{element_angles, element_q};
use bubblemesh::mesher::pack_surface;
use bubblemesh::packing::{
    pack, pack_interior, pack_interior_with, seed, seed_interior, tunables::PACKING_CELL_3D,
    Bubbles, Constraint, PackingParams, PackingReport, Seed3Options, Triangulate,
};
use bubblemesh::size::{Expr, SizeField};
use std::collections::BTreeSet;

fn cube() -> Domain3 {
    Domain3::cuboid([0.0; 3], [1.0; 3]).unwrap()
}

fn field(spec: &str) -> SizeField {
    match spec.parse::<f64>() {
        Ok(h) => SizeField::uniform(h).unwrap(),
        Err(_) => SizeField::expr(Expr::parse(spec).unwrap()),
    }
}

fn lerp(a: [f64; 3], b: [f64; 3], t: f64) -> [f64; 3] {
    std::array::from_fn(|k| a[k] + t * (b[k] - a[k]))
}

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    (0..3).map(|k| (a[k] - b[k]).powi(2)).sum::<f64>().sqrt()
}

/// Points along a..b spaced by h: the integral of 1/h split into equal whole parts.
fn along(a: [f64; 3], b: [f64; 3], size: &SizeField) -> Vec<f64> {
    let steps = 2000;
    let mut cum = vec![0.0];
    for s in 0..steps {
        let t = (s as f64 + 0.5) / steps as f64;
        let h = size.h(&lerp(a, b, t));
        cum.push(cum[s] + dist(a, b) / steps as f64 / h);
    }
    let total = cum[steps];
    let n = total.round().max(1.0) as usize;
    (1..n)
        .map(|k| {
            let want = total * k as f64 / n as f64;
            let s = cum.partition_point(|&c| c < want).clamp(1, steps);
            let f = (want - cum[s - 1]) / (cum[s] - cum[s - 1]);
            (s as f64 - 1.0 + f) / steps as f64
        })
        .collect()
}

/// The interior bubbles of the unit square packed by the 2D packer (what the surface packer
/// does on each facet).
fn packed_square(size: &SizeField) -> Vec<[f64; 2]> {
    let sq = Domain2::from_loops(
        vec![vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]],
        vec![vec![1, 1, 1, 1]],
    )
    .unwrap();
    let params = PackingParams::default();
    let mut b = seed(&sq, size, &params).unwrap();
    let mut report = PackingReport::default();
    pack(&mut b, &sq, size, &params, &mut report, &mut |_| {}).unwrap();
    (0..b.len())
        .filter(|&i| b.constraint[i] == Constraint::Interior)
        .map(|i| b.pos[i])
        .collect()
}

/// The held surface of the cube: corners, edge bubbles by 1/h, and on each face the 2D
/// packer's bubbles of the unit square (uniform h) or the greedy thinning at 0.85 h of a fine
/// grid (graded h).
fn cube_surface(d: &Domain3, size: &SizeField) -> Bubbles<3> {
    let square = if size.as_uniform().is_some() {
        packed_square(size)
    } else {
        Vec::new()
    };
    let mut b = Bubbles::default();
    for &p in &d.vertices {
        b.push(p, 0.5 * size.h(&p), Constraint::Fixed);
    }
    for (e, fe) in d.edges.iter().enumerate() {
        let (p, q) = (
            d.vertices[fe.ends[0] as usize],
            d.vertices[fe.ends[1] as usize],
        );
        for t in along(p, q, size) {
            let x = lerp(p, q, t);
            b.push(x, 0.5 * size.h(&x), Constraint::Edge(e as u32));
        }
    }
    for (f, facet) in d.facets.iter().enumerate() {
        let l = &facet.loops[0];
        let c: Vec<[f64; 3]> = l.iter().map(|&v| d.vertices[v as usize]).collect();
        let at = |u: f64, v: f64| {
            let e = lerp(c[0], c[1], u);
            let g = lerp(c[3], c[2], u);
            lerp(e, g, v)
        };
        let face: Vec<[f64; 3]> = if size.as_uniform().is_some() {
            square.iter().map(|q| at(q[0], q[1])).collect()
        } else {
            let fine = 150;
            let mut cand: Vec<([f64; 3], f64)> = Vec::new();
            for i in 1..fine {
                for j in 1..fine {
                    let p = at(i as f64 / fine as f64, j as f64 / fine as f64);
                    cand.push((p, size.h(&p)));
                }
            }
            cand.sort_by(|a, b| a.1.total_cmp(&b.1));
            let edge_pts: Vec<([f64; 3], f64)> = (0..b.len())
                .map(|i| (b.pos[i], 2.0 * b.radius[i]))
                .collect();
            let mut kept: Vec<([f64; 3], f64)> = Vec::new();
            for (p, h) in cand {
                let clear = |q: &([f64; 3], f64)| dist(p, q.0) >= 0.85 * 0.5 * (h + q.1);
                if edge_pts.iter().all(clear) && kept.iter().all(clear) {
                    kept.push((p, h));
                }
            }
            kept.into_iter().map(|k| k.0).collect()
        };
        for p in face {
            b.push(p, 0.5 * size.h(&p), Constraint::Face(f as u32));
        }
    }
    b
}

fn triangulate(pts: &[[f64; 3]]) -> Vec<u32> {
    match tetrahedralize(pts) {
        Ok(t) => t.tets.into_iter().flatten().collect(),
        Err(_) => Vec::new(),
    }
}

/// What the figures of a packing are.
#[derive(Debug)]
struct Figures {
    bubbles: usize,
    interior: usize,
    density: f64,
    tets: usize,
    mean_q: f64,
    mean_q_interior: f64,
    min_q: f64,
    min_dihedral: f64,
    slivers_10: usize,
    slivers_5: usize,
    band: f64,
    degree: Vec<usize>,
    range_count: Vec<usize>,
    nearest: f64,
    clearance: f64,
}

fn figures(d: &Domain3, b: &Bubbles<3>, held: usize, size: &SizeField) -> Figures {
    let tets = tetrahedralize(&b.pos).unwrap().tets;
    let (mut sq, mut sqi, mut ni) = (0.0, 0.0, 0usize);
    let (mut min_q, mut min_dih) = (f64::INFINITY, f64::INFINITY);
    let (mut s10, mut s5) = (0, 0);
    let mut edges = BTreeSet::new();
    for t in &tets {
        let p = t.map(|v| b.pos[v as usize]);
        let q = element_q(&p);
        let (amin, _) = element_angles(&p);
        sq += q;
        min_q = min_q.min(q);
        min_dih = min_dih.min(amin);
        s10 += (amin < 10.0) as usize;
        s5 += (amin < 5.0) as usize;
        if t.iter().all(|&v| v as usize >= held) {
            sqi += q;
            ni += 1;
        }
        for a in 0..4 {
            for c in a + 1..4 {
                edges.insert((t[a].min(t[c]), t[a].max(t[c])));
            }
        }
    }
    let n = b.len();
    let mut deg = vec![0usize; n];
    let mut inband = 0;
    for &(i, j) in &edges {
        let (p, q) = (b.pos[i as usize], b.pos[j as usize]);
        let r = dist(p, q) / size.h(&lerp(p, q, 0.5));
        inband += (0.7..=1.4).contains(&r) as usize;
        deg[i as usize] += 1;
        deg[j as usize] += 1;
    }
    let mut degree = vec![0usize; 40];
    let mut range_count = vec![0usize; 40];
    let mut nearest = f64::INFINITY;
    let mut clearance = f64::INFINITY;
    let tree = KdTree::new(&b.pos);
    let rmax = b.radius.iter().fold(0.0f64, |m, r| m.max(*r));
    for i in held..n {
        degree[deg[i].min(39)] += 1;
        let mut c = 0;
        tree.within(&b.pos[i], 1.5 * (b.radius[i] + rmax), |j, d2| {
            let j = j as usize;
            if j == i {
                return;
            }
            let r0 = b.radius[i] + b.radius[j];
            let l = d2.sqrt();
            c += (l < 1.5 * r0) as usize;
            nearest = nearest.min(l / r0);
        });
        range_count[c.min(39)] += 1;
        clearance = clearance.min(d.boundary_distance(b.pos[i], 1.0) / (2.0 * b.radius[i]));
    }
    let vol_h3: f64 = (0..n).map(|i| (2.0 * b.radius[i]).powi(3)).sum::<f64>() / n as f64;
    Figures {
        bubbles: n,
        interior: n - held,
        density: n as f64 * vol_h3 / d.volume(),
        tets: tets.len(),
        mean_q: sq / tets.len() as f64,
        mean_q_interior: sqi / ni.max(1) as f64,
        min_q,
        min_dihedral: min_dih,
        slivers_10: s10,
        slivers_5: s5,
        band: inband as f64 / edges.len() as f64,
        degree,
        range_count,
        nearest,
        clearance,
    }
}

fn mode_of(hist: &[usize]) -> (usize, f64) {
    let total: usize = hist.iter().sum();
    let mean = hist.iter().enumerate().map(|(k, c)| k * c).sum::<usize>() as f64 / total as f64;
    (hist.iter().enumerate().max_by_key(|x| x.1).unwrap().0, mean)
}

fn within(hist: &[usize], lo: usize, hi: usize) -> f64 {
    let total: usize = hist.iter().sum();
    hist[lo..=hi].iter().sum::<usize>() as f64 / total as f64
}

fn env(k: &str, default: f64) -> f64 {
    std::env::var(k)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// The figures of one option (`BM3_*` variables choose it; the defaults are the tunables').
#[test]
#[ignore]
fn measure() {
    let d = cube();
    let spec = std::env::var("BM3_H").unwrap_or("0.1".into());
    let size = field(&spec);
    // BM3_SURFACE=packer: the mesher's own surface (mesher::pack_surface), else the one here
    let ts = std::time::Instant::now();
    let surface = if std::env::var("BM3_SURFACE").is_ok_and(|v| v == "packer") {
        let (s, _) = pack_surface(&d, &size, &PackingParams::default(), &mut |_| {}).unwrap();
        s.bubbles
    } else {
        cube_surface(&d, &size)
    };
    let surface_secs = ts.elapsed().as_secs_f64();
    let def = Seed3Options::default();
    let opt = Seed3Options {
        spacing: env("BM3_SPACING", def.spacing),
        split: env("BM3_SPLIT", def.split),
        centres: env("BM3_CENTRES", def.centres as u8 as f64) > 0.0,
        clearance: env("BM3_CLEAR", def.clearance),
        surface_clearance: env("BM3_SURF", def.surface_clearance),
        thinning: env("BM3_THIN", def.thinning),
    };
    let mode = std::env::var("BM3_MODE").unwrap_or("delaunay".into());
    let params = PackingParams {
        relax: mode != "none",
        trace: std::env::var("BM3_TRACE").is_ok(),
        ..PackingParams::default()
    };
    let f: &(dyn Fn(&[[f64; 3]]) -> Vec<u32> + Sync) = &triangulate;
    let mut tri = Triangulate::new(f);
    tri.skin = env("BM3_SKIN", tri.skin);
    tri.empty_sphere = env("BM3_SPHERE", tri.empty_sphere);
    let tri = (mode == "delaunay").then_some(&tri);
    let mut report = PackingReport::default();
    let t = std::time::Instant::now();
    let b = pack_interior_with(
        &d,
        &surface,
        &size,
        &params,
        &opt,
        tri,
        &mut report,
        &mut |_| {},
    )
    .unwrap();
    let secs = t.elapsed().as_secs_f64();
    let tt = std::time::Instant::now();
    let fg = figures(&d, &b, surface.len(), &size);
    let figure_secs = tt.elapsed().as_secs_f64();
    let (dm, dmean) = mode_of(&fg.degree);
    let (rm, rmean) = mode_of(&fg.range_count);
    println!(
        "h={spec} mode={mode} {opt:?} skin={} sphere={}\n  seeded {} final {} (interior {}), \
         N h^3/V {:.3}, tets {}, mean q {:.4}, interior q {:.4}, min q {:.3}, min dihedral \
         {:.1}, <10deg {}, <5deg {}, band {:.3}, Delaunay degree mode {dm} mean {dmean:.2} \
         [10,18] {:.3}, range count mode {rm} mean {rmean:.2} [10,18] {:.3}, nearest {:.3} r0, \
         clearance {:.3} h, steps {}, controls {} (+{} -{}), stable {}, {:.2} s (surface \
         {surface_secs:.2} s, figures with their tetrahedralization {figure_secs:.2} s)",
        env("BM3_SKIN", 0.2),
        env("BM3_SPHERE", 0.85),
        report.seeded,
        fg.bubbles,
        fg.interior,
        fg.density,
        fg.tets,
        fg.mean_q,
        fg.mean_q_interior,
        fg.min_q,
        fg.min_dihedral,
        fg.slivers_10,
        fg.slivers_5,
        fg.band,
        within(&fg.degree, 10, 18),
        within(&fg.range_count, 10, 18),
        fg.nearest,
        fg.clearance,
        report.steps,
        report.controls,
        report.inserted,
        report.deleted,
        report.stable,
        secs
    );
}

/// The mesher's call: the surface held, the interior packed with Delaunay neighbours.
fn packed(size: &SizeField, params: &PackingParams) -> (Domain3, Bubbles<3>, Bubbles<3>) {
    let d = cube();
    let surface = cube_surface(&d, size);
    let f: &(dyn Fn(&[[f64; 3]]) -> Vec<u32> + Sync) = &triangulate;
    let tri = Triangulate::new(f);
    let mut report = PackingReport::default();
    let b = pack_interior(
        &d,
        &surface,
        size,
        params,
        Some(&tri),
        &mut report,
        &mut |_| {},
    )
    .unwrap();
    (d, surface, b)
}

/// The surface comes back first and unchanged, constraints and all.
fn assert_surface_held(surface: &Bubbles<3>, b: &Bubbles<3>) {
    assert!(b.len() > surface.len());
    assert_eq!(&b.pos[..surface.len()], &surface.pos[..]);
    assert_eq!(&b.constraint[..surface.len()], &surface.constraint[..]);
    assert!(b.constraint[surface.len()..]
        .iter()
        .all(|c| *c == Constraint::Interior));
}

/// Measured on the uniform cube (defaults, Delaunay neighbours): h = 0.1: 1713 bubbles, mean q
/// 0.900 (interior tets 0.929), 98.6 % of edges in [0.7, 1.4] h, every interior bubble with
/// 10-18 Delaunay neighbours and 10-18 within 1.5 r0 (mode 14), nearest pair 0.71 r0, nearest
/// to the boundary 0.55 h; h = 0.07: 4745 bubbles, q 0.916, 99.2 %, nearest 0.71 r0, 0.55 h.
#[test]
fn uniform_cube_interior_is_inside_counted_and_uncollapsed() {
    for h in [0.1, 0.07] {
        let size = SizeField::uniform(h).unwrap();
        let (d, surface, b) = packed(&size, &PackingParams::default());
        assert_surface_held(&surface, &b);
        for i in surface.len()..b.len() {
            assert!(d.contains(b.pos[i]), "h = {h}: bubble {i} outside");
            let c = d.boundary_distance(b.pos[i], h);
            assert!(c >= 0.3 * h, "h = {h}: bubble {i} {c} from the boundary");
        }
        let fg = figures(&d, &b, surface.len(), &size);
        let want = d.volume() / (h.powi(3) * PACKING_CELL_3D);
        let ratio = b.len() as f64 / want;
        assert!(
            (0.85..=1.15).contains(&ratio),
            "h = {h}: {} bubbles, {want:.0} expected",
            b.len()
        );
        assert!(
            within(&fg.degree, 10, 18) >= 0.98,
            "h = {h}: {:?}",
            fg.degree
        );
        assert!(
            within(&fg.range_count, 10, 18) >= 0.97,
            "h = {h}: {:?}",
            fg.range_count
        );
        assert!(
            fg.nearest >= 0.55,
            "h = {h}: collapsed, nearest pair {} r0",
            fg.nearest
        );
        assert!(
            fg.mean_q >= 0.89 && fg.mean_q_interior >= 0.92,
            "h = {h}: {fg:?}"
        );
        assert!(fg.band >= 0.95, "h = {h}: {} of edges in band", fg.band);
    }
}

/// `--no-relax` is the seeding itself, the paper's Fig. 8 baseline: octree points inside, at
/// least the clearances from the boundary and from every surface bubble. The seed is a BCC
/// lattice, good inside (interior tets 0.933) but poor against the surface; relaxation mends
/// the boundary layer (measured h = 0.1: mean q 0.875 seeded against 0.900 relaxed, 0.891
/// against 0.914 at h = 0.07).
#[test]
fn no_relax_gives_the_seeded_bubbles() {
    let h = 0.1;
    let size = SizeField::uniform(h).unwrap();
    let plain = PackingParams {
        relax: false,
        ..PackingParams::default()
    };
    let (d, surface, b) = packed(&size, &plain);
    let seeded = seed_interior(&d, &surface, &size, &plain).unwrap();
    assert_eq!(b.pos, seeded.pos);
    assert_surface_held(&surface, &b);
    let opt = Seed3Options::default();
    for i in surface.len()..b.len() {
        let p = b.pos[i];
        assert!(d.contains(p));
        assert!(d.boundary_distance(p, h) >= opt.clearance * h);
        for j in 0..surface.len() {
            let reach = opt.surface_clearance * (0.5 * h + surface.radius[j]);
            assert!(
                dist(p, surface.pos[j]) >= reach,
                "{p:?} near surface bubble {j}"
            );
        }
    }
    let (_, _, relaxed) = packed(&size, &PackingParams::default());
    let q0 = figures(&d, &b, surface.len(), &size).mean_q;
    let q1 = figures(&d, &relaxed, surface.len(), &size).mean_q;
    assert!(q1 > q0 + 0.01, "relaxed {q1} against seeded {q0}");
}

/// A graded field (h = 0.04 + 0.1 x) around a greedy, unrelaxed surface; measured: 4901
/// bubbles, mean q 0.902 (interior 0.920), 98.9 % of edges in band, nearest pair 0.64 r0,
/// nearest to the boundary 0.36 h.
#[test]
fn graded_cube_interior_follows_h() {
    let size = field("0.04 + 0.1*x");
    let (d, surface, b) = packed(&size, &PackingParams::default());
    assert_surface_held(&surface, &b);
    for i in surface.len()..b.len() {
        assert!(d.contains(b.pos[i]));
        assert!(d.boundary_distance(b.pos[i], 1.0) >= 0.25 * 2.0 * b.radius[i]);
    }
    let fg = figures(&d, &b, surface.len(), &size);
    assert!(
        fg.nearest >= 0.5,
        "collapsed: nearest pair {} r0",
        fg.nearest
    );
    assert!(fg.mean_q >= 0.88 && fg.band >= 0.95, "{fg:?}");
    assert!(within(&fg.degree, 10, 18) >= 0.97, "{:?}", fg.degree);
}

#[test]
fn same_bubbles_with_one_and_two_threads() {
    let size = SizeField::uniform(0.1).unwrap();
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| packed(&size, &PackingParams::default()).2)
    };
    let (a, b) = (run(1), run(2));
    let bits =
        |x: &Bubbles<3>| -> Vec<u64> { x.pos.iter().flatten().map(|v| v.to_bits()).collect() };
    assert_eq!(bits(&a), bits(&b));
    assert_eq!(a.radius, b.radius);
}
