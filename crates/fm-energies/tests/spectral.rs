//! Embedding blocks: stacking, block energies, spectral and primal blocks.

mod common;

use common::{random_basis, Rng};
use fm_energies::fmap_update::fmap_single;
use fm_energies::spectral::{
    block_energy, primal_block, spectral_blocks_21, stack_blocks, try_block_energy, EmbeddingBlock,
    SpectralTerms,
};
use fm_energies::EnergyError;
use ndarray::{Array2, ArrayView2};

/// `sum_j ||emb_2[j] - emb_1[p2p[j]]||^2`, the obvious way.
fn naive_energy(emb_1: ArrayView2<f64>, emb_2: ArrayView2<f64>, p2p_21: &[usize]) -> f64 {
    let mut total = 0.0;
    for j in 0..emb_2.nrows() {
        for c in 0..emb_2.ncols() {
            let d = emb_2[[j, c]] - emb_1[[p2p_21[j], c]];
            total += d * d;
        }
    }
    total
}

fn random_block(
    rng: &mut Rng,
    name: &'static str,
    n1: usize,
    n2: usize,
    d: usize,
    weight: f64,
) -> EmbeddingBlock {
    EmbeddingBlock {
        name,
        emb_1: rng.matrix(n1, d),
        emb_2: rng.matrix(n2, d),
        weight,
    }
}

#[test]
fn stacked_energy_is_the_weighted_sum_of_block_energies() {
    let mut rng = Rng::new(1);
    let (n1, n2) = (37, 23);
    let blocks = vec![
        random_block(&mut rng, "a", n1, n2, 5, 0.3),
        random_block(&mut rng, "b", n1, n2, 2, 7.0),
        random_block(&mut rng, "c", n1, n2, 9, 0.0),
        random_block(&mut rng, "d", n1, n2, 1, 1e-3),
    ];
    let (e1, e2) = stack_blocks(&blocks).unwrap();
    assert_eq!(e1.dim(), (n1, 17));
    assert_eq!(e2.dim(), (n2, 17));
    for trial in 0..5 {
        let p2p = rng.map(n2, n1);
        let stacked = naive_energy(e1.view(), e2.view(), &p2p);
        let weighted: f64 = blocks
            .iter()
            .map(|b| b.weight * naive_energy(b.emb_1.view(), b.emb_2.view(), &p2p))
            .sum();
        let by_blocks: f64 = blocks.iter().map(|b| block_energy(b, &p2p)).sum();
        let close = |e: f64| (e - weighted).abs() <= 1e-12 * weighted.max(1.0);
        assert!(close(stacked), "trial {trial}: {stacked} vs {weighted}");
        assert!(close(by_blocks), "trial {trial}: {by_blocks} vs {weighted}");
    }
}

#[test]
fn stack_blocks_rejects_inconsistent_blocks() {
    let mut rng = Rng::new(2);
    assert!(matches!(
        stack_blocks(&[]),
        Err(EnergyError::InvalidParameter(_))
    ));
    let bad_width = EmbeddingBlock {
        name: "w",
        emb_1: rng.matrix(4, 3),
        emb_2: rng.matrix(5, 2),
        weight: 1.0,
    };
    assert!(matches!(
        stack_blocks(&[bad_width]),
        Err(EnergyError::ShapeMismatch(_))
    ));
    let a = random_block(&mut rng, "a", 4, 5, 2, 1.0);
    let b = random_block(&mut rng, "b", 6, 5, 2, 1.0);
    assert!(matches!(
        stack_blocks(&[a.clone(), b]),
        Err(EnergyError::ShapeMismatch(_))
    ));
    let negative = EmbeddingBlock {
        weight: -1.0,
        ..a.clone()
    };
    assert!(matches!(
        stack_blocks(&[negative]),
        Err(EnergyError::InvalidParameter(_))
    ));
    // block_energy: a map too short, or pointing outside S1, gives NaN / an error.
    assert!(block_energy(&a, &[0, 1]).is_nan());
    assert!(matches!(
        try_block_energy(&a, &[0, 1, 2, 3, 4]),
        Err(EnergyError::IndexOutOfRange {
            index: 4,
            position: 4,
            ..
        })
    ));
}

/// S1 = S2 with its vertices reordered; full, independent A-orthonormal
/// bases; the exact C of the true map: every spectral energy vanishes at
/// the true map, and the stacked nearest neighbour recovers it.
#[test]
fn spectral_blocks_vanish_at_the_true_map_and_nn_recovers_it() {
    let mut rng = Rng::new(3);
    let n = 30;
    let mass_2: Vec<f64> = (0..n)
        .map(|_| 0.5 + 0.5 * (rng.symmetric() + 1.0))
        .collect();
    let p2p_21 = rng.permutation(n); // vertex j of S2 is vertex p2p_21[j] of S1
    let p2p_12 = fm_test_support::inverse_permutation(&p2p_21);
    // The permutation is an isometry of the masses: A_1[i] = A_2[p2p_12[i]].
    let mass_1: Vec<f64> = p2p_12.iter().map(|&j| mass_2[j]).collect();
    let phi_1 = random_basis(&mut rng, &mass_1, n);
    let phi_2 = random_basis(&mut rng, &mass_2, n);
    let c_12 = fmap_single(&p2p_21, phi_1.view(), phi_2.view(), &mass_2).unwrap();
    let c_21 = fmap_single(&p2p_12, phi_2.view(), phi_1.view(), &mass_1).unwrap();
    let evals: Vec<f64> = (0..n).map(|i| i as f64 * 0.1).collect();
    let terms = SpectralTerms {
        couple: 1.0,
        orth_couple: 0.5,
        bijective: 2.0,
        conformal: 0.0,
        descriptor: 0.0,
        normalize_terms: true,
        global_reweight: 0.25,
    };
    let (bases, fmaps) = ((phi_1.view(), phi_2.view()), (c_12.view(), c_21.view()));
    let blocks = spectral_blocks_21(&terms, bases, (&evals, &evals), fmaps, None).unwrap();
    let names: Vec<_> = blocks.iter().map(|b| b.name).collect();
    assert_eq!(names, ["orth_coupling", "coupling", "bijectivity"]);
    let scale = 0.25f64 * 0.25 / n as f64;
    let expected = [0.5 * scale, scale, 2.0 * scale];
    for (b, w) in blocks.iter().zip(expected) {
        assert!(
            (b.weight - w).abs() < 1e-15,
            "{}: weight {} vs {w}",
            b.name,
            b.weight
        );
        // Rows of the embeddings have norm ~1/sqrt(area), so 1e-18 is rounding.
        let e = block_energy(b, &p2p_21);
        assert!(e < 1e-18, "{} energy at the true map: {e}", b.name);
        // ... and not at a wrong map.
        let wrong: Vec<usize> = p2p_21.iter().map(|&i| (i + 1) % n).collect();
        assert!(block_energy(b, &wrong) > 1e-3 * b.weight, "{}", b.name);
    }
    let (e1, e2) = stack_blocks(&blocks).unwrap();
    let recovered = fm_spectral::knn::nearest_neighbors(e1.view(), e2.view()).unwrap();
    assert_eq!(recovered, p2p_21);
}

/// The conformal block's energy at the identity of one shape with C = I is
/// zero, and its weight follows normalize / global_reweight, as the
/// descriptors' weight does.
#[test]
fn conformal_and_descriptor_blocks_have_the_documented_weights() {
    let mut rng = Rng::new(4);
    let (n, k, p) = (20, 6, 4);
    let mass: Vec<f64> = vec![0.05; n];
    let phi = random_basis(&mut rng, &mass, k);
    let evals: Vec<f64> = (0..k).map(|i| i as f64).collect();
    let identity = Array2::<f64>::eye(k);
    let d_1 = rng.matrix(k, p);
    let terms = SpectralTerms {
        couple: 0.0,
        orth_couple: 0.0,
        bijective: 0.0,
        conformal: 3.0,
        descriptor: 5.0,
        normalize_terms: true,
        global_reweight: 2.0,
    };
    // The blocks of the self-map with `C_12 = C_21 = c`.
    let blocks_at = |c: &Array2<f64>, descriptors| {
        let (phi, c) = (phi.view(), c.view());
        spectral_blocks_21(&terms, (phi, phi), (&evals, &evals), (c, c), descriptors)
    };
    let blocks = blocks_at(&identity, Some((d_1.view(), d_1.view()))).unwrap();
    assert_eq!(blocks.len(), 2);
    let id: Vec<usize> = (0..n).collect();
    assert_eq!(blocks[0].name, "conformal");
    assert!((blocks[0].weight - 3.0 * 4.0 / k as f64).abs() < 1e-14);
    assert!(block_energy(&blocks[0], &id) < 1e-20);
    assert_eq!(blocks[1].name, "descriptors");
    // Divided by k (docs/algorithm.md), not by p (the reference).
    assert!((blocks[1].weight - 5.0 * 4.0 / k as f64).abs() < 1e-14);
    assert_eq!(blocks[1].emb_1.dim(), (n, p));
    // A C that does not commute with Lambda has a positive conformal energy.
    let mut c = identity.clone();
    c[[1, 2]] = 0.5;
    let blocks = blocks_at(&c, Some((d_1.view(), d_1.view()))).unwrap();
    assert!(block_energy(&blocks[0], &id) > 1e-3);
    // The descriptor term without descriptors is an error, not a panic.
    assert!(blocks_at(&c, None).is_err());
    // A C of the wrong shape too.
    let wrong = Array2::<f64>::eye(k + 1);
    assert!(matches!(
        spectral_blocks_21(
            &terms,
            (phi.view(), phi.view()),
            (&evals, &evals),
            (wrong.view(), c.view()),
            None,
        ),
        Err(EnergyError::ShapeMismatch(_))
    ));
}

#[test]
fn primal_block_weight_is_couple_times_gamma_squared_over_the_area_norm() {
    let mut rng = Rng::new(5);
    let (n1, n2) = (15, 11);
    let x_1 = rng.matrix(n1, 3);
    let y_21 = rng.matrix(n2, 3);
    let mass_2: Vec<f64> = (0..n2).map(|_| 0.1 + 0.05 * rng.symmetric()).collect();
    let p2p = rng.map(n2, n1);
    let (couple, gamma) = (0.7, 0.3);
    let area_norm: f64 = (0..n2)
        .map(|j| mass_2[j] * (0..3).map(|c| y_21[[j, c]] * y_21[[j, c]]).sum::<f64>())
        .sum();
    let raw = naive_energy(x_1.view(), y_21.view(), &p2p);
    let normalized = primal_block(x_1.view(), y_21.view(), &mass_2, couple, true, gamma).unwrap();
    let (e1, e2) = stack_blocks(std::slice::from_ref(&normalized)).unwrap();
    let expected = couple * gamma * gamma * raw / area_norm;
    assert!((naive_energy(e1.view(), e2.view(), &p2p) - expected).abs() < 1e-12 * expected);
    let plain = primal_block(x_1.view(), y_21.view(), &mass_2, couple, false, gamma).unwrap();
    assert!((block_energy(&plain, &p2p) - couple * gamma * gamma * raw).abs() < 1e-12 * raw);
    // Shape errors.
    assert!(primal_block(x_1.view(), y_21.view(), &mass_2[1..], couple, true, gamma).is_err());
    let zero = Array2::<f64>::zeros((n2, 3));
    assert!(matches!(
        primal_block(x_1.view(), zero.view(), &mass_2, couple, true, gamma),
        Err(EnergyError::Numerical(_))
    ));
}
