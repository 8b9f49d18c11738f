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

use fm_match::init::DeriveMissing;
use fm_match::{InitMethod, MatchOptions, Matcher, NoProgress, Shape, SolverConfig};
use fm_mesh::io::{ids, read_mesh, IdBase};
use fm_mesh::{LaplacianKind, VertexMap};
use fm_test_support::cpu_seconds;
use std::path::Path;
use std::sync::Arc;

const SHARED: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared");
const CASE: &str = "reference/maps/faust_r_tr_reg_041_tr_reg_051";

fn read_map(suffix: &str, n_from: usize, n_to: usize) -> Result<VertexMap, fm_mesh::MeshError> {
    let path = format!("{SHARED}/{CASE}_{suffix}.txt");
    ids::read_map(
        Path::new(&path),
        IdBase::Zero,
        n_from,
        n_to,
        ("source", "target"),
    )
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let preset = args.next().unwrap_or_else(|| "dirichlet".into());
    let runs: usize = args.next().map_or(Ok(1), |r| r.parse())?;
    let maps_out = args.next();
    let config = SolverConfig::preset(&preset)?;
    let options = MatchOptions {
        laplacian: LaplacianKind::Intrinsic,
        ..MatchOptions::with_config(config.clone())
    };
    let mesh = |name: &str| read_mesh(Path::new(&format!("{SHARED}/data/faust_r/{name}.off")));
    let shape = |name: &str| -> Result<Arc<Shape>, Box<dyn std::error::Error>> {
        Ok(Arc::new(Shape::new(mesh(name)?, &options.shape_options())?))
    };
    let (s1, s2) = (shape("tr_reg_041")?, shape("tr_reg_051")?);
    let (n1, n2) = (s1.n_original(), s2.n_original());
    let init = InitMethod::Maps {
        src_to_tgt: Some(read_map("init_src_to_tgt", n1, n2)?),
        tgt_to_src: Some(read_map("init_tgt_to_src", n2, n1)?),
        derive: DeriveMissing::NearestImage,
    };
    // The bases (K = 200) and the given maps in processed ids.
    let start = Matcher::start(&s1, &s2, &init, &options, &mut NoProgress)?;
    println!(
        "shapes (2 bases, K = {}): {:.3} s",
        start.n_eigen, start.timings.shapes_wall
    );
    let mut last = None;
    for run in 0..runs {
        let cpu = cpu_seconds();
        let result = Matcher::refine(&start, &config, &mut NoProgress)?.result;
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
