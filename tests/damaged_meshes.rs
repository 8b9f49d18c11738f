//! Every kind of mesh damage (`fm_mesh::damage`) still gives a map, through
//! the library's pipeline with its default preprocessing and Laplacian:
//! full length in the damaged file's ids, finite, and accurate (through the
//! clean mesh's ground truth) within 2x of the clean pair's error, or +3.
//!
//! Pair: FAUST_r tr_reg_000 -> tr_reg_010 (two people), the target damaged,
//! from 5 ground-truth landmarks (the `--landmarks` path) and from WKS (the
//! plain `fm match A B` path), with K = 60 and ZoomOut up to k = 40 (fast
//! enough for CI). The default options (K = 200, the default preset)
//! through the real binary, with the cost of each run, are
//! `crates/fm-cli/tests/damaged_default.rs` (ignored, heavy).

use fmkit::eval::landmarks::farthest_point_landmarks;
use fmkit::eval::{evaluate, GroundTruth, MetricOptions};
use fmkit::matching::{InitMethod, MatchOptions, Matcher, NoProgress, Shape, SolverConfig};
use fmkit::mesh::damage::{damage, Damage, Damaged};
use fmkit::mesh::io::read_mesh;
use fmkit::mesh::{LaplacianKind, TriMesh};
use std::path::PathBuf;
use std::sync::Arc;

fn data(rel: &str) -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/data")).join(rel)
}

/// The pair, its ground truth (clean original ids) and 5 landmarks.
struct Pair {
    src: TriMesh,
    tgt: TriMesh,
    gt: GroundTruth,
    landmarks: Vec<(usize, usize)>,
    eval_src: Shape,
    eval_tgt: Shape,
}

fn pair() -> Pair {
    load_pair("faust_r", "tr_reg_000", "tr_reg_010")
}

fn load_pair(dataset: &str, a: &str, b: &str) -> Pair {
    let src = read_mesh(&data(&format!("{dataset}/{a}.off"))).unwrap();
    let tgt = read_mesh(&data(&format!("{dataset}/{b}.off"))).unwrap();
    let gt = GroundTruth::read_vts(
        &data(&format!("{dataset}/corres/{a}.vts")),
        &data(&format!("{dataset}/corres/{b}.vts")),
        src.n_vertices(),
        tgt.n_vertices(),
    )
    .unwrap();
    let picks = farthest_point_landmarks(&src, gt.as_pairs(), 5).unwrap();
    let landmarks = picks.iter().map(|&i| gt.as_pairs()[i]).collect();
    // At most 500 template points (every 10th on FAUST_r): fewer geodesic
    // sources per evaluation, the mean error within a few percent.
    let stride = gt.len().div_ceil(500);
    let sample = gt.as_pairs().iter().copied().step_by(stride).collect();
    let gt = GroundTruth::from_pairs(sample, src.n_vertices(), tgt.n_vertices()).unwrap();
    let opts = MatchOptions::default().shape_options();
    let eval_src = Shape::new(src.clone(), &opts).unwrap();
    let eval_tgt = Shape::new(tgt.clone(), &opts).unwrap();
    Pair {
        src,
        tgt,
        gt,
        landmarks,
        eval_src,
        eval_tgt,
    }
}

#[derive(Clone, Copy)]
enum Start {
    Landmarks,
    Wks,
}

struct Run {
    n_eigen: usize,
    config: SolverConfig,
    laplacian: LaplacianKind,
}

impl Run {
    fn light() -> Run {
        let mut config = SolverConfig::preset("zoomout").unwrap();
        config.nit = (40 - config.k_init) / config.step.max(1);
        Run {
            n_eigen: 60,
            config,
            laplacian: LaplacianKind::default(),
        }
    }

    fn options(&self) -> MatchOptions {
        MatchOptions {
            n_eigen: self.n_eigen,
            laplacian: self.laplacian,
            ..MatchOptions::with_config(self.config.clone())
        }
    }

    /// The shape of `target` with this run's options (its basis grows on
    /// the first match and is shared by the next ones).
    fn shape(&self, target: &Damaged) -> Arc<Shape> {
        let options = self.options().shape_options();
        Arc::new(Shape::new(target.mesh.clone(), &options).unwrap())
    }

    /// Match `pair.src` (its shape `s1`) to `target` (the clean target or a
    /// damaged one, the landmarks moved to its ids; its shape `s2`) and
    /// return the accuracy of both maps expressed on the clean meshes.
    fn accuracy(
        &self,
        pair: &Pair,
        (s1, s2): (&Arc<Shape>, &Arc<Shape>),
        target: &Damaged,
        start: Start,
    ) -> f64 {
        let options = self.options();
        let init = match start {
            Start::Landmarks => InitMethod::landmarks(
                pair.landmarks
                    .iter()
                    .map(|&(a, b)| (a, target.damaged_of[b]))
                    .collect(),
            ),
            Start::Wks => InitMethod::wks(),
        };
        let outcome = Matcher::match_shapes(s1, s2, &init, &options, &mut NoProgress).unwrap();
        let result = &outcome.result;
        assert!(result
            .c_12
            .iter()
            .chain(result.c_21.iter())
            .all(|x| x.is_finite()));
        // In the files' ids: one entry per vertex of each file as given.
        let (map_12, map_21) = (&outcome.src_to_tgt, &outcome.tgt_to_src);
        assert_eq!(map_12.n_from(), pair.src.n_vertices());
        assert_eq!(map_12.n_to(), target.mesh.n_vertices());
        assert_eq!(map_21.n_from(), target.mesh.n_vertices());
        assert_eq!(map_21.n_to(), pair.src.n_vertices());
        // On the clean meshes, where the ground truth lives.
        let clean_12 = target.image_to_clean(map_12.as_slice());
        let clean_21 = target.domain_to_clean(map_21.as_slice());
        let opts = MetricOptions {
            curve_steps: 0,
            ..MetricOptions::default()
        };
        let m = evaluate(
            &pair.eval_src,
            &pair.eval_tgt,
            &clean_12,
            Some(&clean_21),
            &pair.gt,
            &opts,
        )
        .unwrap();
        assert!(m.accuracy.is_finite() && m.bijectivity.unwrap().is_finite());
        m.accuracy
    }
}

/// The clean target as a "damage" that changes nothing.
fn undamaged(mesh: &TriMesh) -> Damaged {
    Damaged {
        mesh: mesh.clone(),
        clean_of: (0..mesh.n_vertices()).collect(),
        damaged_of: (0..mesh.n_vertices()).collect(),
    }
}

fn check_every_kind(run: &Run, starts: &[Start]) {
    let pair = pair();
    let s1 = Arc::new(Shape::new(pair.src.clone(), &run.options().shape_options()).unwrap());
    let clean = undamaged(&pair.tgt);
    let s2 = run.shape(&clean);
    let clean: Vec<f64> = starts
        .iter()
        .map(|&start| run.accuracy(&pair, (&s1, &s2), &clean, start))
        .collect();
    let mut failures = Vec::new();
    // One damaged shape per kind, shared by the starts.
    for kind in Damage::catalogue() {
        let target = damage(&pair.tgt, &kind, 2024).unwrap();
        let s2 = run.shape(&target);
        for (&start, &clean) in starts.iter().zip(&clean) {
            let bound = (2.0 * clean).max(clean + 3.0);
            let acc = run.accuracy(&pair, (&s1, &s2), &target, start);
            let name = match start {
                Start::Landmarks => "landmarks",
                Start::Wks => "wks",
            };
            eprintln!(
                "{name:9} {:18} accuracy {acc:6.2} (clean {clean:.2})",
                kind.name()
            );
            if acc > bound {
                failures.push(format!(
                    "{name} {}: {acc:.2} > {bound:.2} (clean {clean:.2})",
                    kind.name()
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

#[test]
fn every_damage_kind_matches_nearly_as_well_as_the_clean_mesh() {
    check_every_kind(&Run::light(), &[Start::Landmarks, Start::Wks]);
}

/// The numbers behind the default Laplacian (docs/robustness.md): mean
/// accuracy of the light run from 5 landmarks on the first 6 FAUST_r pairs
/// and the 4 TOSCA pairs, cotan against intrinsic, clean and damaged
/// (collapsed faces, slivers).
#[test]
#[ignore = "measurement: cargo test --release --test damaged_meshes laplacian -- --ignored --nocapture"]
fn laplacian_choice_measurement() {
    let read_pairs = |dataset: &str, n: usize| -> Vec<(String, String, String)> {
        std::fs::read_to_string(data(&format!("{dataset}/pairs.txt")))
            .unwrap()
            .lines()
            .take(n)
            .map(|l| {
                let mut w = l.split_whitespace();
                let (a, b) = (w.next().unwrap(), w.next().unwrap());
                (dataset.to_string(), a.to_string(), b.to_string())
            })
            .collect()
    };
    let mut pairs = read_pairs("faust_r", 6);
    pairs.extend(read_pairs("tosca_noniso_r", 4));
    let damages = [
        None,
        Some(Damage::CollapsedFaces { count: 60 }),
        Some(Damage::Slivers { count: 60 }),
    ];
    for laplacian in [LaplacianKind::Intrinsic, LaplacianKind::Cotan] {
        let run = Run {
            laplacian,
            ..Run::light()
        };
        for damage_kind in &damages {
            let mut sums: std::collections::BTreeMap<String, (f64, usize)> = Default::default();
            for (dataset, a, b) in &pairs {
                let pair = load_pair(dataset, a, b);
                let s1 =
                    Arc::new(Shape::new(pair.src.clone(), &run.options().shape_options()).unwrap());
                let target = match damage_kind {
                    Some(kind) => damage(&pair.tgt, kind, 2024).unwrap(),
                    None => undamaged(&pair.tgt),
                };
                let s2 = run.shape(&target);
                let acc = run.accuracy(&pair, (&s1, &s2), &target, Start::Landmarks);
                let entry = sums.entry(dataset.clone()).or_default();
                entry.0 += acc;
                entry.1 += 1;
            }
            for (dataset, (sum, n)) in sums {
                eprintln!(
                    "{:9} {:16} {dataset:15} mean accuracy {:.2} over {n} pairs",
                    laplacian.name(),
                    damage_kind.as_ref().map_or("clean", |k| k.name()),
                    sum / n as f64
                );
            }
        }
    }
}
