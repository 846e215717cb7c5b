//! Closed-surface inputs of 3D domains: OFF, STL (ASCII and binary) and TetGen `.poly` files,
//! read into plain structs; turning them into a domain (merging coplanar STL triangles,
//! validating the surface) is the geometry module's work.

use std::collections::HashMap;
use std::path::Path;

use super::lines::Lines;
use super::read_text;
use super::triangle::index;
use crate::error::{Error, Result};

/// A polygonal surface: vertices, faces as vertex loops, one marker per face.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SurfaceFile {
    /// Vertex coordinates.
    pub vertices: Vec<[f64; 3]>,
    /// Each face as a loop of 0-based vertex indices, in the file's order.
    pub faces: Vec<Vec<usize>>,
    /// Marker of each face: k + 1 for OFF face k, 0 for STL (numbered by the caller after
    /// coplanar triangles are merged).
    pub face_markers: Vec<i32>,
}

/// One facet of a TetGen `.poly` file: planar polygons (the first is the outline; others
/// may be holes or internal segments) and points inside its holes.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Facet {
    /// Polygons as 0-based vertex loops.
    pub polygons: Vec<Vec<usize>>,
    /// One point inside each hole of the facet.
    pub holes: Vec<[f64; 3]>,
    /// The facet's marker: the file's, or k + 1 for facet k when the file gives none.
    pub marker: i32,
}

/// A TetGen `.poly` file: the piecewise linear complex of a 3D domain.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Poly3File {
    /// Vertex coordinates.
    pub vertices: Vec<[f64; 3]>,
    /// Boundary marker of each vertex (0 when the file has none).
    pub vertex_markers: Vec<i32>,
    /// The facets.
    pub facets: Vec<Facet>,
    /// One point inside each hole (cavity) of the volume.
    pub holes: Vec<[f64; 3]>,
}

/// Reads an OFF file (`OFF` header, counts, vertices, faces `n i1 .. in`; colours skipped).
pub fn read_off(path: &Path) -> Result<SurfaceFile> {
    let text = read_text(path)?;
    let mut l = Lines::new(path.display().to_string(), &text, true);
    let first = l.expect("the OFF header")?;
    let counts_line = match first.strip_prefix("OFF") {
        Some(rest) if rest.trim().is_empty() => {
            l.expect("the counts '<vertices> <faces> <edges>'")?
        }
        Some(rest) if rest.starts_with(char::is_whitespace) => rest.trim(),
        _ => return Err(l.err(format!("expected the OFF header, found '{first}'"))),
    };
    let c: Vec<usize> = l.numbers(counts_line, 2, true)?;
    if c.len() > 3 {
        return Err(l.err("expected '<vertices> <faces> <edges>'"));
    }
    let (nv, nf) = (c[0], c[1]);
    let mut out = SurfaceFile::default();
    out.vertices.reserve(nv.min(1 << 20));
    for _ in 0..nv {
        let line = l.expect("a vertex")?;
        let v: Vec<f64> = l.numbers(line, 3, false)?;
        out.vertices.push([v[0], v[1], v[2]]);
    }
    for k in 0..nf {
        let line = l.expect("a face")?;
        let mut tok = line.split_whitespace();
        let n: usize = super::lines::parse_one(&l, tok.next().unwrap_or(""))?;
        let idx: Vec<&str> = tok.collect();
        // Anything after the n indices is a colour.
        if n < 3 || idx.len() < n {
            return Err(l.err(format!(
                "a face needs at least 3 vertices and lists them all (found {n} and {})",
                idx.len()
            )));
        }
        let mut face = Vec::with_capacity(n);
        for t in &idx[..n] {
            let i: usize = super::lines::parse_one(&l, t)?;
            if i >= nv {
                return Err(l.err(format!(
                    "vertex {i} does not exist (vertices are 0..={})",
                    nv as i64 - 1
                )));
            }
            face.push(i);
        }
        out.faces.push(face);
        out.face_markers.push(k as i32 + 1);
    }
    Ok(out)
}

/// Reads an STL file, ASCII or binary; identical vertices are merged so that triangles share
/// them.
pub fn read_stl(path: &Path) -> Result<SurfaceFile> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    let name = path.display().to_string();
    let binary_len = |n: usize| 84 + 50 * n;
    let is_binary = bytes.len() >= 84 && {
        let n = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as usize;
        binary_len(n) == bytes.len()
    };
    let mut tris: Vec<[[f64; 3]; 3]> = Vec::new();
    if is_binary {
        for t in bytes[84..].chunks_exact(50) {
            let f = |o: usize| f32::from_le_bytes([t[o], t[o + 1], t[o + 2], t[o + 3]]) as f64;
            tris.push(std::array::from_fn(|v| {
                std::array::from_fn(|k| f(12 + 12 * v + 4 * k))
            }));
        }
    } else {
        let text = std::str::from_utf8(&bytes).map_err(|_| {
            Error::input(format!(
                "{name}: neither a binary STL (wrong size) nor ASCII text"
            ))
        })?;
        let mut l = Lines::new(name.clone(), text, false);
        let first = l.expect("'solid'")?;
        if !first.starts_with("solid") {
            return Err(l.err(format!("expected 'solid', found '{first}'")));
        }
        let mut corners: Vec<[f64; 3]> = Vec::new();
        while let Some(line) = l.next_line() {
            let mut tok = line.split_whitespace();
            match tok.next() {
                Some("vertex") => {
                    let v: Vec<f64> = l.numbers(line.trim_start_matches("vertex"), 3, false)?;
                    corners.push([v[0], v[1], v[2]]);
                }
                Some("endloop") => {
                    if corners.len() != 3 {
                        return Err(l.err(format!(
                            "a facet has {} vertices, expected 3",
                            corners.len()
                        )));
                    }
                    tris.push([corners[0], corners[1], corners[2]]);
                    corners.clear();
                }
                Some("facet" | "outer" | "endfacet" | "endsolid" | "solid") => {}
                Some(other) => return Err(l.err(format!("unexpected '{other}' in an ASCII STL"))),
                None => {}
            }
        }
    }
    let mut out = SurfaceFile::default();
    let mut index: HashMap<[u64; 3], usize> = HashMap::new();
    for t in &tris {
        let face = t
            .iter()
            .map(|p| {
                // -0.0 and 0.0 are the same point.
                let key = p.map(|x| (x + 0.0).to_bits());
                *index.entry(key).or_insert_with(|| {
                    out.vertices.push(*p);
                    out.vertices.len() - 1
                })
            })
            .collect();
        out.faces.push(face);
        out.face_markers.push(0);
    }
    Ok(out)
}

/// Reads a TetGen `.poly` file (3D): vertices (or those of the `.node` beside it), facets of
/// polygons with holes and markers, volume holes; region attributes are skipped.
pub fn read_poly3(path: &Path) -> Result<Poly3File> {
    let text = read_text(path)?;
    let mut l = Lines::new(path.display().to_string(), &text, true);
    let header = l.expect("the header '<vertices> <dimension> <attributes> <markers>'")?;
    let h: Vec<i64> = l.numbers(header, 1, true)?;
    let pts = if h[0] == 0 {
        let node = path.with_extension("node");
        if !node.exists() {
            return Err(Error::input(format!(
                "{}: lists no vertices and {} does not exist",
                path.display(),
                node.display()
            )));
        }
        super::triangle::read_node(&node)?
    } else {
        super::triangle::read_vertices(&mut l, header, Some(3))?
    };
    if pts.dim != 3 {
        return Err(Error::input(format!(
            "{}: dimension {}, expected 3",
            path.display(),
            pts.dim
        )));
    }
    let (n, base) = (pts.len(), pts.first_index);
    let mut out = Poly3File {
        vertices: pts.points::<3>().unwrap_or_default(),
        vertex_markers: pts.markers,
        ..Poly3File::default()
    };
    let fh: Vec<i64> = {
        let line = l.expect("the facet header '<facets> <markers>'")?;
        l.numbers(line, 1, true)?
    };
    let has_markers = fh.get(1).copied().unwrap_or(0) == 1;
    if fh[0] < 0 || fh.len() > 2 {
        return Err(l.err("expected '<facets> <markers (0 or 1)>'"));
    }
    for k in 0..fh[0] as usize {
        let line = l.expect("a facet header '<polygons> [holes] [marker]'")?;
        let v: Vec<i64> = l.numbers(line, 1, true)?;
        let (np, nh) = (
            v[0].max(0) as usize,
            v.get(1).copied().unwrap_or(0).max(0) as usize,
        );
        let marker = match (has_markers, v.get(2)) {
            (true, Some(&m)) => m as i32,
            _ => k as i32 + 1,
        };
        let mut facet = Facet {
            marker,
            ..Facet::default()
        };
        for _ in 0..np {
            let line = l.expect("a polygon '<corners> <corner> ...'")?;
            let v: Vec<i64> = l.numbers(line, 1, true)?;
            let c = v[0].max(0) as usize;
            if v.len() < 1 + c {
                return Err(l.err(format!("a polygon of {c} corners lists {}", v.len() - 1)));
            }
            let poly = v[1..1 + c]
                .iter()
                .map(|&x| index(&l, x, base, n))
                .collect::<Result<Vec<_>>>()?;
            facet.polygons.push(poly);
        }
        for _ in 0..nh {
            let line = l.expect("a facet hole")?;
            let v: Vec<f64> = l.numbers(line, 4, false)?;
            facet.holes.push([v[1], v[2], v[3]]);
        }
        out.facets.push(facet);
    }
    if let Some(line) = l.next_line() {
        let nh: i64 = l.numbers(line, 1, false)?[0];
        for _ in 0..nh.max(0) {
            let line = l.expect("a hole")?;
            let v: Vec<f64> = l.numbers(line, 4, false)?;
            out.holes.push([v[1], v[2], v[3]]);
        }
    }
    Ok(out)
}
