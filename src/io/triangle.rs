//! Triangle / TetGen files: `.node` (points), `.ele` (elements), `.poly` (2D segments with
//! markers and holes) and `.face` (3D boundary triangles with markers). We write 1-based
//! indices, as Triangle does by default; readers take the base from the file's first vertex.

use std::io::Write;
use std::path::{Path, PathBuf};

use super::lines::Lines;
use super::{read_text, write_atomic, RawCells, RawMesh};
use crate::error::{Error, Result};
use crate::mesh::Mesh;

/// The points of a `.node` file.
#[derive(Clone, Debug, PartialEq)]
pub struct NodePoints {
    /// 2 or 3.
    pub dim: usize,
    /// `dim` coordinates per point, point after point.
    pub coords: Vec<f64>,
    /// The number of the first vertex in the file (0 or 1), which element files share.
    pub first_index: usize,
    /// Boundary marker of each point (0 when the file has none).
    pub markers: Vec<i32>,
}

impl NodePoints {
    /// Number of points.
    pub fn len(&self) -> usize {
        self.coords.len() / self.dim.max(1)
    }

    /// True when there are no points.
    pub fn is_empty(&self) -> bool {
        self.coords.is_empty()
    }

    /// The points as `[f64; D]`; `None` when the file's dimension is not `D`.
    pub fn points<const D: usize>(&self) -> Option<Vec<[f64; D]>> {
        (self.dim == D).then(|| {
            self.coords
                .chunks_exact(D)
                .map(|c| std::array::from_fn(|k| c[k]))
                .collect()
        })
    }
}

/// A Triangle `.poly` file: the planar straight-line graph of a 2D domain.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PolyFile {
    /// Vertex coordinates.
    pub vertices: Vec<[f64; 2]>,
    /// Boundary marker of each vertex (0 when the file has none).
    pub vertex_markers: Vec<i32>,
    /// Segments as 0-based vertex indices.
    pub segments: Vec<[usize; 2]>,
    /// Marker of each segment (0 when the file has none).
    pub segment_markers: Vec<i32>,
    /// One point inside each hole.
    pub holes: Vec<[f64; 2]>,
}

fn sibling(node_path: &Path, ext: &str) -> PathBuf {
    node_path.with_extension(ext)
}

/// Writes `mesh` as `NAME.node` and `NAME.ele`, with the boundary in `NAME.poly` (2D) or
/// `NAME.face` (3D), each atomically; when one fails, the files written before it are removed.
pub fn write_triangle<const D: usize>(node_path: &Path, mesh: &Mesh<D>) -> Result<()> {
    let mut written: Vec<PathBuf> = Vec::new();
    let boundary_ext = if D == 2 { "poly" } else { "face" };
    let result = (|| {
        let ele = sibling(node_path, "ele");
        write_atomic(&ele, |w| write_ele(w, mesh))?;
        written.push(ele);
        let b = sibling(node_path, boundary_ext);
        write_atomic(&b, |w| write_boundary(w, mesh))?;
        written.push(b);
        write_atomic(node_path, |w| write_node(w, mesh))
    })();
    if result.is_err() {
        for p in written {
            let _ = std::fs::remove_file(p);
        }
    }
    result
}

fn node_markers<const D: usize>(mesh: &Mesh<D>) -> Vec<i32> {
    // A node takes the marker of the first boundary element through it, as Triangle copies
    // segment markers to their vertices.
    let mut m = vec![0; mesh.nodes.len()];
    let mut set = vec![false; mesh.nodes.len()];
    for (b, el) in mesh.boundary_elements().enumerate() {
        for &v in el {
            let v = v as usize;
            if !set[v] {
                set[v] = true;
                m[v] = mesh.boundary_markers.get(b).copied().unwrap_or(1);
            }
        }
    }
    m
}

fn write_node<const D: usize>(w: &mut dyn Write, mesh: &Mesh<D>) -> std::io::Result<()> {
    let markers = node_markers(mesh);
    writeln!(w, "{} {D} 0 1", mesh.nodes.len())?;
    for (i, p) in mesh.nodes.iter().enumerate() {
        write!(w, "{}", i + 1)?;
        for x in p {
            write!(w, " {x}")?;
        }
        writeln!(w, " {}", markers[i])?;
    }
    writeln!(w, "# written by bubblemesh")
}

fn write_ele<const D: usize>(w: &mut dyn Write, mesh: &Mesh<D>) -> std::io::Result<()> {
    writeln!(w, "{} {} 1", mesh.n_elements(), D + 1)?;
    for (e, el) in mesh.elements().enumerate() {
        write!(w, "{}", e + 1)?;
        for v in el {
            write!(w, " {}", v + 1)?;
        }
        writeln!(w, " {}", mesh.element_tags.get(e).copied().unwrap_or(1))?;
    }
    writeln!(w, "# written by bubblemesh")
}

fn write_boundary<const D: usize>(w: &mut dyn Write, mesh: &Mesh<D>) -> std::io::Result<()> {
    if D == 2 {
        // The vertices are in the .node file beside it, as `triangle -p` output does.
        writeln!(w, "0 2 0 1\n{} 1", mesh.n_boundary())?;
    } else {
        writeln!(w, "{} 1", mesh.n_boundary())?;
    }
    for (b, el) in mesh.boundary_elements().enumerate() {
        write!(w, "{}", b + 1)?;
        for v in el {
            write!(w, " {}", v + 1)?;
        }
        writeln!(w, " {}", mesh.boundary_markers.get(b).copied().unwrap_or(0))?;
    }
    if D == 2 {
        writeln!(w, "0")?;
    }
    writeln!(w, "# written by bubblemesh")
}

/// Reads the vertex list that starts at the header line `header` (already read).
pub(super) fn read_vertices(
    l: &mut Lines<'_>,
    header: &str,
    dim_expected: Option<usize>,
) -> Result<NodePoints> {
    let h: Vec<i64> = l.numbers(header, 1, true)?;
    let n = h[0];
    let dim = h.get(1).copied().unwrap_or(2);
    let nattr = h.get(2).copied().unwrap_or(0);
    let nmark = h.get(3).copied().unwrap_or(0);
    if n < 0 || nattr < 0 || !(0..=1).contains(&nmark) || h.len() > 4 {
        return Err(l.err("expected '<vertices> <dimension> <attributes> <markers (0 or 1)>'"));
    }
    if dim != 2 && dim != 3 {
        return Err(l.err(format!("dimension {dim}: expected 2 or 3")));
    }
    if let Some(d) = dim_expected.filter(|&d| d != dim as usize) {
        return Err(l.err(format!("dimension {dim}: expected {d}")));
    }
    let (dim, n, nattr, nmark) = (dim as usize, n as usize, nattr as usize, nmark as usize);
    let mut out = NodePoints {
        dim,
        coords: Vec::with_capacity(n.min(1 << 20) * dim),
        first_index: 0,
        markers: Vec::with_capacity(n.min(1 << 20)),
    };
    let width = 1 + dim + nattr + nmark;
    for i in 0..n {
        let line = l.expect("a vertex")?;
        let v: Vec<f64> = l.numbers(line, width, false)?;
        let index = v[0];
        if i == 0 {
            if index != 0.0 && index != 1.0 {
                return Err(l.err(format!(
                    "the first vertex is numbered {index}: expected 0 or 1"
                )));
            }
            out.first_index = index as usize;
        } else if index != (out.first_index + i) as f64 {
            return Err(l.err(format!(
                "vertex numbered {index}, expected {}",
                out.first_index + i
            )));
        }
        out.coords.extend_from_slice(&v[1..1 + dim]);
        out.markers
            .push(if nmark == 1 { v[width - 1] as i32 } else { 0 });
    }
    Ok(out)
}

/// Reads a Triangle / TetGen `.node` file (2D or 3D points; attributes are skipped).
pub fn read_node(path: &Path) -> Result<NodePoints> {
    let text = read_text(path)?;
    let mut l = Lines::new(path.display().to_string(), &text, true);
    let header = l.expect("the header '<vertices> <dimension> <attributes> <markers>'")?;
    read_vertices(&mut l, header, None)
}

/// Converts a vertex number of the file to a 0-based index, checking its range.
pub(super) fn index(l: &Lines<'_>, v: i64, base: usize, n: usize) -> Result<usize> {
    let i = v - base as i64;
    if i < 0 || i as usize >= n {
        return Err(l.err(format!(
            "vertex {v} does not exist (vertices are {base}..={})",
            n as i64 - 1 + base as i64
        )));
    }
    Ok(i as usize)
}

/// A section header '<count> <markers (0 or 1)>', read as `what` and checked against `layout`:
/// the count and the number of markers on each line after it.
fn count_header(l: &mut Lines<'_>, what: &str, layout: &str) -> Result<(i64, i64)> {
    let h: Vec<i64> = {
        let line = l.expect(what)?;
        l.numbers(line, 1, true)?
    };
    let nmark = h.get(1).copied().unwrap_or(0);
    if h[0] < 0 || !(0..=1).contains(&nmark) || h.len() > 2 {
        return Err(l.err(format!("expected '{layout}'")));
    }
    Ok((h[0], nmark))
}

/// Reads a Triangle `.poly` file; when it lists no vertices they come from the `.node` file
/// beside it. Regional attributes are skipped.
pub fn read_poly(path: &Path) -> Result<PolyFile> {
    let text = read_text(path)?;
    let mut l = Lines::new(path.display().to_string(), &text, true);
    let header = l.expect("the header '<vertices> <dimension> <attributes> <markers>'")?;
    let mut pts = read_vertices(&mut l, header, Some(2))?;
    if pts.is_empty() {
        let node = sibling(path, "node");
        if !node.exists() {
            return Err(Error::input(format!(
                "{}: lists no vertices and {} does not exist",
                path.display(),
                node.display()
            )));
        }
        pts = read_node(&node)?;
        if pts.dim != 2 {
            return Err(Error::input(format!(
                "{}: dimension {}, a .poly domain is 2D",
                node.display(),
                pts.dim
            )));
        }
    }
    let n = pts.len();
    let base = pts.first_index;
    let mut out = PolyFile {
        vertices: pts.points::<2>().unwrap_or_default(),
        vertex_markers: pts.markers,
        ..PolyFile::default()
    };
    let (count, nmark) = count_header(
        &mut l,
        "the segment header '<segments> <markers>'",
        "<segments> <markers (0 or 1)>",
    )?;
    for _ in 0..count {
        let line = l.expect("a segment")?;
        let v: Vec<i64> = l.numbers(line, 3 + nmark as usize, false)?;
        out.segments
            .push([index(&l, v[1], base, n)?, index(&l, v[2], base, n)?]);
        out.segment_markers
            .push(if nmark == 1 { v[3] as i32 } else { 0 });
    }
    // Triangle allows the hole section to be missing at the end of the file.
    if let Some(line) = l.next_line() {
        let nh: i64 = l.numbers(line, 1, false)?[0];
        for _ in 0..nh.max(0) {
            let line = l.expect("a hole")?;
            let v: Vec<f64> = l.numbers(line, 3, false)?;
            out.holes.push([v[1], v[2]]);
        }
    }
    Ok(out)
}

/// Reads `NAME.node` with `NAME.ele` and, if present, `NAME.poly` (2D) or `NAME.face` (3D).
pub fn read_triangle<const D: usize>(node_path: &Path) -> Result<(Mesh<D>, super::MeshData)> {
    read_triangle_raw(node_path)?.into_mesh::<D>(node_path)
}

pub(super) fn read_triangle_raw(node_path: &Path) -> Result<RawMesh> {
    let pts = read_node(node_path)?;
    let (n, base, dim) = (pts.len(), pts.first_index, pts.dim);
    let mut raw = RawMesh {
        points: pts
            .coords
            .chunks_exact(dim)
            .map(|c| [c[0], c[1], if dim == 3 { c[2] } else { 0.0 }])
            .collect(),
        ..RawMesh::default()
    };
    let ele = sibling(node_path, "ele");
    let text = read_text(&ele)?;
    let mut l = Lines::new(ele.display().to_string(), &text, true);
    let h: Vec<i64> = {
        let line = l.expect("the header '<elements> <nodes per element> <attributes>'")?;
        l.numbers(line, 1, true)?
    };
    let per = h.get(1).copied().unwrap_or(dim as i64 + 1);
    let nattr = h.get(2).copied().unwrap_or(0);
    if per != dim as i64 + 1 || nattr < 0 || h[0] < 0 || h.len() > 3 {
        return Err(l.err(format!(
            "expected '<elements> {} <attributes>' (linear elements in {dim}D)",
            dim + 1
        )));
    }
    let mut block = RawCells {
        nodes_per: dim + 1,
        ..RawCells::default()
    };
    for _ in 0..h[0] {
        let line = l.expect("an element")?;
        let v: Vec<f64> = l.numbers(line, 1 + dim + 1 + nattr as usize, false)?;
        for &x in &v[1..dim + 2] {
            block.conn.push(index(&l, x as i64, base, n)? as u32);
        }
        block
            .tags
            .push(if nattr > 0 { v[dim + 2] as i32 } else { 1 });
    }
    raw.cells.push(block);
    let bpath = sibling(node_path, if dim == 2 { "poly" } else { "face" });
    if bpath.exists() {
        let mut b = RawCells {
            nodes_per: dim,
            ..RawCells::default()
        };
        if dim == 2 {
            let poly = read_poly(&bpath)?;
            for (s, m) in poly.segments.iter().zip(&poly.segment_markers) {
                b.conn.extend([s[0] as u32, s[1] as u32]);
                b.tags.push(*m);
            }
        } else {
            let text = read_text(&bpath)?;
            let mut l = Lines::new(bpath.display().to_string(), &text, true);
            let (count, nmark) = count_header(
                &mut l,
                "the header '<faces> <markers>'",
                "<faces> <markers (0 or 1)>",
            )?;
            for _ in 0..count {
                let line = l.expect("a face")?;
                let v: Vec<i64> = l.numbers(line, 4 + nmark as usize, false)?;
                for &x in &v[1..4] {
                    b.conn.push(index(&l, x, base, n)? as u32);
                }
                b.tags.push(if nmark == 1 { v[4] as i32 } else { 0 });
            }
        }
        raw.cells.push(b);
    }
    Ok(raw)
}
