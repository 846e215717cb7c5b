//! The crate's layering, checked on its source: every `crate::` path in a stage points down the
//! chain geometry → size → packing → delaunay → mesh → mesher → fem → estimate → adapt → app;
//! `io` (formats) and `report` (pictures) stand beside it and only `app` uses them; `error` is
//! the sink that names the typed errors of the stages it carries. No source file is over 800
//! lines, and none points the reader outside the repository.

use std::path::{Path, PathBuf};

const CHAIN: &[&str] = &[
    "geometry", "size", "packing", "delaunay", "mesh", "mesher", "fem", "estimate", "adapt", "app",
];

/// The modules each module beside the chain may use.
const BESIDE: &[(&str, &[&str])] = &[
    ("error", &["size", "fem", "delaunay"]),
    ("io", &["error", "geometry", "mesh"]),
    ("report", &["error", "mesh"]),
];

/// Items re-exported at the crate root, and the module each comes from.
const ROOT_ITEMS: &[(&str, &str)] = &[
    ("Error", "error"),
    ("Result", "error"),
    ("Mesh", "mesh"),
    ("Mesh2", "mesh"),
    ("Mesh3", "mesh"),
    ("MeshOutput", "mesher"),
    ("mesh_2d", "mesher"),
    ("mesh_3d", "mesher"),
    ("triangulate_bubbles", "mesher"),
    ("Problem", "app"),
    ("Solved", "app"),
    ("mesh_problem", "app"),
    ("solve_problem", "app"),
    ("adapt_problem", "app"),
    ("solution_data", "app"),
    ("demos", "app"),
];

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let p = entry.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push(p);
        }
    }
}

/// The first path segment of every `crate::` path in `text`, braces expanded.
fn crate_references(text: &str) -> Vec<String> {
    let mut refs = Vec::new();
    let mut rest = text;
    while let Some(i) = rest.find("crate::") {
        rest = &rest[i + "crate::".len()..];
        if let Some(group) = rest.strip_prefix('{') {
            let mut depth = 1;
            let mut item = String::new();
            for c in group.chars() {
                match c {
                    '{' => depth += 1,
                    '}' => depth -= 1,
                    _ => {}
                }
                if depth == 0 || (depth == 1 && c == ',') {
                    refs.push(first_segment(&item));
                    item.clear();
                    if depth == 0 {
                        break;
                    }
                } else {
                    item.push(c);
                }
            }
        } else {
            refs.push(first_segment(rest));
        }
    }
    refs.retain(|r| !r.is_empty());
    refs
}

fn first_segment(s: &str) -> String {
    s.trim_start()
        .chars()
        .take_while(|c| c.is_alphanumeric() || *c == '_')
        .collect()
}

/// The top module a file belongs to (`src/fem/element.rs` → `fem`), or None for the root.
fn module_of(src: &Path, file: &Path) -> Option<String> {
    let rel = file.strip_prefix(src).unwrap();
    let mut parts = rel.components();
    let first = parts.next()?.as_os_str().to_string_lossy().to_string();
    match first.strip_suffix(".rs") {
        Some("lib" | "main") => None,
        Some(m) => Some(m.to_string()),
        None => Some(first),
    }
}

#[test]
fn every_import_points_down_the_chain() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    files.sort();
    let mut wrong = Vec::new();
    for file in &files {
        let Some(module) = module_of(&src, file) else {
            continue;
        };
        let text = std::fs::read_to_string(file).unwrap();
        for r in crate_references(&text) {
            let target = if CHAIN.contains(&r.as_str()) || BESIDE.iter().any(|b| b.0 == r) {
                r.clone()
            } else if let Some((_, m)) = ROOT_ITEMS.iter().find(|(n, _)| *n == r) {
                m.to_string()
            } else if r == "self" || r == "super" {
                continue;
            } else {
                wrong.push(format!(
                    "{}: crate::{r} is not a known module or root item",
                    file.display()
                ));
                continue;
            };
            if target == module {
                continue;
            }
            let allowed = match (
                CHAIN.iter().position(|m| *m == module),
                CHAIN.iter().position(|m| *m == target),
            ) {
                // a stage uses the stages before it, the error type, and (app alone) io and report
                (Some(a), Some(b)) => b < a,
                (Some(a), None) => {
                    target == "error"
                        || (CHAIN[a] == "app" && (target == "io" || target == "report"))
                }
                (None, _) => BESIDE
                    .iter()
                    .find(|b| b.0 == module)
                    .is_some_and(|b| b.1.contains(&target.as_str())),
            };
            if !allowed {
                wrong.push(format!(
                    "{}: {module} uses {target} (crate::{r})",
                    file.display()
                ));
            }
        }
    }
    assert!(
        wrong.is_empty(),
        "imports against the chain:\n{}",
        wrong.join("\n")
    );
}

#[test]
fn source_files_are_short_and_point_inside_the_repository() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    for dir in ["src", "tests", "benches", "examples"] {
        rust_files(&root.join(dir), &mut files);
    }
    let mut wrong = Vec::new();
    for file in &files {
        let text = std::fs::read_to_string(file).unwrap();
        let lines = text.lines().count();
        if lines > 800 {
            wrong.push(format!("{}: {lines} lines", file.display()));
        }
        if file.ends_with("tests/architecture.rs") {
            continue;
        }
        for (k, line) in text.lines().enumerate() {
            let comment = line.trim_start().starts_with("//");
            if comment && (line.contains("INTERFACE.md") || line.contains("shared/spec")) {
                wrong.push(format!("{}:{}: {}", file.display(), k + 1, line.trim()));
            }
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}

#[test]
fn the_reference_parser_sees_braces_and_paths() {
    let refs = crate_references(
        "use crate::{io::{self, A}, mesh::Mesh, Error};\nlet x = crate::fem::solve;",
    );
    assert_eq!(refs, ["io", "mesh", "Error", "fem"]);
}
