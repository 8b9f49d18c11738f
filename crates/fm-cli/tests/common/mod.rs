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

/// The keys of `summary.json` that are null when absent (an option not
/// set, no metrics without ground truth, no guidance without landmarks, no
/// reduced problems below the large-mesh threshold). serde_json writes a
/// non-finite f64 as null too, so a null anywhere else is a NaN or an
/// infinity.
const OPTIONAL_KEYS: [&str; 5] = [
    "metrics",
    ".gamma",
    ".descriptor_k",
    ".guidance",
    ".reduced",
];

/// The paths (`a.b[].c`) of every null in `value`.
fn null_paths(value: &serde_json::Value, path: &str, out: &mut Vec<String>) {
    match value {
        serde_json::Value::Null => out.push(path.to_string()),
        serde_json::Value::Array(items) => {
            for item in items {
                null_paths(item, &format!("{path}[]"), out);
            }
        }
        serde_json::Value::Object(map) => {
            for (key, item) in map {
                null_paths(item, &format!("{path}.{key}"), out);
            }
        }
        _ => {}
    }
}

/// The outputs of a finished `fm match` in `out_dir`, checked: both maps
/// with one line per vertex of each file as given (`n_src`, `n_tgt`) and
/// ids in range, finite functional maps, no null in `summary.json` but its
/// optional keys (a null elsewhere is a NaN or an infinity). Returns
/// `(src_to_tgt, tgt_to_src)` and the summary; `what` names the run in
/// failures.
pub fn checked_match_outputs(
    out_dir: &Path,
    n_src: usize,
    n_tgt: usize,
    what: &str,
) -> (Vec<usize>, Vec<usize>, serde_json::Value) {
    let lines = |file: &str| -> Vec<usize> {
        std::fs::read_to_string(out_dir.join(file))
            .unwrap()
            .lines()
            .map(|l| l.parse().unwrap())
            .collect()
    };
    let (map_12, map_21) = (lines("src_to_tgt.txt"), lines("tgt_to_src.txt"));
    assert_eq!(map_12.len(), n_src, "{what}");
    assert_eq!(map_21.len(), n_tgt, "{what}");
    assert!(map_12.iter().all(|&j| j < n_tgt), "{what}");
    assert!(map_21.iter().all(|&i| i < n_src), "{what}");
    for fmap in ["fmap_12.txt", "fmap_21.txt"] {
        let text = std::fs::read_to_string(out_dir.join(fmap)).unwrap();
        for value in text
            .lines()
            .filter(|l| !l.starts_with('#'))
            .flat_map(str::split_whitespace)
        {
            assert!(
                value.parse::<f64>().unwrap().is_finite(),
                "{what} {fmap}: {value}"
            );
        }
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out_dir.join("summary.json")).unwrap())
            .unwrap();
    let mut nulls = Vec::new();
    null_paths(&summary, "", &mut nulls);
    assert!(
        nulls
            .iter()
            .all(|p| OPTIONAL_KEYS.iter().any(|k| p.ends_with(k))),
        "{what}: summary.json has null (a non-finite number?) at {nulls:?}"
    );
    (map_12, map_21, summary)
}
