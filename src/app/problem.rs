//! The problem file (docs/problem-files.md): a TOML document with the domain, the size field, the
//! packing parameters, the material, boundary conditions, loads and the adaptive target.
//! Unknown keys are errors that name the key and its line; relative paths are taken from the
//! problem file's folder.

use crate::fem::linsolve::{SolverKind, SolverOptions};
use crate::fem::{self, BcKind, BoundaryCondition, Field, Material, PlaneModel};
use crate::geometry::{Domain2, Domain3};

mod geometry3;
use crate::packing::PackingParams;
use crate::size::{Background, Expr, SizeField, DEFAULT_GRADING};
use crate::{Error, Result};
use geometry3::{domain_3d, read_background3, RawBox, RawExtrude};
use serde::Deserialize;
use std::path::{Path, PathBuf};
use std::sync::Arc;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Raw {
    dimension: i64,
    geometry: RawGeometry,
    #[serde(default)]
    size: Option<RawSize>,
    #[serde(default)]
    packing: Option<RawPacking>,
    #[serde(default)]
    material: Option<RawMaterial>,
    #[serde(default)]
    bc: Vec<RawBc>,
    #[serde(default)]
    load: Option<RawLoad>,
    #[serde(default)]
    adapt: Option<RawAdapt>,
    #[serde(default)]
    solver: Option<RawSolver>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawGeometry {
    outer: Option<Vec<[f64; 2]>>,
    markers: Option<Vec<i32>>,
    holes: Option<Vec<Vec<[f64; 2]>>>,
    hole_markers: Option<Vec<Vec<i32>>>,
    file: Option<String>,
    #[serde(rename = "box")]
    bbox: Option<RawBox>,
    extrude: Option<RawExtrude>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSize {
    h: Option<f64>,
    expr: Option<String>,
    background: Option<String>,
    grading: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPacking {
    damping_ratio: Option<f64>,
    population_controls: Option<usize>,
    iterations: Option<usize>,
    neighbors_2d: Option<[usize; 2]>,
    neighbors_3d: Option<[usize; 2]>,
    seed: Option<u64>,
    time_step: Option<f64>,
    tolerance: Option<f64>,
    max_bubbles: Option<usize>,
    smoothing: Option<usize>,
    improve: Option<bool>,
    features: Option<bool>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawMaterial {
    young: Option<f64>,
    poisson: Option<f64>,
    model: Option<String>,
    thickness: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawBc {
    marker: i32,
    kind: String,
    value: Option<toml::Value>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawLoad {
    body_force: Option<Vec<toml::Value>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawAdapt {
    target_error: Option<f64>,
    max_steps: Option<usize>,
    order: Option<u32>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSolver {
    kind: Option<String>,
    tolerance: Option<f64>,
    max_iterations: Option<usize>,
}

/// The adaptive loop's target (`[adapt]`).
#[derive(Clone, Debug, PartialEq)]
pub struct AdaptParams {
    /// eta-bar, the allowed relative error in energy norm (0.05 = 5 %).
    pub target_error: f64,
    /// Most remeshing steps.
    pub max_steps: usize,
    /// p in h_new = h / xi^(1/p).
    pub order: u32,
}

impl Default for AdaptParams {
    fn default() -> Self {
        AdaptParams {
            target_error: 0.05,
            max_steps: 8,
            order: 1,
        }
    }
}

/// The domain of a problem.
#[derive(Clone, Debug)]
pub enum Domain {
    /// A polygon with holes.
    D2(Domain2),
    /// A closed polyhedral surface of planar facets.
    D3(Domain3),
}

/// A problem file, read and checked.
#[derive(Clone, Debug)]
pub struct Problem {
    /// The file it came from.
    pub path: PathBuf,
    /// 2 or 3.
    pub dimension: usize,
    /// The domain.
    pub domain: Domain,
    /// The target edge length, graded.
    pub size: SizeField,
    /// The grading limit on |grad h|.
    pub grading: f64,
    /// Packing parameters.
    pub packing: PackingParams,
    /// The elasticity problem (material, supports, loads) of a 2D problem; for a 3D one it
    /// carries the material alone.
    pub elasticity: fem::Problem2,
    /// The elasticity problem of a 3D problem (3-component values); for a 2D one, the material
    /// alone. Read and checked; the 3D solver is another issue's.
    pub elasticity3: fem::Problem<3>,
    /// True when the file has a `[material]` table or `[[bc]]` entries.
    pub has_elasticity: bool,
    /// The adaptive target.
    pub adapt: AdaptParams,
    /// The linear solver of the stiffness system (`[solver]`).
    pub solver: SolverOptions,
    /// The elements the size field asks for once graded, estimated before meshing (see
    /// [`crate::size::count`]); checked against the element limit when read.
    pub estimated_elements: f64,
    /// Seconds preparing the size field (the estimate and the grading), counted in `seconds`.
    pub seconds_size: f64,
    /// The element limit it was read under (`--max-elements`; `None`: the default), which the
    /// adaptive loop applies to every step's new sizes as well.
    pub max_elements: Option<f64>,
}

fn line_of(text: &str, offset: usize) -> usize {
    text[..offset.min(text.len())]
        .bytes()
        .filter(|&b| b == b'\n')
        .count()
        + 1
}

impl Problem {
    /// Reads and checks a problem file, under the default element limit.
    pub fn read(path: &Path) -> Result<Problem> {
        Problem::read_limited(path, None)
    }

    /// [`Problem::read`] under an element limit (`--max-elements`; `None`: the default,
    /// [`DEFAULT_MAX_ELEMENTS`]).
    pub fn read_limited(path: &Path, max_elements: Option<f64>) -> Result<Problem> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        Problem::parse_limited(&text, path, max_elements)
    }

    /// Parses a problem from its text; `path` names it in errors and anchors relative paths.
    pub fn parse(text: &str, path: &Path) -> Result<Problem> {
        Problem::parse_limited(text, path, None)
    }

    /// [`Problem::parse`] under an element limit, as [`Problem::read_limited`].
    pub fn parse_limited(text: &str, path: &Path, max_elements: Option<f64>) -> Result<Problem> {
        let file = path.display().to_string();
        let toml_error = |e: toml::de::Error, key: String| {
            let msg = crate::error::shorten_quoted(e.message().trim()).replace('\n', " ");
            // serde_path_to_error names the key of a wrongly typed value ("size.h"), which
            // toml's own message leaves out.
            let msg = if key.is_empty() || key == "." || msg.contains("unknown field") {
                msg
            } else {
                format!("{key}: {msg}")
            };
            match e.span() {
                Some(s) => Error::input(format!("{file}:{}: {msg}", line_of(text, s.start))),
                None => Error::input(format!("{file}: {msg}")),
            }
        };
        let de = toml::Deserializer::parse(text).map_err(|e| toml_error(e, String::new()))?;
        let raw: Raw = serde_path_to_error::deserialize(de).map_err(|e| {
            let key = e.path().to_string();
            toml_error(e.into_inner(), key)
        })?;
        let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
        let mut p = Problem::build(raw, &base, max_elements).map_err(|e| e.context(&file))?;
        p.path = path.to_path_buf();
        Ok(p)
    }

    fn build(raw: Raw, base: &Path, max_elements: Option<f64>) -> Result<Problem> {
        let dimension = dimension_of(raw.dimension)?;
        let (size, grading) = size_field(raw.size, base, dimension)?;
        let packing = packing_params(raw.packing, grading, dimension)?;
        let (domain, size, estimated_elements, seconds_size) = if dimension == 2 {
            let domain = domain_2d(raw.geometry, base)?;
            let t = std::time::Instant::now();
            let estimate = crate::size::count::estimated_elements_2d(&domain, &size, grading);
            check_max_elements(estimate, max_elements)?;
            // h is sampled in the domain only, a few cells per bubble: the bubble limit bounds them
            let size = size.graded_2d(&domain, grading, packing.max_bubbles.saturating_mul(4))?;
            (
                Domain::D2(domain),
                size,
                estimate,
                t.elapsed().as_secs_f64(),
            )
        } else {
            let domain = domain_3d(raw.geometry, base)?;
            let t = std::time::Instant::now();
            let estimate = crate::size::count::estimated_elements_3d(&domain, &size, grading);
            check_max_elements(estimate, max_elements)?;
            let size = size.graded_3d(&domain, grading, packing.max_bubbles.saturating_mul(4))?;
            (
                Domain::D3(domain),
                size,
                estimate,
                t.elapsed().as_secs_f64(),
            )
        };
        let has_elasticity = raw.material.is_some() || !raw.bc.is_empty();
        let material = material_of(raw.material)?;
        let body_force = raw.load.and_then(|l| l.body_force);
        let body = |v: &Option<Vec<toml::Value>>| -> Option<toml::Value> {
            v.clone().map(toml::Value::Array)
        };
        let (elasticity, elasticity3) = if dimension == 2 {
            let bf = body(&body_force);
            let body_force = match bf {
                None => None,
                Some(v) => Some(vector::<2>(Some(&v), "load.body_force")?),
            };
            (
                fem::Problem2 {
                    material,
                    bcs: boundary_conditions(raw.bc)?,
                    body_force,
                },
                fem::Problem {
                    material,
                    bcs: Vec::new(),
                    body_force: None,
                },
            )
        } else {
            let bf = body(&body_force);
            let body_force = match bf {
                None => None,
                Some(v) => Some(vector::<3>(Some(&v), "load.body_force")?),
            };
            (
                fem::Problem2 {
                    material,
                    bcs: Vec::new(),
                    body_force: None,
                },
                fem::Problem {
                    material,
                    bcs: boundary_conditions(raw.bc)?,
                    body_force,
                },
            )
        };
        let adapt = adapt_params(raw.adapt)?;
        let solver = solver_options(raw.solver)?;
        Ok(Problem {
            path: PathBuf::new(),
            dimension,
            domain,
            size,
            grading,
            packing,
            elasticity,
            elasticity3,
            has_elasticity,
            adapt,
            solver,
            estimated_elements,
            seconds_size,
            max_elements,
        })
    }

    /// The 2D domain. Panics on a 3D problem: callers that take either match on `domain` or
    /// use [`Problem::domain3`].
    pub fn domain2(&self) -> &Domain2 {
        match &self.domain {
            Domain::D2(d) => d,
            Domain::D3(_) => panic!("domain2() on a 3D problem"),
        }
    }

    /// The 3D domain, or None for a 2D problem.
    pub fn domain3(&self) -> Option<&Domain3> {
        match &self.domain {
            Domain::D3(d) => Some(d),
            Domain::D2(_) => None,
        }
    }
}

pub use crate::size::count::DEFAULT_MAX_ELEMENTS;

/// Refuses a size field whose estimated element count is beyond the limit, before the
/// grading and the packing, which would cost time and memory in proportion to it.
pub(crate) fn check_max_elements(estimate: f64, max: Option<f64>) -> Result<()> {
    crate::size::count::check_limit(estimate, max, "size: h", "h")
}

/// The dimension, 2 or 3.
fn dimension_of(dimension: i64) -> Result<usize> {
    match dimension {
        2 | 3 => Ok(dimension as usize),
        d => Err(Error::input(format!("dimension = {d}: must be 2 or 3"))),
    }
}

/// The 2D domain of `[geometry]`: its loops given inline (`outer`, `holes`) or a `.poly` file.
fn domain_2d(g: RawGeometry, base: &Path) -> Result<Domain2> {
    if g.bbox.is_some() || g.extrude.is_some() {
        return Err(Error::input(
            "geometry.box and geometry.extrude are 3D forms; dimension is 2",
        ));
    }
    match (g.outer, g.file) {
        (Some(_), Some(_)) => Err(Error::input(
            "geometry: give either outer or file, not both",
        )),
        (None, None) => Err(Error::input("geometry: missing outer (or file)")),
        (Some(outer), None) => domain_from_inline_loops(outer, g.markers, g.holes, g.hole_markers),
        (None, Some(f)) => {
            if g.markers.is_some() || g.holes.is_some() || g.hole_markers.is_some() {
                return Err(Error::input(
                    "geometry: markers and holes come from the file with geometry.file",
                ));
            }
            let p = base.join(&f);
            let ext = p
                .extension()
                .and_then(|e| e.to_str())
                .unwrap_or("")
                .to_ascii_lowercase();
            if ext != "poly" {
                return Err(Error::input(format!(
                    "geometry.file = \"{f}\": 2D domains are read from .poly files"
                )));
            }
            domain_from_poly(&crate::io::read_poly(&p)?, &p.display().to_string())
        }
    }
}

/// The domain of `geometry.outer` and `geometry.holes`, with their markers (edge numbers 1, 2,
/// ... on the outer loop and 0 on the holes by default).
fn domain_from_inline_loops(
    outer: Vec<[f64; 2]>,
    markers: Option<Vec<i32>>,
    holes: Option<Vec<Vec<[f64; 2]>>>,
    hole_markers: Option<Vec<Vec<i32>>>,
) -> Result<Domain2> {
    let (loops, marks, names) = crate::geometry::marked_loops(
        "geometry",
        outer,
        markers,
        holes.unwrap_or_default(),
        hole_markers,
    )?;
    Domain2::from_named_loops(loops, marks, &names)
}

/// The size field of `[size]` (one of h, expr, background), not yet graded, and its grading
/// limit.
fn size_field(s: Option<RawSize>, base: &Path, dimension: usize) -> Result<(SizeField, f64)> {
    let s = s.unwrap_or(RawSize {
        h: None,
        expr: None,
        background: None,
        grading: None,
    });
    let grading = s.grading.unwrap_or(DEFAULT_GRADING);
    if !(grading > 0.0 && grading.is_finite()) {
        return Err(Error::input(format!(
            "size.grading = {grading}: must be positive"
        )));
    }
    let size = match (s.h, s.expr, s.background) {
        (Some(h), None, None) => SizeField::uniform(h)?,
        (None, Some(e), None) => {
            SizeField::expr(Expr::parse(&e).map_err(|err| Error::expression("size.expr", err))?)
        }
        (None, None, Some(b)) if dimension == 3 => read_background3(&base.join(&b), &b)?,
        (None, None, Some(b)) => read_background(&base.join(&b), &b)?,
        (None, None, None) => return Err(Error::input("size: give one of h, expr or background")),
        _ => {
            return Err(Error::input(
                "size: give only one of h, expr and background",
            ))
        }
    };
    Ok((size, grading))
}

/// The packing parameters: the defaults with the grading and what `[packing]` sets.
fn packing_params(p: Option<RawPacking>, grading: f64, dimension: usize) -> Result<PackingParams> {
    let mut packing = PackingParams {
        grading,
        ..PackingParams::for_dimension(dimension)
    };
    if let Some(p) = p {
        let pos = |v: Option<f64>, name: &str, d: f64| -> Result<f64> {
            match v {
                None => Ok(d),
                Some(x) if x > 0.0 && x.is_finite() => Ok(x),
                Some(x) => Err(Error::input(format!(
                    "packing.{name} = {x}: must be positive"
                ))),
            }
        };
        packing.damping_ratio = pos(p.damping_ratio, "damping_ratio", packing.damping_ratio)?;
        packing.time_step = pos(p.time_step, "time_step", packing.time_step)?;
        packing.tolerance = pos(p.tolerance, "tolerance", packing.tolerance)?;
        packing.population_controls = p.population_controls.unwrap_or(packing.population_controls);
        packing.iterations = p.iterations.unwrap_or(packing.iterations);
        packing.seed = p.seed.unwrap_or(packing.seed);
        packing.max_bubbles = p.max_bubbles.unwrap_or(packing.max_bubbles);
        packing.smoothing = p.smoothing.unwrap_or(packing.smoothing);
        packing.improve = p.improve.unwrap_or(packing.improve);
        packing.features = p.features.unwrap_or(packing.features);
        for (key, given, bounds) in [
            ("neighbors_2d", p.neighbors_2d, &mut packing.neighbors),
            ("neighbors_3d", p.neighbors_3d, &mut packing.neighbors_3d),
        ] {
            if let Some(n) = given {
                if n[0] > n[1] || n[1] == 0 {
                    return Err(Error::input(format!(
                        "packing.{key} = {n:?}: need lower <= upper"
                    )));
                }
                *bounds = n;
            }
        }
    }
    Ok(packing)
}

/// The material: the defaults with what `[material]` sets, checked.
fn material_of(m: Option<RawMaterial>) -> Result<Material> {
    let mut material = Material::default();
    if let Some(m) = m {
        material.young = m.young.unwrap_or(material.young);
        material.poisson = m.poisson.unwrap_or(material.poisson);
        material.thickness = m.thickness.unwrap_or(material.thickness);
        material.model = match m.model.as_deref() {
            None | Some("plane_stress") => PlaneModel::PlaneStress,
            Some("plane_strain") => PlaneModel::PlaneStrain,
            Some(o) => {
                return Err(Error::input(format!(
                    "material.model = \"{o}\": must be plane_stress or plane_strain"
                )))
            }
        };
        material.validate()?;
    }
    Ok(material)
}

/// The `[[bc]]` entries, in file order.
fn boundary_conditions<const D: usize>(raw: Vec<RawBc>) -> Result<Vec<BoundaryCondition<D>>> {
    let mut bcs = Vec::new();
    for (k, b) in raw.into_iter().enumerate() {
        let at = format!("bc[{k}] (marker {})", b.marker);
        bcs.push(BoundaryCondition {
            marker: b.marker,
            kind: bc_kind(&b, &at)?,
        });
    }
    Ok(bcs)
}

/// The kind of one `[[bc]]` entry and its value; `at` names the entry in errors.
fn bc_kind<const D: usize>(b: &RawBc, at: &str) -> Result<BcKind<D>> {
    Ok(match b.kind.as_str() {
        "fixed" | "roller" => {
            if b.value.is_some() {
                return Err(Error::input(format!(
                    "{at}: kind = \"{}\" takes no value",
                    b.kind
                )));
            }
            if b.kind == "fixed" {
                BcKind::Fixed
            } else {
                BcKind::Roller
            }
        }
        "traction" => BcKind::Traction(vector(b.value.as_ref(), at)?),
        "pressure" => BcKind::Pressure(match &b.value {
            Some(v) => field(v, &format!("{at}: value"))?,
            None => return Err(Error::input(format!("{at}: pressure needs a value"))),
        }),
        "displacement" => BcKind::Displacement(vector::<D>(b.value.as_ref(), at)?.map(Some)),
        o => {
            return Err(Error::input(format!(
                "{at}: kind = \"{o}\": must be fixed, roller, traction, pressure or displacement"
            )))
        }
    })
}

/// The adaptive target: the defaults with what `[adapt]` sets, checked.
fn adapt_params(a: Option<RawAdapt>) -> Result<AdaptParams> {
    let mut adapt = AdaptParams::default();
    if let Some(a) = a {
        adapt.target_error = a.target_error.unwrap_or(adapt.target_error);
        if !(adapt.target_error > 0.0 && adapt.target_error < 1.0) {
            return Err(Error::input(format!(
                "adapt.target_error = {}: must lie in (0, 1) (0.05 means 5 %)",
                adapt.target_error
            )));
        }
        adapt.max_steps = a.max_steps.unwrap_or(adapt.max_steps);
        adapt.order = a.order.unwrap_or(adapt.order);
        if adapt.order == 0 {
            return Err(Error::input("adapt.order = 0: must be at least 1"));
        }
    }
    Ok(adapt)
}

/// The linear solver: the defaults with what `[solver]` sets, checked.
fn solver_options(s: Option<RawSolver>) -> Result<SolverOptions> {
    let mut options = SolverOptions::default();
    let Some(s) = s else {
        return Ok(options);
    };
    if let Some(k) = s.kind {
        options.kind = SolverKind::from_name(&k).ok_or_else(|| {
            Error::input(format!(
                "solver.kind = \"{k}\": must be auto, cholesky or amg"
            ))
        })?;
    }
    options.tolerance = s.tolerance.unwrap_or(options.tolerance);
    options.max_iterations = s.max_iterations.unwrap_or(options.max_iterations);
    options.validate("solver.")?;
    Ok(options)
}

fn field<const D: usize>(v: &toml::Value, at: &str) -> Result<Field<D>> {
    match v {
        toml::Value::Float(x) => Ok(fem::constant(*x)),
        toml::Value::Integer(i) => Ok(fem::constant(*i as f64)),
        toml::Value::String(s) => {
            let e =
                Expr::parse(s).map_err(|err| Error::expression(format!("{at}: \"{s}\""), err))?;
            if D == 2 && e.uses('z') {
                return Err(Error::input(format!(
                    "{at}: \"{s}\" uses z in a 2D problem"
                )));
            }
            Ok(Arc::new(move |p: [f64; D]| {
                let mut x = [0.0; 3];
                x[..D].copy_from_slice(&p);
                e.eval(x)
            }))
        }
        o => Err(Error::input(format!(
            "{at}: {o} is neither a number nor an expression string"
        ))),
    }
}

fn vector<const D: usize>(v: Option<&toml::Value>, at: &str) -> Result<[Field<D>; D]> {
    let form = if D == 2 { "[vx, vy]" } else { "[vx, vy, vz]" };
    match v {
        Some(toml::Value::Array(a)) if a.len() == D => {
            let mut out = Vec::with_capacity(D);
            for (k, c) in a.iter().enumerate() {
                out.push(field::<D>(c, &format!("{at}: value[{k}]"))?);
            }
            out.try_into()
                .map_err(|_| Error::internal("a vector of the wrong length"))
        }
        Some(toml::Value::Array(a)) => Err(Error::input(format!(
            "{at}: value has {} components; {D}D needs {D}",
            a.len()
        ))),
        Some(o) => Err(Error::input(format!("{at}: value = {o}: expected {form}"))),
        None => Err(Error::input(format!("{at}: missing value = {form}"))),
    }
}

/// A 2D background size field from a mesh file with a nodal `size` array.
pub fn read_background(path: &Path, shown: &str) -> Result<SizeField> {
    let (bg, origin) = nodal_sizes::<2>(path, shown)?;
    Ok(SizeField::background2(bg, origin))
}

/// The background of a mesh file with a nodal `size` array, in D dimensions, and its name in
/// messages (`size.background = "..."`).
pub(super) fn nodal_sizes<const D: usize>(
    path: &Path,
    shown: &str,
) -> Result<(Background<D>, String)> {
    let (mesh, data) = crate::io::read_mesh::<D>(path)?;
    let origin = format!("size.background = \"{shown}\"");
    let sizes = data.point("size").ok_or_else(|| {
        Error::input(format!(
            "{origin}: the mesh has no nodal data named \"size\""
        ))
    })?;
    if sizes.components != 1 {
        return Err(Error::input(format!(
            "{origin}: \"size\" has {} components, expected 1",
            sizes.components
        )));
    }
    let bg = Background::new(mesh.nodes, mesh.elements, sizes.values.clone(), &origin)?;
    Ok((bg, origin))
}

/// A domain from a Triangle .poly file: its segments must form closed loops; the loop that
/// encloses the others is the outer boundary, and every other loop must hold a hole point.
pub fn domain_from_poly(poly: &crate::io::PolyFile, file: &str) -> Result<Domain2> {
    let nv = poly.vertices.len();
    let mut degree = vec![0usize; nv];
    for s in &poly.segments {
        degree[s[0]] += 1;
        degree[s[1]] += 1;
    }
    if let Some(v) = (0..nv).find(|&v| degree[v] != 0 && degree[v] != 2) {
        return Err(Error::input(format!(
            "{file}: vertex {v} ends {} segments; the segments must form closed loops",
            degree[v]
        )));
    }
    // segments may be given in either direction: orient each loop by walking undirected links
    let mut adj = vec![Vec::new(); nv];
    for (k, s) in poly.segments.iter().enumerate() {
        adj[s[0]].push((s[1], k));
        adj[s[1]].push((s[0], k));
    }
    let mut used = vec![false; poly.segments.len()];
    let mut loops: Vec<(Vec<[f64; 2]>, Vec<i32>, usize)> = Vec::new();
    for start in 0..nv {
        if degree[start] == 0 || adj[start].iter().all(|&(_, k)| used[k]) {
            continue;
        }
        let mut pts = Vec::new();
        let mut mk = Vec::new();
        let mut v = start;
        while let Some(&(w, k)) = adj[v].iter().find(|&&(_, k)| !used[k]) {
            used[k] = true;
            pts.push(poly.vertices[v]);
            mk.push(poly.segment_markers.get(k).copied().unwrap_or(0));
            v = w;
            if v == start {
                break;
            }
        }
        loops.push((pts, mk, start));
    }
    if loops.is_empty() {
        return Err(Error::input(format!("{file}: no segments")));
    }
    // the outer loop is the one with the largest area
    let outer = (0..loops.len())
        .max_by(|&a, &b| {
            crate::geometry::signed_area(&loops[a].0)
                .abs()
                .total_cmp(&crate::geometry::signed_area(&loops[b].0).abs())
        })
        .unwrap();
    let mut order = vec![outer];
    order.extend((0..loops.len()).filter(|&k| k != outer));
    let mut names = Vec::new();
    let mut pts = Vec::new();
    let mut marks = Vec::new();
    for (rank, &k) in order.iter().enumerate() {
        let (p, m, start) = &loops[k];
        if rank > 0
            && !poly
                .holes
                .iter()
                .any(|h| crate::geometry::point_in_loop(*h, p))
        {
            return Err(Error::input(format!(
                "{file}: the loop through vertex {start} lies inside the outer boundary but holds no hole point; internal boundaries are not supported"
            )));
        }
        names.push(format!("{file}: loop through vertex {start}"));
        pts.push(p.clone());
        marks.push(m.clone());
    }
    Domain2::from_named_loops(pts, marks, &names)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn err(text: &str) -> String {
        Problem::parse(text, Path::new("p.toml"))
            .unwrap_err()
            .to_string()
    }

    const SQ: &str = "dimension = 2\n[geometry]\nouter = [[0,0],[1,0],[1,1],[0,1]]\n";

    #[test]
    fn reads_the_contracts_example() {
        let p = Problem::parse(&format!("{SQ}[size]\nh = 0.1\n"), Path::new("p.toml")).unwrap();
        assert_eq!(p.domain2().segments.len(), 4);
        assert_eq!(p.domain2().segments[2].marker, 3);
        assert_eq!(p.size.as_uniform(), Some(0.1));
        assert_eq!(p.packing, PackingParams::for_dimension(2));
        assert_eq!(p.adapt, AdaptParams::default());
    }

    #[test]
    fn errors_name_key_and_line() {
        assert_eq!(
            err(&format!("{SQ}[size]\nh = 0.1\nhh = 2\n")),
            "p.toml:6: unknown field `hh`, expected one of `h`, `expr`, `background`, `grading`"
        );
        assert_eq!(
            err(&format!("{SQ}[size]\nh = -1\n")),
            "p.toml: size.h: -1 is not a positive finite length"
        );
        assert_eq!(
            err(&format!("{SQ}[size]\nh = 0.1\nexpr = \"x\"\n")),
            "p.toml: size: give only one of h, expr and background"
        );
        assert!(err(&format!("{SQ}[size]\nexpr = \"x +\"\n"))
            .starts_with("p.toml: size.expr: unexpected end of expression"));
        assert_eq!(
            err("dimension = 4\n[geometry]\nouter = [[0,0],[1,0],[1,1]]\n[size]\nh=1\n"),
            "p.toml: dimension = 4: must be 2 or 3"
        );
        assert!(err("dimension = 2\n").contains("missing field `geometry`"));
        assert_eq!(
            err(&format!("{SQ}[size]\nh = 0.1\n[[bc]]\nmarker = 1\nkind = \"glued\"\n")),
            "p.toml: bc[0] (marker 1): kind = \"glued\": must be fixed, roller, traction, pressure or displacement"
        );
        assert_eq!(
            err(&format!(
                "{SQ}[size]\nh = 0.1\n[material]\nmodel = \"3d\"\n"
            )),
            "p.toml: material.model = \"3d\": must be plane_stress or plane_strain"
        );
    }
}
