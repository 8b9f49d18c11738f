//! The cluster-pruned search against the brute force (itself checked
//! against the definition in `knn.rs`): identical indices and distances on
//! data where pruning barely works (uniform), where it works well (samples
//! of smooth surfaces, spectral embeddings of real meshes), with exact ties
//! and duplicates, and with good, bad and random hints.

use fm_spectral::knn::{
    nearest_neighbors, nearest_neighbors_with, nearest_neighbors_with_distances,
    nearest_neighbors_with_hint, nearest_neighbors_with_memory, squared_distance, KnnOptions,
    Precision, SearchMemory, Strategy,
};
use fm_spectral::SpectralError;
use fm_test_support::Rng;
use ndarray::{s, Array2, ArrayView2};
use std::f64::consts::TAU;

fn options(strategy: Strategy) -> KnnOptions {
    KnnOptions {
        strategy,
        ..KnnOptions::default()
    }
}

fn brute(emb_1: ArrayView2<'_, f64>, emb_2: ArrayView2<'_, f64>) -> (Vec<usize>, Vec<f64>) {
    nearest_neighbors_with_distances(emb_1, emb_2, &options(Strategy::BruteForce)).unwrap()
}

/// Pruned (several ball sizes, both precisions, every hint), the automatic
/// choice and the hinted automatic search all return the brute force's
/// indices and distances.
fn assert_all_strategies_agree(
    emb_1: ArrayView2<'_, f64>,
    emb_2: ArrayView2<'_, f64>,
    hints: &[(&str, &[usize])],
    what: &str,
) -> Vec<usize> {
    let (expected, expected_dist) = brute(emb_1, emb_2);
    // (precision, rows per ball (0: default), how many of the hints).
    let variants = [
        (Precision::F32Rerank, 0, hints.len()),
        (Precision::F64, 0, 1),
        (Precision::F32Rerank, 7, 1),
        (Precision::F64, 40, 0),
    ];
    for (precision, cluster_rows, n_hints) in variants {
        let opts = KnnOptions {
            precision,
            strategy: Strategy::Pruned,
            cluster_rows,
            ..KnnOptions::default()
        };
        let (got, dist) = nearest_neighbors_with_distances(emb_1, emb_2, &opts).unwrap();
        assert_eq!(
            got, expected,
            "{what}: pruned, {precision:?}, cluster_rows {cluster_rows}"
        );
        assert_eq!(dist, expected_dist, "{what}: pruned distances");
        for &(name, hint) in hints.iter().take(n_hints) {
            let got = nearest_neighbors_with_hint(emb_1, emb_2, Some(hint), &opts).unwrap();
            assert_eq!(
                got, expected,
                "{what}: pruned with {name} hint, {precision:?}, cluster_rows {cluster_rows}"
            );
        }
    }
    let auto = nearest_neighbors(emb_1, emb_2).unwrap();
    assert_eq!(auto, expected, "{what}: default (automatic) strategy");
    for &(name, hint) in hints {
        let got =
            nearest_neighbors_with_hint(emb_1, emb_2, Some(hint), &KnnOptions::default()).unwrap();
        assert_eq!(got, expected, "{what}: automatic strategy with {name} hint");
    }
    expected
}

fn uniform(rng: &mut Rng, n: usize, d: usize) -> Array2<f64> {
    Array2::from_shape_fn((n, d), |_| rng.uniform() * 2.0 - 1.0)
}

fn random_hint(rng: &mut Rng, n2: usize, n1: usize) -> Vec<usize> {
    (0..n2).map(|_| rng.below(n1)).collect()
}

fn check_uniform(d: usize, n1: usize, n2: usize, seed: u64) {
    let mut rng = Rng::new(seed);
    let emb_1 = uniform(&mut rng, n1, d);
    let emb_2 = uniform(&mut rng, n2, d);
    let hint = random_hint(&mut rng, n2, n1);
    assert_all_strategies_agree(
        emb_1.view(),
        emb_2.view(),
        &[("random", &hint)],
        &format!("uniform d = {d}"),
    );
}

/// Uniform embeddings from 3 to 180 dimensions, (d, n1, n2) with seeds 21,
/// 22, ...
#[test]
fn uniform_pruned_equals_brute_force() {
    let sizes = [
        (3, 2500, 1300),
        (10, 2300, 1100),
        (60, 2100, 900),
        (180, 2000, 600),
    ];
    for (seed, (d, n1, n2)) in (21..).zip(sizes) {
        check_uniform(d, n1, n2, seed);
    }
}

/// `rows` samples of a torus grid (`nu x nv` points, phase-shifted by
/// `shift`) mapped into d dimensions by fixed smooth periodic functions
/// `a_k cos(m_k u + l_k v + phase_k)` (the same for every call with the same
/// `seed`), plus uniform noise of amplitude `noise`.
fn torus_embedding(
    nu: usize,
    nv: usize,
    shift: f64,
    d: usize,
    seed: u64,
    noise: f64,
) -> Array2<f64> {
    let mut rng = Rng::new(seed);
    let funcs: Vec<(f64, f64, f64, f64)> = (0..d)
        .map(|k| {
            let m = (rng.below(5) as f64) - 2.0;
            let l = (rng.below(5) as f64) - 2.0 + if k % 3 == 0 { 1.0 } else { 0.0 };
            (m, l, rng.uniform() * TAU, 1.0 / (1.0 + k as f64 / 8.0))
        })
        .collect();
    let mut noise_rng = Rng::new(seed ^ 0xABCD ^ (nu * nv) as u64);
    Array2::from_shape_fn((nu * nv, d), |(i, k)| {
        let u = TAU * ((i / nv) as f64 + shift) / nu as f64;
        let v = TAU * ((i % nv) as f64 + shift) / nv as f64;
        let (m, l, phase, a) = funcs[k];
        a * (m * u + l * v + phase).cos() + noise * (noise_rng.uniform() - 0.5)
    })
}

/// Different samplings (`grid_1`, `grid_2`) of the same surface.
fn check_manifold(d: usize, grid_1: (usize, usize), grid_2: (usize, usize)) {
    let emb_1 = torus_embedding(grid_1.0, grid_1.1, 0.0, d, 31, 0.0);
    let emb_2 = torus_embedding(grid_2.0, grid_2.1, 0.37, d, 31, 0.02);
    let (n1, n2) = (emb_1.nrows(), emb_2.nrows());
    let (exact, _) = brute(emb_1.view(), emb_2.view());
    let mut rng = Rng::new(32);
    // A good hint (the answer, perturbed for one query in five), a bad one
    // (shifted by many rows), a random one.
    let good: Vec<usize> = exact
        .iter()
        .map(|&i| if rng.below(5) == 0 { (i + 1) % n1 } else { i })
        .collect();
    let bad: Vec<usize> = exact.iter().map(|&i| (i + n1 / 2) % n1).collect();
    let random = random_hint(&mut rng, n2, n1);
    let got = assert_all_strategies_agree(
        emb_1.view(),
        emb_2.view(),
        &[
            ("exact", &exact),
            ("good", &good),
            ("bad", &bad),
            ("random", &random),
        ],
        &format!("torus manifold d = {d}"),
    );
    // The data is not degenerate: the answers spread over the surface.
    let mut distinct = got.clone();
    distinct.sort_unstable();
    distinct.dedup();
    assert!(
        distinct.len() > n1 / 2,
        "{} distinct answers",
        distinct.len()
    );
}

#[test]
fn manifold_d10_pruned_equals_brute_force() {
    check_manifold(10, (60, 60), (70, 70));
}

#[test]
fn manifold_d60_pruned_equals_brute_force() {
    check_manifold(60, (60, 60), (70, 70));
}

#[test]
fn manifold_d180_pruned_equals_brute_force() {
    check_manifold(180, (40, 50), (45, 50));
}

/// One memory across a sequence of searches like a solver's: slowly moving
/// embeddings of the same width (the remembered partitions are reused), a
/// wider one, an unrelated one (they no longer fit), other row counts, and
/// the first one again: every answer is the brute force's.
#[test]
fn a_search_memory_never_changes_the_answers() {
    let base_1 = torus_embedding(40, 40, 0.0, 24, 5, 0.0);
    let base_2 = torus_embedding(45, 40, 0.21, 24, 5, 0.01);
    let mut steps: Vec<(String, Array2<f64>, Array2<f64>)> = (0..4)
        .map(|t| {
            let drift = 0.02 * t as f64;
            let moved_1 = &base_1 + &torus_embedding(40, 40, 0.0, 24, 9, 0.0).mapv(|v| v * drift);
            let moved_2 = &base_2 + &torus_embedding(45, 40, 0.21, 24, 9, 0.0).mapv(|v| v * drift);
            (format!("drift {drift}"), moved_1, moved_2)
        })
        .collect();
    steps.push((
        "wider".into(),
        torus_embedding(40, 40, 0.0, 30, 5, 0.0),
        torus_embedding(45, 40, 0.21, 30, 5, 0.01),
    ));
    steps.push((
        "unrelated".into(),
        torus_embedding(40, 40, 0.3, 30, 77, 0.05),
        torus_embedding(45, 40, 0.0, 30, 78, 0.05),
    ));
    steps.push((
        "other sizes".into(),
        torus_embedding(30, 40, 0.0, 30, 5, 0.0),
        torus_embedding(35, 40, 0.21, 30, 5, 0.01),
    ));
    steps.push(("first again".into(), base_1.clone(), base_2.clone()));
    let opts = options(Strategy::Pruned);
    let mut memory = SearchMemory::new();
    let mut previous: Option<Vec<usize>> = None;
    for (what, emb_1, emb_2) in &steps {
        let (expected, _) = brute(emb_1.view(), emb_2.view());
        let hint = previous
            .as_ref()
            .filter(|p| p.len() == emb_2.nrows() && p.iter().all(|&i| i < emb_1.nrows()));
        let got = nearest_neighbors_with_memory(
            emb_1.view(),
            emb_2.view(),
            hint.map(|h| h.as_slice()),
            &opts,
            &mut memory,
        )
        .unwrap();
        assert_eq!(got, expected, "{what}");
        previous = Some(got);
    }
}

/// Quantized coordinates: many exact duplicates among the rows of emb_1 and
/// many equal distances; each query gets the smallest index among its
/// equally near rows (checked against the definition for a subset).
#[test]
fn quantized_data_with_ties_keeps_the_smallest_index() {
    let quantize = |e: Array2<f64>, step: f64| e.mapv(|v| (v / step).round() * step);
    let emb_1 = quantize(torus_embedding(50, 50, 0.0, 12, 41, 0.0), 0.25);
    let mut emb_2 = quantize(torus_embedding(60, 55, 0.5, 12, 41, 0.1), 0.25);
    // Some queries equal to rows of emb_1, which are duplicated.
    let (n1, n2) = (emb_1.nrows(), emb_2.nrows());
    for j in (0..n2).step_by(7) {
        let src = emb_1.row((j * 13) % n1).to_owned();
        emb_2.row_mut(j).assign(&src);
    }
    let mut rng = Rng::new(42);
    let hint = random_hint(&mut rng, n2, n1);
    let got = assert_all_strategies_agree(
        emb_1.view(),
        emb_2.view(),
        &[("random", &hint)],
        "quantized",
    );
    let mut tied_queries = 0;
    for j in (0..n2).step_by(11) {
        let q = emb_2.row(j).to_vec();
        let dists: Vec<f64> = (0..n1)
            .map(|i| squared_distance(&emb_1.row(i).to_vec(), &q))
            .collect();
        let best = dists.iter().copied().fold(f64::INFINITY, f64::min);
        let first = dists.iter().position(|&v| v == best).unwrap();
        assert_eq!(got[j], first, "query {j}");
        if dists.iter().filter(|&&v| v == best).count() > 1 {
            tied_queries += 1;
        }
    }
    // The test exercises the tie rule.
    assert!(tied_queries > 50, "only {tied_queries} queries with ties");
}

/// Every row equal: one ball of radius 0 holding ties everywhere.
#[test]
fn identical_rows_give_index_zero() {
    let emb_1 = Array2::from_elem((2100, 16), 0.5);
    let emb_2 = Array2::from_shape_fn((700, 16), |(j, _)| j as f64 * 1e-3);
    let opts = options(Strategy::Pruned);
    assert_eq!(
        nearest_neighbors_with(emb_1.view(), emb_2.view(), &opts).unwrap(),
        vec![0; 700]
    );
}

/// Huge and tiny magnitudes: the bounds must neither overflow nor lose
/// the absolute margins to underflow.
#[test]
fn extreme_magnitudes_stay_exact() {
    for scale in [1e-160, 1e-30, 1e30, 1e120] {
        let emb_1 = torus_embedding(30, 40, 0.0, 8, 51, 0.0).mapv(|v| v * scale);
        let emb_2 = torus_embedding(25, 30, 0.3, 8, 51, 0.05).mapv(|v| v * scale);
        assert_all_strategies_agree(emb_1.view(), emb_2.view(), &[], &format!("scale {scale:e}"));
    }
}

/// A wide offset of all rows: large norms make the GEMM bounds loose and
/// the f32 scan keep many candidates, still exactly re-ranked.
#[test]
fn large_common_offset_stays_exact() {
    let emb_1 = torus_embedding(40, 50, 0.0, 20, 61, 0.0).mapv(|v| v + 1e4);
    let emb_2 = torus_embedding(45, 45, 0.4, 20, 61, 0.01).mapv(|v| v + 1e4);
    assert_all_strategies_agree(emb_1.view(), emb_2.view(), &[], "offset 1e4");
}

#[test]
fn bad_hints_are_typed_errors() {
    let mut rng = Rng::new(71);
    let emb_1 = uniform(&mut rng, 50, 6);
    let emb_2 = uniform(&mut rng, 20, 6);
    let short = vec![0usize; 19];
    assert!(matches!(
        nearest_neighbors_with_hint(
            emb_1.view(),
            emb_2.view(),
            Some(&short),
            &KnnOptions::default()
        ),
        Err(SpectralError::ShapeMismatch(_))
    ));
    let mut out_of_range = vec![0usize; 20];
    out_of_range[13] = 50;
    let err = nearest_neighbors_with_hint(
        emb_1.view(),
        emb_2.view(),
        Some(&out_of_range),
        &KnnOptions::default(),
    )
    .unwrap_err();
    assert!(
        matches!(
            err,
            SpectralError::IndexOutOfRange {
                index: 50,
                n_vertices: 50,
                ..
            }
        ),
        "{err}"
    );
    assert!(err.to_string().contains("entry 13"), "{err}");
    // No hint is the plain search.
    assert_eq!(
        nearest_neighbors_with_hint(emb_1.view(), emb_2.view(), None, &KnnOptions::default())
            .unwrap(),
        nearest_neighbors(emb_1.view(), emb_2.view()).unwrap()
    );
}

/// The K = 60 eigenbasis of a FAUST_r shape (preprocessed, cotan) and its
/// ground-truth template ids (`corres/NAME.vts`, 0-based).
fn faust_basis(name: &str, k: usize) -> (Array2<f64>, Vec<usize>) {
    let mesh = fm_test_support::shared_mesh(&format!("data/faust_r/{name}.off"));
    let pre = fm_mesh::preprocess::preprocess(&mesh, &Default::default()).unwrap();
    assert_eq!(
        pre.mesh.n_vertices(),
        pre.n_original,
        "{name}: no vertex dropped"
    );
    let laplacian = fm_mesh::laplacian::cotan_laplacian(&pre.mesh);
    let basis = fm_spectral::eigen::eigen_basis(&laplacian, k, &Default::default()).unwrap();
    let vts_path = fm_test_support::shared_path(&format!("data/faust_r/corres/{name}.vts"));
    let vts = fm_test_support::read_text(&vts_path);
    let gt = vts
        .lines()
        .map(|l| l.trim().parse::<usize>().unwrap() - 1)
        .collect();
    (basis.vectors, gt)
}

/// Real spectral embeddings (FAUST_r 041 -> 051, k = 60 and its first 30
/// columns, Phi_2 columns sign-fixed to Phi_1 through the ground truth).
#[test]
fn faust_spectral_embeddings_pruned_equals_brute_force() {
    let k = 60;
    let ((phi_1, gt_1), (phi_2, gt_2)) = rayon::join(
        || faust_basis("tr_reg_041", k),
        || faust_basis("tr_reg_051", k),
    );
    let mut phi_2 = phi_2;
    fm_test_support::align_column_signs(phi_1.view(), &mut phi_2, (&gt_1, &gt_2));
    for width in [30, 60] {
        let emb_1 = phi_1.slice(s![.., ..width]);
        let emb_2 = phi_2.slice(s![.., ..width]);
        let mut rng = Rng::new(81 + width as u64);
        let random = random_hint(&mut rng, emb_2.nrows(), emb_1.nrows());
        let (exact, _) = brute(emb_1, emb_2);
        let shifted: Vec<usize> = exact.iter().map(|&i| (i + 1) % emb_1.nrows()).collect();
        for (strategy, hint) in [
            (Strategy::Pruned, None),
            (Strategy::Pruned, Some(&random)),
            (Strategy::Pruned, Some(&shifted)),
            (Strategy::Auto, None),
            (Strategy::Auto, Some(&random)),
        ] {
            let got = nearest_neighbors_with_hint(
                emb_1,
                emb_2,
                hint.map(|h| h.as_slice()),
                &options(strategy),
            )
            .unwrap();
            assert_eq!(
                got,
                exact,
                "k = {width}, {strategy:?}, hint {}",
                hint.is_some()
            );
        }
        // Both directions.
        let (exact_12, _) = brute(emb_2, emb_1);
        let got_12 = nearest_neighbors_with(emb_2, emb_1, &options(Strategy::Pruned)).unwrap();
        assert_eq!(got_12, exact_12, "k = {width}, 1 -> 2");
    }
}
