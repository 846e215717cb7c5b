//! Atomic writes: every file goes to a temporary name in its folder and is renamed into place
//! when complete; the temporary names in flight are kept, so that an interrupted run (Ctrl-C,
//! SIGTERM) removes them before it exits ([`exit_interrupted`]) and leaves no partial file.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Mutex, MutexGuard};

use crate::error::{Error, Result};

static TEMP_COUNTER: AtomicUsize = AtomicUsize::new(0);

/// The temporary files being written now. A write renames its file and takes it off the list
/// under the lock, so the interrupt handler, which removes what is listed under the same lock,
/// sees each file either complete under its name or unfinished under its temporary one.
static IN_FLIGHT: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn in_flight() -> MutexGuard<'static, Vec<PathBuf>> {
    IN_FLIGHT.lock().unwrap_or_else(|e| e.into_inner())
}

/// Writes `path` through `fill` atomically: the bytes go to a temporary file in the same
/// directory, renamed over `path` only when `fill` and the flush succeed; on any error (a full
/// disk, a folder that cannot be written) the temporary file is removed and `path` is untouched.
pub fn write_atomic(
    path: &Path,
    fill: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let name = path
        .file_name()
        .ok_or_else(|| Error::input(format!("{}: not a file name", path.display())))?;
    let tmp = dir.join(format!(
        ".{}.tmp{}-{}",
        name.to_string_lossy(),
        std::process::id(),
        TEMP_COUNTER.fetch_add(1, Ordering::Relaxed)
    ));
    // listed and created under the lock, so an interrupt finds it whenever it comes
    let mut list = in_flight();
    list.push(tmp.clone());
    let file = File::create(&tmp);
    drop(list);
    let written = file.and_then(|file| {
        let mut w = BufWriter::with_capacity(1 << 16, file);
        fill(&mut w)?;
        w.flush()
    });
    let mut list = in_flight();
    let result = written.and_then(|()| std::fs::rename(&tmp, path));
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    list.retain(|t| t != &tmp);
    drop(list);
    result.map_err(|e| Error::io(path, e))
}

/// Ends the program after an interrupt (Ctrl-C, SIGTERM): removes the temporary files of the
/// writes in flight, says so in one line on stderr, and exits with `code` (128 + the signal).
/// The binary calls it from the one thread that waits for the signals; holding the list's
/// lock until the exit keeps any write from renaming its file into place meanwhile.
pub fn exit_interrupted(signal: &str, code: i32) -> ! {
    let list = in_flight();
    for tmp in list.iter() {
        let _ = std::fs::remove_file(tmp);
    }
    let _ = writeln!(
        std::io::stderr(),
        "bubblemesh: interrupted ({signal}); no partial file left"
    );
    std::process::exit(code)
}
