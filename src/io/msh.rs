//! Gmsh `.msh` files, ASCII 4.1 (the default) and 2.2: domain elements with physical group =
//! element tag, boundary edges / triangles with physical group = marker, each group named in
//! `$PhysicalNames` (`domain_1`, `marker_3`), `$NodeData` and `$ElementData` for the mesh data.
//! Domain elements are numbered first (1..=n_elements). Reading also takes binary files
//! (`msh_binary`).

use std::collections::HashMap;
use std::io::Write;
use std::path::Path;

use super::lines::{parse_one, Lines};
use super::{distinct, write_atomic, xyz, DataArray, MeshData, RawMesh};
use crate::error::{Error, Result};
use crate::mesh::Mesh;

/// The `.msh` version to write.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum MshVersion {
    /// MSH 4.1 ASCII, with an `$Entities` section (Gmsh's current format).
    #[default]
    V41,
    /// MSH 2.2 ASCII, for older tools.
    V22,
}

/// More values per node or element than any field of ours (a 3x3 tensor has 9).
pub(super) const MAX_COMPONENTS: usize = 64;

/// Gmsh element type codes.
const GMSH_POINT: u32 = 15;
const GMSH_LINE: u32 = 1;
const GMSH_TRIANGLE: u32 = 2;
const GMSH_TETRAHEDRON: u32 = 4;

pub(super) fn nodes_of_type(t: u32) -> Option<usize> {
    match t {
        GMSH_POINT => Some(1),
        GMSH_LINE => Some(2),
        GMSH_TRIANGLE => Some(3),
        GMSH_TETRAHEDRON => Some(4),
        _ => None,
    }
}

/// One group of elements of one type and one physical tag: an entity of its own in 4.1.
struct Group {
    dim: usize,
    entity: usize,
    gmsh_type: u32,
    physical: i32,
    /// (element id, node indices) of the group's elements, in mesh order.
    members: Vec<usize>,
    boundary: bool,
}

fn groups<const D: usize>(mesh: &Mesh<D>) -> Vec<Group> {
    let ne = mesh.n_elements();
    let mut out = Vec::new();
    let domain_tags = if mesh.element_tags.len() == ne {
        mesh.element_tags.clone()
    } else {
        vec![1; ne]
    };
    let mut tags = distinct(&domain_tags);
    if tags.is_empty() {
        // Nodes must sit on some entity even in a mesh without elements.
        tags.push(1);
    }
    for (k, &t) in tags.iter().enumerate() {
        out.push(Group {
            dim: D,
            entity: k + 1,
            gmsh_type: if D == 2 {
                GMSH_TRIANGLE
            } else {
                GMSH_TETRAHEDRON
            },
            physical: t,
            members: (0..ne).filter(|&e| domain_tags[e] == t).collect(),
            boundary: false,
        });
    }
    let nb = mesh.n_boundary();
    let markers = if mesh.boundary_markers.len() == nb {
        mesh.boundary_markers.clone()
    } else {
        vec![0; nb]
    };
    for (k, &m) in distinct(&markers).iter().enumerate() {
        out.push(Group {
            dim: D - 1,
            entity: k + 1,
            gmsh_type: if D == 2 { GMSH_LINE } else { GMSH_TRIANGLE },
            physical: m,
            members: (0..nb).filter(|&b| markers[b] == m).collect(),
            boundary: true,
        });
    }
    out
}

/// Writes `mesh` and its data as a Gmsh `.msh` file (atomically).
pub fn write_msh<const D: usize>(
    path: &Path,
    mesh: &Mesh<D>,
    data: &MeshData,
    version: MshVersion,
) -> Result<()> {
    data.check(mesh)?;
    write_atomic(path, |w| match version {
        MshVersion::V41 => write_v41(w, mesh, data),
        MshVersion::V22 => write_v22(w, mesh, data),
    })
}

fn element_nodes<'a, const D: usize>(mesh: &'a Mesh<D>, g: &Group, i: usize) -> &'a [u32] {
    if g.boundary {
        mesh.boundary_element(i)
    } else {
        mesh.element(i)
    }
}

fn element_id<const D: usize>(mesh: &Mesh<D>, g: &Group, i: usize) -> usize {
    if g.boundary {
        mesh.n_elements() + i + 1
    } else {
        i + 1
    }
}

/// The name of a group: `domain_T` for the domain elements of tag T, `marker_M` for the
/// boundary elements of marker M.
pub fn group_name(boundary: bool, tag: i32) -> String {
    if boundary {
        format!("marker_{tag}")
    } else {
        format!("domain_{tag}")
    }
}

/// `$PhysicalNames`: one name per group but the unmarked boundary (marker 0), which has no
/// group in MSH 2.2 and whose name Gmsh would give to physical group 1 in 4.1.
fn physical_names(w: &mut dyn Write, groups: &[Group]) -> std::io::Result<()> {
    let named: Vec<&Group> = groups.iter().filter(|g| g.physical != 0).collect();
    writeln!(w, "$PhysicalNames\n{}", named.len())?;
    for g in named {
        let name = group_name(g.boundary, g.physical);
        writeln!(w, "{} {} \"{name}\"", g.dim, g.physical)?;
    }
    writeln!(w, "$EndPhysicalNames")
}

fn write_v41<const D: usize>(
    w: &mut dyn Write,
    mesh: &Mesh<D>,
    data: &MeshData,
) -> std::io::Result<()> {
    writeln!(w, "$MeshFormat\n4.1 0 8\n$EndMeshFormat")?;
    let groups = groups(mesh);
    physical_names(w, &groups)?;
    let (mut lo, mut hi) = ([0.0f64; 3], [0.0f64; 3]);
    if let Some(p) = mesh.nodes.first() {
        lo = xyz(p);
        hi = lo;
    }
    for p in &mesh.nodes {
        let p = xyz(p);
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let count = |dim: usize| groups.iter().filter(|g| g.dim == dim).count();
    writeln!(w, "$Entities\n0 {} {} {}", count(1), count(2), count(3))?;
    for dim in 1..=3 {
        for g in groups.iter().filter(|g| g.dim == dim) {
            // Every entity gets its group, 0 included: meshio rejects a file where some
            // element blocks have a physical tag and others none.
            let phys = format!("1 {}", g.physical);
            writeln!(
                w,
                "{} {} {} {} {} {} {} {phys} 0",
                g.entity, lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]
            )?;
        }
    }
    writeln!(w, "$EndEntities")?;

    let n = mesh.nodes.len();
    writeln!(w, "$Nodes\n1 {n} {} {n}", n.min(1))?;
    writeln!(w, "{D} 1 0 {n}")?;
    for i in 1..=n {
        writeln!(w, "{i}")?;
    }
    for p in &mesh.nodes {
        let [x, y, z] = xyz(p);
        writeln!(w, "{x} {y} {z}")?;
    }
    writeln!(w, "$EndNodes")?;

    let total = mesh.n_elements() + mesh.n_boundary();
    writeln!(
        w,
        "$Elements\n{} {total} {} {total}",
        groups.len(),
        total.min(1)
    )?;
    for g in &groups {
        writeln!(
            w,
            "{} {} {} {}",
            g.dim,
            g.entity,
            g.gmsh_type,
            g.members.len()
        )?;
        for &i in &g.members {
            write!(w, "{}", element_id(mesh, g, i))?;
            for &v in element_nodes(mesh, g, i) {
                write!(w, " {}", v + 1)?;
            }
            writeln!(w)?;
        }
    }
    writeln!(w, "$EndElements")?;
    write_data(w, mesh, data, &groups)
}

fn write_v22<const D: usize>(
    w: &mut dyn Write,
    mesh: &Mesh<D>,
    data: &MeshData,
) -> std::io::Result<()> {
    writeln!(w, "$MeshFormat\n2.2 0 8\n$EndMeshFormat")?;
    let groups = groups(mesh);
    physical_names(w, &groups)?;
    let n = mesh.nodes.len();
    writeln!(w, "$Nodes\n{n}")?;
    for (i, p) in mesh.nodes.iter().enumerate() {
        let [x, y, z] = xyz(p);
        writeln!(w, "{} {x} {y} {z}", i + 1)?;
    }
    writeln!(w, "$EndNodes")?;
    writeln!(w, "$Elements\n{}", mesh.n_elements() + mesh.n_boundary())?;
    for g in &groups {
        for &i in &g.members {
            write!(
                w,
                "{} {} 2 {} {}",
                element_id(mesh, g, i),
                g.gmsh_type,
                g.physical,
                g.entity
            )?;
            for &v in element_nodes(mesh, g, i) {
                write!(w, " {}", v + 1)?;
            }
            writeln!(w)?;
        }
    }
    writeln!(w, "$EndElements")?;
    write_data(w, mesh, data, &groups)
}

/// The domain element each boundary element bounds (`usize::MAX` if none).
fn boundary_owners<const D: usize>(mesh: &Mesh<D>) -> Vec<usize> {
    let key = |nodes: &[u32]| {
        let mut k = [u32::MAX; 3];
        k[..nodes.len()].copy_from_slice(nodes);
        k[..nodes.len()].sort_unstable();
        k
    };
    let mut at: HashMap<[u32; 3], usize> = HashMap::with_capacity(mesh.n_boundary());
    for (b, nodes) in mesh.boundary_elements().enumerate() {
        at.insert(key(nodes), b);
    }
    let mut owner = vec![usize::MAX; mesh.n_boundary()];
    let mut facet = [0u32; 3];
    for (e, el) in mesh.elements().enumerate() {
        for skip in 0..el.len() {
            let mut n = 0;
            for (k, &v) in el.iter().enumerate() {
                if k != skip {
                    facet[n] = v;
                    n += 1;
                }
            }
            if let Some(&b) = at.get(&key(&facet[..n])) {
                owner[b] = e;
            }
        }
    }
    owner
}

fn write_data<const D: usize>(
    w: &mut dyn Write,
    mesh: &Mesh<D>,
    data: &MeshData,
    groups: &[Group],
) -> std::io::Result<()> {
    // Gmsh draws 3-component data as vectors; a 2D vector gets a zero z so it is one.
    let width = |c: usize| if c == 2 { 3 } else { c };
    let header = |w: &mut dyn Write, section: &str, a: &DataArray, n: usize| {
        writeln!(
            w,
            "${section}\n1\n\"{}\"\n1\n0.0\n3\n0\n{}\n{n}",
            a.name.replace('"', "'"),
            width(a.components)
        )
    };
    let row = |w: &mut dyn Write, id: usize, v: &[f64]| -> std::io::Result<()> {
        write!(w, "{id}")?;
        for x in v {
            write!(w, " {x}")?;
        }
        if v.len() == 2 {
            write!(w, " 0")?;
        }
        writeln!(w)
    };
    for a in &data.point_data {
        header(w, "NodeData", a, mesh.nodes.len())?;
        for i in 0..a.len() {
            row(w, i + 1, a.item(i))?;
        }
        writeln!(w, "$EndNodeData")?;
    }
    let owner = if data.cell_data.is_empty() {
        Vec::new()
    } else {
        boundary_owners(mesh)
    };
    for a in &data.cell_data {
        header(w, "ElementData", a, mesh.n_elements() + mesh.n_boundary())?;
        // Every element, in block order: meshio ignores the ids, takes the rows in file order
        // and wants one per element. A boundary element repeats the value of its element.
        for g in groups {
            for &i in &g.members {
                let e = if g.boundary { owner[i] } else { i };
                match e {
                    usize::MAX => row(w, element_id(mesh, g, i), &vec![0.0; a.components])?,
                    e => row(w, element_id(mesh, g, i), a.item(e))?,
                }
            }
        }
        writeln!(w, "$EndElementData")?;
    }
    Ok(())
}

/// Reads a Gmsh `.msh` file (ASCII 4.1 or 2.2).
pub fn read_msh<const D: usize>(path: &Path) -> Result<(Mesh<D>, MeshData)> {
    read_msh_raw(path)?.into_mesh::<D>(path)
}

pub(super) fn read_msh_raw(path: &Path) -> Result<RawMesh> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    let name = path.display().to_string();
    if super::msh_binary::is_binary(&bytes) {
        return super::msh_binary::parse(&name, &bytes);
    }
    let text = String::from_utf8(bytes).map_err(|e| {
        Error::input(format!(
            "{name}: byte {}: not UTF-8 text, and not a binary .msh file",
            e.utf8_error().valid_up_to()
        ))
    })?;
    parse_msh(&name, &text)
}

struct MshReader<'a> {
    lines: Lines<'a>,
    version: Option<u32>,
    /// Physical tags of (dim, entity tag), from `$Entities`.
    physical: HashMap<(usize, i64), Option<i32>>,
    node_index: HashMap<u64, u32>,
    /// True while the node tags are 1..=n in order, so that `node_index` is not needed.
    dense: bool,
    raw: RawMesh,
}

fn parse_msh(name: &str, text: &str) -> Result<RawMesh> {
    let mut r = MshReader {
        lines: Lines::new(name, text, false),
        version: None,
        physical: HashMap::new(),
        node_index: HashMap::new(),
        dense: true,
        raw: RawMesh::default(),
    };
    let mut saw_nodes = false;
    while let Some(l) = r.lines.next_line() {
        let Some(section) = l.strip_prefix('$') else {
            return Err(r
                .lines
                .err(format!("expected a section like $Nodes, found '{l}'")));
        };
        let section = section.to_string();
        if r.version.is_none() && section != "MeshFormat" {
            return Err(r.lines.err("the file must start with $MeshFormat"));
        }
        match section.as_str() {
            "MeshFormat" => r.mesh_format()?,
            "Entities" => r.entities()?,
            "Nodes" => {
                r.nodes()?;
                saw_nodes = true;
            }
            "Elements" => {
                if !saw_nodes {
                    return Err(r.lines.err("$Elements before $Nodes"));
                }
                r.elements()?
            }
            "NodeData" => r.data(true)?,
            "ElementData" => r.data(false)?,
            _ => r.skip(&section)?,
        }
    }
    if r.version.is_none() {
        return Err(Error::input(format!(
            "{name}: empty file, not a Gmsh .msh file"
        )));
    }
    if !saw_nodes {
        return Err(Error::input(format!("{name}: no $Nodes section")));
    }
    in_written_order(&mut r.raw);
    Ok(r.raw)
}

/// 4.1 groups elements by entity; their ids give back the order they were written in.
pub(super) fn in_written_order(raw: &mut RawMesh) {
    for block in &mut raw.cells {
        let k = block.nodes_per;
        let mut order: Vec<usize> = (0..block.ids.len()).collect();
        order.sort_by_key(|&i| block.ids[i]);
        if order.iter().enumerate().any(|(a, &b)| a != b) {
            block.conn = order
                .iter()
                .flat_map(|&i| block.conn[i * k..(i + 1) * k].to_vec())
                .collect();
            block.tags = order.iter().map(|&i| block.tags[i]).collect();
            block.ids = order.iter().map(|&i| block.ids[i]).collect();
        }
    }
}

impl<'a> MshReader<'a> {
    fn end(&mut self, section: &str) -> Result<()> {
        let l = self.lines.expect(&format!("$End{section}"))?;
        if l != format!("$End{section}") {
            return Err(self
                .lines
                .err(format!("expected $End{section}, found '{l}'")));
        }
        Ok(())
    }

    fn skip(&mut self, section: &str) -> Result<()> {
        let end = format!("$End{section}");
        loop {
            if self.lines.expect(&end)? == end {
                return Ok(());
            }
        }
    }

    fn mesh_format(&mut self) -> Result<()> {
        let l = self.lines.expect("the version line")?;
        let t: Vec<&str> = l.split_whitespace().collect();
        if t.len() != 3 {
            return Err(self.lines.err(format!(
                "expected 'version file-type data-size', found {} fields",
                t.len()
            )));
        }
        let version = match t[0] {
            "4.1" => 41,
            "2.2" | "2.1" | "2" | "2.0" => 22,
            v => {
                return Err(self.lines.err(format!(
                    "MSH version {v} is not supported; write 4.1 or 2.2 ASCII"
                )))
            }
        };
        if t[1] != "0" {
            return Err(self.lines.err("file-type must be 0 (ASCII) or 1 (binary)"));
        }
        self.version = Some(version);
        self.end("MeshFormat")
    }

    fn entities(&mut self) -> Result<()> {
        let c: Vec<usize> = self.lines.next_numbers(4, "the entity counts")?;
        for (dim, &n) in c.iter().enumerate() {
            for _ in 0..n {
                let l = self.lines.expect("an entity")?;
                let t: Vec<&str> = l.split_whitespace().collect();
                // Points: tag x y z nphys ...; others: tag box(6) nphys ...
                let at = if dim == 0 { 4 } else { 7 };
                if t.len() <= at {
                    return Err(self.lines.err(format!(
                        "expected at least {} numbers, found {}",
                        at + 1,
                        t.len()
                    )));
                }
                let tag: i64 = parse_one(&self.lines, t[0])?;
                let nphys: usize = parse_one(&self.lines, t[at])?;
                let phys = if nphys > 0 {
                    let Some(p) = t.get(at + 1) else {
                        return Err(self.lines.err("missing physical tag"));
                    };
                    Some(parse_one(&self.lines, p)?)
                } else {
                    None
                };
                self.physical.insert((dim, tag), phys);
            }
        }
        self.end("Entities")
    }

    fn add_node(&mut self, tag: u64, p: [f64; 3]) -> Result<()> {
        let i = self.raw.points.len() as u32;
        // Tags 1, 2, 3, ... (nearly every file) need no map; the first gap starts one.
        if self.dense && tag == i as u64 + 1 {
            self.raw.points.push(p);
            return Ok(());
        }
        if self.dense {
            self.dense = false;
            self.node_index = (0..i).map(|k| (k as u64 + 1, k)).collect();
        }
        if self.node_index.insert(tag, i).is_some() {
            return Err(self.lines.err(format!("node {tag} is defined twice")));
        }
        self.raw.points.push(p);
        Ok(())
    }

    fn node_of_tag(&self, tag: u64) -> Option<u32> {
        if self.dense {
            (tag >= 1 && tag <= self.raw.points.len() as u64).then(|| (tag - 1) as u32)
        } else {
            self.node_index.get(&tag).copied()
        }
    }

    fn nodes(&mut self) -> Result<()> {
        if self.version == Some(22) {
            let n: usize = self.lines.next_numbers(1, "the node count")?[0];
            for _ in 0..n {
                let l = self.lines.expect("a node")?;
                let v: Vec<f64> = self.lines.numbers(l, 4, false)?;
                self.add_node(v[0] as u64, [v[1], v[2], v[3]])?;
            }
        } else {
            let h: Vec<usize> = self.lines.next_numbers(4, "the $Nodes header")?;
            for _ in 0..h[0] {
                let b: Vec<i64> = self.lines.next_numbers(4, "a node block header")?;
                let (parametric, count) = (b[2] != 0, b[3].max(0) as usize);
                let mut tags = Vec::with_capacity(count.min(1 << 20));
                for _ in 0..count {
                    tags.push(self.lines.next_numbers::<u64>(1, "a node tag")?[0]);
                }
                for tag in tags {
                    let l = self.lines.expect("node coordinates")?;
                    let v: Vec<f64> = self.lines.numbers(l, 3, parametric)?;
                    self.add_node(tag, [v[0], v[1], v[2]])?;
                }
            }
            if self.raw.points.len() != h[1] {
                return Err(self.lines.err(format!(
                    "the $Nodes header announces {} nodes, the blocks hold {}",
                    h[1],
                    self.raw.points.len()
                )));
            }
        }
        self.end("Nodes")
    }

    fn node(&self, tag: u64) -> Result<u32> {
        self.node_of_tag(tag).ok_or_else(|| {
            self.lines
                .err(format!("element refers to undefined node {tag}"))
        })
    }

    fn push_cell(&mut self, gmsh_type: u32, tag: i32, id: u64, nodes: &[u64]) -> Result<()> {
        let Some(k) = nodes_of_type(gmsh_type) else {
            return Ok(()); // other element types (quads, high order) are not ours: skipped
        };
        if nodes.len() != k {
            return Err(self.lines.err(format!(
                "element {id} of type {gmsh_type} needs {k} nodes, found {}",
                nodes.len()
            )));
        }
        let mut conn = [0u32; 4];
        for (c, &t) in conn.iter_mut().zip(nodes) {
            *c = self.node(t)?;
        }
        self.raw.push_cell(&conn[..k], tag, id);
        Ok(())
    }

    fn elements(&mut self) -> Result<()> {
        if self.version == Some(22) {
            let n: usize = self.lines.next_numbers(1, "the element count")?[0];
            for _ in 0..n {
                let l = self.lines.expect("an element")?;
                let v: Vec<i64> = self.lines.numbers(l, 3, true)?;
                let ntags = v[2].max(0) as usize;
                if v.len() < 3 + ntags {
                    return Err(self.lines.err(format!(
                        "element {} announces {ntags} tags, found {}",
                        v[0],
                        v.len() - 3
                    )));
                }
                let phys = if ntags > 0 { v[3] as i32 } else { 0 };
                let nodes: Vec<u64> = v[3 + ntags..].iter().map(|&x| x as u64).collect();
                self.push_cell(v[1] as u32, phys, v[0] as u64, &nodes)?;
            }
        } else {
            let h: Vec<usize> = self.lines.next_numbers(4, "the $Elements header")?;
            for _ in 0..h[0] {
                let b: Vec<i64> = self.lines.next_numbers(4, "an element block header")?;
                let (dim, entity, gmsh_type) = (b[0] as usize, b[1], b[2] as u32);
                // An entity listed without a physical group is unmarked (0), as we write
                // marker 0; one missing from $Entities (meshio writes such files) is known by
                // its own tag, like meshio's gmsh:geometrical.
                let tag = match self.physical.get(&(dim, entity)) {
                    Some(&p) => p.unwrap_or(0),
                    None => entity as i32,
                };
                let want = nodes_of_type(gmsh_type).map(|k| k + 1);
                for _ in 0..b[3].max(0) {
                    let l = self.lines.expect("an element")?;
                    let v: Vec<u64> = match want {
                        Some(k) => self.lines.numbers(l, k, false)?,
                        None => continue,
                    };
                    self.push_cell(gmsh_type, tag, v[0], &v[1..])?;
                }
            }
        }
        self.end("Elements")
    }

    fn data(&mut self, nodal: bool) -> Result<()> {
        let section = if nodal { "NodeData" } else { "ElementData" };
        let ns: usize = self.lines.next_numbers(1, "the number of string tags")?[0];
        let mut name = String::new();
        for i in 0..ns {
            let l = self.lines.expect("a string tag")?;
            if i == 0 {
                name = l.trim_matches('"').to_string();
            }
        }
        let nr: usize = self.lines.next_numbers(1, "the number of real tags")?[0];
        for _ in 0..nr {
            self.lines.expect("a real tag")?;
        }
        let ni: usize = self.lines.next_numbers(1, "the number of integer tags")?[0];
        let mut ints = Vec::new();
        for _ in 0..ni {
            ints.push(self.lines.next_numbers::<i64>(1, "an integer tag")?[0]);
        }
        if ints.len() < 3 || ints[1] < 1 || ints[2] < 0 {
            return Err(self.lines.err(format!(
                "${section} needs integer tags: time step, components, count"
            )));
        }
        let (c, count) = (ints[1] as usize, ints[2] as usize);
        if c > MAX_COMPONENTS {
            return Err(self.lines.err(format!(
                "${section} with {c} components per item (at most {MAX_COMPONENTS})"
            )));
        }
        let mut ids = Vec::with_capacity(count.min(1 << 20));
        let mut rows = Vec::with_capacity(count.min(1 << 20) * c);
        for _ in 0..count {
            let l = self.lines.expect("a data row")?;
            let v: Vec<f64> = self.lines.numbers(l, c + 1, false)?;
            ids.push(v[0] as u64);
            rows.extend_from_slice(&v[1..]);
        }
        self.end(section)?;
        let nodes = match nodal {
            true => Some(
                ids.iter()
                    .map(|&id| {
                        self.node_of_tag(id).ok_or_else(|| {
                            self.lines
                                .err(format!("${section} refers to undefined node {id}"))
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
