//! A `fm match` stopped by SIGTERM or SIGINT at any moment leaves its
//! output folder without result files or with complete ones, and no
//! temporary file: the real binary is killed at many moments of a run,
//! most of them near its end, where the files are written.
//!
//! Two ways to pick the moments: fractions of a first run's duration (spread
//! over the run, dense near its end), and "the moment the m-th file appears
//! in the output folder" (inside the writing phase, whatever the load).
//!
//! CI runs the bundled pair (2636 vertices). The goal's case, an 80K-vertex
//! pair (FAUST_r subdivided twice at edge midpoints), killed at each file
//! being written, is `#[ignore]`d:
//! `cargo test --release -p fm-cli --test kill_cli -- --ignored`.
#![cfg(unix)]

use fm_test_support::repo_path as repo;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::Instant;

fn spawn_match(src: &Path, tgt: &Path, landmarks: &Path, out: &Path, extra: &[&str]) -> Child {
    Command::new(env!("CARGO_BIN_EXE_fm"))
        .arg("-q")
        .arg("match")
        .args([src, tgt])
        .arg("--landmarks")
        .arg(landmarks)
        .arg("-o")
        .arg(out)
        .args(extra)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("run fm")
}

/// Send `signal` ("-TERM" or "-INT") to `child` with the kill system call
/// itself: spawning `kill(1)` takes milliseconds under load, longer than
/// writing a file, so the signal would land after the moment aimed at.
fn send(child: &Child, signal: &str) {
    extern "C" {
        fn kill(pid: i32, sig: i32) -> i32;
    }
    // The same numbers on Linux and the BSDs.
    let number = match signal {
        "-TERM" => 15,
        "-INT" => 2,
        other => panic!("no signal {other}"),
    };
    let pid = i32::try_from(child.id()).expect("a pid fits in i32");
    // SAFETY: kill(2) takes two integers and touches no memory of ours. It
    // fails (ESRCH) only when the child has already exited, which the
    // callers accept.
    unsafe { kill(pid, number) };
}

/// Wait for a signalled `child`, check its folder `out` (see
/// [`check_folder`]) and its exit: killed by the signal (its default
/// action, re-raised after the clean-up), or it had finished and wrote all
/// 5 result files. Returns the result files left and the exit status.
fn wait_and_check(
    mut child: Child,
    out: &Path,
    n: (usize, usize),
    moment: &str,
) -> (usize, std::process::ExitStatus) {
    use std::os::unix::process::ExitStatusExt;
    let status = child.wait().unwrap();
    let files = check_folder(out, n.0, n.1);
    assert!(
        status.success() || status.signal().is_some(),
        "{moment}: {status:?}"
    );
    if status.success() {
        assert_eq!(files, 5, "{moment}: a run that finished wrote everything");
    }
    (files, status)
}

fn line_count(path: &Path) -> usize {
    std::fs::read_to_string(path).unwrap().lines().count()
}

/// The folder holds no temporary file and every result file in it is
/// complete. Returns how many result files there were.
fn check_folder(out: &Path, n_src: usize, n_tgt: usize) -> usize {
    let Ok(entries) = std::fs::read_dir(out) else {
        return 0;
    };
    let mut results = 0;
    for entry in entries {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        assert!(!name.ends_with(".tmp"), "temporary file left: {name}");
        results += 1;
        match name.as_str() {
            "src_to_tgt.txt" => assert_eq!(line_count(&path), n_src, "{name} is partial"),
            "tgt_to_src.txt" => assert_eq!(line_count(&path), n_tgt, "{name} is partial"),
            "summary.json" => {
                let text = std::fs::read_to_string(&path).unwrap();
                let v: serde_json::Value = serde_json::from_str(&text).expect("complete JSON");
                assert_eq!(v["command"], "match");
            }
            "fmap_12.txt" | "fmap_21.txt" => {
                let text = std::fs::read_to_string(&path).unwrap();
                let rows: Vec<&str> = text.lines().filter(|l| !l.starts_with('#')).collect();
                let k = rows[0].split_whitespace().count();
                assert_eq!(rows.len(), k, "{name} is partial");
                assert!(rows.iter().all(|r| r.split_whitespace().count() == k));
            }
            other => panic!("unexpected file {other}"),
        }
    }
    results
}

/// Run once to learn the duration T, then kill runs at `fractions` of T
/// with each signal, and check the folder after each.
fn kill_at_many_moments(
    src: &Path,
    tgt: &Path,
    landmarks: &Path,
    extra: &[&str],
    n: (usize, usize),
) {
    let base = tempfile::tempdir().unwrap();
    let out = base.path().join("full");
    let t = Instant::now();
    let status = spawn_match(src, tgt, landmarks, &out, extra)
        .wait()
        .unwrap();
    let total = t.elapsed();
    assert!(status.success(), "a full run succeeds");
    assert_eq!(check_folder(&out, n.0, n.1), 5);
    // Spread over the run, and densely over its last 10%, where the files
    // are written.
    let mut fractions: Vec<f64> = (1..10).map(|i| i as f64 / 10.0).collect();
    fractions.extend((0..16).map(|i| 0.9 + 0.12 * i as f64 / 16.0));
    let mut outcomes: HashMap<usize, usize> = HashMap::new();
    for (i, f) in fractions.iter().enumerate() {
        let signal = if i % 2 == 0 { "-TERM" } else { "-INT" };
        let out = base.path().join(format!("run{i}"));
        let child = spawn_match(src, tgt, landmarks, &out, extra);
        std::thread::sleep(total.mul_f64(*f));
        send(&child, signal);
        let (files, _) = wait_and_check(child, &out, n, &format!("kill at {f:.2} T"));
        *outcomes.entry(files).or_default() += 1;
    }
    eprintln!("result files left after each kill (count -> runs): {outcomes:?}, T = {total:?}");
    assert!(
        outcomes.contains_key(&0),
        "some kill came before the writing"
    );
}

/// Kill runs while `fm` writes its files: watch the output folder and send
/// the signal the moment its `m`-th entry (the temporary file of the m-th
/// output) appears, for each m of `moments` (1..=5), so every kill lands
/// inside the writing phase whatever the run's duration. Returns the
/// result files left after each kill.
fn kill_during_writes(
    src: &Path,
    tgt: &Path,
    landmarks: &Path,
    extra: &[&str],
    n: (usize, usize),
    moments: &[usize],
) -> Vec<usize> {
    let base = tempfile::tempdir().unwrap();
    let mut left = Vec::new();
    for &m in moments {
        let signal = if m % 2 == 1 { "-TERM" } else { "-INT" };
        let out = base.path().join(format!("write{m}"));
        let started = Instant::now();
        let mut child = spawn_match(src, tgt, landmarks, &out, extra);
        let seen = loop {
            let entries = std::fs::read_dir(&out).map_or(0, |d| d.count());
            if entries >= m {
                send(&child, signal);
                break true;
            }
            if child.try_wait().unwrap().is_some() {
                break false;
            }
            std::thread::sleep(std::time::Duration::from_micros(500));
        };
        let (files, status) = wait_and_check(child, &out, n, &format!("kill at entry {m}"));
        eprintln!(
            "signal {signal} at folder entry {m} (sent: {seen}, after {:?}): {files} result files, {status:?}",
            started.elapsed()
        );
        left.push(files);
    }
    left
}

#[test]
fn a_killed_match_leaves_no_partial_file() {
    let pair = repo("fixtures/pair");
    kill_at_many_moments(
        &pair.join("creature_a.off"),
        &pair.join("creature_b.off"),
        &pair.join("landmarks.txt"),
        &["-k", "60", "--config", &write_fast_config()],
        (2636, 2636),
    );
}

#[test]
fn a_match_killed_while_writing_leaves_no_partial_file() {
    let pair = repo("fixtures/pair");
    kill_during_writes(
        &pair.join("creature_a.off"),
        &pair.join("creature_b.off"),
        &pair.join("landmarks.txt"),
        &["-k", "60", "--config", &write_fast_config()],
        (2636, 2636),
        &[1, 2, 3, 4, 5],
    );
}

/// A short ZoomOut schedule (k = 10..40) for the CI variant.
fn write_fast_config() -> String {
    let path = std::env::temp_dir().join(format!("fm_kill_cli_{}.toml", std::process::id()));
    std::fs::write(
        &path,
        "preset = 'zoomout'\nk_init = 10\nstep = 5\nnit = 6\n",
    )
    .unwrap();
    path.to_string_lossy().into_owned()
}

/// A FAUST_r shape subdivided twice (~80K vertices), as an OFF file.
fn write_80k(name: &str, dir: &Path) -> (PathBuf, usize) {
    let source = repo(&format!("../shared/data/faust_r/{name}.off"));
    let mesh = fm_mesh::io::read_mesh(&source).unwrap();
    let fine = fm_mesh::subdivide::midpoint_subdivide(&mesh, 2).unwrap();
    let path = dir.join(format!("{name}_80k.off"));
    fm_mesh::io::write_mesh(&path, &fine, None).unwrap();
    (path, fine.n_vertices())
}

#[test]
#[ignore = "heavy: an 80K-vertex pair, 3 runs of fm match killed while writing (run in release)"]
fn a_killed_match_on_an_80k_pair_leaves_no_partial_file() {
    let dir = tempfile::tempdir().unwrap();
    let (src, n_src) = write_80k("tr_reg_000", dir.path());
    let (tgt, n_tgt) = write_80k("tr_reg_010", dir.path());
    assert!(n_src > 75_000 && n_tgt > 75_000);
    // Any valid landmarks do: this test is about the files, not the map.
    let marks = dir.path().join("landmarks.txt");
    std::fs::write(
        &marks,
        "412 412\n3011 3011\n1500 1500\n4000 4000\n2500 2500\n",
    )
    .unwrap();
    // Every run costs the whole match (minutes at this size): the kills go
    // where the files are written, into each of the two 80K-line maps and
    // the summary.
    let left = kill_during_writes(
        &src,
        &tgt,
        &marks,
        &["-k", "40", "--config", &write_fast_config()],
        (n_src, n_tgt),
        &[1, 2, 5],
    );
    assert!(
        left.iter().any(|&f| f < 5),
        "every kill came after the run: {left:?}"
    );
}
