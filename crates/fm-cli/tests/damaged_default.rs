//! The default preset on every kind of damage, through the real binary as
//! a user runs it: `fm match A B --landmarks L` and plain `fm match A B`.
//!
//! Per kind of `Damage::catalogue()` (the target damaged and written to a
//! file, the landmarks moved to its ids) and per command: exit 0, a map
//! line for every vertex of each file, ids in range, finite functional
//! maps and summary; with landmarks, the accuracy through the clean mesh's
//! ground truth within 2x of the clean target's, or +3, and the peak RSS at
//! most twice the clean run's. Without landmarks the accuracy is printed,
//! not bounded (a landmark-free start may flip the body).
//!
//! - CI: the bundled creature pair (2.6K vertices, its 5 landmarks and
//!   ground truth), the default preset with `-k 40` and a short schedule.
//! - Heavy, ignored: FAUST_r tr_reg_000 -> tr_reg_010 (two people, 5
//!   ground-truth landmarks by farthest points), nothing but the files on
//!   the command line (K = 200, the default schedule), 26 runs:
//!
//! ```sh
//! RAYON_NUM_THREADS=1 cargo test --release -p fm-cli --test damaged_default -- --ignored --nocapture
//! ```
//!
//! Both print the table of `docs/robustness.md` (with the user CPU seconds
//! and peak RSS of each `fm match`, from `/usr/bin/time -v` when it
//! exists). `FM_DAMAGE_KINDS=holes,noise` runs those kinds only (the clean
//! pair always runs: it sets the bounds); `FM_MATCH_ARGS="--preset
//! dirichlet"` adds those options to every `fm match` (the same table for
//! another preset); `FM_DAMAGE_OUT=DIR` keeps the damaged files, the
//! landmark files and every output folder in DIR; `FM_DAMAGE_SEED=N` draws
//! the damage from seed N (2024 by default).

mod common;

use fm_eval::landmarks::farthest_point_landmarks;
use fm_eval::IdBase;
use fm_eval::{evaluate, GroundTruth, MetricOptions};
use fm_match::MatchOptions;
use fm_mesh::damage::{damage, Damage, Damaged};
use fm_mesh::TriMesh;
use fm_spectral::Shape;
use fm_test_support::{repo_path, shared_mesh, shared_path};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// What `/usr/bin/time -v` measured of one run.
#[derive(Clone, Copy, Default)]
struct Usage {
    user_seconds: f64,
    peak_rss_mb: f64,
}

/// Run the release `fm` with `args`, under `/usr/bin/time -v` when it
/// exists (then with its measurements).
fn fm_measured(args: &[&std::ffi::OsStr]) -> (Output, Option<Usage>) {
    let time = Path::new("/usr/bin/time");
    let out = if time.exists() {
        Command::new(time)
            .arg("-v")
            .arg(env!("CARGO_BIN_EXE_fm"))
            .args(args)
            .output()
    } else {
        Command::new(env!("CARGO_BIN_EXE_fm")).args(args).output()
    }
    .expect("run fm");
    if !time.exists() {
        return (out, None);
    }
    let stderr = String::from_utf8_lossy(&out.stderr);
    let field = |name: &str| -> Option<f64> {
        stderr
            .lines()
            .find_map(|l| l.trim().strip_prefix(name))
            .and_then(|v| v.trim().parse().ok())
    };
    let usage = match (
        field("User time (seconds):"),
        field("Maximum resident set size (kbytes):"),
    ) {
        (Some(user_seconds), Some(kb)) => Some(Usage {
            user_seconds,
            peak_rss_mb: kb / 1024.0,
        }),
        _ => None,
    };
    (out, usage)
}

/// The clean pair: the source file, the clean target, the ground truth
/// (clean ids, every 10th pair), the landmarks, and the shapes the maps
/// are scored on.
struct Pair {
    src_path: PathBuf,
    n_src: usize,
    tgt: TriMesh,
    gt: GroundTruth,
    landmarks: Vec<(usize, usize)>,
    eval: [Shape; 2],
}

fn faust_pair() -> Pair {
    let (a, b) = ("tr_reg_000", "tr_reg_010");
    let src_path = shared_path(&format!("data/faust_r/{a}.off"));
    let src = shared_mesh(&format!("data/faust_r/{a}.off"));
    let tgt = shared_mesh(&format!("data/faust_r/{b}.off"));
    let full = GroundTruth::read_vts(
        &shared_path(&format!("data/faust_r/corres/{a}.vts")),
        &shared_path(&format!("data/faust_r/corres/{b}.vts")),
        src.n_vertices(),
        tgt.n_vertices(),
    )
    .unwrap();
    let picks = farthest_point_landmarks(&src, full.as_pairs(), 5).unwrap();
    let landmarks = picks.iter().map(|&i| full.as_pairs()[i]).collect();
    // Every 10th ground-truth point: a tenth of the geodesic sources, the
    // mean error within a few percent of the full one.
    let sample = full.as_pairs().iter().copied().step_by(10).collect();
    let gt = GroundTruth::from_pairs(sample, src.n_vertices(), tgt.n_vertices()).unwrap();
    let options = MatchOptions::default().shape_options();
    let eval = [
        Shape::new(src.clone(), &options).unwrap(),
        Shape::new(tgt.clone(), &options).unwrap(),
    ];
    Pair {
        src_path,
        n_src: src.n_vertices(),
        tgt,
        gt,
        landmarks,
        eval,
    }
}

/// The bundled creature pair with its 5 landmarks and full ground truth.
fn creature_pair() -> Pair {
    let src_path = repo_path("fixtures/pair/creature_a.off");
    let src = fm_test_support::read_mesh(&src_path);
    let tgt = fm_test_support::fixture_mesh("pair/creature_b.off");
    let (n_src, n_tgt) = (src.n_vertices(), tgt.n_vertices());
    let gt = GroundTruth::read_map(
        &repo_path("fixtures/pair/gt_a_to_b.txt"),
        IdBase::Zero,
        n_src,
        n_tgt,
    )
    .unwrap();
    let landmarks = fm_mesh::io::ids::read_pairs(
        &repo_path("fixtures/pair/landmarks.txt"),
        IdBase::Zero,
        n_src,
        n_tgt,
    )
    .unwrap();
    let options = MatchOptions::default().shape_options();
    let eval = [
        Shape::new(src, &options).unwrap(),
        Shape::new(tgt.clone(), &options).unwrap(),
    ];
    Pair {
        src_path,
        n_src,
        tgt,
        gt,
        landmarks,
        eval,
    }
}

/// One `fm match` on a (damaged) target: its accuracy through the clean
/// ground truth and what it cost.
struct Row {
    accuracy: f64,
    /// `summary.json`'s orientation score of the source-to-target map
    /// (+1 kept, -1 a mirror image): tells a flipped map from a damaged one.
    orientation: f64,
    usage: Option<Usage>,
}

/// `fm -q match SRC TGT [--landmarks L] -o OUT` on `target` (written to
/// `dir` as `name.off`), checked (see the module documentation) and
/// scored on the clean meshes. `Err` says why a run failed.
fn run(
    pair: &Pair,
    target: &Damaged,
    name: &str,
    with_landmarks: bool,
    extra: &[String],
    dir: &Path,
) -> Result<Row, String> {
    let tgt_path = dir.join(format!("{name}.off"));
    fm_mesh::io::write_mesh(&tgt_path, &target.mesh, None).unwrap();
    let start = if with_landmarks { "landmarks" } else { "plain" };
    let out_dir = dir.join(format!("out_{name}_{start}"));
    let mut args = vec![
        "-q".as_ref(),
        "match".as_ref(),
        pair.src_path.as_os_str(),
        tgt_path.as_os_str(),
        "-o".as_ref(),
        out_dir.as_os_str(),
    ];
    args.extend(extra.iter().map(std::ffi::OsStr::new));
    let landmarks_path = dir.join(format!("{name}_landmarks.txt"));
    if with_landmarks {
        let text: String = pair
            .landmarks
            .iter()
            .map(|&(a, b)| format!("{a} {}\n", target.damaged_of[b]))
            .collect();
        std::fs::write(&landmarks_path, text).unwrap();
        args.extend(["--landmarks".as_ref(), landmarks_path.as_os_str()]);
    }
    let (out, usage) = fm_measured(&args);
    if !out.status.success() {
        return Err(format!(
            "{name} {start}: fm match failed ({}): {}",
            out.status,
            String::from_utf8_lossy(&out.stderr)
        ));
    }
    let what = format!("{name} {start}");
    let (map_12, map_21, summary) =
        common::checked_match_outputs(&out_dir, pair.n_src, target.mesh.n_vertices(), &what);
    let clean_12 = target.image_to_clean(&map_12);
    let clean_21 = target.domain_to_clean(&map_21);
    let options = MetricOptions {
        curve_steps: 0,
        ..MetricOptions::default()
    };
    let [s1, s2] = &pair.eval;
    let m = evaluate(s1, s2, &clean_12, Some(&clean_21), &pair.gt, &options).unwrap();
    assert!(m.accuracy.is_finite(), "{what}");
    let orientation = summary["confidence"]["orientation_score"]
        .as_f64()
        .unwrap_or_else(|| panic!("{what}: no confidence.orientation_score in summary.json"));
    Ok(Row {
        accuracy: m.accuracy,
        orientation,
        usage,
    })
}

fn usage_cells(usage: Option<Usage>) -> String {
    match usage {
        Some(u) => format!("{:.1} | {:.0}", u.user_seconds, u.peak_rss_mb),
        None => "- | -".into(),
    }
}

/// The table of every damage kind on `pair`, every `fm match` with the
/// options `extra`, printed; the failures (a failed run, an accuracy above
/// its bound, a peak RSS above twice the clean run's), one line each.
fn damage_table(pair: &Pair, extra: &[String]) -> Vec<String> {
    let only: Option<Vec<String>> = std::env::var("FM_DAMAGE_KINDS")
        .ok()
        .map(|s| s.split(',').map(|k| k.trim().to_string()).collect());
    // FM_DAMAGE_OUT=DIR keeps the damaged files and every output folder.
    let temp = tempfile::tempdir().unwrap();
    let kept = std::env::var_os("FM_DAMAGE_OUT").map(PathBuf::from);
    let dir = kept.as_deref().unwrap_or(temp.path());
    std::fs::create_dir_all(dir).unwrap();
    let clean = Damaged {
        mesh: pair.tgt.clone(),
        clean_of: (0..pair.tgt.n_vertices()).collect(),
        damaged_of: (0..pair.tgt.n_vertices()).collect(),
    };
    // FM_DAMAGE_SEED=N draws other damage (2024 by default).
    let seed = std::env::var("FM_DAMAGE_SEED")
        .map_or(2024, |s| s.parse().expect("FM_DAMAGE_SEED: a number"));
    let mut kinds: Vec<(String, Damaged)> = vec![("none (clean)".into(), clean)];
    for kind in Damage::catalogue() {
        if only
            .as_ref()
            .is_some_and(|o| !o.iter().any(|k| k == kind.name()))
        {
            continue;
        }
        kinds.push((kind.name().into(), damage(&pair.tgt, &kind, seed).unwrap()));
    }
    eprintln!(
        "| damage | landmarks: accuracy | bound | orientation | CPU s | peak RSS MB | \
         plain: accuracy | orientation | CPU s | peak RSS MB |"
    );
    eprintln!("|---|---|---|---|---|---|---|---|---|---|");
    let mut failures = Vec::new();
    let mut clean: Option<(f64, Option<Usage>)> = None;
    for (name, target) in &kinds {
        let file_name = name.split(' ').next().unwrap();
        let landmarks = run(pair, target, file_name, true, extra, dir);
        let plain = run(pair, target, file_name, false, extra, dir);
        let (landmarks, plain) = match (landmarks, plain) {
            (Ok(l), Ok(p)) => (l, p),
            (l, p) => {
                failures.extend(l.err());
                failures.extend(p.err());
                continue;
            }
        };
        let (clean_accuracy, clean_usage) =
            *clean.get_or_insert((landmarks.accuracy, landmarks.usage));
        let bound = (2.0 * clean_accuracy).max(clean_accuracy + 3.0);
        eprintln!(
            "| {name} | {:.2} | {bound:.2} | {:.2} | {} | {:.2} | {:.2} | {} |",
            landmarks.accuracy,
            landmarks.orientation,
            usage_cells(landmarks.usage),
            plain.accuracy,
            plain.orientation,
            usage_cells(plain.usage)
        );
        if landmarks.accuracy > bound {
            failures.push(format!(
                "{name}: accuracy {:.2} > {bound:.2} (clean {clean_accuracy:.2})",
                landmarks.accuracy
            ));
        }
        if let (Some(u), Some(c)) = (landmarks.usage, clean_usage) {
            if u.peak_rss_mb > 2.0 * c.peak_rss_mb {
                failures.push(format!(
                    "{name}: peak RSS {:.0} MB > 2 x the clean run's {:.0} MB",
                    u.peak_rss_mb, c.peak_rss_mb
                ));
            }
        }
    }
    failures
}

/// The default preset with a short schedule (k = 10..30 of K = 40).
const SHORT_SCHEDULE: &str = "preset = 'rhm_oriented'\nk_init = 10\nstep = 5\nnit = 4\n";

#[test]
fn every_damage_kind_matches_with_the_default_preset_on_a_small_pair() {
    let dir = tempfile::tempdir().unwrap();
    let config = dir.path().join("short.toml");
    std::fs::write(&config, SHORT_SCHEDULE).unwrap();
    let extra = [
        "-k".into(),
        "40".into(),
        "--config".into(),
        config.to_string_lossy().into_owned(),
    ];
    let failures = damage_table(&creature_pair(), &extra);
    assert!(failures.is_empty(), "{failures:#?}");
}

#[test]
#[ignore = "heavy: 26 runs of fm match with the default options (minutes in release)"]
fn every_damage_kind_matches_nearly_as_well_with_the_default_options() {
    let extra: Vec<String> = std::env::var("FM_MATCH_ARGS")
        .unwrap_or_default()
        .split_whitespace()
        .map(String::from)
        .collect();
    let failures = damage_table(&faust_pair(), &extra);
    assert!(failures.is_empty(), "{failures:#?}");
}
