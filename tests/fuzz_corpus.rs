//! The committed fuzz corpus (fuzz/corpus/TARGET/*) and the inputs that found bugs
//! (fuzz/regressions/TARGET/*) replayed as a plain test, without nightly or libFuzzer: every
//! file goes through the same body as its `cargo fuzz` target (fuzz/src/lib.rs), so an input
//! that once crashed, hung or broke a mesh stays fixed.

#[path = "../fuzz/src/lib.rs"]
mod harness;

use std::path::Path;

fn fuzz_dir() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/fuzz"))
}

/// Runs every corpus file of `name`; fails naming each file that panicked.
fn replay(name: &str) {
    let mut files = harness::corpus(&fuzz_dir().join("corpus"), name);
    assert!(!files.is_empty(), "fuzz/corpus/{name} is empty");
    files.extend(harness::corpus(&fuzz_dir().join("regressions"), name));
    let failed: Vec<String> = files
        .iter()
        .filter(|f| {
            let data = std::fs::read(f).unwrap();
            std::panic::catch_unwind(|| harness::run(name, &data)).is_err()
        })
        .map(|f| f.display().to_string())
        .collect();
    assert!(
        failed.is_empty(),
        "{name}: {} inputs failed: {failed:?}",
        failed.len()
    );
}

#[test]
fn every_target_has_a_body_and_a_corpus() {
    let dir = fuzz_dir().join("fuzz_targets");
    let mut bins: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| {
            e.unwrap()
                .path()
                .file_stem()
                .unwrap()
                .to_string_lossy()
                .into_owned()
        })
        .collect();
    bins.sort();
    let mut names: Vec<String> = harness::TARGETS.iter().map(|s| s.to_string()).collect();
    names.sort();
    assert_eq!(bins, names, "fuzz/fuzz_targets and harness::TARGETS differ");
    for name in harness::TARGETS {
        let body = std::fs::read_to_string(dir.join(format!("{name}.rs"))).unwrap();
        assert!(
            body.contains(&format!("bubblemesh_fuzz::run(\"{name}\", data)")),
            "fuzz_targets/{name}.rs does not call the shared body"
        );
    }
}

macro_rules! replay_tests {
    ($($name:ident),*) => {
        $(#[test]
        fn $name() {
            replay(stringify!($name));
        })*
    };
}

replay_tests!(
    problem_toml,
    size_expr,
    poly2,
    poly3,
    node,
    off,
    stl_ascii,
    stl_binary,
    msh,
    vtu,
    medit,
    mesh2d,
    mesh3d
);
