//! Development harness for orientation-aware and landmark-bound matching:
//! runs several variants on a list of pairs and prints the accuracy of each.
//!
//! `cargo run --release -p fm-eval --example orient_dev -- DATASET ROOT PAIRS VARIANT...`
//!
//! A VARIANT is `INIT:PRESET[:TOML]`: INIT `lmk5` (the paper's 5 x 5 fit
//! from 5 farthest-point ground-truth landmarks), `geo` (nearest geodesic
//! distances to those landmarks); PRESET a solver preset or `none` (the
//! init alone); TOML a file of overrides (`[orientation]`, `[landmarks]`).

use fm_eval::datasets;
use fm_eval::landmarks::farthest_point_landmarks;
use fm_eval::report::{evaluate_many_processed, MetricOptions};
use fm_eval::EvalShape;
use fm_match::guidance::{descriptor_initial_maps, wks_descriptors, Guidance, LandmarkPairs};
use fm_match::{init, solve_guided, Shape, ShapeOptions, SolverConfig};
use fm_mesh::LaplacianKind;
use rayon::prelude::*;
use std::collections::BTreeMap;
use std::path::Path;
use std::time::Instant;

struct Variant {
    label: String,
    init: String,
    config: Option<SolverConfig>,
}

fn parse_variant(spec: &str) -> Variant {
    let parts: Vec<&str> = spec.splitn(3, ':').collect();
    let init = parts[0].to_string();
    let preset = parts.get(1).copied().unwrap_or("none");
    let config = (preset != "none").then(|| {
        let mut c = SolverConfig::preset(preset).unwrap();
        if let Some(path) = parts.get(2) {
            let text = std::fs::read_to_string(path).unwrap();
            c = c.with_toml(&text).unwrap();
        }
        c
    });
    Variant {
        label: spec.to_string(),
        init,
        config,
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (name, root, pairs) = (&args[0], Path::new(&args[1]), Path::new(&args[2]));
    let variants: Vec<Variant> = args[3..].iter().map(|s| parse_variant(s)).collect();
    let dataset = datasets::load(name, root, Some(pairs)).unwrap();
    let names: std::collections::BTreeSet<&str> = dataset
        .pairs
        .iter()
        .flat_map(|p| [p.src.as_str(), p.tgt.as_str()])
        .collect();
    let t0 = Instant::now();
    let shapes: BTreeMap<String, (Shape, EvalShape)> = names
        .par_iter()
        .map(|n| {
            let entry = dataset.shape(n).unwrap();
            let mesh = fm_mesh::io::read_mesh(&entry.mesh).unwrap();
            let opts = ShapeOptions {
                laplacian: LaplacianKind::Intrinsic,
                n_eigen: 200.min(mesh.n_vertices()),
                ..ShapeOptions::default()
            };
            let s = Shape::new(mesh, &opts).unwrap();
            let e = EvalShape::from_match_shape(&s);
            (n.to_string(), (s, e))
        })
        .collect();
    eprintln!("shapes in {:.1} s", t0.elapsed().as_secs_f64());
    let results: Vec<(String, Vec<(f64, f64, f64)>)> = dataset
        .pairs
        .par_iter()
        .map(|pair| {
            let (s1, e1) = &shapes[&pair.src];
            let (s2, e2) = &shapes[&pair.tgt];
            let gt = pair.gt.load(s1.n_original(), s2.n_original()).unwrap();
            let gt_pairs = e1.pairs_to_processed(gt.as_pairs(), e2).unwrap();
            let picks = farthest_point_landmarks(s1.mesh(), &gt_pairs, 5).unwrap();
            let lm: Vec<(usize, usize)> = picks.iter().map(|&k| gt_pairs[k]).collect();
            let mut maps = Vec::new();
            for v in &variants {
                let t = Instant::now();
                let orient = v
                    .config
                    .as_ref()
                    .map(|c| c.orientation.clone())
                    .unwrap_or_default();
                let pairs = LandmarkPairs::new(&lm, s1.n_vertices(), s2.n_vertices(), 1).unwrap();
                let guidance = if v.init.starts_with("wks") {
                    let (f1, f2) = (
                        wks_descriptors(s1, 50, 20).unwrap(),
                        wks_descriptors(s2, 50, 20).unwrap(),
                    );
                    Guidance::from_descriptors(s1, s2, f1, f2, orient.k, orient.max_descriptors)
                        .unwrap()
                } else {
                    Guidance::from_landmarks(s1, s2, pairs, orient.k, orient.max_descriptors)
                        .unwrap()
                };
                let w_orient: f64 = std::env::var("W_ORIENT")
                    .ok()
                    .and_then(|v| v.parse().ok())
                    .unwrap_or(1.0);
                let (guidance, start) = if v.init == "auto" {
                    let c = v.config.as_ref().expect("auto needs a preset");
                    let hyps = fm_match::hypotheses::extremity_hypotheses(s1, s2, 5, 6).unwrap();
                    let (scores, best) =
                        fm_match::hypotheses::score_landmark_hypotheses(s1, s2, &hyps, c, 30)
                            .unwrap();
                    // Which hypotheses are right: their landmarks' GT error.
                    let heat = fm_mesh::geodesic::HeatGeodesics::new(s2.mesh(), &Default::default()).unwrap();
                    for (i, (h, sc)) in hyps.iter().zip(&scores).enumerate() {
                        let errs: Vec<f64> = h
                            .pairs
                            .iter()
                            .map(|&(a, b)| {
                                let truth = gt_pairs.iter().filter(|p| p.0 == a).map(|p| p.1).next();
                                truth.map_or(f64::NAN, |t| 100.0 * heat.distances_at(&[(t, b)]).unwrap()[0])
                            })
                            .collect();
                        eprintln!(
                            "  {} hyp {i}{}: distortion {:.2} quality {:.3e} orient {:.3} landmark errors {:?}",
                            pair.src,
                            if i == best { "*" } else { "" },
                            h.distortion,
                            sc.quality,
                            sc.orientation_score,
                            errs.iter().map(|e| (e * 10.0).round() / 10.0).collect::<Vec<_>>()
                        );
                    }
                    let pairs = LandmarkPairs::new(&hyps[best].pairs, s1.n_vertices(), s2.n_vertices(), 1).unwrap();
                    let g = Guidance::from_landmarks(s1, s2, pairs, orient.k, orient.max_descriptors).unwrap();
                    let st = descriptor_initial_maps(&g, s1.n_vertices(), s2.n_vertices()).unwrap();
                    (g, st)
                } else {
                let start = match v.init.as_str() {
                    "lmk5" => init::from_landmarks(s1, s2, &lm, &Default::default()).unwrap(),
                    "geo" => descriptor_initial_maps(&guidance, s1.n_vertices(), s2.n_vertices())
                        .unwrap(),
                    "wks" => {
                        let mut o = init::WksInitOptions::default();
                        if let Some(k) = std::env::var("FIT_K").ok().and_then(|v| v.parse().ok()) {
                            o.fit.fmap_size = k;
                        }
                        init::from_wks(s1, s2, &o).unwrap()
                    }
                    "wkso" | "wksr" => {
                        let mut o = init::WksInitOptions::default();
                        if let Some(k) = std::env::var("FIT_K").ok().and_then(|v| v.parse().ok()) {
                            o.fit.fmap_size = k;
                        }
                        o.fit.w_orient = w_orient;
                        o.fit.orient_reversing = v.init == "wksr";
                        init::from_wks(s1, s2, &o).unwrap()
                    }
                    other => panic!("unknown init {other}"),
                };
                (guidance, start)
                };
                let (m12, m21) = match &v.config {
                    None => (start.p2p_12, start.p2p_21),
                    Some(c) => {
                        let r = solve_guided(s1, s2, &start, c, &guidance, &mut |_| {}).unwrap();
                        if let Some(last) = r.iterations.last() {
                            let e: Vec<String> = last
                                .energies
                                .iter()
                                .map(|(n, e)| format!("{n}={e:.4e}"))
                                .collect();
                            eprintln!("  {} {} energies {}", pair.src, v.label, e.join(" "));
                        }
                        (r.p2p_12, r.p2p_21)
                    }
                };
                maps.push((m12, m21, t.elapsed().as_secs_f64()));
            }
            let refs: Vec<(&[usize], Option<&[usize]>)> = maps
                .iter()
                .map(|(a, b, _)| (a.as_slice(), Some(b.as_slice())))
                .collect();
            let opts = MetricOptions {
                curve_steps: 0,
                ..Default::default()
            };
            let metrics = evaluate_many_processed(e1, e2, &refs, &gt_pairs, &opts).unwrap();
            let row: Vec<(f64, f64, f64)> = metrics
                .iter()
                .zip(&maps)
                .map(|(m, (_, _, s))| (m.accuracy, *s, m.smoothness_ratio))
                .collect();
            for (v, (m12, m21, _)) in variants.iter().zip(&maps) {
                let c = fm_match::confidence::assess(s1, s2, m12, m21).unwrap();
                eprintln!(
                    "  {}: orient {:.3} / {:.3} collapsed {:.3} cov {:.3} / {:.3} rt {:.2}",
                    v.label,
                    c.orientation_score,
                    c.orientation_score_21,
                    c.collapsed_fraction,
                    c.coverage_12,
                    c.coverage_21,
                    c.round_trip
                );
            }
            let line: Vec<String> = row.iter().map(|(a, _, _)| format!("{a:6.2}")).collect();
            eprintln!("{} -> {}: {}", pair.src, pair.tgt, line.join(" "));
            (format!("{} {}", pair.src, pair.tgt), row)
        })
        .collect();
    println!("| variant | mean | median | >6 | max | smooth ratio | s |");
    println!("|---|---|---|---|---|---|---|");
    for (i, v) in variants.iter().enumerate() {
        let mut acc: Vec<f64> = results.iter().map(|r| r.1[i].0).collect();
        let secs: f64 = results.iter().map(|r| r.1[i].1).sum::<f64>() / results.len() as f64;
        let smooth: f64 = results.iter().map(|r| r.1[i].2).sum::<f64>() / results.len() as f64;
        let mean = acc.iter().sum::<f64>() / acc.len() as f64;
        let above = acc.iter().filter(|&&a| a > 6.0).count();
        acc.sort_by(f64::total_cmp);
        let median = acc[acc.len() / 2];
        let max = acc.last().copied().unwrap_or(0.0);
        println!(
            "| {} | {mean:.2} | {median:.2} | {above} | {max:.2} | {smooth:.3} | {secs:.1} |",
            v.label
        );
    }
    for (pair, row) in &results {
        let line: Vec<String> = row.iter().map(|(a, _, _)| format!("{a:.2}")).collect();
        println!("{pair} {}", line.join(" "));
    }
}
