//! VTK XML UnstructuredGrid (`.vtu`), ASCII: the domain elements with point and cell data, for
//! ParaView and meshio. The reader takes ASCII and inline binary arrays, raw or zlib-compressed
//! (ours, meshio's default and `binary=False`, ParaView's non-appended output), and says
//! plainly when a file is in appended form.

use std::io::Write;
use std::path::Path;

use super::{vtk_binary, write_atomic, xyz, DataArray, MeshData, RawCells, RawMesh};
use crate::error::{Error, Result};
use crate::mesh::Mesh;

const VTK_VERTEX: u8 = 1;
const VTK_LINE: u8 = 3;
const VTK_TRIANGLE: u8 = 5;
const VTK_TETRA: u8 = 10;

/// Writes the domain elements of `mesh` with its data as an ASCII `.vtu` file (atomically).
pub fn write_vtu<const D: usize>(path: &Path, mesh: &Mesh<D>, data: &MeshData) -> Result<()> {
    data.check(mesh)?;
    write_atomic(path, |w| write_vtu_to(w, mesh, data))
}

fn xml_name(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('"', "&quot;")
        .replace('<', "&lt;")
}

fn write_array(w: &mut dyn Write, a: &DataArray) -> std::io::Result<()> {
    // ParaView's vector filters (Warp By Vector, Glyph) want 3 components: a 2D vector gets
    // z = 0, as in the .msh writer.
    let pad = a.components == 2;
    writeln!(
        w,
        "<DataArray type=\"Float64\" Name=\"{}\" NumberOfComponents=\"{}\" format=\"ascii\">",
        xml_name(&a.name),
        if pad { 3 } else { a.components }
    )?;
    for i in 0..a.len() {
        let mut sep = "";
        for x in a.item(i) {
            write!(w, "{sep}{x}")?;
            sep = " ";
        }
        if pad {
            write!(w, " 0")?;
        }
        writeln!(w)?;
    }
    writeln!(w, "</DataArray>")
}

fn write_vtu_to<const D: usize>(
    w: &mut dyn Write,
    mesh: &Mesh<D>,
    data: &MeshData,
) -> std::io::Result<()> {
    let (n, ne) = (mesh.nodes.len(), mesh.n_elements());
    writeln!(w, "<?xml version=\"1.0\"?>")?;
    writeln!(
        w,
        "<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">"
    )?;
    writeln!(
        w,
        "<UnstructuredGrid>\n<Piece NumberOfPoints=\"{n}\" NumberOfCells=\"{ne}\">"
    )?;
    writeln!(w, "<Points>")?;
    writeln!(
        w,
        "<DataArray type=\"Float64\" Name=\"Points\" NumberOfComponents=\"3\" format=\"ascii\">"
    )?;
    for p in &mesh.nodes {
        let [x, y, z] = xyz(p);
        writeln!(w, "{x} {y} {z}")?;
    }
    writeln!(w, "</DataArray>\n</Points>\n<Cells>")?;
    writeln!(
        w,
        "<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">"
    )?;
    for el in mesh.elements() {
        let mut sep = "";
        for v in el {
            write!(w, "{sep}{v}")?;
            sep = " ";
        }
        writeln!(w)?;
    }
    writeln!(w, "</DataArray>")?;
    writeln!(
        w,
        "<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">"
    )?;
    for e in 1..=ne {
        writeln!(w, "{}", e * (D + 1))?;
    }
    writeln!(w, "</DataArray>")?;
    writeln!(
        w,
        "<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">"
    )?;
    let t = if D == 2 { VTK_TRIANGLE } else { VTK_TETRA };
    for _ in 0..ne {
        writeln!(w, "{t}")?;
    }
    writeln!(w, "</DataArray>\n</Cells>")?;
    if !data.point_data.is_empty() {
        writeln!(w, "<PointData>")?;
        for a in &data.point_data {
            write_array(w, a)?;
        }
        writeln!(w, "</PointData>")?;
    }
    if !data.cell_data.is_empty() {
        writeln!(w, "<CellData>")?;
        for a in &data.cell_data {
            write_array(w, a)?;
        }
        writeln!(w, "</CellData>")?;
    }
    writeln!(w, "</Piece>\n</UnstructuredGrid>\n</VTKFile>")
}

/// Reads an ASCII `.vtu` file: its triangles (2D) or tetrahedra (3D) and their data.
pub fn read_vtu<const D: usize>(path: &Path) -> Result<(Mesh<D>, MeshData)> {
    read_vtu_raw(path)?.into_mesh::<D>(path)
}

/// One XML tag: its name, attributes, whether it closes itself, and where it ends.
struct Tag<'a> {
    name: &'a str,
    attrs: Vec<(&'a str, String)>,
    closing: bool,
    self_closing: bool,
    /// Byte offsets of '<' and just after '>'.
    start: usize,
    end: usize,
}

impl Tag<'_> {
    fn attr(&self, key: &str) -> Option<&str> {
        self.attrs
            .iter()
            .find(|(k, _)| *k == key)
            .map(|(_, v)| v.as_str())
    }
}

struct Xml<'a> {
    name: String,
    text: &'a str,
    pos: usize,
}

impl<'a> Xml<'a> {
    fn line_of(&self, offset: usize) -> usize {
        self.text[..offset.min(self.text.len())]
            .matches('\n')
            .count()
            + 1
    }

    fn err(&self, offset: usize, msg: impl std::fmt::Display) -> Error {
        Error::input(format!(
            "{}:{}: {}",
            self.name,
            self.line_of(offset),
            super::lines::one_line(msg)
        ))
    }

    /// The next element tag (declarations and comments skipped), or None at the end.
    fn next_tag(&mut self) -> Result<Option<Tag<'a>>> {
        loop {
            let Some(rel) = self.text[self.pos..].find('<') else {
                return Ok(None);
            };
            let start = self.pos + rel;
            let rest = &self.text[start..];
            if rest.starts_with("<!--") {
                let Some(e) = rest.find("-->") else {
                    return Err(self.err(start, "unterminated comment"));
                };
                self.pos = start + e + 3;
                continue;
            }
            let Some(e) = rest.find('>') else {
                return Err(self.err(start, "unterminated tag"));
            };
            self.pos = start + e + 1;
            let inner = &rest[1..e];
            if inner.starts_with('?') || inner.starts_with('!') {
                continue;
            }
            let closing = inner.starts_with('/');
            let self_closing = inner.ends_with('/');
            let inner = inner.trim_start_matches('/').trim_end_matches('/');
            let name_end = inner.find(char::is_whitespace).unwrap_or(inner.len());
            let name = &inner[..name_end];
            let mut attrs = Vec::new();
            let mut s = &inner[name_end..];
            loop {
                s = s.trim_start();
                if s.is_empty() {
                    break;
                }
                let Some(eq) = s.find('=') else {
                    return Err(self.err(start, format!("malformed attribute in <{name}>")));
                };
                let key = s[..eq].trim();
                let after = s[eq + 1..].trim_start();
                let Some(q) = after.chars().next().filter(|c| *c == '"' || *c == '\'') else {
                    return Err(self.err(start, format!("unquoted attribute {key} in <{name}>")));
                };
                let Some(close) = after[1..].find(q) else {
                    return Err(self.err(start, format!("unterminated attribute {key}")));
                };
                let value = after[1..1 + close]
                    .replace("&quot;", "\"")
                    .replace("&lt;", "<")
                    .replace("&gt;", ">")
                    .replace("&amp;", "&");
                attrs.push((key, value));
                s = &after[close + 2..];
            }
            return Ok(Some(Tag {
                name,
                attrs,
                closing,
                self_closing,
                start,
                end: self.pos,
            }));
        }
    }
}

/// A `<DataArray>` with its section and its numbers.
struct Array {
    section: String,
    name: String,
    components: usize,
    values: Vec<f64>,
}

pub(super) fn read_vtu_raw(path: &Path) -> Result<RawMesh> {
    let name = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    // Raw appended data is binary: only the XML before it must be text.
    let split = bytes.windows(13).position(|w| w == b"<AppendedData");
    let (head, appended) = match split {
        None => (&bytes[..], None),
        Some(at) => {
            let rest = &bytes[at..];
            let gt = rest.iter().position(|&b| b == b'>');
            let under = gt.and_then(|g| rest[g..].iter().position(|&b| b == b'_').map(|u| g + u));
            let (Some(gt), Some(under)) = (gt, under) else {
                return Err(Error::input(format!(
                    "{name}: <AppendedData> without its '_' marker"
                )));
            };
            let tag = String::from_utf8_lossy(&rest[..gt]);
            let base64_encoded = !tag.contains("encoding=\"raw\"");
            let end = rest
                .windows(15)
                .rposition(|w| w == b"</AppendedData>")
                .unwrap_or(rest.len());
            (
                &bytes[..at],
                Some((&rest[under + 1..end.max(under + 1)], base64_encoded)),
            )
        }
    };
    let text = std::str::from_utf8(head)
        .map_err(|_| Error::input(format!("{name}: the XML part is not UTF-8 text")))?;
    parse_vtu(&name, text, appended)
}

/// What the pass over the tags gathers: the arrays by section, the appended ones still to
/// decode, and the header's encoding.
struct Scan {
    /// Each array with the offset of its tag, for errors that point at it.
    arrays: Vec<(usize, Array)>,
    /// Arrays in the appended section: (index in `arrays`, offset, type), decoded at the end
    /// when every offset, and so every array's extent, is known.
    pending: Vec<(usize, usize, String)>,
    pieces: usize,
    grid: bool,
    /// NumberOfPoints and NumberOfCells of the `<Piece>`.
    declared: (usize, usize),
    zlib: bool,
    header_type: String,
}

fn parse_vtu(name: &str, text: &str, appended: Option<(&[u8], bool)>) -> Result<RawMesh> {
    let mut x = Xml {
        name: name.to_string(),
        text,
        pos: 0,
    };
    let mut scan = scan_tags(&mut x, appended.is_some())?;
    if let Some((data, base64_encoded)) = appended {
        decode_pending(&x, &mut scan, data, base64_encoded)?;
    }
    if !scan.grid || scan.pieces == 0 {
        return Err(Error::input(format!(
            "{name}: no UnstructuredGrid <Piece> found"
        )));
    }
    let (np, nc) = scan.declared;
    let arrays = &scan.arrays;
    let mut raw = RawMesh {
        points: points_of(&x, arrays, np)?,
        ..RawMesh::default()
    };
    let by_size = cells_of(&x, arrays, np, nc)?;
    attach_data(&mut raw, arrays, np, nc);
    raw.cells = by_size.into_iter().filter(|b| b.nodes_per > 0).collect();
    Ok(raw)
}

/// Walks the tags once: the header, the `<Piece>`, the sections and every `<DataArray>`.
fn scan_tags(x: &mut Xml, has_appended: bool) -> Result<Scan> {
    let mut scan = Scan {
        arrays: Vec::new(),
        pending: Vec::new(),
        pieces: 0,
        grid: false,
        declared: (0, 0),
        zlib: false,
        header_type: "UInt32".to_string(),
    };
    let mut section = String::new();
    while let Some(tag) = x.next_tag()? {
        match (tag.name, tag.closing) {
            ("VTKFile", false) => read_header(x, &tag, &mut scan)?,
            ("UnstructuredGrid", false) => scan.grid = true,
            ("Piece", false) => {
                scan.pieces += 1;
                if scan.pieces > 1 {
                    return Err(x.err(tag.start, "several <Piece>s are not supported"));
                }
                let get = |k: &str| -> Result<usize> {
                    tag.attr(k)
                        .and_then(|v| v.trim().parse().ok())
                        .ok_or_else(|| x.err(tag.start, format!("<Piece> without a valid {k}")))
                };
                scan.declared = (get("NumberOfPoints")?, get("NumberOfCells")?);
            }

            ("Points" | "Cells" | "PointData" | "CellData", false) if !tag.self_closing => {
                section = tag.name.to_string()
            }
            ("Points" | "Cells" | "PointData" | "CellData", true) => section.clear(),
            ("DataArray", false) => {
                let format = tag.attr("format").unwrap_or("ascii");
                if format == "appended" {
                    let Some(off) = tag.attr("offset").and_then(|o| o.trim().parse().ok()) else {
                        return Err(x.err(tag.start, "appended DataArray without a valid offset"));
                    };
                    if !has_appended {
                        return Err(x.err(tag.start, "appended DataArray but no <AppendedData>"));
                    }
                    let dtype = tag.attr("type").unwrap_or("Float64").to_string();
                    scan.pending.push((scan.arrays.len(), off, dtype));
                } else if format != "ascii" && format != "binary" {
                    return Err(x.err(
                        tag.start,
                        format!(
                            "DataArray format \"{format}\" is not supported; write ASCII or inline binary (meshio's default)"
                        ),
                    ));
                }
                let array = read_data_array(x, &tag, format, &section, &scan)?;
                scan.arrays.push((tag.start, array));
            }
            _ => {}
        }
    }
    Ok(scan)
}

/// The `<VTKFile>` attributes: the grid type, the compressor, the byte order, the header type.
fn read_header(x: &Xml, tag: &Tag, scan: &mut Scan) -> Result<()> {
    if let Some(t) = tag.attr("type").filter(|t| *t != "UnstructuredGrid") {
        return Err(x.err(tag.start, format!("a {t} file, not an UnstructuredGrid")));
    }
    match tag.attr("compressor") {
        None | Some("") => {}
        Some("vtkZLibDataCompressor") => scan.zlib = true,
        Some(c) => {
            return Err(x.err(
                tag.start,
                format!("compressor {c} is not supported; use zlib or none"),
            ))
        }
    }
    if tag.attr("byte_order") == Some("BigEndian") {
        return Err(x.err(tag.start, "big-endian .vtu files are not supported"));
    }
    scan.header_type = tag.attr("header_type").unwrap_or("UInt32").to_string();
    Ok(())
}

/// One `<DataArray>` of an accepted `format`: its components and, unless it is appended or
/// closes itself, the numbers of its body up to `</DataArray>`.
fn read_data_array(
    x: &mut Xml,
    tag: &Tag,
    format: &str,
    section: &str,
    scan: &Scan,
) -> Result<Array> {
    let components = match tag.attr("NumberOfComponents") {
        None => 1,
        Some(c) => c
            .trim()
            .parse()
            .ok()
            .filter(|&c: &usize| c > 0)
            .ok_or_else(|| {
                x.err(
                    tag.start,
                    format!("NumberOfComponents=\"{c}\" is not a count"),
                )
            })?,
    };
    let name = tag.attr("Name").unwrap_or("").to_string();
    let mut values = Vec::new();
    if !tag.self_closing {
        let body_start = tag.end;
        let Some(close) = x.next_tag()? else {
            return Err(x.err(tag.start, "DataArray without </DataArray>"));
        };
        if close.name != "DataArray" || !close.closing {
            return Err(x.err(close.start, "expected </DataArray>"));
        }
        let body = &x.text[body_start..close.start];
        if format == "binary" {
            let dtype = tag.attr("type").unwrap_or("Float64");
            values = vtk_binary::decode(body, dtype, &scan.header_type, scan.zlib)
                .map_err(|e| x.err(tag.start, format!("DataArray \"{name}\": {e}")))?;
        } else if format == "ascii" {
            values = ascii_values(x, body, body_start, &name)?;
        }
        if values.len() % components != 0 {
            return Err(x.err(
                tag.start,
                format!(
                    "DataArray \"{name}\" has {} values, not a multiple of its {components} components",
                    values.len()
                ),
            ));
        }
    }
    Ok(Array {
        section: section.to_string(),
        name,
        components,
        values,
    })
}

/// The numbers of an ASCII array's body, which starts at byte `body_start` of the file.
fn ascii_values(x: &Xml, body: &str, body_start: usize, name: &str) -> Result<Vec<f64>> {
    let mut values = Vec::with_capacity(body.len() / 8);
    for tok in body.split_ascii_whitespace() {
        match tok.parse::<f64>() {
            Ok(v) => values.push(v),
            Err(_) => {
                // Find the token's line only on the error path.
                let off = body_start + (tok.as_ptr() as usize - body.as_ptr() as usize);
                return Err(x.err(
                    off,
                    format!("'{tok}' is not a number in DataArray \"{name}\""),
                ));
            }
        }
    }
    Ok(values)
}

/// Decodes the appended arrays, each running from its offset to the next one's.
fn decode_pending(x: &Xml, scan: &mut Scan, data: &[u8], base64_encoded: bool) -> Result<()> {
    let mut offsets: Vec<usize> = scan.pending.iter().map(|p| p.1).collect();
    offsets.sort_unstable();
    for (i, off, dtype) in &scan.pending {
        let next = offsets
            .iter()
            .copied()
            .find(|&o| o > *off)
            .unwrap_or(data.len());
        let (at, a) = &mut scan.arrays[*i];
        let chunk = data.get(*off..next.min(data.len())).unwrap_or(&[]);
        a.values =
            vtk_binary::decode_appended(chunk, base64_encoded, dtype, &scan.header_type, scan.zlib)
                .map_err(|e| x.err(*at, format!("DataArray \"{}\": {e}", a.name)))?;
        if a.values.len() % a.components != 0 {
            return Err(x.err(*at, format!("DataArray \"{}\": not whole tuples", a.name)));
        }
    }
    Ok(())
}

/// The first array of section `sec` named `key` (any name when `key` is empty).
fn find_array<'s>(
    arrays: &'s [(usize, Array)],
    sec: &str,
    key: &str,
) -> Option<&'s (usize, Array)> {
    arrays
        .iter()
        .find(|(_, a)| a.section == sec && (key.is_empty() || a.name == key))
}

/// The `<Points>` array as `np` points.
fn points_of(x: &Xml, arrays: &[(usize, Array)], np: usize) -> Result<Vec<[f64; 3]>> {
    let Some((at, pts)) = find_array(arrays, "Points", "") else {
        return Err(Error::input(format!("{}: no <Points> array", x.name)));
    };
    if pts.components != 3 || pts.values.len() != 3 * np {
        return Err(x.err(
            *at,
            format!(
                "<Points> has {} values of {} components, expected {np} points of 3",
                pts.values.len(),
                pts.components
            ),
        ));
    }
    Ok(pts
        .values
        .chunks_exact(3)
        .map(|c| [c[0], c[1], c[2]])
        .collect())
}

/// The `<Cells>` as blocks by nodes per cell, in file order; cells of other types go to a block
/// of 0 nodes per cell, kept out of the mesh but counted for cell data.
fn cells_of(x: &Xml, arrays: &[(usize, Array)], np: usize, nc: usize) -> Result<Vec<RawCells>> {
    let cell_array = |key: &str| {
        find_array(arrays, "Cells", key)
            .ok_or_else(|| Error::input(format!("{}: no <Cells> array \"{key}\"", x.name)))
    };
    let (_, conn) = cell_array("connectivity")?;
    let (at_off, offsets) = cell_array("offsets")?;
    let (at_types, types) = cell_array("types")?;
    if offsets.values.len() != nc || types.values.len() != nc {
        return Err(x.err(
            *at_off.min(at_types),
            format!(
                "{nc} cells declared, but {} offsets and {} types",
                offsets.values.len(),
                types.values.len()
            ),
        ));
    }
    let mut by_size: Vec<RawCells> = Vec::new();
    let mut prev = 0usize;
    for (c, (&off, &t)) in offsets.values.iter().zip(&types.values).enumerate() {
        let off = off as usize;
        if off < prev || off > conn.values.len() {
            return Err(x.err(
                *at_off,
                format!("cell {c}: offset {off} out of order or range"),
            ));
        }
        let nodes = &conn.values[prev..off];
        prev = off;
        let k = match (t as u8, nodes.len()) {
            (VTK_VERTEX, 1) | (VTK_LINE, 2) | (VTK_TRIANGLE, 3) | (VTK_TETRA, 4) => nodes.len(),
            _ => 0, // another cell type: kept out of the mesh but still counted for cell data
        };
        let block = block_of(&mut by_size, k);
        for &v in nodes.iter().take(if k == 0 { 0 } else { k }) {
            if v < 0.0 || v as usize >= np {
                return Err(x.err(
                    *at_off,
                    format!("cell {c} refers to node {v}, outside 0..{np}"),
                ));
            }
            block.conn.push(v as u32);
        }
        // VTU has no tags: domain elements get the default 1.
        block.tags.push(1);
        block.ids.push(c as u64);
    }
    Ok(by_size)
}

/// The block of cells with `k` nodes each, added at the end when there is none yet.
fn block_of(by_size: &mut Vec<RawCells>, k: usize) -> &mut RawCells {
    let pos = match by_size.iter().position(|b| b.nodes_per == k) {
        Some(p) => p,
        None => {
            by_size.push(RawCells {
                nodes_per: k,
                ..RawCells::default()
            });
            by_size.len() - 1
        }
    };
    &mut by_size[pos]
}

/// The point and cell data whose length fits the declared counts; the others are skipped.
fn attach_data(raw: &mut RawMesh, arrays: &[(usize, Array)], np: usize, nc: usize) {
    raw.point_data = fitting(arrays, "PointData", np);
    raw.cell_data = fitting(arrays, "CellData", nc);
    // Cell data are given per cell in file order; the ids carry that order to the mesh.
    raw.cell_data_ids = Some(vec![(0..nc as u64).collect(); raw.cell_data.len()]);
}

/// The arrays of section `sec` with one tuple for each of `n` items.
fn fitting(arrays: &[(usize, Array)], sec: &str, n: usize) -> Vec<DataArray> {
    arrays
        .iter()
        .filter(|(_, a)| a.section == sec && a.values.len() == n * a.components)
        .map(|(_, a)| DataArray::new(a.name.clone(), a.components, a.values.clone()))
        .collect()
}
