//! The 3D solver (linear tetrahedra) against exact solutions: the patch test (a linear field to
//! round-off on an irregular tet mesh, under prescribed displacements and under tractions),
//! rollers and pressure on oblique facets, the convergence rate N^(-1/3) and the effectivity of
//! the estimator on a smooth field, determinism, the free rigid-body motion's message, and
//! scikit-fem's displacements on the same mesh (when a Python with skfem is found).

#[allow(dead_code)]
#[path = "support/exact.rs"]
mod exact;
#[allow(dead_code)]
#[path = "support/testmesh.rs"]
mod testmesh;

use bubblemesh::estimate::{estimate, Recovery};
use bubblemesh::fem::tet4::{apply_3d, elasticity_matrix_3d};
use bubblemesh::fem::{constant, solve, BcKind, BoundaryCondition, Field, Material, Problem};
use bubblemesh::Mesh;
use exact::{energy_error3, problem3, voigt_times_normal, Manufactured3};
use std::sync::Arc;
use testmesh::cuboid;

fn material() -> Material {
    Material {
        young: 200.0,
        poisson: 0.3,
        ..Default::default()
    }
}

/// u = c + G x: uniform strain and stress.
#[derive(Clone, Copy)]
struct Linear3 {
    c: [f64; 3],
    g: [[f64; 3]; 3],
}

impl Linear3 {
    fn sample() -> Self {
        Linear3 {
            c: [0.01, -0.02, 0.015],
            g: [
                [1.0e-3, -2.0e-3, 0.5e-3],
                [0.7e-3, 1.5e-3, -1.2e-3],
                [-0.4e-3, 0.9e-3, 2.0e-3],
            ],
        }
    }
    fn displacement(&self, x: [f64; 3]) -> [f64; 3] {
        std::array::from_fn(|i| self.c[i] + (0..3).map(|j| self.g[i][j] * x[j]).sum::<f64>())
    }
    fn stress(&self, m: &Material) -> [f64; 6] {
        let g = self.g;
        let e = [
            g[0][0],
            g[1][1],
            g[2][2],
            g[1][2] + g[2][1],
            g[0][2] + g[2][0],
            g[0][1] + g[1][0],
        ];
        apply_3d(&elasticity_matrix_3d(m), &e)
    }
    fn fields(self) -> [Option<Field<3>>; 3] {
        std::array::from_fn(|i| {
            let f: Field<3> = Arc::new(move |x| self.displacement(x)[i]);
            Some(f)
        })
    }
}

/// σ n on the box face of `marker` (outward normals ±e_a).
fn box_traction(s: [f64; 6], marker: i32) -> [Field<3>; 3] {
    let a = ((marker - 1) / 2) as usize;
    let sign = if marker % 2 == 0 { 1.0 } else { -1.0 };
    // Row a of the symmetric stress tensor from Voigt (xx, yy, zz, yz, zx, xy).
    let t = [[s[0], s[5], s[4]], [s[5], s[1], s[3]], [s[4], s[3], s[2]]][a];
    t.map(|c| -> Field<3> { Arc::new(move |_| sign * c) })
}

fn max_nodal_error(mesh: &Mesh<3>, u: &[[f64; 3]], ex: &Linear3) -> f64 {
    mesh.nodes
        .iter()
        .zip(u)
        .map(|(&x, uh)| {
            let ue = ex.displacement(x);
            (0..3).map(|k| (uh[k] - ue[k]).abs()).fold(0.0, f64::max)
        })
        .fold(0.0, f64::max)
}

#[test]
fn patch_test_displacement_and_traction() {
    let mesh = cuboid([3, 4, 3], [0.0, -1.0, 0.5], [2.0, 1.0, 1.5], 0.25, 7);
    let m = material();
    let ex = Linear3::sample();
    let s = ex.stress(&m);
    let scale = s.iter().fold(0.0f64, |a, c| a.max(c.abs()));
    // All faces prescribed: the interior nodes must take the linear field.
    let all: Vec<BoundaryCondition<3>> = (1..=6)
        .map(|marker| BoundaryCondition {
            marker,
            kind: BcKind::Displacement(ex.fields()),
        })
        .collect();
    // One face prescribed, the five others loaded by σ n.
    let mut loaded = vec![BoundaryCondition {
        marker: 1,
        kind: BcKind::Displacement(ex.fields()),
    }];
    loaded.extend((2..=6).map(|marker| BoundaryCondition {
        marker,
        kind: BcKind::Traction(box_traction(s, marker)),
    }));
    for bcs in [all, loaded] {
        let p = Problem {
            material: m,
            bcs,
            body_force: None,
        };
        let sol = solve(&mesh, &p).unwrap();
        let err = max_nodal_error(&mesh, &sol.displacement, &ex);
        assert!(err < 1e-13, "nodal error {err:e}");
        for se in &sol.stress {
            for k in 0..6 {
                assert!((se[k] - s[k]).abs() < 1e-11 * scale, "{se:?} vs {s:?}");
            }
        }
    }
}

/// The cuboid `[0, 1]³` mapped by x ↦ A x: planar faces of oblique, non-orthogonal normals.
fn sheared(n: usize, a: [[f64; 3]; 3]) -> Mesh<3> {
    let mut mesh = cuboid([n; 3], [0.0; 3], [1.0; 3], 0.2, 3);
    for p in mesh.nodes.iter_mut() {
        *p = std::array::from_fn(|i| (0..3).map(|j| a[i][j] * p[j]).sum());
    }
    mesh
}

/// The rotation about the axes z, x and y by 0.5, 0.4 and −0.3 radians.
fn rotation() -> [[f64; 3]; 3] {
    let mul = |a: [[f64; 3]; 3], b: [[f64; 3]; 3]| -> [[f64; 3]; 3] {
        std::array::from_fn(|i| std::array::from_fn(|j| (0..3).map(|k| a[i][k] * b[k][j]).sum()))
    };
    let (s1, c1) = 0.5f64.sin_cos();
    let (s2, c2) = 0.4f64.sin_cos();
    let (s3, c3) = (-0.3f64).sin_cos();
    let rz = [[c1, -s1, 0.0], [s1, c1, 0.0], [0.0, 0.0, 1.0]];
    let rx = [[1.0, 0.0, 0.0], [0.0, c2, -s2], [0.0, s2, c2]];
    let ry = [[c3, 0.0, s3], [0.0, 1.0, 0.0], [-s3, 0.0, c3]];
    mul(mul(rz, rx), ry)
}

#[test]
fn rollers_on_oblique_facets_their_edges_and_corner() {
    let m = material();
    // A rotated box: u = R diag(c) Rᵀ x is a principal strain state of the box's own axes, so
    // its stress σ = R diag(σ') Rᵀ loads the faces normally. Rollers on the three faces through
    // the origin (meeting in three edges and a corner) and σ n on the three others make it exact.
    let r = rotation();
    let mesh = sheared(3, r);
    let c = [1.0e-3, -0.6e-3, 0.8e-3];
    let g: [[f64; 3]; 3] = std::array::from_fn(|i| {
        std::array::from_fn(|j| (0..3).map(|k| r[i][k] * c[k] * r[j][k]).sum())
    });
    let ex = Linear3 { c: [0.0; 3], g };
    let s = ex.stress(&m);
    let mut bcs: Vec<BoundaryCondition<3>> = [1, 3, 5]
        .map(|marker| BoundaryCondition {
            marker,
            kind: BcKind::Roller,
        })
        .to_vec();
    for axis in 0..3 {
        let n: [f64; 3] = std::array::from_fn(|k| r[k][axis]);
        let t = voigt_times_normal(&s, &n);
        bcs.push(BoundaryCondition {
            marker: 2 * axis as i32 + 2,
            kind: BcKind::Traction(t.map(constant)),
        });
    }
    let p = Problem {
        material: m,
        bcs,
        body_force: None,
    };
    let sol = solve(&mesh, &p).unwrap();
    let err = max_nodal_error(&mesh, &sol.displacement, &ex);
    assert!(err < 1e-14, "nodal error {err:e}");
    // A sheared box (non-orthogonal oblique faces) under hydrostatic load: pressure p on the
    // three outer faces, rollers on the three through the origin, u = −p(1 − 2ν)/E x (the only
    // linear field whose traction is normal on every plane).
    let mesh = sheared(3, [[1.0, 0.3, -0.2], [0.25, 0.9, 0.35], [-0.15, 0.2, 1.1]]);
    // Hydrostatic: pressure p on the three outer faces, rollers on the others, u = −p(1 − 2ν)/E x.
    let pressure = 2.5;
    let mut bcs: Vec<BoundaryCondition<3>> = [1, 3, 5]
        .map(|marker| BoundaryCondition {
            marker,
            kind: BcKind::Roller,
        })
        .to_vec();
    bcs.extend([2, 4, 6].map(|marker| BoundaryCondition {
        marker,
        kind: BcKind::Pressure(Arc::new(move |x: [f64; 3]| pressure + 0.0 * x[0])),
    }));
    let p = Problem {
        material: m,
        bcs,
        body_force: None,
    };
    let sol = solve(&mesh, &p).unwrap();
    let k = -pressure * (1.0 - 2.0 * m.poisson) / m.young;
    let ex = Linear3 {
        c: [0.0; 3],
        g: std::array::from_fn(|i| std::array::from_fn(|j| if i == j { k } else { 0.0 })),
    };
    let err = max_nodal_error(&mesh, &sol.displacement, &ex);
    assert!(err < 1e-11 * k.abs(), "hydrostatic nodal error {err:e}");
    for se in &sol.stress {
        for i in 0..6 {
            let want = if i < 3 { -pressure } else { 0.0 };
            assert!((se[i] - want).abs() < 1e-10 * pressure, "{se:?}");
        }
    }
}

#[test]
fn free_rigid_body_motion_is_named() {
    let mesh = cuboid([2, 2, 2], [0.0; 3], [1.0, 2.0, 3.0], 0.0, 0);
    let run = |bcs: Vec<BoundaryCondition<3>>| {
        let p = Problem {
            material: material(),
            bcs,
            body_force: None,
        };
        solve(&mesh, &p).unwrap_err()
    };
    let roller = |marker| BoundaryCondition {
        marker,
        kind: BcKind::Roller,
    };
    // Rollers on x = 0 and y = 0 stop five motions; the translation along z is left.
    let err = run(vec![roller(1), roller(3)]);
    assert!(err.is_input());
    assert_eq!(
        err.to_string(),
        "rigid-body motion is free: the supports on markers 1, 3 leave a translation along \
         (0.000000, 0.000000, 1.000000) unconstrained; add supports"
    );
    // No supports at all: all six modes are free.
    let err = run(vec![BoundaryCondition {
        marker: 6,
        kind: BcKind::Pressure(constant(1.0)),
    }]);
    assert!(err.is_input());
    assert!(
        err.to_string()
            .starts_with("rigid-body motion is free: no supports leave a "),
        "{err}"
    );
    // Three rollers on the faces through the origin stop all six.
    let p = Problem {
        material: material(),
        bcs: vec![roller(1), roller(3), roller(5)],
        body_force: Some([constant(0.0), constant(0.0), constant(-1.0)]),
    };
    solve(&mesh, &p).unwrap();
}

#[test]
fn an_inverted_tetrahedron_is_named() {
    let mut mesh = cuboid([1, 1, 1], [0.0; 3], [1.0; 3], 0.0, 0);
    mesh.elements.swap(4 * 3 + 1, 4 * 3 + 2);
    let p = Problem {
        material: material(),
        bcs: vec![BoundaryCondition {
            marker: 1,
            kind: BcKind::Fixed,
        }],
        body_force: None,
    };
    let err = solve(&mesh, &p).unwrap_err();
    assert!(err.is_input());
    assert_eq!(
        err.to_string(),
        "element 3 has non-positive volume -1.6666666666666666e-1: elements must be positively \
         oriented and not degenerate"
    );
}

/// The smooth problem on the unit cube of `n³` cells: the exact displacement on the faces
/// x = 0, y = 0, z = 0, its tractions on the three others, its body force.
fn smooth(n: usize) -> (Mesh<3>, Material, Manufactured3, Problem<3>) {
    let mesh = cuboid([n; 3], [0.0; 3], [1.0; 3], 0.0, 0);
    let m = Material {
        young: 1.0e3,
        poisson: 0.3,
        ..Default::default()
    };
    let ex = Manufactured3::new(&m);
    let p = problem3(
        ex,
        m,
        &[1, 3, 5],
        &[
            (2, [1.0, 0.0, 0.0]),
            (4, [0.0, 1.0, 0.0]),
            (6, [0.0, 0.0, 1.0]),
        ],
    );
    (mesh, m, ex, p)
}

#[test]
fn smooth_field_converges_at_the_optimal_rate_and_spr_is_accurate() {
    let mut rows = Vec::new();
    for n in [6, 12, 24] {
        let (mesh, m, ex, p) = smooth(n);
        let sol = solve(&mesh, &p).unwrap();
        let exact = energy_error3(&mesh, &m, &sol, &ex);
        let spr = estimate(&mesh, &m, &sol, Recovery::Spr).unwrap();
        let l2 = estimate(&mesh, &m, &sol, Recovery::L2Projection).unwrap();
        let (e_spr, e_l2) = (
            spr.error_norm / exact.error_norm,
            l2.error_norm / exact.error_norm,
        );
        println!(
            "n = {n:2}: {} dofs, exact relative error {:.5}, effectivity SPR {e_spr:.4}, L2 {e_l2:.4}, eta {:.5}",
            sol.dofs,
            exact.relative(),
            spr.eta
        );
        rows.push((sol.dofs as f64, exact.error_norm, e_spr));
    }
    let k = rows.len() - 1;
    let slope = (rows[k].1 / rows[k - 1].1).ln() / (rows[k].0 / rows[k - 1].0).ln();
    println!("energy error against unknowns: slope {slope:.4}");
    assert!((slope + 1.0 / 3.0).abs() < 0.1, "slope {slope}");
    let eff = rows[k].2;
    assert!((0.95..=1.05).contains(&eff), "SPR effectivity {eff}");
}

#[test]
fn the_thread_count_changes_no_bit() {
    let (mesh, m, _, p) = smooth(5);
    let run = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| {
                let sol = solve(&mesh, &p).unwrap();
                let est = estimate(&mesh, &m, &sol, Recovery::Spr).unwrap();
                (sol.displacement, sol.stress, est.element_errors, est.eta)
            })
    };
    let (a, b) = (run(1), run(2));
    let bits = |v: &[[f64; 3]]| v.iter().flatten().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&a.0), bits(&b.0));
    assert!(a
        .1
        .iter()
        .zip(&b.1)
        .all(|(x, y)| x.map(f64::to_bits) == y.map(f64::to_bits)));
    assert_eq!(
        a.2.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
        b.2.iter().map(|x| x.to_bits()).collect::<Vec<_>>()
    );
    assert_eq!(a.3.to_bits(), b.3.to_bits());
}

/// The same elasticity problem in scikit-fem: the mesh and the loads from argv[1] (JSON), the
/// nodal displacements as JSON on stdout.
const SKFEM: &str = r#"
import json, sys
import numpy as np
from skfem import Basis, ElementTetP1, ElementVector, FacetBasis, LinearForm, MeshTet, asm, condense, solve
from skfem.models.elasticity import lame_parameters, linear_elasticity

d = json.load(open(sys.argv[1]))
p = np.array(d["nodes"], dtype=float).T
t = np.array(d["elements"], dtype=np.int64).T
mesh = MeshTet(p, t)
e = ElementVector(ElementTetP1())
ib = Basis(mesh, e)
K = asm(linear_elasticity(*lame_parameters(d["young"], d["poisson"])), ib)

@LinearForm
def body(v, w):
    x = w.x
    return 0.5 * v.value[0] - 2.0 * x[0] * v.value[2]

@LinearForm
def traction(v, w):
    x = w.x
    return 0.3 * v.value[1] - (1.0 + x[1]) * v.value[2]

xmax = p[0].max()
fb = FacetBasis(mesh, e, facets=mesh.facets_satisfying(lambda x: x[0] > xmax - 1e-9))
f = asm(body, ib) + asm(traction, fb)
fixed = np.where(p[0] < p[0].min() + 1e-9)[0]
D = ib.nodal_dofs[:, fixed].ravel()
u = solve(*condense(K, f, D=D))
print(json.dumps(u[ib.nodal_dofs].T.tolist()))
"#;

/// A Python that imports skfem: $BUBBLEMESH_REFEREE_PYTHON, else python3 on the PATH.
fn skfem_python() -> Option<String> {
    let candidates = std::env::var("BUBBLEMESH_REFEREE_PYTHON")
        .into_iter()
        .chain(["python3".to_string()]);
    for py in candidates {
        let ok = std::process::Command::new(&py)
            .args(["-c", "import skfem"])
            .output()
            .map(|o| o.status.success())
            .unwrap_or(false);
        if ok {
            return Some(py);
        }
    }
    None
}

#[test]
fn displacements_equal_scikit_fem_on_the_same_mesh() {
    let Some(py) = skfem_python() else {
        println!(
            "skipped: no Python with scikit-fem (set BUBBLEMESH_REFEREE_PYTHON to one that has it)"
        );
        return;
    };
    let mesh = cuboid([5, 3, 3], [0.0; 3], [2.0, 1.0, 1.0], 0.25, 11);
    let m = Material {
        young: 1.0e3,
        poisson: 0.3,
        ..Default::default()
    };
    let p = Problem {
        material: m,
        bcs: vec![
            BoundaryCondition {
                marker: 1,
                kind: BcKind::Fixed,
            },
            BoundaryCondition {
                marker: 2,
                kind: BcKind::Traction([
                    constant(0.0),
                    constant(0.3),
                    Arc::new(|x: [f64; 3]| -(1.0 + x[1])),
                ]),
            },
        ],
        body_force: Some([
            constant(0.5),
            constant(0.0),
            Arc::new(|x: [f64; 3]| -2.0 * x[0]),
        ]),
    };
    let sol = solve(&mesh, &p).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("mesh.json");
    let data = serde_json::json!({
        "nodes": mesh.nodes,
        "elements": mesh.elements.chunks_exact(4).collect::<Vec<_>>(),
        "young": m.young,
        "poisson": m.poisson,
    });
    std::fs::write(&input, data.to_string()).unwrap();
    let script = dir.path().join("skfem_elasticity.py");
    std::fs::write(&script, SKFEM).unwrap();
    let out = std::process::Command::new(&py)
        .arg(&script)
        .arg(&input)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let theirs: Vec<[f64; 3]> = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(theirs.len(), mesh.nodes.len());
    let scale = sol
        .displacement
        .iter()
        .flatten()
        .fold(0.0f64, |a, c| a.max(c.abs()));
    let diff = sol
        .displacement
        .iter()
        .zip(&theirs)
        .flat_map(|(a, b)| (0..3).map(move |k| (a[k] - b[k]).abs()))
        .fold(0.0f64, f64::max);
    println!("scikit-fem: max |u - u_skfem| = {diff:.3e}, max |u| = {scale:.3e}");
    assert!(diff <= 1e-6 * scale, "{diff:e} of {scale:e}");
}

fn bm(dir: &std::path::Path, args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_bubblemesh"))
        .current_dir(dir)
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn solve_command_on_a_3d_problem() {
    let d = tempfile::tempdir().unwrap();
    let toml = "dimension = 3\n[geometry]\nbox = { min = [0, 0, 0], max = [2, 0.5, 0.5] }\n\
                [size]\nh = 0.15\n[material]\nyoung = 1000.0\npoisson = 0.3\n\
                [[bc]]\nmarker = 1\nkind = \"fixed\"\n\
                [[bc]]\nmarker = 3\nkind = \"roller\"\n\
                [[bc]]\nmarker = 2\nkind = \"traction\"\nvalue = [0.0, 0.0, \"-1 - z\"]\n\
                [[bc]]\nmarker = 6\nkind = \"pressure\"\nvalue = \"0.1*x\"\n\
                [load]\nbody_force = [0.0, 0.0, \"-0.5*y\"]\n";
    std::fs::write(d.path().join("b.toml"), toml).unwrap();
    let o = bm(d.path(), &["mesh", "b.toml", "-o", "b.msh", "--quiet"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let mut vtus = Vec::new();
    for threads in ["1", "2"] {
        let out = format!("b{threads}.vtu");
        let o = bm(
            d.path(),
            &[
                "solve",
                "b.toml",
                "--mesh",
                "b.msh",
                "-o",
                &out,
                "--json",
                "--threads",
                threads,
            ],
        );
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let s: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        let eta = s["eta"].as_f64().unwrap();
        assert!(eta > 0.0 && eta < 0.5, "{s}");
        vtus.push(std::fs::read(d.path().join(&out)).unwrap());
    }
    assert!(
        vtus[0] == vtus[1],
        "the .vtu differs between 1 and 2 threads"
    );
    let (mesh, data) = bubblemesh::io::read_mesh::<3>(&d.path().join("b1.vtu")).unwrap();
    let u = data.point("displacement").unwrap();
    assert_eq!((u.components, u.values.len()), (3, 3 * mesh.nodes.len()));
    let stress = data.cell("stress").unwrap();
    assert_eq!(stress.components, 6);
    for name in ["von_mises", "error"] {
        assert_eq!(
            data.cell(name).unwrap().values.len(),
            mesh.n_elements(),
            "{name}"
        );
    }
    // The fixed face does not move, the roller face does not move along y, the load bends down.
    let mut tip = 0.0f64;
    for (v, x) in mesh.nodes.iter().enumerate() {
        let uv = &u.values[3 * v..3 * v + 3];
        if x[0] == 0.0 {
            assert!(uv.iter().all(|c| *c == 0.0), "{x:?} {uv:?}");
        }
        if x[1] == 0.0 {
            assert!(uv[1].abs() < 1e-14, "{x:?} {uv:?}");
        }
        tip = tip.min(uv[2]);
    }
    assert!(tip < 0.0);
    let o = bm(
        d.path(),
        &["solve", "b.toml", "--mesh", "b.msh", "-o", "c.vtu"],
    );
    let line = String::from_utf8_lossy(&o.stdout);
    assert!(
        line.starts_with("eta = ") && line.contains(" % ("),
        "{line}"
    );
    // Free motion: only the roller on y = 0 holds the body.
    let loose = toml.replace(
        "marker = 1\nkind = \"fixed\"",
        "marker = 4\nkind = \"roller\"",
    );
    std::fs::write(d.path().join("loose.toml"), loose).unwrap();
    let o = bm(
        d.path(),
        &["solve", "loose.toml", "--mesh", "b.msh", "-o", "l.vtu"],
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert_eq!(
        err,
        "bubblemesh: loose.toml: rigid-body motion is free: the supports on markers 4, 3 leave \
         a translation along (1.000000, 0.000000, 0.000000) unconstrained; add supports\n"
    );
    assert!(!d.path().join("l.vtu").exists());
}
