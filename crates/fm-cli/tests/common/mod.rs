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

/// Run `fm COMMAND SRC TGT OPTIONS...`, the form of every pair command
/// (`match`, `view`, `eval`, `render`, `transfer`).
pub fn fm_pair(command: &str, src: &str, tgt: &str, options: &[&str]) -> Output {
    fm(&[&[command, src, tgt], options].concat())
}
