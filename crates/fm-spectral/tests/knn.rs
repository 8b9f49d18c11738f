//! Nearest neighbours against the definition: a naive double loop.

use fm_spectral::knn::{
    nearest_neighbors, nearest_neighbors_3d, nearest_neighbors_with,
    nearest_neighbors_with_distances, squared_distance, KnnOptions, Precision, Strategy,
};
use fm_spectral::SpectralError;
use fm_test_support::Rng;
use ndarray::Array2;

fn naive(emb_1: &Array2<f64>, emb_2: &Array2<f64>) -> Vec<usize> {
    emb_2
        .rows()
        .into_iter()
        .map(|q| {
            let q = q.to_vec();
            let mut best = (f64::INFINITY, 0);
            for (i, x) in emb_1.rows().into_iter().enumerate() {
                let dist = squared_distance(&x.to_vec(), &q);
                if dist < best.0 {
                    best = (dist, i);
                }
            }
            best.1
        })
        .collect()
}

/// Random data with exact duplicates in emb_1 (ties), queries equal to some
/// emb_1 rows, and quantized coordinates (many equal distances).
fn tie_heavy_data(rng: &mut Rng, n1: usize, n2: usize, d: usize) -> (Array2<f64>, Array2<f64>) {
    let mut emb_1 = Array2::from_shape_fn((n1, d), |_| rng.uniform() * 2.0 - 1.0);
    // Rows 0..n1/5 duplicated later in the array: ties must go to the first.
    for i in 0..n1 / 5 {
        let target = n1 - 1 - i;
        let src = emb_1.row(i).to_owned();
        emb_1.row_mut(target).assign(&src);
    }
    // A quantized block: coordinates on a coarse grid give exact ties.
    for i in n1 / 5..(2 * n1 / 5) {
        for k in 0..d {
            emb_1[[i, k]] = (rng.below(3) as f64) * 0.5;
        }
    }
    let mut emb_2 = Array2::from_shape_fn((n2, d), |_| rng.uniform() * 2.0 - 1.0);
    for j in 0..n2 {
        match j % 4 {
            0 => {
                let src = emb_1.row(rng.below(n1)).to_owned();
                emb_2.row_mut(j).assign(&src);
            }
            1 => {
                for k in 0..d {
                    emb_2[[j, k]] = (rng.below(3) as f64) * 0.5 + 0.25;
                }
            }
            _ => {}
        }
    }
    (emb_1, emb_2)
}

fn check_against_naive(d: usize, n1: usize, n2: usize, seed: u64) {
    let mut rng = Rng::new(seed);
    let (emb_1, emb_2) = tie_heavy_data(&mut rng, n1, n2, d);
    let expected = naive(&emb_1, &emb_2);
    for precision in [Precision::F64, Precision::F32Rerank] {
        for tile_rows in [0, 7, 64] {
            let options = KnnOptions {
                precision,
                tile_rows,
                strategy: Strategy::BruteForce,
                ..KnnOptions::default()
            };
            let got = nearest_neighbors_with(emb_1.view(), emb_2.view(), &options).unwrap();
            assert_eq!(
                got, expected,
                "d = {d}, {precision:?}, tile_rows = {tile_rows}"
            );
        }
        // Cluster-pruned: default ball sizes, tiny balls (many of them), and
        // the automatic choice.
        for (strategy, cluster_rows) in [
            (Strategy::Pruned, 0),
            (Strategy::Pruned, 5),
            (Strategy::Auto, 0),
        ] {
            let options = KnnOptions {
                precision,
                strategy,
                cluster_rows,
                ..KnnOptions::default()
            };
            let got = nearest_neighbors_with(emb_1.view(), emb_2.view(), &options).unwrap();
            assert_eq!(
                got, expected,
                "d = {d}, {precision:?}, {strategy:?}, cluster_rows = {cluster_rows}"
            );
        }
    }
    let (p2p, dist) =
        nearest_neighbors_with_distances(emb_1.view(), emb_2.view(), &KnnOptions::default())
            .unwrap();
    for (j, (&i, &dd)) in p2p.iter().zip(&dist).enumerate() {
        let exact = squared_distance(&emb_1.row(i).to_vec(), &emb_2.row(j).to_vec());
        assert_eq!(dd, exact);
    }
}

/// Dimensions from 1 to 180, with (d, n1, n2, seed) rows.
#[test]
fn matches_naive_loop() {
    for (d, n1, n2, seed) in [
        (1, 300, 257, 1),
        (3, 500, 333, 2),
        (7, 400, 517, 3),
        (60, 2500, 300, 4),
        (180, 700, 260, 5),
    ] {
        check_against_naive(d, n1, n2, seed);
    }
}

/// Near-ties that f32 cannot separate: rows differing by one f64 ulp-scale
/// perturbation must still be ranked as in f64.
#[test]
fn f32_rerank_separates_what_f32_cannot() {
    let mut rng = Rng::new(11);
    let (n1, d) = (200, 40);
    let base = Array2::from_shape_fn((1, d), |_| rng.uniform() * 10.0);
    let mut emb_1 = Array2::zeros((n1, d));
    for i in 0..n1 {
        for k in 0..d {
            // 1e-9 relative perturbations: far below f32 resolution.
            emb_1[[i, k]] = base[[0, k]] + 1e-9 * rng.uniform();
        }
    }
    let emb_2 = Array2::from_shape_fn((50, d), |(_, k)| base[[0, k]] + 1e-9 * rng.uniform());
    let expected = naive(&emb_1, &emb_2);
    let options = KnnOptions {
        precision: Precision::F32Rerank,
        tile_rows: 16,
        ..KnnOptions::default()
    };
    let got = nearest_neighbors_with(emb_1.view(), emb_2.view(), &options).unwrap();
    assert_eq!(got, expected);
    // The answers are not all the same row: the test does discriminate.
    assert!(expected.iter().any(|&i| i != expected[0]));
}

#[test]
fn large_offsets_fall_back_and_stay_exact() {
    let mut rng = Rng::new(12);
    let emb_1 = Array2::from_shape_fn((120, 9), |_| 1e20 * (rng.uniform() - 0.5));
    let emb_2 = Array2::from_shape_fn((40, 9), |_| 1e20 * (rng.uniform() - 0.5));
    let got = nearest_neighbors(emb_1.view(), emb_2.view()).unwrap();
    assert_eq!(got, naive(&emb_1, &emb_2));
}

#[test]
fn all_identical_points_give_index_zero() {
    let emb_1 = Array2::from_elem((100, 3), 0.5);
    let emb_2 = Array2::from_elem((10, 3), 0.25);
    assert_eq!(
        nearest_neighbors(emb_1.view(), emb_2.view()).unwrap(),
        vec![0; 10]
    );
    let emb_1 = Array2::from_elem((100, 20), 0.5);
    let emb_2 = Array2::from_elem((10, 20), 0.25);
    assert_eq!(
        nearest_neighbors(emb_1.view(), emb_2.view()).unwrap(),
        vec![0; 10]
    );
}

#[test]
fn three_d_api_matches_naive() {
    let mut rng = Rng::new(13);
    let (emb_1, emb_2) = tie_heavy_data(&mut rng, 400, 300, 3);
    let to_points = |e: &Array2<f64>| -> Vec<[f64; 3]> {
        e.rows().into_iter().map(|r| [r[0], r[1], r[2]]).collect()
    };
    let got = nearest_neighbors_3d(&to_points(&emb_1), &to_points(&emb_2)).unwrap();
    assert_eq!(got, naive(&emb_1, &emb_2));
}

#[test]
fn non_contiguous_views_are_accepted() {
    let mut rng = Rng::new(14);
    let big_1 = Array2::from_shape_fn((150, 30), |_| rng.uniform());
    let big_2 = Array2::from_shape_fn((30, 90), |_| rng.uniform());
    let emb_1 = big_1.slice(ndarray::s![.., ..12]);
    let emb_2 = big_2.t();
    let emb_2 = emb_2.slice(ndarray::s![.., ..12]);
    let got = nearest_neighbors(emb_1, emb_2).unwrap();
    assert_eq!(got, naive(&emb_1.to_owned(), &emb_2.to_owned()));
}

#[test]
fn bad_input_is_a_typed_error() {
    let a = Array2::<f64>::zeros((5, 4));
    let b = Array2::<f64>::zeros((3, 5));
    assert!(matches!(
        nearest_neighbors(a.view(), b.view()),
        Err(SpectralError::ShapeMismatch(_))
    ));
    let empty = Array2::<f64>::zeros((0, 4));
    assert!(matches!(
        nearest_neighbors(empty.view(), a.view()),
        Err(SpectralError::InvalidSize(_))
    ));
    let mut nan = a.clone();
    nan[[2, 1]] = f64::NAN;
    let err = nearest_neighbors(a.view(), nan.view()).unwrap_err();
    assert!(err.to_string().contains("emb_2[2, 1]"), "{err}");
    assert!(nearest_neighbors_3d(&[], &[[0.0; 3]]).is_err());
    assert!(nearest_neighbors_3d(&[[0.0, f64::INFINITY, 0.0]], &[[0.0; 3]]).is_err());
    // No queries: an empty map, not an error.
    assert_eq!(
        nearest_neighbors(a.view(), empty.view()).unwrap(),
        Vec::<usize>::new()
    );
}
