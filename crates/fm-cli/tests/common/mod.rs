//! Helpers of the fm-cli integration tests: running the `fm` binary built
//! for them, paths inside the repository, reading its outputs.
#![allow(dead_code, unused_imports)]

use std::ffi::OsStr;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Run `fm` with `args`.
pub fn fm<S: AsRef<OsStr>>(args: &[S]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_fm"))
        .args(args)
        .output()
        .expect("run fm")
}

/// Run `fm` with `args` in the folder `dir`.
pub fn fm_in<S: AsRef<OsStr>>(dir: &Path, args: &[S]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_fm"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("run fm")
}

/// Paths inside the repository and the shared data set, as arguments.
pub use fm_test_support::{repo_arg as repo, shared_arg as shared};

/// The JSON `fm` printed on stdout; fails with its stderr if it failed.
pub fn json(out: &Output) -> serde_json::Value {
    assert!(
        out.status.success(),
        "fm failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("stdout is JSON")
}

/// Write `text` to the file `name` of `dir`.
pub fn write_tmp(dir: &tempfile::TempDir, name: &str, text: &str) -> PathBuf {
    let p = dir.path().join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// What `fm` wrote on stderr.
pub fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// A path as an argument.
pub fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}
