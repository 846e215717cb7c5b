//! Medit `.mesh` files (as read by mmg, FreeFem and meshio): `Vertices`, `Triangles` or
//! `Tetrahedra` with reference = element tag, and the boundary as `Edges` (2D) or `Triangles`
//! (3D) with reference = marker. Indices in the file are 1-based.

use std::io::Write;
use std::path::Path;

use super::lines::Lines;
use super::{read_text, write_atomic, MeshData, RawCells, RawMesh};
use crate::error::Result;
use crate::mesh::Mesh;

/// Writes `mesh` as a Medit `.mesh` file (atomically).
pub fn write_medit<const D: usize>(path: &Path, mesh: &Mesh<D>) -> Result<()> {
    write_atomic(path, |w| write_medit_to(w, mesh))
}

fn write_cells(
    w: &mut dyn Write,
    keyword: &str,
    cells: std::slice::ChunksExact<'_, u32>,
    refs: &[i32],
    default: i32,
) -> std::io::Result<()> {
    if cells.len() == 0 {
        return Ok(());
    }
    writeln!(w, "\n{keyword}\n{}", cells.len())?;
    for (i, c) in cells.enumerate() {
        for v in c {
            write!(w, "{} ", v + 1)?;
        }
        writeln!(w, "{}", refs.get(i).copied().unwrap_or(default))?;
    }
    Ok(())
}

fn write_medit_to<const D: usize>(w: &mut dyn Write, mesh: &Mesh<D>) -> std::io::Result<()> {
    writeln!(
        w,
        "MeshVersionFormatted 2\n\nDimension {D}\n\nVertices\n{}",
        mesh.nodes.len()
    )?;
    for p in &mesh.nodes {
        for x in p {
            write!(w, "{x} ")?;
        }
        writeln!(w, "0")?;
    }
    let (domain, boundary) = if D == 2 {
        ("Triangles", "Edges")
    } else {
        ("Tetrahedra", "Triangles")
    };
    write_cells(w, domain, mesh.elements(), &mesh.element_tags, 1)?;
    write_cells(
        w,
        boundary,
        mesh.boundary_elements(),
        &mesh.boundary_markers,
        0,
    )?;
    writeln!(w, "\nEnd")
}

/// Reads a Medit `.mesh` file (ASCII, one entity per line).
pub fn read_medit<const D: usize>(path: &Path) -> Result<(Mesh<D>, MeshData)> {
    read_medit_raw(path)?.into_mesh::<D>(path)
}

pub(super) fn read_medit_raw(path: &Path) -> Result<RawMesh> {
    let text = read_text(path)?;
    let mut l = Lines::new(path.display().to_string(), &text, true);
    let mut raw = RawMesh::default();
    let mut dim = 0usize;
    while let Some(line) = l.next_line() {
        let mut tok = line.split_whitespace();
        let key = tok.next().unwrap_or("");
        // A count may follow the keyword on the same line or on the next one.
        let mut inline = tok.next();
        let mut count = |l: &mut Lines<'_>, what: &str| -> Result<usize> {
            match inline.take() {
                Some(t) => super::lines::parse_one(l, t),
                None => Ok(l.next_numbers::<usize>(1, what)?[0]),
            }
        };
        match key {
            "MeshVersionFormatted" => {
                count(&mut l, "the version")?;
            }
            "Dimension" => {
                dim = count(&mut l, "the dimension")?;
                if dim != 2 && dim != 3 {
                    return Err(l.err(format!("dimension {dim}: expected 2 or 3")));
                }
            }
            "Vertices" => {
                if dim == 0 {
                    return Err(l.err("Vertices before Dimension"));
                }
                let n = count(&mut l, "the vertex count")?;
                raw.points.reserve(n.min(1 << 20)); // a count is only a claim
                for _ in 0..n {
                    let v: Vec<f64> = l.next_numbers(dim + 1, "a vertex")?;
                    raw.points.push([v[0], v[1], if dim == 3 { v[2] } else { 0.0 }]);
                }
            }
            "Edges" | "Triangles" | "Tetrahedra" => {
                let k = match key {
                    "Edges" => 2,
                    "Triangles" => 3,
                    _ => 4,
                };
                let n = count(&mut l, "the element count")?;
                let mut block = RawCells { nodes_per: k, ..RawCells::default() };
                for _ in 0..n {
                    let v: Vec<i64> = l.next_numbers(k + 1, key)?;
                    for &x in &v[..k] {
                        if x < 1 {
                            return Err(l.err(format!("vertex index {x}: indices start at 1")));
                        }
                        block.conn.push((x - 1) as u32);
                    }
                    block.tags.push(v[k] as i32);
                }
                raw.cells.push(block);
            }
            "End" => break,
            // Sections of one entity per line that carry nothing we keep.
            "Corners" | "RequiredVertices" | "Ridges" | "RequiredEdges" | "RequiredTriangles"
            | "RequiredTetrahedra" | "Normals" | "NormalAtVertices" | "Tangents"
            | "TangentAtVertices" | "Quadrilaterals" | "Hexahedra" | "Prisms" => {
                let n = count(&mut l, "the entry count")?;
                for _ in 0..n {
                    l.expect(key)?;
                }
            }
            other => {
                return Err(l.err(format!(
                    "unsupported keyword '{other}' (expected Vertices, Edges, Triangles, Tetrahedra or End)"
                )))
            }
        }
    }
    Ok(raw)
}
