//! Classic one-way ZoomOut on samples (`fm_match::zoomout_sampled`): the
//! ground truth is a fixed point (a permuted copy keeps its permutation),
//! on the fixture pair it scores within 10% of classic ZoomOut on every
//! vertex from the same start, and bad inputs are errors.

mod common;

use common::{permutation, permuted, read, read_map, repo};
use fm_match::zoomout_sampled::{zoomout_sampled, SampledZoomOut};
use fm_match::{solve, Directions, InitialMaps, NoProgress, Shape, ShapeOptions, SolverConfig};
use fm_mesh::TriMesh;

fn shape(mesh: TriMesh) -> Shape {
    let shape = Shape::new(mesh, &ShapeOptions::default()).unwrap();
    shape.basis(40).unwrap();
    shape
}

/// k 10 -> 30 on 400 samples.
fn opts() -> SampledZoomOut {
    SampledZoomOut {
        k_init: 10,
        step: 5,
        nit: 4,
        n_samples: 400,
    }
}

#[test]
fn a_permuted_copy_keeps_its_permutation() {
    let mesh = read(&repo("fixtures/pair/creature_a.off"));
    let n = mesh.n_vertices();
    // Vertex j of the copy is vertex old_of_new[j] of the original.
    let old_of_new = permutation(n, 7);
    let (s1, s2) = (shape(mesh.clone()), shape(permuted(&mesh, &old_of_new)));
    let out = zoomout_sampled(&s1, &s2, &old_of_new, &opts()).unwrap();
    assert_eq!(out.c_12.dim(), (30, 30));
    assert_eq!(out.samples[0].len(), 400);
    let kept = out
        .p2p_21
        .iter()
        .zip(&old_of_new)
        .filter(|(a, b)| a == b)
        .count();
    assert!(kept as f64 >= 0.99 * n as f64, "{kept} of {n}");
}

/// Mean Euclidean error on S1 (unit area) of `p2p_21` against `gt_21`.
fn error(s1: &Shape, p2p_21: &[usize], gt_21: &[usize]) -> f64 {
    let x = s1.points();
    let sum: f64 = p2p_21
        .iter()
        .zip(gt_21)
        .map(|(&a, &b)| {
            (0..3)
                .map(|d| (x[[a, d]] - x[[b, d]]).powi(2))
                .sum::<f64>()
                .sqrt()
        })
        .sum();
    sum / p2p_21.len() as f64
}

#[test]
fn on_the_fixture_pair_it_scores_near_classic_zoomout() {
    // S1 = creature_b, S2 = creature_a: the fixture's a -> b ground truth
    // is p2p_21.
    let s1 = shape(read(&repo("fixtures/pair/creature_b.off")));
    let s2 = shape(read(&repo("fixtures/pair/creature_a.off")));
    let gt_21 = read_map(&repo("fixtures/pair/gt_a_to_b.txt"));
    // The start: the ground truth blurred through a 6 x 6 functional map.
    let blur = SampledZoomOut {
        k_init: 6,
        nit: 0,
        ..opts()
    };
    let start = zoomout_sampled(&s1, &s2, &gt_21, &blur).unwrap().p2p_21;
    let sampled = zoomout_sampled(&s1, &s2, &start, &opts()).unwrap();
    let mut config = SolverConfig::preset("zoomout").unwrap();
    config.spectral.couple = 0.0;
    config.directions = Directions::TargetToSource;
    (config.k_init, config.step, config.nit) = (10, 5, 4);
    let initial = InitialMaps {
        p2p_12: vec![0; s1.n_vertices()],
        p2p_21: start.clone(),
    };
    let classic = solve(&s1, &s2, &initial, &config, &mut NoProgress).unwrap();
    let (e_start, e_sampled, e_classic) = (
        error(&s1, &start, &gt_21),
        error(&s1, &sampled.p2p_21, &gt_21),
        error(&s1, &classic.p2p_21, &gt_21),
    );
    assert!(e_classic < e_start, "classic {e_classic}, start {e_start}");
    assert!(
        e_sampled <= 1.1 * e_classic,
        "sampled {e_sampled}, classic {e_classic}, start {e_start}"
    );
}

#[test]
fn bad_inputs_are_errors() {
    let s = shape(read(&repo("fixtures/pair/creature_a.off")));
    let n = s.n_vertices();
    let identity: Vec<usize> = (0..n).collect();
    let few = SampledZoomOut {
        n_samples: 20,
        ..opts()
    };
    let e = zoomout_sampled(&s, &s, &identity, &few).unwrap_err();
    assert!(e.to_string().contains("at least 30 samples"), "{e}");
    assert!(zoomout_sampled(&s, &s, &identity[1..], &opts()).is_err());
    let mut out_of_range = identity.clone();
    out_of_range[0] = n;
    assert!(zoomout_sampled(&s, &s, &out_of_range, &opts()).is_err());
    let zero = SampledZoomOut {
        k_init: 0,
        ..opts()
    };
    assert!(zoomout_sampled(&s, &s, &identity, &zero).is_err());
}
