//! Limits instead of crashes, and the same bytes every time: the element-count estimate and
//! `--max-elements`, Ctrl-C and unwritable or full outputs leaving no partial file, and
//! byte-identical output for any thread count and across processes.

use std::path::{Path, PathBuf};
use std::process::Output;
#[path = "support/run.rs"]
mod run;
use run::{bm, bm_command, stderr};

use bubblemesh::app::problem::Problem;

/// The names in `dir`, sorted.
fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .collect();
    v.sort();
    v
}

const SQUARE: &str = "dimension = 2\n[geometry]\nouter = [[0, 0], [1, 0], [1, 1], [0, 1]]\n";
const CUBE: &str = "dimension = 3\n[geometry]\nbox = { min = [0, 0, 0], max = [1, 1, 1] }\n";

#[test]
fn absurd_sizes_are_refused_at_once_with_the_estimate() {
    let d = tempfile::tempdir().unwrap();
    let cases = [
        ("h2.toml", format!("{SQUARE}[size]\nh = 1e-9\n"), "2.30e18"),
        (
            "e2.toml",
            format!("{SQUARE}[size]\nexpr = \"1e-9 + 0*x\"\n"),
            // 2.305e18 exactly, rounded up by the cells' sums
            "2.31e18",
        ),
        ("h3.toml", format!("{CUBE}[size]\nh = 1e-9\n"), "8.73e27"),
        (
            "e3.toml",
            format!("{CUBE}[size]\nexpr = \"1e-6 + 0*z\"\n"),
            "8.73e18",
        ),
    ];
    for (name, text, estimate) in cases {
        std::fs::write(d.path().join(name), text).unwrap();
        let o = bm(d.path(), &["mesh", name, "-o", "out.msh"]);
        assert_eq!(o.status.code(), Some(2), "{name}: {}", stderr(&o));
        assert_eq!(
            stderr(&o),
            format!(
                "bubblemesh: {name}: size: h asks for about {estimate} elements, more than the \
                 default limit 5.0e7 (--max-elements); raise h or the limit\n"
            )
        );
        assert!(!d.path().join("out.msh").exists());
    }
}

#[test]
fn max_elements_refuses_or_lets_through() {
    let d = tempfile::tempdir().unwrap();
    std::fs::write(
        d.path().join("p.toml"),
        format!("{SQUARE}[size]\nh = 0.05\n"),
    )
    .unwrap();
    let o = bm(
        d.path(),
        &["mesh", "p.toml", "-o", "out.msh", "--max-elements", "500"],
    );
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(
        stderr(&o),
        "bubblemesh: p.toml: size: h asks for about 9.22e2 elements, more than --max-elements \
         500; raise h or the limit\n"
    );
    assert!(!d.path().join("out.msh").exists());
    let o = bm(
        d.path(),
        &["mesh", "p.toml", "-o", "out.msh", "--max-elements", "2000"],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let o = bm(
        d.path(),
        &["mesh", "p.toml", "-o", "out.msh", "--max-elements", "abc"],
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("'abc' is not a positive element count"));
}

/// The estimate is within 20 % of the elements made, on uniform and graded fields, 2D and 3D.
#[test]
fn the_estimate_matches_the_meshes() {
    let cases = [
        format!("{SQUARE}[size]\nh = 0.04\n"),
        format!("{SQUARE}[size]\nexpr = \"0.01 + 0.1*x\"\n"),
        "dimension = 2\n[geometry]\nouter = [[0, 0], [2, 0], [2, 1], [1, 1], [1, 2], [0, 2]]\n\
         holes = [[[0.3, 0.3], [0.6, 0.3], [0.6, 0.6], [0.3, 0.6]]]\n[size]\n\
         expr = \"0.02 + 0.1*sqrt((x-1)^2 + (y-1)^2)\"\n"
            .to_string(),
        format!("{CUBE}[size]\nh = 0.125\n"),
        format!("{CUBE}[size]\nexpr = \"0.08 + 0.15*z\"\n"),
    ];
    for text in cases {
        let p = Problem::parse(&text, Path::new("p.toml")).unwrap();
        let made = match bubblemesh::app::mesh_problem_any(&p, |_| {}).unwrap() {
            bubblemesh::app::AnyOutput::Two(o) => o.mesh.n_elements(),
            bubblemesh::app::AnyOutput::Three(o) => o.mesh.n_elements(),
        };
        let ratio = made as f64 / p.estimated_elements;
        assert!(
            (0.8..1.2).contains(&ratio),
            "{text}: made {made}, estimated {}",
            p.estimated_elements
        );
    }
}

/// Ctrl-C at any moment: the run stops with exit code 130 and one line, and leaves nothing
/// but its input (the temporary files of the writes in flight are removed); a run that ends
/// before the signal leaves complete files.
#[cfg(unix)]
#[test]
fn sigint_leaves_no_partial_file() {
    use std::os::unix::process::CommandExt;
    let d = tempfile::tempdir().unwrap();
    let text = format!("{SQUARE}[size]\nh = 0.006\n");
    let mut interrupted = 0;
    for (k, delay_ms) in [100u64, 400, 800, 1500, 2500, 4000, 6000, 9000]
        .into_iter()
        .enumerate()
    {
        let dir = d.path().join(format!("run{k}"));
        std::fs::create_dir(&dir).unwrap();
        std::fs::write(dir.join("p.toml"), &text).unwrap();
        let mut cmd = bm_command(
            &dir,
            &[
                "mesh", "p.toml", "-o", "m.msh", "-o", "m.vtu", "-o", "m.mesh",
            ],
        );
        // SAFETY: only async-signal-safe calls between fork and exec; a parent that ignores
        // SIGINT (a background job) must not make the child ignore it.
        unsafe {
            cmd.pre_exec(|| {
                libc::signal(libc::SIGINT, libc::SIG_DFL);
                Ok(())
            });
        }
        let child = cmd
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        std::thread::sleep(std::time::Duration::from_millis(delay_ms));
        // SAFETY: a plain kill(2) on the child's pid, which is not reaped before wait below.
        unsafe {
            libc::kill(child.id() as i32, libc::SIGINT);
        }
        let o = child.wait_with_output().unwrap();
        if o.status.success() {
            for f in ["m.msh", "m.vtu", "m.mesh"] {
                bubblemesh::io::read_mesh::<2>(&dir.join(f)).unwrap();
            }
            assert_eq!(names(&dir), ["m.mesh", "m.msh", "m.vtu", "p.toml"]);
            break;
        }
        assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
        assert_eq!(
            stderr(&o),
            "bubblemesh: interrupted (SIGINT); no partial file left\n"
        );
        // What is left is the problem and the outputs finished before the signal, in the order
        // they are written, each whole: no temporary file, no half of one.
        let left: Vec<String> = names(&dir).into_iter().filter(|n| n != "p.toml").collect();
        let order = ["m.msh", "m.vtu", "m.mesh"];
        assert!(
            left.len() < order.len()
                && left
                    .iter()
                    .all(|n| order[..left.len()].contains(&n.as_str())),
            "after {delay_ms} ms: {left:?}"
        );
        for f in &left {
            bubblemesh::io::read_mesh::<2>(&dir.join(f)).unwrap();
        }
        interrupted += 1;
    }
    assert!(interrupted > 0);
}

/// An output that cannot be written is one line and exit code 2, and leaves no file: a
/// folder that does not exist, a path through a file, a folder without write permission
/// (skipped when running as root, who may write anyway), and a full disk (a file size limit).
#[cfg(unix)]
#[test]
fn unwritable_and_full_outputs_are_one_line_errors() {
    use std::os::unix::fs::PermissionsExt;
    use std::os::unix::process::CommandExt;
    let d = tempfile::tempdir().unwrap();
    std::fs::write(
        d.path().join("p.toml"),
        format!("{SQUARE}[size]\nh = 0.05\n"),
    )
    .unwrap();
    std::fs::write(d.path().join("file"), "x").unwrap();
    let one_line = |o: &Output, want: &str| {
        assert_eq!(o.status.code(), Some(2), "{}", stderr(o));
        assert_eq!(stderr(o), format!("bubblemesh: {want}\n"));
    };
    let o = bm(d.path(), &["mesh", "p.toml", "-o", "missing/m.msh"]);
    one_line(&o, "missing/m.msh: No such file or directory (os error 2)");
    let o = bm(d.path(), &["mesh", "p.toml", "-o", "file/m.msh"]);
    one_line(&o, "file/m.msh: Not a directory (os error 20)");

    let ro = d.path().join("ro");
    std::fs::create_dir(&ro).unwrap();
    std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o555)).unwrap();
    if std::fs::write(ro.join("probe"), "x").is_ok() {
        std::fs::remove_file(ro.join("probe")).unwrap();
        io_support_skip("the read-only folder case: this user may write anywhere");
    } else {
        let o = bm(d.path(), &["mesh", "p.toml", "-o", "ro/m.msh"]);
        one_line(&o, "ro/m.msh: Permission denied (os error 13)");
        assert!(names(&ro).is_empty());
    }

    // A full disk, as a file size limit of 4 KiB: the write fails half-way (SIGXFSZ ignored,
    // so write(2) returns EFBIG), and the half-written temporary file is removed.
    let full = d.path().join("full");
    std::fs::create_dir(&full).unwrap();
    std::fs::write(full.join("p.toml"), format!("{SQUARE}[size]\nh = 0.05\n")).unwrap();
    let mut cmd = bm_command(&full, &["mesh", "p.toml", "-o", "m.msh"]);
    // SAFETY: setrlimit and signal are async-signal-safe, called between fork and exec.
    unsafe {
        cmd.pre_exec(|| {
            let lim = libc::rlimit {
                rlim_cur: 4096,
                rlim_max: 4096,
            };
            libc::setrlimit(libc::RLIMIT_FSIZE, &lim);
            libc::signal(libc::SIGXFSZ, libc::SIG_IGN);
            Ok(())
        });
    }
    let o = cmd.output().unwrap();
    one_line(&o, "m.msh: File too large (os error 27)");
    assert_eq!(names(&full), ["p.toml"]);
    std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o755)).unwrap();
}

fn io_support_skip(why: &str) {
    use std::io::Write;
    let _ = writeln!(std::io::stderr(), "skipped: {why}");
}

/// The L-shape of the paper's 4.2 at h = 5, adapted for three steps.
fn lshape() -> String {
    let demo = bubblemesh::demos::demo("lshape2d").unwrap();
    demo.replace("h = 10.0", "h = 5.0")
        .replace("max_steps = 8", "max_steps = 3")
}

/// The cube of the paper's 4.3 at h = 10, with a target of 15 % so that its second step stays
/// small.
fn cube() -> String {
    bubblemesh::demos::demo("cube3d")
        .unwrap()
        .replace("h = 8.0", "h = 10.0")
        .replace("target_error = 0.005", "target_error = 0.15")
}

/// One command run for the reproducibility test: a name, its arguments (in a fresh folder
/// holding the problems `l2.toml` and `c3.toml` and their meshes `ref2.msh` and `ref3.msh`),
/// and the files or folders it writes.
type Case = (
    &'static str,
    &'static [&'static str],
    &'static [&'static str],
);

const CASES: &[Case] = &[
    (
        "mesh 2D",
        &[
            "mesh", "l2.toml", "-o", "m.msh", "-o", "m.vtu", "-o", "m.node",
        ],
        &["m.msh", "m.vtu", "m.node", "m.ele", "m.poly"],
    ),
    (
        "mesh 3D",
        &[
            "mesh", "c3.toml", "-o", "m.msh", "-o", "m.vtu", "-o", "m.mesh",
        ],
        &["m.msh", "m.vtu", "m.mesh"],
    ),
    (
        "solve 2D",
        &["solve", "l2.toml", "--mesh", "ref2.msh", "-o", "s.vtu"],
        &["s.vtu"],
    ),
    ("adapt 2D", &["adapt", "l2.toml", "--out-dir", "a"], &["a"]),
    (
        "solve 3D",
        &["solve", "c3.toml", "--mesh", "ref3.msh", "-o", "s.vtu"],
        &["s.vtu"],
    ),
    ("adapt 3D", &["adapt", "c3.toml", "--out-dir", "a"], &["a"]),
];

/// The bytes of `path` (a file, or every file of a folder but `report.json`, which holds the
/// seconds), by name.
fn contents(path: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    if path.is_dir() {
        names(path)
            .into_iter()
            .filter(|n| n != "report.json")
            .flat_map(|n| contents(&path.join(n)))
            .collect()
    } else {
        vec![(path.to_path_buf(), std::fs::read(path).unwrap())]
    }
}

#[test]
fn same_bytes_for_1_2_and_4_threads_and_across_processes() {
    let d = tempfile::tempdir().unwrap();
    let setup = |dir: &Path| {
        std::fs::create_dir_all(dir).unwrap();
        std::fs::write(dir.join("l2.toml"), lshape()).unwrap();
        std::fs::write(dir.join("c3.toml"), cube()).unwrap();
    };
    let base = d.path().join("base");
    setup(&base);
    for (p, m) in [("l2.toml", "ref2.msh"), ("c3.toml", "ref3.msh")] {
        let o = bm(&base, &["mesh", p, "-o", m, "--quiet"]);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    for (name, args, outputs) in CASES {
        let mut first: Option<Vec<(PathBuf, Vec<u8>)>> = None;
        // 1 thread twice: two processes must agree as well as two thread counts
        for (run, threads) in ["1", "2", "4", "1"].into_iter().enumerate() {
            let dir = d.path().join(format!("{}-{run}", name.replace(' ', "_")));
            setup(&dir);
            for m in ["ref2.msh", "ref3.msh"] {
                std::fs::copy(base.join(m), dir.join(m)).unwrap();
            }
            let o = bm_command(&dir, args)
                .arg("--quiet")
                .env("RAYON_NUM_THREADS", threads)
                .output()
                .unwrap();
            assert!(o.status.success(), "{name}: {}", stderr(&o));
            let got: Vec<(PathBuf, Vec<u8>)> = outputs
                .iter()
                .flat_map(|f| contents(&dir.join(f)))
                .map(|(p, b)| (p.strip_prefix(&dir).unwrap().to_path_buf(), b))
                .collect();
            assert!(!got.is_empty() && got.iter().all(|(_, b)| !b.is_empty()));
            match &first {
                None => first = Some(got),
                Some(want) => {
                    assert_eq!(got.len(), want.len(), "{name}");
                    for ((p, a), (_, b)) in got.iter().zip(want) {
                        assert!(
                            a == b,
                            "{name}: {} differs at {threads} threads",
                            p.display()
                        );
                    }
                }
            }
        }
    }
}
