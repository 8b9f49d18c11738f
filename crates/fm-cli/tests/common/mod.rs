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

/// Asserts that `fm` exited with `code` and that its stderr contains every
/// one of `needles` (file names, line numbers, offending values); `case`
/// names the case in the failure message.
pub fn assert_fails_naming(out: &Output, code: i32, case: &str, needles: &[&str]) {
    let err = stderr(out);
    assert_eq!(out.status.code(), Some(code), "{case}: {err}");
    for needle in needles {
        assert!(err.contains(needle), "{case}: '{needle}' not in {err}");
    }
}

/// The `fm ...` commands of the ```sh blocks of docs/cli.md, in order, as
/// the words after `fm` (continuation lines ending in `\` joined, split on
/// whitespace).
pub fn documented_commands() -> Vec<Vec<String>> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/cli.md");
    let text = std::fs::read_to_string(&path).expect("docs/cli.md exists");
    let mut commands = Vec::new();
    let (mut in_sh, mut pending) = (false, String::new());
    for line in text.lines() {
        let trimmed = line.trim();
        if trimmed.starts_with("```") {
            in_sh = trimmed == "```sh";
            continue;
        }
        if !in_sh {
            continue;
        }
        pending.push_str(trimmed.trim_end_matches('\\'));
        pending.push(' ');
        if trimmed.ends_with('\\') {
            continue;
        }
        let words: Vec<String> = pending.split_whitespace().map(String::from).collect();
        pending.clear();
        if words.first().map(String::as_str) == Some("fm") {
            commands.push(words[1..].to_vec());
        }
    }
    commands
}

/// The vertex ids of a map file, one a line (blank lines and `#` comments
/// skipped).
pub fn read_ids<P: AsRef<Path>>(path: P) -> Vec<usize> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .filter(|l| !l.trim().is_empty() && !l.starts_with('#'))
        .map(|l| l.trim().parse().unwrap())
        .collect()
}

/// `values` one a line, as a map or field file.
pub fn lines<T: std::fmt::Display>(values: &[T]) -> String {
    values.iter().map(|v| format!("{v}\n")).collect()
}

pub use fm_test_support::inverse_permutation;

/// Asserts that `fm COMMAND... --help` succeeds and mentions every one of
/// `needles`; `command` is empty for the top-level help.
pub fn assert_help_mentions(command: &[&str], needles: &[&str]) {
    let out = fm(&[command, &["--help"]].concat());
    assert!(out.status.success(), "{command:?} --help: {}", stderr(&out));
    let text = String::from_utf8_lossy(&out.stdout);
    for needle in needles {
        assert!(
            text.contains(needle),
            "{command:?} --help lacks {needle}:\n{text}"
        );
    }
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

/// Run `fm COMMAND SRC TGT OPTIONS...`, the form of every pair command
/// (`match`, `view`, `eval`, `render`, `transfer`).
pub fn fm_pair(command: &str, src: &str, tgt: &str, options: &[&str]) -> Output {
    fm(&[&[command, src, tgt], options].concat())
}
