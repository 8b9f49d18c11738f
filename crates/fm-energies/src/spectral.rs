//! Energies of the pointwise-map update as nearest-neighbour embeddings
//! (docs/algorithm.md sections 2 and 5).
//!
//! Every energy used to update `p2p_21` reads
//! `weight * sum_j ||emb_2[j] - emb_1[p2p_21[j]]||^2`, so its minimizer over
//! `p2p_21` is, for each row of `emb_2`, the nearest row of `emb_1`. Energies
//! add by concatenating columns, each block scaled by `sqrt(weight)`
//! ([`stack_blocks`]); feed the result to
//! `fm_spectral::knn::nearest_neighbors(emb_1.view(), emb_2.view())`.
//!
//! Weights are kept on the blocks (not baked into the embeddings) so the
//! energy of each term can be logged ([`block_energy`]).

use crate::check;
use crate::EnergyError;
use ndarray::{concatenate, Array2, ArrayView2, Axis};

/// One block of a nearest-neighbour embedding: the energy
/// `weight * sum_j ||emb_2[j] - emb_1[p2p_21[j]]||^2`.
#[derive(Debug, Clone, PartialEq)]
pub struct EmbeddingBlock {
    /// What the block is (`"coupling"`, `"orth_coupling"`, `"bijectivity"`,
    /// `"conformal"`, `"descriptors"`, `"primal_coupling"`,
    /// `"primal_bijectivity"`), for logs.
    pub name: &'static str,
    /// Embedding of S1's vertices, n1 x d.
    pub emb_1: Array2<f64>,
    /// Embedding of S2's vertices, n2 x d (same d as `emb_1`).
    pub emb_2: Array2<f64>,
    /// The block's weight (>= 0); the stacked embedding scales it by `sqrt(weight)`.
    pub weight: f64,
}

impl EmbeddingBlock {
    /// `emb_1` and `emb_2` have the same width d; `what` names the caller.
    fn check_widths(&self, what: &str) -> Result<(), EnergyError> {
        if self.emb_1.ncols() != self.emb_2.ncols() {
            return Err(EnergyError::ShapeMismatch(format!(
                "{what}: block '{}' has emb_1 of width {} but emb_2 of width {}",
                self.name,
                self.emb_1.ncols(),
                self.emb_2.ncols()
            )));
        }
        Ok(())
    }
}

/// Concatenate the blocks' columns, each block scaled by `sqrt(weight)`.
///
/// Returns `(emb_1, emb_2)`: n1 x D and n2 x D with D the sum of the block
/// widths, such that `sum_j ||emb_2[j] - emb_1[p2p_21[j]]||^2` equals the sum
/// of the blocks' [`block_energy`]. Feed them to
/// `fm_spectral::knn::nearest_neighbors(emb_1.view(), emb_2.view())`, which
/// returns `p2p_21` (n2 entries, vertex of S1 for each vertex of S2).
///
/// Errors: no block, a block whose `emb_1`/`emb_2` widths differ, blocks with
/// different row counts, or a negative / non-finite weight.
pub fn stack_blocks(blocks: &[EmbeddingBlock]) -> Result<(Array2<f64>, Array2<f64>), EnergyError> {
    let first = blocks.first().ok_or_else(|| {
        EnergyError::InvalidParameter(
            "stack_blocks: no embedding block (every term has weight 0?)".into(),
        )
    })?;
    let (n1, n2) = (first.emb_1.nrows(), first.emb_2.nrows());
    for b in blocks {
        check::weight(
            &format!("stack_blocks: weight of block '{}'", b.name),
            b.weight,
        )?;
        b.check_widths("stack_blocks")?;
        if b.emb_1.nrows() != n1 || b.emb_2.nrows() != n2 {
            return Err(EnergyError::ShapeMismatch(format!(
                "stack_blocks: block '{}' is {} / {} rows but block '{}' is {n1} / {n2} (emb_1 n1 rows, emb_2 n2 rows)",
                b.name,
                b.emb_1.nrows(),
                b.emb_2.nrows(),
                first.name
            )));
        }
    }
    let scaled = |pick: fn(&EmbeddingBlock) -> &Array2<f64>| -> Array2<f64> {
        let parts: Vec<Array2<f64>> = blocks.iter().map(|b| pick(b) * b.weight.sqrt()).collect();
        let views: Vec<_> = parts.iter().map(|p| p.view()).collect();
        concatenate(Axis(1), &views).expect("row counts checked above")
    };
    Ok((scaled(|b| &b.emb_1), scaled(|b| &b.emb_2)))
}

/// `weight * sum_j ||emb_2[j] - emb_1[p2p_21[j]]||^2`, for logging.
///
/// `p2p_21`: n2 entries, vertex of S1 for each vertex of S2. Returns NaN when
/// the map does not fit the block (use [`try_block_energy`] for the reason).
pub fn block_energy(block: &EmbeddingBlock, p2p_21: &[usize]) -> f64 {
    try_block_energy(block, p2p_21).unwrap_or(f64::NAN)
}

/// [`block_energy`] with an error when `p2p_21` does not have n2 entries below n1.
pub fn try_block_energy(block: &EmbeddingBlock, p2p_21: &[usize]) -> Result<f64, EnergyError> {
    check::map(
        "block_energy: p2p_21",
        p2p_21,
        block.emb_2.nrows(),
        block.emb_1.nrows(),
    )?;
    block.check_widths("block_energy")?;
    let sum: f64 = block
        .emb_2
        .rows()
        .into_iter()
        .zip(p2p_21)
        .map(|(row_2, &i)| {
            row_2
                .iter()
                .zip(block.emb_1.row(i))
                .map(|(a, b)| (a - b) * (a - b))
                .sum::<f64>()
        })
        .sum();
    Ok(block.weight * sum)
}

/// Weights of the spectral energies (docs/algorithm.md section 2).
///
/// A block's weight is `term weight * global_reweight^2`, divided by its width
/// when `normalize_terms` is set:
/// - `global_reweight` multiplies the *embeddings* (as the reference's
///   `get_spectral_embeddings_21` does, and docs/algorithm.md's "multiplies all
///   spectral blocks"), so it enters the energy squared: 0.25 gives 1/16;
/// - `normalize_terms` divides each embedding by `sqrt(k)`, k its width
///   (k1 for coupling, k2 for orthogonal coupling, bijectivity and
///   conformal). The descriptor block (width p, the number of descriptors) is
///   also divided by `sqrt(k)` (k = k2), as docs/algorithm.md says for every
///   spectral block; the reference's `descriptor_emb` divides it by `sqrt(p)`
///   instead (no preset uses descriptors).
///
/// In the reference `orth_coupling` is a switch that adds the orthogonal
/// coupling block with the *coupling* weight; here it is a weight of its own:
/// set `orth_couple = couple` to reproduce it (presets with "orthogonal
/// coupling: yes" in docs/algorithm.md's table use both blocks).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SpectralTerms {
    /// Coupling `||Phi_2 C_12 - Pi_21 Phi_1||^2_{A_2}`: emb_1 `Phi_1`, emb_2 `Phi_2 C_12`.
    pub couple: f64,
    /// Orthogonal (ZoomOut) coupling: emb_1 `Phi_1 C_12^T`, emb_2 `Phi_2`.
    pub orth_couple: f64,
    /// Bijectivity `||Pi_21 Phi_1 C_21 - Phi_2||^2`: emb_1 `Phi_1 C_21`, emb_2 `Phi_2`.
    pub bijective: f64,
    /// Laplacian commutativity: emb_1 `Phi_1 Lambda_1 C_12^T`, emb_2 `Phi_2 Lambda_2`.
    pub conformal: f64,
    /// Descriptor preservation: emb_1 `Phi_1 D_1`, emb_2 `Phi_2 D_2` (projected descriptors).
    pub descriptor: f64,
    /// Divide each block's embedding by the square root of its width.
    pub normalize_terms: bool,
    /// Factor multiplying every spectral embedding (its square multiplies the weights).
    pub global_reweight: f64,
}

impl Default for SpectralTerms {
    /// The weights of the smooth presets (docs/algorithm.md table, reference v1):
    /// coupling 1, bijectivity 1, no orthogonal coupling, conformal or
    /// descriptor term, `normalize_terms`, global reweight 0.25.
    fn default() -> Self {
        SpectralTerms {
            couple: 1.0,
            orth_couple: 0.0,
            bijective: 1.0,
            conformal: 0.0,
            descriptor: 0.0,
            normalize_terms: true,
            global_reweight: 0.25,
        }
    }
}

/// The spectral blocks for updating `p2p_21` (docs/algorithm.md section 2).
///
/// - `phi_1`: n1 x k1, `phi_2`: n2 x k2, the bases truncated to the current size;
/// - `evals_1`: k1, `evals_2`: k2 eigenvalues (read only by the conformal term);
/// - `c_12`: k2 x k1 (from `p2p_21`), `c_21`: k1 x k2 (from `p2p_12`;
///   read only by the bijectivity term);
/// - `descriptors`: `(D_1, D_2)`, k1 x p and k2 x p, the descriptors already
///   projected on the bases (`Phi^T A f`); read only by the descriptor term.
///
/// Zero-weight terms are omitted (a zero `global_reweight` omits all). For
/// `p2p_12` call with the roles of the shapes swapped (`(phi_2, phi_1)`,
/// ..., `(c_21, c_12)`).
pub fn spectral_blocks_21(
    terms: &SpectralTerms,
    (phi_1, phi_2): (ArrayView2<f64>, ArrayView2<f64>),
    (evals_1, evals_2): (&[f64], &[f64]),
    (c_12, c_21): (ArrayView2<f64>, ArrayView2<f64>),
    descriptors: Option<(ArrayView2<f64>, ArrayView2<f64>)>,
) -> Result<Vec<EmbeddingBlock>, EnergyError> {
    let (k1, k2) = (phi_1.ncols(), phi_2.ncols());
    for (what, w) in [
        ("SpectralTerms.couple", terms.couple),
        ("SpectralTerms.orth_couple", terms.orth_couple),
        ("SpectralTerms.bijective", terms.bijective),
        ("SpectralTerms.conformal", terms.conformal),
        ("SpectralTerms.descriptor", terms.descriptor),
    ] {
        check::weight(what, w)?;
    }
    if !terms.global_reweight.is_finite() {
        return Err(EnergyError::InvalidParameter(format!(
            "SpectralTerms.global_reweight = {} must be finite",
            terms.global_reweight
        )));
    }
    let global = terms.global_reweight * terms.global_reweight;
    let block_weight = |w: f64, width: usize| {
        if terms.normalize_terms {
            w * global / width.max(1) as f64
        } else {
            w * global
        }
    };
    let active = |w: f64| w > 0.0 && global > 0.0;
    let uses_c12 = active(terms.couple) || active(terms.orth_couple) || active(terms.conformal);
    if uses_c12 {
        check::shape(
            "spectral_blocks_21: c_12 (k2 x k1)",
            &c_12,
            Some(k2),
            Some(k1),
        )?;
    }
    let mut blocks = Vec::new();
    if active(terms.orth_couple) {
        blocks.push(EmbeddingBlock {
            name: "orth_coupling",
            emb_1: check::matmul(phi_1, c_12.t()),
            emb_2: phi_2.to_owned(),
            weight: block_weight(terms.orth_couple, k2),
        });
    }
    if active(terms.couple) {
        blocks.push(EmbeddingBlock {
            name: "coupling",
            emb_1: phi_1.to_owned(),
            emb_2: check::matmul(phi_2, c_12),
            weight: block_weight(terms.couple, k1),
        });
    }
    if active(terms.bijective) {
        check::shape(
            "spectral_blocks_21: c_21 (k1 x k2)",
            &c_21,
            Some(k1),
            Some(k2),
        )?;
        blocks.push(EmbeddingBlock {
            name: "bijectivity",
            emb_1: check::matmul(phi_1, c_21),
            emb_2: phi_2.to_owned(),
            weight: block_weight(terms.bijective, k2),
        });
    }
    if active(terms.conformal) {
        check::len("spectral_blocks_21: evals_1 (k1)", evals_1, k1)?;
        check::len("spectral_blocks_21: evals_2 (k2)", evals_2, k2)?;
        // Phi_1 Lambda_1 C_12^T: scale the rows of C_12^T by Lambda_1.
        let mut lambda_c = c_12.t().to_owned();
        for (mut row, &l) in lambda_c.rows_mut().into_iter().zip(evals_1) {
            row *= l;
        }
        let mut emb_2 = phi_2.to_owned();
        for (mut col, &l) in emb_2.columns_mut().into_iter().zip(evals_2) {
            col *= l;
        }
        blocks.push(EmbeddingBlock {
            name: "conformal",
            emb_1: check::matmul(phi_1, lambda_c.view()),
            emb_2,
            weight: block_weight(terms.conformal, k2),
        });
    }
    if active(terms.descriptor) {
        let (d_1, d_2) = descriptors.ok_or_else(|| {
            EnergyError::InvalidParameter(
                "spectral_blocks_21: the descriptor term has a weight but no descriptors were given".into(),
            )
        })?;
        let p = d_1.ncols();
        check::shape(
            "spectral_blocks_21: projected descriptors D_1 (k1 x p)",
            &d_1,
            Some(k1),
            None,
        )?;
        check::shape(
            "spectral_blocks_21: projected descriptors D_2 (k2 x p)",
            &d_2,
            Some(k2),
            Some(p),
        )?;
        blocks.push(EmbeddingBlock {
            name: "descriptors",
            emb_1: check::matmul(phi_1, d_1),
            emb_2: check::matmul(phi_2, d_2),
            weight: block_weight(terms.descriptor, k2),
        });
    }
    Ok(blocks)
}

/// The primal coupling block of the smooth method (docs/algorithm.md section 5):
/// emb_1 = `X_1` (n1 x 3), emb_2 = `Y_21` (n2 x 3), energy
/// `weight * sum_j ||Y_21[j] - X_1[p2p_21[j]]||^2` with
///
/// `weight = couple_weight * gamma^2 / (normalize ? sum_j A_2[j] ||Y_21[j]||^2 : 1)`.
///
/// That is docs/algorithm.md's "multiplied by `sqrt(couple_weight)`, divided
/// by `sqrt(sum_j A_2[j] ||Y_21[j]||^2)`, and multiplied by the smoothness
/// factor `gamma_t`" (section 5) applied to the embeddings. `gamma` (the smoothness factor `gamma_t`) multiplies the
/// **embedding**, so it enters the weight squared: the reference sets
/// `sm_params.global_reweight = gamma_t` and `get_primal_embeddings_21`
/// multiplies both embeddings by it.
///
/// `points_1`: X_1, n1 x 3; `y_21`: n2 x 3; `mass_2`: A_2, n2 entries;
/// `couple_weight` is the *smoothness* parameters' coupling weight.
/// Errors on shape mismatch, negative weights, or a zero normalizer.
pub fn primal_block(
    points_1: ArrayView2<f64>,
    y_21: ArrayView2<f64>,
    mass_2: &[f64],
    couple_weight: f64,
    normalize: bool,
    gamma: f64,
) -> Result<EmbeddingBlock, EnergyError> {
    let d = points_1.ncols();
    check::shape("primal_block: y_21 (n2 x 3)", &y_21, None, Some(d))?;
    check::len("primal_block: mass_2 (n2)", mass_2, y_21.nrows())?;
    check::weight("primal_block: couple_weight", couple_weight)?;
    check::weight("primal_block: gamma", gamma)?;
    let weight =
        couple_weight * gamma * gamma / primal_normalizer("primal_block", y_21, mass_2, normalize)?;
    Ok(EmbeddingBlock {
        name: "primal_coupling",
        emb_1: points_1.to_owned(),
        emb_2: y_21.to_owned(),
        weight,
    })
}

/// The primal bijectivity block of RHM (used by the reference only when
/// `only_coupling_for_nn` is off, which no preset does): emb_1 = `Y_12`
/// (n1 x 3), emb_2 = `X_2` (n2 x 3), energy
/// `weight * ||Pi_21 Y_12 - X_2||^2`, with `weight = bij_weight * gamma^2`,
/// divided with `normalize` by the same `sum_j A_2[j] ||Y_21[j]||^2` as
/// [`primal_block`] (the reference normalizes both primal blocks by `Y_21`).
pub fn primal_bijectivity_block(
    y_12: ArrayView2<f64>,
    points_2: ArrayView2<f64>,
    y_21: ArrayView2<f64>,
    mass_2: &[f64],
    bij_weight: f64,
    normalize: bool,
    gamma: f64,
) -> Result<EmbeddingBlock, EnergyError> {
    let d = points_2.ncols();
    check::shape(
        "primal_bijectivity_block: y_12 (n1 x 3)",
        &y_12,
        None,
        Some(d),
    )?;
    check::shape(
        "primal_bijectivity_block: y_21 (n2 x 3)",
        &y_21,
        Some(points_2.nrows()),
        Some(d),
    )?;
    check::len(
        "primal_bijectivity_block: mass_2 (n2)",
        mass_2,
        points_2.nrows(),
    )?;
    check::weight("primal_bijectivity_block: bij_weight", bij_weight)?;
    check::weight("primal_bijectivity_block: gamma", gamma)?;
    let normalizer = primal_normalizer("primal_bijectivity_block", y_21, mass_2, normalize)?;
    Ok(EmbeddingBlock {
        name: "primal_bijectivity",
        emb_1: y_12.to_owned(),
        emb_2: points_2.to_owned(),
        weight: bij_weight * gamma * gamma / normalizer,
    })
}

/// `sum_j mass[j] ||rows[j]||^2`: the squared A-norm of an embedding
/// (`rows`: n x d, `mass`: n entries), what the primal and descriptor blocks
/// divide their weight by.
pub fn mass_weighted_sq_norm(rows: ArrayView2<f64>, mass: &[f64]) -> f64 {
    rows.rows()
        .into_iter()
        .zip(mass)
        .map(|(row, &a)| a * row.dot(&row))
        .sum()
}

/// `sum_j A_2[j] ||Y_21[j]||^2` (or 1 without normalization).
fn primal_normalizer(
    what: &str,
    y_21: ArrayView2<f64>,
    mass_2: &[f64],
    normalize: bool,
) -> Result<f64, EnergyError> {
    if !normalize {
        return Ok(1.0);
    }
    let sq_norm = mass_weighted_sq_norm(y_21, mass_2);
    if !(sq_norm.is_finite() && sq_norm > 0.0) {
        return Err(EnergyError::Numerical(format!(
            "{what}: cannot normalize, sum_j A_2[j] ||Y_21[j]||^2 = {sq_norm} (Y_21 all zero or not finite)"
        )));
    }
    Ok(sq_norm)
}
