//! Profile one solver preset on the FAUST_r pair tr_reg_041 -> tr_reg_051
//! (about 5000 vertices each) from the authors' initial maps, as the
//! reference's timings were taken: intrinsic Laplacian, K = 200.
//!
//! `RAYON_NUM_THREADS=1 cargo run --release -p fm-match --example profile_solve -- PRESET [RUNS] [MAPS_OUT]`
//!
//! Prints the basis seconds, then for each run the solve seconds and the
//! per-k sums of the iteration records; the last run's maps are written to
//! `MAPS_OUT` (one line "p2p_12" then "p2p_21", for comparing two builds)
//! and summarized by a checksum. Run under `valgrind --tool=callgrind` or
//! `perf record` to see where the time goes.

use fm_match::{solve, InitialMaps, Shape, ShapeOptions, SolverConfig};
use fm_mesh::io::read_mesh;
use fm_mesh::LaplacianKind;
use std::path::Path;
use std::time::Instant;

const SHARED: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared");
const CASE: &str = "reference/maps/faust_r_tr_reg_041_tr_reg_051";

fn read_map(suffix: &str) -> Result<Vec<usize>, Box<dyn std::error::Error>> {
    let path = format!("{SHARED}/{CASE}_{suffix}.txt");
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{path}: {e}"))?;
    text.lines()
        .enumerate()
        .map(|(i, l)| {
            l.trim()
                .parse::<usize>()
                .map_err(|e| format!("{path}:{}: {e}", i + 1).into())
        })
        .collect()
}

/// CPU seconds (user + system, all threads) of this process so far, from
/// `/proc/self/stat` (Linux; NaN elsewhere): on a shared machine CPU time
/// is a steadier measure than wall time.
fn cpu_seconds() -> f64 {
    let Ok(stat) = std::fs::read_to_string("/proc/self/stat") else {
        return f64::NAN;
    };
    // Fields after the parenthesized command name; utime and stime are the
    // 14th and 15th fields of the whole line, in clock ticks (100 per second
    // on Linux).
    let after = stat.rsplit(')').next().unwrap_or("");
    let fields: Vec<&str> = after.split_whitespace().collect();
    let ticks = |i: usize| fields.get(i).and_then(|v| v.parse::<f64>().ok());
    match (ticks(11), ticks(12)) {
        (Some(u), Some(s)) => (u + s) / 100.0,
        _ => f64::NAN,
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let preset = args.next().unwrap_or_else(|| "dirichlet".into());
    let runs: usize = args.next().map_or(Ok(1), |r| r.parse())?;
    let maps_out = args.next();
    let config = SolverConfig::preset(&preset)?;
    let opts = ShapeOptions {
        laplacian: LaplacianKind::Intrinsic,
        ..ShapeOptions::default()
    };
    let mesh = |name: &str| read_mesh(Path::new(&format!("{SHARED}/data/faust_r/{name}.off")));
    let t = Instant::now();
    let s1 = Shape::new(mesh("tr_reg_041")?, &opts)?;
    let s2 = Shape::new(mesh("tr_reg_051")?, &opts)?;
    println!(
        "shapes (2 bases, K = 200): {:.3} s",
        t.elapsed().as_secs_f64()
    );
    let initial = InitialMaps {
        p2p_12: s1.map_from_original(&read_map("init_src_to_tgt")?, &s2, "init")?,
        p2p_21: s2.map_from_original(&read_map("init_tgt_to_src")?, &s1, "init")?,
    };
    let mut last = None;
    for run in 0..runs {
        let cpu = cpu_seconds();
        let result = solve(&s1, &s2, &initial, &config, &mut |_| {})?;
        let cpu = cpu_seconds() - cpu;
        let mut per_k: Vec<(usize, f64)> = Vec::new();
        for r in &result.iterations {
            match per_k.last_mut() {
                Some((k, s)) if *k == r.k => *s += r.seconds,
                _ => per_k.push((r.k, r.seconds)),
            }
        }
        let per_k: Vec<String> = per_k.iter().map(|(k, s)| format!("{k}:{s:.3}")).collect();
        println!(
            "run {run}: {preset} solve {:.3} s (cpu {cpu:.2} s); per k: {}",
            result.seconds,
            per_k.join(" ")
        );
        last = Some(result);
    }
    if let Some(result) = last {
        let checksum = result
            .p2p_12
            .iter()
            .chain(&result.p2p_21)
            .fold(0u64, |h, &v| {
                h.wrapping_mul(1_000_003).wrapping_add(v as u64 + 1)
            });
        println!("maps checksum {checksum:016x}");
        if let Some(energies) = result.iterations.last().map(|r| &r.energies) {
            let text: Vec<String> = energies
                .iter()
                .map(|(n, e)| format!("{n}={e:.6e}"))
                .collect();
            println!("last energies: {}", text.join(" "));
        }
        if let Some(path) = maps_out {
            let line = |m: &[usize]| {
                m.iter()
                    .map(|v| v.to_string())
                    .collect::<Vec<_>>()
                    .join(" ")
            };
            std::fs::write(
                &path,
                format!("{}\n{}\n", line(&result.p2p_12), line(&result.p2p_21)),
            )?;
        }
    }
    Ok(())
}
