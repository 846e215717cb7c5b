//! Running the built binary from the integration tests: one way to start it in a folder and
//! to read what it said, so that every command-line test sees the same process set-up.
#![allow(dead_code)]

use std::path::Path;
use std::process::{Command, Output};

/// `bubblemesh ARGS` started in `dir`, ready to run or to be given an environment.
pub fn bm_command(dir: &Path, args: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_bubblemesh"));
    c.current_dir(dir).args(args);
    c
}

/// `bubblemesh ARGS` run in `dir` to its end.
pub fn bm(dir: &Path, args: &[&str]) -> Output {
    bm_command(dir, args).output().unwrap()
}

/// What the run wrote on stderr.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).to_string()
}
