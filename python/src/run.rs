//! What every binding shares: running the library without the GIL while Ctrl-C and Python
//! errors can still stop it, the library's errors as Python exceptions, numpy arrays both ways.

use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use std::panic::{catch_unwind, resume_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::RecvTimeoutError;
use std::sync::Mutex;

/// The payload of the unwind that stops the library when Python has an error to raise
/// (Ctrl-C, or an exception in a callback): the error itself waits in the [`Slot`].
struct Stop;

/// A Python error raised in a callback while the library ran, to be raised when it returns.
#[derive(Default)]
pub struct Slot(Mutex<Option<PyErr>>);

impl Slot {
    /// Keeps `e` (the first one) for the caller.
    pub fn put(&self, e: PyErr) {
        let mut s = self.0.lock().unwrap_or_else(|p| p.into_inner());
        s.get_or_insert(e);
    }

    fn take(&self) -> Option<PyErr> {
        self.0.lock().unwrap_or_else(|p| p.into_inner()).take()
    }
}

/// The library's error as Python sees it: bad input is a `ValueError` with the command line's
/// one-line message; the rest (a bug, a numerical breakdown) a `RuntimeError`.
pub fn py_err(e: bubblemesh::Error) -> PyErr {
    if e.is_input() {
        PyValueError::new_err(e.to_string())
    } else {
        PyRuntimeError::new_err(e.to_string())
    }
}

/// How often the caller's thread looks for Ctrl-C while the pool works.
const SIGNAL_POLL: std::time::Duration = std::time::Duration::from_millis(20);

/// Runs `work` without the GIL, on rayon's pool. It gets a progress callback that, between the
/// library's stages, calls `progress(stage)` when given and stops when Ctrl-C came; a Python
/// error there (a `KeyboardInterrupt`, or the callback's own) unwinds out of the library and
/// is raised here. Callbacks of `work` that meet a Python error put it in the [`Slot`] and
/// fail; it is then raised instead of the library's error.
///
/// The work runs on a pool thread, as the `bubblemesh` command's does: from the caller's thread,
/// outside the pool, each of the library's parallel loops would be a job sent into the pool
/// that wakes a sleeping worker (graded_1e4's relaxation 7 % slower so). Python looks for
/// signals on its main thread only, so the caller's thread does that meanwhile, every
/// [`SIGNAL_POLL`], and tells the work to stop at its next stage.
pub fn detached<T: Send>(
    py: Python<'_>,
    progress: Option<&Py<PyAny>>,
    work: impl FnOnce(&mut dyn FnMut(&str), &Slot) -> bubblemesh::Result<T> + Send,
) -> PyResult<T> {
    let slot = Slot::default();
    let stop = AtomicBool::new(false);
    if rayon::current_thread_index().is_some() {
        // called back from the library's own work (a callback meshing again): on this pool
        // thread, as waiting here for a job of the pool could wait for ever on one thread;
        // the outer call looks for Ctrl-C
        return finish(py.detach(|| inline(progress, &slot, None, work)), &slot);
    }
    let result = py.detach(|| {
        let (done, outcome) = std::sync::mpsc::channel();
        rayon::in_place_scope(|s| {
            let (slot, stop) = (&slot, &stop);
            s.spawn(move |_| {
                // the receiver waits below until this comes
                let _ = done.send(inline(progress, slot, Some(stop), work));
            });
            loop {
                match outcome.recv_timeout(SIGNAL_POLL) {
                    Ok(r) => return r,
                    Err(RecvTimeoutError::Timeout) => {
                        if let Err(e) = Python::attach(|py| py.check_signals()) {
                            slot.put(e);
                            stop.store(true, Ordering::Release);
                        }
                    }
                    Err(RecvTimeoutError::Disconnected) => {
                        return Err(Box::new("the pool dropped the work") as Box<_>);
                    }
                }
            }
        })
    });
    finish(result, &slot)
}

/// The work's outcome as Python sees it.
type Outcome<T> = std::thread::Result<bubblemesh::Result<T>>;

/// Runs `work` on this thread, its progress callback as in [`detached`], stopping at a stage
/// once `stop` is set.
fn inline<T>(
    progress: Option<&Py<PyAny>>,
    slot: &Slot,
    stop: Option<&AtomicBool>,
    work: impl FnOnce(&mut dyn FnMut(&str), &Slot) -> bubblemesh::Result<T>,
) -> Outcome<T> {
    let mut hear = |stage: &str| {
        let failed = stop.is_some_and(|s| s.load(Ordering::Acquire))
            || progress.is_some_and(|cb| {
                Python::attach(|py| cb.call1(py, (stage,)).map_err(|e| slot.put(e))).is_err()
            });
        if failed {
            resume_unwind(Box::new(Stop));
        }
    };
    catch_unwind(AssertUnwindSafe(|| work(&mut hear, slot)))
}

/// The value, or the Python error of the slot, of the library's error or of a stop.
fn finish<T>(result: Outcome<T>, slot: &Slot) -> PyResult<T> {
    match result {
        Ok(Ok(v)) => Ok(v),
        Ok(Err(e)) => Err(slot.take().unwrap_or_else(|| py_err(e))),
        Err(payload) if payload.is::<Stop>() => Err(slot
            .take()
            .unwrap_or_else(|| PyRuntimeError::new_err("interrupted"))),
        Err(payload) => resume_unwind(payload),
    }
}

/// `obj` (a sequence, a numpy array) as n points of dimension `D`, or a `ValueError` naming
/// `what`.
pub fn points<const D: usize>(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<[f64; D]>> {
    let np = obj.py().import("numpy")?;
    let arr = np
        .call_method1("ascontiguousarray", (obj, "float64"))
        .map_err(|e| PyValueError::new_err(format!("{what}: {e}")))?;
    let arr: PyReadonlyArray2<'_, f64> = arr.extract().map_err(|_| {
        PyValueError::new_err(format!("{what}: expected an array of shape (n, {D})"))
    })?;
    if arr.shape()[1] != D {
        return Err(PyValueError::new_err(format!(
            "{what}: expected an array of shape (n, {D}), got {:?}",
            arr.shape()
        )));
    }
    let flat = arr.as_slice()?;
    Ok(flat
        .chunks_exact(D)
        .map(|c| std::array::from_fn(|k| c[k]))
        .collect())
}

/// `obj` as rows of `k` indices (u32), or a `ValueError` naming `what`.
pub fn indices(obj: &Bound<'_, PyAny>, k: usize, what: &str) -> PyResult<Vec<u32>> {
    let np = obj.py().import("numpy")?;
    let arr = np
        .call_method1("asarray", (obj, "int64"))
        .map_err(|e| PyValueError::new_err(format!("{what}: {e}")))?;
    let shape: Vec<usize> = arr.getattr("shape")?.extract()?;
    let n = shape.first().copied().unwrap_or(0);
    if !(shape.len() == 2 && shape[1] == k || n == 0) {
        return Err(PyValueError::new_err(format!(
            "{what}: expected an array of shape (n, {k}), got {shape:?}"
        )));
    }
    let flat: Vec<i64> = arr.call_method0("ravel")?.extract()?;
    flat.iter()
        .map(|&v| {
            u32::try_from(v)
                .map_err(|_| PyValueError::new_err(format!("{what}: index {v} out of range")))
        })
        .collect()
}

/// A flat vector as a numpy array of `cols` columns (`cols` = 0: one-dimensional).
pub fn array<'py, T: numpy::Element>(
    py: Python<'py>,
    flat: Vec<T>,
    cols: usize,
) -> PyResult<Bound<'py, PyAny>> {
    let a = PyArray1::from_vec(py, flat);
    if cols == 0 {
        return Ok(a.into_any());
    }
    let rows = a.len() / cols;
    Ok(a.reshape([rows, cols])?.into_any())
}

/// A JSON document (the library's reports) as Python objects.
pub fn json<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyAny>> {
    py.import("json")?.call_method1("loads", (text,))
}
