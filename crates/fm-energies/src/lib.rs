//! # fm-energies
//!
//! The energies minimized by functional-map refinement (docs/algorithm.md sections
//! 2, 3 and 5). It owns:
//! - [`spectral`]: the spectral energies as nearest-neighbour embedding blocks
//!   (coupling, orthogonal coupling, bijectivity, Laplacian commutativity,
//!   descriptors) and the primal blocks of the smooth method;
//! - [`fmap_update`]: the functional-map updates (single and weighted
//!   bijective) and orthogonalization;
//! - [`smooth`]: the smoothness energies behind one trait
//!   ([`smooth::SmoothnessEnergy`]): Dirichlet, reversible harmonic maps,
//!   ARAP, non-rigid ICP, Smooth Shells; each with its own parameter type
//!   ([`smooth::EnergyParams`]), listed once in [`smooth::registry`] (the
//!   names of configurations, presets and hints). A user's own energy is
//!   injected through [`smooth::SmoothParams::energy`].
//!
//! ## Conventions
//!
//! S1 is the source, S2 the target. `p2p_21` has n2 entries: for each vertex
//! of S2 its vertex on S1; its matrix `Pi_21` is n2 x n1 and pulls functions
//! back, `f_2 = Pi_21 f_1`. `C_12` (k2 x k1) comes *from* `p2p_21`:
//! `C_12 = Phi_2^T A_2 Pi_21 Phi_1`. The primal variable `Y_21` (n2 x 3) holds
//! the positions on S1 that S2's vertices should map to (a smoothed
//! `Pi_21 X_1`). Every function here works for one direction; for the other,
//! swap the roles of the two shapes.
//!
//! Dense matrices cross the API as ndarray arrays (row-major), sparse ones as
//! sprs CSC matrices; computation inside uses faer. No function allocates an
//! n x n dense matrix: the n-sized systems are sparse Cholesky
//! factorizations, computed once where the matrix does not change.
//!
//! ## Where this differs from the authors' code
//!
//! The reference is the authors' smoothFM (v1) on top of pyFM; docs/algorithm.md
//! wins where the two disagree. Each deviation is documented at the item
//! concerned; in short:
//! - nICP's stiffness uses the cotan weights `w_ij` (the reference's
//!   incidence matrix squares them), see [`smooth::nicp`];
//! - the descriptor block is normalized by `sqrt(k)` like every spectral
//!   block (the reference uses `sqrt(p)`), see [`spectral::SpectralTerms`];
//! - the RHM bijectivity term reads `||Pi_12 Y_21 - X_1||` (as in
//!   docs/algorithm.md and the reference; the method's original write-up
//!   prints `X_2` in the term but uses `X_1` in its right-hand side);
//! - Smooth Shells is not in the reference code; [`smooth::shells`] follows
//!   the seed's description.
//!
//! Matching the reference: `global_reweight` and the smoothness factor
//! `gamma_t` multiply *embeddings* (so weights by their square); ARAP's
//! local step starts from `Pi_21 X_1`; ARAP's coupling and nICP's data term
//! are unweighted by area (nICP has an option for the seed's area weights).
//!
//! ## Energy values
//!
//! [`smooth::SmoothnessEnergy::energy`] returns "smoothness + mu coupling"
//! with `mu = couple_weight / smooth_weight`, i.e. the weighted energy
//! divided by `smooth_weight`: the quantity each solve decreases.

mod check;
mod error;
pub mod fmap_update;
pub mod smooth;
pub mod spectral;

pub use error::EnergyError;
