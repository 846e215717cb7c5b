//! Population control's stopping rule and the graded seeding on real meshes: the loop stops
//! when a control finds the population stable and says so, the cap is honoured, the plate
//! with a steep field around its round hole gets edges of the size asked for, and the result
//! does not depend on the number of threads.

use bubblemesh::app::problem::Problem;
use bubblemesh::mesher::MeshOutput;
use std::path::Path;

fn mesh(text: &str) -> MeshOutput<2> {
    let p = Problem::parse(text, Path::new("test.toml")).unwrap();
    let out = bubblemesh::mesh_2d(p.domain2(), &p.size, &p.packing, |_| {}).unwrap();
    out.mesh.sanity_check().unwrap();
    out
}

/// The plate: 2 x 1, a round hole of radius 0.25 (a 48-gon) and a square hole, h
/// graded at slope `s` from 0.008 on the round hole up to 0.08; `extra` is appended.
fn plate(s: f64, extra: &str) -> String {
    let ring: Vec<String> = (0..48)
        .map(|k| {
            let a = k as f64 * std::f64::consts::TAU / 48.0;
            format!("[{}, {}]", 0.6 + 0.25 * a.cos(), 0.5 + 0.25 * a.sin())
        })
        .collect();
    format!(
        "dimension = 2\n[geometry]\nouter = [[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]]\n\
         holes = [[{}], [[1.3, 0.35], [1.6, 0.35], [1.6, 0.65], [1.3, 0.65]]]\n[size]\n\
         expr = \"min(0.08, 0.008 + {s}*abs(sqrt((x-0.6)^2 + (y-0.5)^2) - 0.25))\"\n{extra}",
        ring.join(", ")
    )
}

/// The fraction of the mesh's edges whose length lies within [0.7, 1.4] h(midpoint).
fn in_band(out: &MeshOutput<2>, h: impl Fn([f64; 2]) -> f64) -> f64 {
    let m = &out.mesh;
    let mut edges = std::collections::BTreeSet::new();
    for t in m.elements.chunks(3) {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            edges.insert((a.min(b), a.max(b)));
        }
    }
    let good = edges
        .iter()
        .filter(|&&(a, b)| {
            let (p, q) = (m.nodes[a as usize], m.nodes[b as usize]);
            let l = ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt();
            let r = l / h([0.5 * (p[0] + q[0]), 0.5 * (p[1] + q[1])]);
            (0.7..=1.4).contains(&r)
        })
        .count();
    good as f64 / edges.len() as f64
}

#[test]
fn the_loop_stops_when_the_population_is_stable_and_says_so() {
    let out =
        mesh("dimension = 2\n[geometry]\nouter = [[0,0],[1,0],[1,1],[0,1]]\n[size]\nh = 0.05\n");
    let r = &out.packing;
    assert!(r.stable, "{r:?}");
    assert!(r.controls >= 1 && r.controls < 10, "{r:?}");
    let changed = (r.last_inserted + r.last_deleted - 2 * r.last_swaps) as f64;
    assert!(changed <= 0.001 * r.bubbles as f64, "{r:?}");
    assert_eq!(r.bubbles, r.seeded + r.inserted - r.deleted, "{r:?}");
}

/// At the tip of a 3-degree notch a crowded bubble is deleted and the angular gap it leaves is
/// filled again in the same control, control after control; counted as swaps, those trades no
/// longer keep the loop running to its cap (it had run all 10 controls).
#[test]
fn swaps_at_a_notch_tip_leave_the_population_stable() {
    let half = (1.5f64.to_radians()).tan() * 0.6;
    let out = mesh(&format!(
        "dimension = 2\n[geometry]\nouter = [[0, 0], [1.5, 0], [1.5, 1], [{}, 1], [0.75, 0.4], \
         [{}, 1], [0, 1]]\n[size]\nh = 0.03\n",
        0.75 + half,
        0.75 - half
    ));
    let r = &out.packing;
    assert!(r.stable && r.controls < 10, "{r:?}");
    assert!(
        r.last_swaps > 0 && r.last_swaps <= r.last_inserted.min(r.last_deleted),
        "{r:?}"
    );
    let changed = (r.last_inserted + r.last_deleted - 2 * r.last_swaps) as f64;
    assert!(changed <= 0.001 * r.bubbles as f64, "{r:?}");
    assert_eq!(r.bubbles, r.seeded + r.inserted - r.deleted, "{r:?}");
}

#[test]
fn the_cap_on_population_controls_is_honoured() {
    for cap in [0usize, 1] {
        let out = mesh(&plate(
            0.2,
            &format!("[packing]\npopulation_controls = {cap}\n"),
        ));
        let r = &out.packing;
        assert_eq!(r.controls, cap, "{r:?}");
        if cap == 0 {
            assert!(!r.stable && r.inserted == 0 && r.deleted == 0, "{r:?}");
        }
    }
}

#[test]
fn the_plate_gets_edges_of_the_size_asked_for() {
    for s in [0.2, 0.3] {
        let out = mesh(&plate(s, ""));
        let h = |p: [f64; 2]| {
            let r = ((p[0] - 0.6).powi(2) + (p[1] - 0.5).powi(2)).sqrt();
            (0.008 + s * (r - 0.25).abs()).min(0.08)
        };
        let f = in_band(&out, h);
        assert!(f >= 0.95, "s = {s}: {f:.3} of edges in [0.7, 1.4] h");
        assert!(out.packing.stable, "s = {s}: {:?}", out.packing);
    }
}

#[test]
fn the_same_mesh_on_one_thread_and_on_two() {
    let run = |threads| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| mesh(&plate(0.3, "")))
    };
    let (a, b) = (run(1), run(2));
    assert_eq!(a.mesh.elements, b.mesh.elements);
    let bits = |m: &MeshOutput<2>| -> Vec<[u64; 2]> {
        m.mesh.nodes.iter().map(|p| p.map(f64::to_bits)).collect()
    };
    assert_eq!(bits(&a), bits(&b));
    assert_eq!(a.packing.controls, b.packing.controls);
}
