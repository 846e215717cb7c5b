//! Binary Gmsh `.msh` files, 4.1 and 2.2 (little-endian, 8-byte size_t), as Gmsh writes them
//! with `-bin` and meshio by default: the sections of the ASCII format with their numbers as
//! raw bytes, read into the same raw mesh as the ASCII reader (`msh`).

use std::collections::HashMap;

use super::msh::{in_written_order, nodes_of_type, MAX_COMPONENTS};
use super::RawMesh;
use crate::error::{Error, Result};

/// Nodes of every Gmsh element type up to 31, so that blocks of types we do not mesh with
/// (quadrangles, high order) can be stepped over.
fn type_nodes(t: i32) -> Option<usize> {
    const N: [usize; 31] = [
        2, 3, 4, 4, 8, 6, 5, 3, 6, 9, 10, 27, 18, 14, 1, 8, 20, 15, 13, 9, 10, 12, 15, 15, 21, 4,
        5, 6, 20, 35, 56,
    ];
    usize::try_from(t - 1).ok().and_then(|i| N.get(i).copied())
}

/// True when the `$MeshFormat` of `bytes` says binary (file-type 1).
pub(super) fn is_binary(bytes: &[u8]) -> bool {
    let head = &bytes[..bytes.len().min(256)];
    let text = String::from_utf8_lossy(head);
    let mut lines = text.lines().map(str::trim).filter(|l| !l.is_empty());
    lines.next() == Some("$MeshFormat")
        && lines
            .next()
            .and_then(|l| l.split_whitespace().nth(1))
            .is_some_and(|t| t == "1")
}

struct Bin<'a> {
    name: &'a str,
    b: &'a [u8],
    pos: usize,
    v41: bool,
    physical: HashMap<(usize, i32), i32>,
    node_index: HashMap<u64, u32>,
    raw: RawMesh,
}

/// Reads a binary `.msh` file; `name` names it in errors ("m.msh: byte 120: ...").
pub(super) fn parse(name: &str, bytes: &[u8]) -> Result<RawMesh> {
    let mut r = Bin {
        name,
        b: bytes,
        pos: 0,
        v41: true,
        physical: HashMap::new(),
        node_index: HashMap::new(),
        raw: RawMesh::default(),
    };
    r.mesh_format()?;
    let mut saw_nodes = false;
    while let Some(l) = r.next_line() {
        let Some(section) = l.strip_prefix('$') else {
            return Err(r.err(format!("expected a section like $Nodes, found '{l}'")));
        };
        match section {
            "Entities" if r.v41 => r.entities()?,
            "Nodes" => {
                r.nodes()?;
                saw_nodes = true;
            }
            "Elements" if !saw_nodes => return Err(r.err("$Elements before $Nodes")),
            "Elements" => r.elements()?,
            "NodeData" => r.data(true)?,
            "ElementData" => r.data(false)?,
            s => r.skip(s)?,
        }
    }
    if !saw_nodes {
        return Err(Error::input(format!("{name}: no $Nodes section")));
    }
    in_written_order(&mut r.raw);
    Ok(r.raw)
}

impl<'a> Bin<'a> {
    fn err(&self, msg: impl std::fmt::Display) -> Error {
        Error::input(format!(
            "{}: byte {}: {}",
            self.name,
            self.pos,
            super::lines::one_line(msg)
        ))
    }

    /// The next non-blank line (up to a newline), trimmed; None at the end.
    fn next_line(&mut self) -> Option<&'a str> {
        while self.pos < self.b.len() {
            let rest = &self.b[self.pos..];
            let end = rest.iter().position(|&c| c == b'\n').unwrap_or(rest.len());
            self.pos += (end + 1).min(rest.len());
            let line = std::str::from_utf8(&rest[..end])
                .unwrap_or("\u{fffd}")
                .trim();
            if !line.is_empty() {
                return Some(line);
            }
        }
        None
    }

    fn line(&mut self, what: &str) -> Result<&'a str> {
        self.next_line()
            .ok_or_else(|| self.err(format!("unexpected end of file, expected {what}")))
    }

    fn ascii<T: std::str::FromStr>(&mut self, what: &str) -> Result<T> {
        let l = self.line(what)?;
        l.parse()
            .map_err(|_| self.err(format!("expected {what}, found '{l}'")))
    }

    fn end(&mut self, section: &str) -> Result<()> {
        let want = format!("$End{section}");
        match self.next_line() {
            Some(l) if l == want => Ok(()),
            Some(_) => Err(self.err(format!("expected {want}"))),
            None => Err(self.err(format!("unexpected end of file, expected {want}"))),
        }
    }

    fn skip(&mut self, section: &str) -> Result<()> {
        let want = format!("\n$End{section}");
        let rest = &self.b[self.pos..];
        match rest.windows(want.len()).position(|w| w == want.as_bytes()) {
            Some(k) => {
                self.pos += k + want.len();
                Ok(())
            }
            None => Err(self.err(format!("${section} has no $End{section}"))),
        }
    }

    fn take(&mut self, n: usize) -> Result<&'a [u8]> {
        if self.b.len() - self.pos < n {
            return Err(self.err("unexpected end of file inside binary data"));
        }
        let s = &self.b[self.pos..self.pos + n];
        self.pos += n;
        Ok(s)
    }

    fn i32(&mut self) -> Result<i32> {
        Ok(i32::from_le_bytes(
            self.take(4)?.try_into().expect("4 bytes"),
        ))
    }

    fn u64(&mut self) -> Result<u64> {
        Ok(u64::from_le_bytes(
            self.take(8)?.try_into().expect("8 bytes"),
        ))
    }

    fn f64(&mut self) -> Result<f64> {
        Ok(f64::from_le_bytes(
            self.take(8)?.try_into().expect("8 bytes"),
        ))
    }

    /// A count of items of at least `bytes` bytes each, refused when the file is too short to
    /// hold them (a damaged count must not allocate without bound).
    fn count(&mut self, n: u64, bytes: usize, what: &str) -> Result<usize> {
        let room = ((self.b.len() - self.pos) / bytes.max(1)) as u64;
        if n > room {
            return Err(self.err(format!(
                "{n} {what} announced, the rest of the file holds at most {room}"
            )));
        }
        Ok(n as usize)
    }

    fn mesh_format(&mut self) -> Result<()> {
        if self.next_line() != Some("$MeshFormat") {
            return Err(self.err("the file must start with $MeshFormat"));
        }
        let l = self.line("the version line")?;
        let t: Vec<&str> = l.split_whitespace().collect();
        self.v41 = match t.first() {
            Some(&"4.1") => true,
            Some(&"2.2") => false,
            v => {
                let v = v.copied().unwrap_or("");
                return Err(self.err(format!(
                    "binary MSH version {v} is not supported; write 4.1 or 2.2"
                )));
            }
        };
        if t.get(2) != Some(&"8") {
            return Err(self.err("binary .msh with a data size other than 8 is not supported"));
        }
        let at = self.pos;
        if self.i32().ok() != Some(1) {
            self.pos = at;
            return Err(self.err(
                "expected the integer 1 in 4 bytes after the version line (a big-endian or damaged binary file)",
            ));
        }
        self.end("MeshFormat")
    }

    fn entities(&mut self) -> Result<()> {
        let mut n = [0u64; 4];
        for c in &mut n {
            *c = self.u64()?;
        }
        for (dim, &count) in n.iter().enumerate() {
            let count = self.count(count, 4, "entities")?;
            for _ in 0..count {
                let tag = self.i32()?;
                self.take(8 * if dim == 0 { 3 } else { 6 })?;
                let nphys = self.u64()?;
                let nphys = self.count(nphys, 4, "physical tags")?;
                let mut first = None;
                for _ in 0..nphys {
                    let p = self.i32()?;
                    first.get_or_insert(p);
                }
                self.physical.insert((dim, tag), first.unwrap_or(0));
                if dim > 0 {
                    let nb = self.u64()?;
                    let nb = self.count(nb, 4, "bounding entities")?;
                    self.take(4 * nb)?;
                }
            }
        }
        self.end("Entities")
    }

    fn add_node(&mut self, tag: u64, p: [f64; 3]) -> Result<()> {
        let i = self.raw.points.len() as u32;
        if self.node_index.insert(tag, i).is_some() {
            return Err(self.err(format!("node {tag} is defined twice")));
        }
        self.raw.points.push(p);
        Ok(())
    }

    fn nodes(&mut self) -> Result<()> {
        if self.v41 {
            let (blocks, total) = (self.u64()?, self.u64()?);
            self.take(16)?;
            let blocks = self.count(blocks, 20, "node blocks")?;
            for _ in 0..blocks {
                let (_dim, _entity, parametric) = (self.i32()?, self.i32()?, self.i32()?);
                let n = self.u64()?;
                let n = self.count(n, 32, "nodes")?;
                let tags: Vec<u64> = (0..n).map(|_| self.u64()).collect::<Result<_>>()?;
                if parametric != 0 {
                    return Err(self.err("parametric node coordinates are not supported"));
                }
                for tag in tags {
                    let p = [self.f64()?, self.f64()?, self.f64()?];
                    self.add_node(tag, p)?;
                }
            }
            if self.raw.points.len() as u64 != total {
                return Err(self.err(format!(
                    "the $Nodes header announces {total} nodes, the blocks hold {}",
                    self.raw.points.len()
                )));
            }
        } else {
            let n: u64 = self.ascii("the node count")?;
            let n = self.count(n, 28, "nodes")?;
            for _ in 0..n {
                let tag = self.i32()? as u64;
                let p = [self.f64()?, self.f64()?, self.f64()?];
                self.add_node(tag, p)?;
            }
        }
        self.end("Nodes")
    }

    fn push_cell(&mut self, gmsh_type: i32, tag: i32, id: u64, nodes: &[u64]) -> Result<()> {
        let Some(k) = u32::try_from(gmsh_type).ok().and_then(nodes_of_type) else {
            return Ok(()); // other element types are not ours: stepped over
        };
        let mut conn = [0u32; 4];
        for (c, t) in conn.iter_mut().zip(nodes) {
            *c = *self
                .node_index
                .get(t)
                .ok_or_else(|| self.err(format!("element {id} refers to undefined node {t}")))?;
        }
        self.raw.push_cell(&conn[..k], tag, id);
        Ok(())
    }

    fn elements(&mut self) -> Result<()> {
        if self.v41 {
            let blocks = self.u64()?;
            self.take(24)?;
            let blocks = self.count(blocks, 20, "element blocks")?;
            for _ in 0..blocks {
                let (dim, entity, t) = (self.i32()?, self.i32()?, self.i32()?);
                let n = self.u64()?;
                let Some(k) = type_nodes(t) else {
                    return Err(self.err(format!("unknown element type {t}")));
                };
                let n = self.count(n, 8 * (k + 1), "elements")?;
                let tag = match self.physical.get(&(dim as usize, entity)) {
                    Some(&p) => p,
                    None => entity,
                };
                let mut v = vec![0u64; k + 1];
                for _ in 0..n {
                    for x in &mut v {
                        *x = self.u64()?;
                    }
                    self.push_cell(t, tag, v[0], &v[1..])?;
                }
            }
        } else {
            let total: u64 = self.ascii("the element count")?;
            let total = self.count(total, 12, "elements")?;
            let mut read = 0;
            while read < total {
                let (t, n, ntags) = (self.i32()?, self.i32()?, self.i32()?);
                let (Some(k), Ok(n), Ok(ntags)) =
                    (type_nodes(t), usize::try_from(n), usize::try_from(ntags))
                else {
                    return Err(self.err(format!("bad element block header ({t}, {n}, {ntags})")));
                };
                let n = self.count(n as u64, 4 * (1 + ntags + k), "elements")?;
                for _ in 0..n {
                    let id = self.i32()? as u64;
                    let tags: Vec<i32> = (0..ntags).map(|_| self.i32()).collect::<Result<_>>()?;
                    let nodes: Vec<u64> = (0..k)
                        .map(|_| self.i32().map(|v| v as u64))
                        .collect::<Result<_>>()?;
                    self.push_cell(t, tags.first().copied().unwrap_or(0), id, &nodes)?;
                }
                read += n.max(1);
            }
        }
        self.end("Elements")
    }

    fn data(&mut self, nodal: bool) -> Result<()> {
        let section = if nodal { "NodeData" } else { "ElementData" };
        let ns: usize = self.ascii("the number of string tags")?;
        let mut name = String::new();
        for i in 0..ns {
            let l = self.line("a string tag")?;
            if i == 0 {
                name = l.trim_matches('"').to_string();
            }
        }
        let nr: usize = self.ascii("the number of real tags")?;
        for _ in 0..nr {
            self.line("a real tag")?;
        }
        let ni: usize = self.ascii("the number of integer tags")?;
        let ints: Vec<i64> = (0..ni)
            .map(|_| self.ascii("an integer tag"))
            .collect::<Result<_>>()?;
        if ints.len() < 3 || ints[1] < 1 || ints[2] < 0 {
            return Err(self.err(format!(
                "${section} needs integer tags: time step, components, count"
            )));
        }
        let c = ints[1] as usize;
        if c > MAX_COMPONENTS {
            return Err(self.err(format!(
                "${section} with {c} components per item (at most {MAX_COMPONENTS})"
            )));
        }
        let count = self.count(ints[2] as u64, 4 + 8 * c, "data rows")?;
        let mut ids = Vec::with_capacity(count);
        let mut rows = Vec::with_capacity(count * c);
        for _ in 0..count {
            ids.push(self.i32()? as u64);
            for _ in 0..c {
                rows.push(self.f64()?);
            }
        }
        self.end(section)?;
        let nodes = match nodal {
            true => Some(
                ids.iter()
                    .map(|id| {
                        self.node_index.get(id).copied().ok_or_else(|| {
                            self.err(format!("${section} refers to undefined node {id}"))
                        })
                    })
                    .collect::<Result<Vec<u32>>>()?,
            ),
            false => None,
        };
        self.raw.store_gmsh_data(name, c, ids, rows, nodes);
        Ok(())
    }
}
