//! `bubblemesh.mesh(...)`'s keywords as a problem file's table: the geometry, size and packing
//! keys under the file's own names, read by `Problem::parse`, so that defaults, checks and
//! messages are the command line's. A callable size is sampled by the library in batches.

use crate::run::{indices, points, py_err, Slot};
use bubblemesh::Problem;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyString};
use std::path::Path;

/// What names the call in messages, as a file name does for a problem file.
const ORIGIN: &str = "bubblemesh.mesh";

/// The keywords of one call, sorted into the problem's tables.
pub struct MeshCall {
    geometry: toml::Table,
    size: toml::Table,
    packing: toml::Table,
    dimension: i64,
    callable: Option<Py<PyAny>>,
    relax: bool,
    /// A temporary `.off` file for `surface=(points, facets)`, removed when the call ends.
    surface: Option<tempfile::TempDir>,
    /// The progress callback, `progress(stage)`.
    pub progress: Option<Py<PyAny>>,
}

/// A Python value (numbers, strings, sequences, dicts, numpy arrays) as a TOML value.
fn to_toml(v: &Bound<'_, PyAny>, key: &str) -> PyResult<toml::Value> {
    if v.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(v.extract()?));
    }
    if v.is_instance_of::<PyInt>() {
        return Ok(toml::Value::Integer(v.extract()?));
    }
    if v.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(v.extract()?));
    }
    if v.is_instance_of::<PyString>() {
        return Ok(toml::Value::String(v.extract()?));
    }
    if let Ok(d) = v.cast::<PyDict>() {
        let mut t = toml::Table::new();
        for (k, x) in d.iter() {
            let k: String = k.extract()?;
            let at = format!("{key}.{k}");
            t.insert(k, to_toml(&x, &at)?);
        }
        return Ok(toml::Value::Table(t));
    }
    // numpy arrays and scalars become lists and Python numbers
    if v.hasattr("tolist")? {
        return to_toml(&v.call_method0("tolist")?, key);
    }
    if let Ok(fs) = v.call_method0("__fspath__") {
        return to_toml(&fs, key);
    }
    if let Ok(it) = v.try_iter() {
        let items: PyResult<Vec<_>> = it.map(|x| to_toml(&x?, key)).collect();
        return Ok(toml::Value::Array(items?));
    }
    Err(PyValueError::new_err(format!(
        "{ORIGIN}: {key} = {}: not a number, string, sequence or dict",
        v.repr()?
    )))
}

/// A path-like or string keyword as a string.
fn path_of(v: &Bound<'_, PyAny>) -> PyResult<String> {
    let os = v.py().import("os")?;
    os.call_method1("fspath", (v,))?.extract()
}

impl MeshCall {
    pub fn new(
        outer: Option<Bound<'_, PyAny>>,
        kwargs: Option<Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let mut call = MeshCall {
            geometry: toml::Table::new(),
            size: toml::Table::new(),
            packing: toml::Table::new(),
            dimension: 2,
            callable: None,
            relax: true,
            surface: None,
            progress: None,
        };
        let mut dimension = None;
        if let Some(o) = outer {
            call.geometry.insert("outer".into(), to_toml(&o, "outer")?);
        }
        for (k, v) in kwargs.iter().flat_map(|d| d.iter()) {
            let k: String = k.extract()?;
            if v.is_none() {
                continue;
            }
            match k.as_str() {
                "holes" | "markers" | "hole_markers" => {
                    call.geometry.insert(k.clone(), to_toml(&v, &k)?);
                }
                "file" => {
                    call.geometry.insert(k, toml::Value::String(path_of(&v)?));
                }
                "box" => {
                    let b = match v.cast::<PyDict>() {
                        Ok(_) => to_toml(&v, "box")?,
                        Err(_) => {
                            let (lo, hi): (Bound<'_, PyAny>, Bound<'_, PyAny>) =
                                v.extract().map_err(|_| {
                                    PyValueError::new_err(format!(
                                        "{ORIGIN}: box: expected (min, max)"
                                    ))
                                })?;
                            let mut t = toml::Table::new();
                            t.insert("min".into(), to_toml(&lo, "box.min")?);
                            t.insert("max".into(), to_toml(&hi, "box.max")?);
                            toml::Value::Table(t)
                        }
                    };
                    call.geometry.insert("box".into(), b);
                    call.dimension = 3;
                }
                "extrude" => {
                    call.geometry.insert(k.clone(), to_toml(&v, &k)?);
                    call.dimension = 3;
                }
                "surface" => {
                    let file = if v.is_instance_of::<PyString>() || v.hasattr("__fspath__")? {
                        path_of(&v)?
                    } else {
                        call.surface_file(&v)?
                    };
                    call.geometry
                        .insert("file".into(), toml::Value::String(file));
                    call.dimension = 3;
                }
                "h" => {
                    call.set_h(to_toml(&v, &k)?)?;
                }
                "size" => {
                    if v.is_instance_of::<PyString>() {
                        call.size.insert("expr".into(), to_toml(&v, "size")?);
                    } else if v.is_callable() {
                        call.callable = Some(v.unbind());
                    } else {
                        call.set_h(to_toml(&v, "size")?)?;
                    }
                }
                "background" => {
                    call.size.insert(k, toml::Value::String(path_of(&v)?));
                }
                "grading" => {
                    call.size.insert(k.clone(), to_toml(&v, &k)?);
                }
                "dimension" => dimension = Some(v.extract()?),
                "relax" => call.relax = v.extract()?,
                "progress" => call.progress = Some(v.unbind()),
                _ => {
                    call.packing.insert(k.clone(), to_toml(&v, &k)?);
                }
            }
        }
        call.dimension = dimension.unwrap_or(call.dimension);
        if call.callable.is_some() {
            if let Some(k) = ["h", "expr", "background"]
                .iter()
                .find(|k| call.size.contains_key(**k))
            {
                return Err(PyValueError::new_err(format!(
                    "{ORIGIN}: size: give one of h, expr (size=\"...\"), background or a callable size, not {k} and a callable"
                )));
            }
            // a stand-in, replaced by the sampled callable once the domain is known
            call.size.insert("h".into(), toml::Value::Float(f64::MAX));
        }
        Ok(call)
    }

    /// `h=` or a number `size=`: one of them.
    fn set_h(&mut self, h: toml::Value) -> PyResult<()> {
        if self.size.insert("h".into(), h).is_some() {
            return Err(PyValueError::new_err(format!(
                "{ORIGIN}: size: give h or a number size, not both"
            )));
        }
        Ok(())
    }

    /// `surface=(points, facets)` as an OFF file (facet k takes marker k + 1, as an OFF
    /// file's faces do), read as `geometry.file` is.
    fn surface_file(&mut self, v: &Bound<'_, PyAny>) -> PyResult<String> {
        let (p, f): (Bound<'_, PyAny>, Bound<'_, PyAny>) = v.extract().map_err(|_| {
            PyValueError::new_err(format!(
                "{ORIGIN}: surface: expected a path or (points, facets)"
            ))
        })?;
        let pts = points::<3>(&p, "surface points")?;
        let mut facets: Vec<Vec<u32>> = Vec::new();
        let np_facets = p
            .py()
            .import("numpy")?
            .call_method1("ndim", (&f,))?
            .extract::<usize>()?
            == 2;
        if np_facets {
            let k: Vec<usize> = p
                .py()
                .import("numpy")?
                .call_method1("shape", (&f,))?
                .extract()?;
            let flat = indices(&f, k[1], "surface facets")?;
            facets.extend(flat.chunks(k[1]).map(<[u32]>::to_vec));
        } else {
            for face in f.try_iter()? {
                facets.push(face?.extract()?);
            }
        }
        let mut text = format!("OFF\n{} {} 0\n", pts.len(), facets.len());
        for q in &pts {
            text.push_str(&format!("{:?} {:?} {:?}\n", q[0], q[1], q[2]));
        }
        for face in &facets {
            let ids: Vec<String> = face.iter().map(|v| v.to_string()).collect();
            text.push_str(&format!("{} {}\n", face.len(), ids.join(" ")));
        }
        let dir = tempfile::tempdir().map_err(|e| PyValueError::new_err(e.to_string()))?;
        let path = dir.path().join("surface.off");
        std::fs::write(&path, text).map_err(|e| PyValueError::new_err(e.to_string()))?;
        self.surface = Some(dir);
        Ok(path.display().to_string())
    }

    /// The problem the keywords describe, as `Problem::parse` reads it.
    pub fn problem(&self, py: Python<'_>) -> PyResult<Problem> {
        let mut doc = toml::Table::new();
        doc.insert("dimension".into(), toml::Value::Integer(self.dimension));
        doc.insert("geometry".into(), toml::Value::Table(self.geometry.clone()));
        if !self.size.is_empty() {
            doc.insert("size".into(), toml::Value::Table(self.size.clone()));
        }
        if !self.packing.is_empty() {
            doc.insert("packing".into(), toml::Value::Table(self.packing.clone()));
        }
        let text = toml::to_string(&doc).map_err(|e| PyValueError::new_err(e.to_string()))?;
        let mut problem = py
            .detach(|| Problem::parse(&text, Path::new(ORIGIN)))
            .map_err(|e| match e.is_input() {
                true => PyValueError::new_err(without_line(&e.to_string())),
                false => py_err(e),
            })?;
        problem.packing.relax = self.relax;
        if let Some(f) = &self.callable {
            problem = crate::run::detached(py, None, |_, slot| sampled(problem, f, slot))?;
        }
        Ok(problem)
    }
}

/// A message of the problem reader without the line number of the table the keywords made,
/// which means nothing to the caller: `bubblemesh.mesh:7: size.h: ...` is `bubblemesh.mesh:
/// size.h: ...`.
fn without_line(msg: &str) -> String {
    let rest = msg.strip_prefix(ORIGIN).and_then(|r| r.strip_prefix(':'));
    match rest.map(|r| r.trim_start_matches(|c: char| c.is_ascii_digit())) {
        Some(r) if r.starts_with(": ") && r.len() < rest.map_or(0, str::len) => {
            format!("{ORIGIN}{r}")
        }
        _ => msg.to_string(),
    }
}

/// The problem with its size the callable `f`, called as f(x, y) or f(x, y, z) on batches of
/// points (numpy arrays), returning an array of h (or one number for all).
fn sampled(problem: Problem, f: &Py<PyAny>, slot: &Slot) -> bubblemesh::Result<Problem> {
    let origin = format!("{ORIGIN}: size (the callable)");
    let call = |coords: Vec<Vec<f64>>, n: usize| -> bubblemesh::Result<Vec<f64>> {
        Python::attach(|py| {
            let np = py.import("numpy")?;
            let args: Vec<Bound<'_, PyAny>> = coords
                .into_iter()
                .map(|c| crate::run::array(py, c, 0))
                .collect::<PyResult<_>>()?;
            let h = f.call1(py, pyo3::types::PyTuple::new(py, args)?)?;
            let h = np.call_method1(
                "broadcast_to",
                (np.call_method1("asarray", (h, "float64"))?, (n,)),
            )?;
            h.call_method0("tolist")?.extract::<Vec<f64>>()
        })
        .map_err(|e| {
            let msg = format!("{origin}: {e}");
            slot.put(e);
            bubblemesh::Error::input(msg)
        })
    };
    let mut f2 = |p: &[[f64; 2]]| {
        call(
            (0..2).map(|k| p.iter().map(|q| q[k]).collect()).collect(),
            p.len(),
        )
    };
    let mut f3 = |p: &[[f64; 3]]| {
        call(
            (0..3).map(|k| p.iter().map(|q| q[k]).collect()).collect(),
            p.len(),
        )
    };
    problem.with_sampled_size(&mut f2, &mut f3, &origin)
}
