//! Every kind of mesh damage (`fm_mesh::damage`) still gives a map, through
//! the library's pipeline with its default preprocessing and Laplacian:
//! full length in the damaged file's ids, finite, and accurate (through the
//! clean mesh's ground truth) within 2x of the clean pair's error, or +3.
//!
//! Pair: FAUST_r tr_reg_000 -> tr_reg_010 (two people), the target damaged,
//! from 5 ground-truth landmarks (the `--landmarks` path) and from WKS (the
//! plain `fm match A B` path). The CI variant uses K = 60 and ZoomOut up to
//! k = 40; the heavy variant (default K = 200 and the default preset) runs
//! with `cargo test --release --test damaged_meshes -- --ignored`.

use fmkit::eval::landmarks::farthest_point_landmarks;
use fmkit::eval::{evaluate, EvalShape, GroundTruth, MetricOptions};
use fmkit::matching::{init, solve, Shape, ShapeOptions, SolverConfig};
use fmkit::mesh::damage::{damage, Damage, Damaged};
use fmkit::mesh::io::read_mesh;
use fmkit::mesh::TriMesh;
use std::path::PathBuf;

fn data(rel: &str) -> PathBuf {
    PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../shared/data/faust_r"
    ))
    .join(rel)
}

/// The pair, its ground truth (clean original ids) and 5 landmarks.
struct Pair {
    src: TriMesh,
    tgt: TriMesh,
    gt: GroundTruth,
    landmarks: Vec<(usize, usize)>,
    eval_src: EvalShape,
    eval_tgt: EvalShape,
}

fn pair() -> Pair {
    let (a, b) = ("tr_reg_000", "tr_reg_010");
    let src = read_mesh(&data(&format!("{a}.off"))).unwrap();
    let tgt = read_mesh(&data(&format!("{b}.off"))).unwrap();
    let gt = GroundTruth::read_vts(
        &data(&format!("corres/{a}.vts")),
        &data(&format!("corres/{b}.vts")),
        src.n_vertices(),
        tgt.n_vertices(),
    )
    .unwrap();
    let picks = farthest_point_landmarks(&src, gt.as_pairs(), 5).unwrap();
    let landmarks = picks.iter().map(|&i| gt.as_pairs()[i]).collect();
    // Every 10th template point: 500 geodesic sources per evaluation
    // instead of 5000, the mean error within a few percent.
    let sample = gt.as_pairs().iter().copied().step_by(10).collect();
    let gt = GroundTruth::from_pairs(sample, src.n_vertices(), tgt.n_vertices()).unwrap();
    let (eval_src, eval_tgt) = (EvalShape::new(&src).unwrap(), EvalShape::new(&tgt).unwrap());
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
}

impl Run {
    fn light() -> Run {
        let mut config = SolverConfig::preset("zoomout").unwrap();
        config.nit = (40 - config.k_init) / config.step.max(1);
        Run {
            n_eigen: 60,
            config,
        }
    }

    fn heavy() -> Run {
        Run {
            n_eigen: ShapeOptions::default().n_eigen,
            config: SolverConfig::preset("dirichlet").unwrap(),
        }
    }

    /// Match `pair.src` to `target` (the clean target or a damaged one,
    /// with `landmarks` in its ids) and return the accuracy of both maps
    /// expressed on the clean meshes.
    fn options(&self) -> ShapeOptions {
        ShapeOptions {
            n_eigen: self.n_eigen,
            ..ShapeOptions::default()
        }
    }

    fn accuracy(&self, pair: &Pair, s1: &Shape, target: &Damaged, start: Start) -> f64 {
        let s2 = Shape::new(target.mesh.clone(), &self.options()).unwrap();
        let init = match start {
            Start::Landmarks => {
                let marks: Vec<(usize, usize)> = pair
                    .landmarks
                    .iter()
                    .map(|&(a, b)| {
                        (
                            s1.processed_vertex(a).unwrap(),
                            s2.processed_vertex(target.damaged_of[b]).unwrap(),
                        )
                    })
                    .collect();
                init::from_landmarks(s1, &s2, &marks, &Default::default()).unwrap()
            }
            Start::Wks => init::from_wks(s1, &s2, &Default::default()).unwrap(),
        };
        let result = solve(s1, &s2, &init, &self.config, &mut |_| {}).unwrap();
        assert!(result
            .c_12
            .iter()
            .chain(result.c_21.iter())
            .all(|x| x.is_finite()));
        // In the files' ids: one entry per vertex of each file as given.
        let map_12 = s1.map_to_original(&result.p2p_12, &s2).unwrap();
        let map_21 = s2.map_to_original(&result.p2p_21, s1).unwrap();
        assert_eq!(map_12.len(), pair.src.n_vertices());
        assert_eq!(map_21.len(), target.mesh.n_vertices());
        assert!(map_12.iter().all(|&j| j < target.mesh.n_vertices()));
        assert!(map_21.iter().all(|&i| i < pair.src.n_vertices()));
        // On the clean meshes, where the ground truth lives.
        let clean_12 = target.image_to_clean(&map_12);
        let clean_21 = target.domain_to_clean(&map_21);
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
    let s1 = Shape::new(pair.src.clone(), &run.options()).unwrap();
    let mut failures = Vec::new();
    for &start in starts {
        let clean = run.accuracy(&pair, &s1, &undamaged(&pair.tgt), start);
        let bound = (2.0 * clean).max(clean + 3.0);
        for kind in Damage::catalogue() {
            let target = damage(&pair.tgt, &kind, 2024).unwrap();
            let acc = run.accuracy(&pair, &s1, &target, start);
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

#[test]
#[ignore = "heavy: K = 200 and the default preset on every damage kind (minutes in release)"]
fn every_damage_kind_matches_nearly_as_well_with_the_default_options() {
    check_every_kind(&Run::heavy(), &[Start::Landmarks, Start::Wks]);
}
