//! The limits that stop a run before it costs the machine: the element estimate of a steep or
//! thin-layered size field counts the graded h, every adapt step's new sizes are checked, and a
//! solve whose memory would not fit is refused (or, under `auto`, moved from Cholesky to AMG)
//! before the assembly. Each with the exact line the user sees.

use std::path::Path;
#[path = "support/run.rs"]
mod run;
use run::{bm, stderr};

const SQUARE: &str = "dimension = 2\n[geometry]\nouter = [[0, 0], [1, 0], [1, 1], [0, 1]]\n";

/// Writes `text` as `name` in `dir`, runs `mesh` on it, and returns the error line.
fn refused(dir: &Path, name: &str, text: &str, extra: &[&str]) -> String {
    std::fs::write(dir.join(name), text).unwrap();
    let mut args = vec!["mesh", name, "-o", "out.msh"];
    args.extend_from_slice(extra);
    let o = bm(dir, &args);
    assert_eq!(o.status.code(), Some(2), "{name}: {}", stderr(&o));
    assert!(!dir.join("out.msh").exists());
    stderr(&o)
}

#[test]
fn a_thin_layer_of_small_h_is_counted_and_refused() {
    // 1e-5 + 0.01 x: its integral of h^-2 is 9.99e6, 2.30e7 elements; the old grid's first
    // samples, 0.002 in, saw 1.48e7. With the limit at 2e7 it must be refused.
    let d = tempfile::tempdir().unwrap();
    let text = format!("{SQUARE}[size]\nexpr = \"1e-5 + 0.01*x\"\n");
    assert_eq!(
        refused(d.path(), "thin.toml", &text, &["--max-elements", "2e7"]),
        "bubblemesh: thin.toml: size: h asks for about 2.33e7 elements, more than \
         --max-elements 20000000; raise h or the limit\n"
    );
}

#[test]
fn a_field_steeper_than_the_grading_is_counted_as_graded() {
    // 2e-5 + 10 x is graded to 2e-5 + 0.3 x: 1.67e5 per unit of the integral, about 3.8e5
    // elements (the envelope's slope, 0.3 / 1.08, gives 4.2e5 and the cells' samples lean
    // high), where the field as written asks for 1.2e4 and the old grid saw 2.9e1
    let d = tempfile::tempdir().unwrap();
    let text = format!("{SQUARE}[size]\nexpr = \"2e-5 + 10*x\"\n");
    assert_eq!(
        refused(d.path(), "steep.toml", &text, &["--max-elements", "1e5"]),
        "bubblemesh: steep.toml: size: h asks for about 5.93e5 elements, more than \
         --max-elements 100000; raise h or the limit\n"
    );
}

const BLOCK: &str =
    "dimension = 2\n[geometry]\nouter = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]\n\
markers = [1, 2, 3, 4]\n[size]\nh = 0.1\n[material]\nyoung = 1.0\npoisson = 0.3\n\
model = \"plane_strain\"\n[[bc]]\nmarker = 1\nkind = \"fixed\"\n[[bc]]\nmarker = 4\n\
kind = \"traction\"\nvalue = [1.0, 0.0]\n[adapt]\ntarget_error = 1e-4\nmax_steps = 8\n";

#[test]
fn every_adapt_step_is_checked_against_the_limit() {
    // steps 0 and 1 pass; an error target of 1e-4 asks step 2 for far more than the limit of
    // 20 000, refused before it packs, the files of the steps done kept whole
    let d = tempfile::tempdir().unwrap();
    std::fs::write(d.path().join("block.toml"), BLOCK).unwrap();
    let o = bm(
        d.path(),
        &[
            "adapt",
            "block.toml",
            "--out-dir",
            "run",
            "--max-elements",
            "2e4",
            "--quiet",
        ],
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    // the estimate follows step 1's mesh, which the packer's tuning may move by a few per mille
    let line = stderr(&o);
    let estimate = line
        .strip_prefix("bubblemesh: block.toml: adapt step 2: the new size field asks for about ")
        .and_then(|rest| {
            rest.strip_suffix(
            " elements, more than --max-elements 20000; raise adapt.target_error or the limit\n",
        )
        })
        .and_then(|n| n.parse::<f64>().ok())
        .unwrap_or_else(|| panic!("unexpected message: {line}"));
    assert!((5.5e4..7e4).contains(&estimate), "{line}");
    assert!(d.path().join("run/step_1.msh").exists());
    assert!(!d.path().join("run/step_2.msh").exists());
}

#[test]
fn a_solve_that_would_not_fit_is_refused_before_the_assembly() {
    let d = tempfile::tempdir().unwrap();
    std::fs::write(d.path().join("block.toml"), BLOCK).unwrap();
    let o = bm(d.path(), &["mesh", "block.toml", "-o", "m.msh", "--quiet"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = bm(
        d.path(),
        &[
            "solve",
            "block.toml",
            "--mesh",
            "m.msh",
            "-o",
            "s.vtu",
            "--solver",
            "cholesky",
            "--max-memory",
            "1e-5",
        ],
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert_eq!(
        stderr(&o),
        "bubblemesh: block.toml: solve: sparse Cholesky of 238 unknowns on 218 elements would \
         take about 0.2 MiB, more than --max-memory 0.00001; set [solver] kind = \"amg\", \
         coarsen the mesh or raise the limit\n"
    );
    assert!(!d.path().join("s.vtu").exists());
}
