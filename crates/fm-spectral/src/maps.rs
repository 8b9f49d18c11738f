//! Pointwise maps and functional maps, and the conversions between them
//! (docs/algorithm.md section 1).
//!
//! Direction convention, everywhere: `p2p_21` has n2 entries, the vertex of
//! S1 for each vertex of S2; its matrix `Pi_21` is n2 x n1 and pulls
//! functions back, `f_2 = Pi_21 f_1`; the functional map it induces is
//! `C_12 = Phi_2^T A_2 Pi_21 Phi_1`, k2 x k1, which transfers coefficients
//! from S1 to S2. `Pi` is never formed densely: its rows are gathered.

use crate::knn::{nearest_neighbors_with, KnnOptions};
use crate::SpectralError;
use faer::linalg::matmul::matmul;
use faer::{Accum, Par};
use fm_mesh::linalg::{faer_view, to_ndarray};
use ndarray::{s, Array2, ArrayView2};
use sprs::{CsMat, TriMat};

/// Check that every entry of `p2p` is a vertex id `< n_target`; `what` names
/// the map in the error (e.g. "p2p_21"). The check is
/// [`fm_mesh::vertex_map::check_ids`], the one validator of vertex maps.
pub fn validate_p2p(p2p: &[usize], n_target: usize, what: &str) -> Result<(), SpectralError> {
    Ok(fm_mesh::vertex_map::check_ids(what, p2p, n_target)?)
}

/// `Pi_21 f_1` for a vertex map: row j of the result (n2 x d) is row
/// `p2p_21[j]` of `f_1` (n1 x d). `p2p_21` has n2 entries `< n1`.
pub fn pull_back_p2p(
    p2p_21: &[usize],
    f_1: ArrayView2<'_, f64>,
) -> Result<Array2<f64>, SpectralError> {
    validate_p2p(p2p_21, f_1.nrows(), "pull_back_p2p: p2p_21")?;
    Ok(gather_rows(p2p_21, f_1))
}

/// [`pull_back_p2p`] for validated ids. Contiguous rows (a basis truncated
/// to its first k columns has them) are copied as slices: several times
/// faster than row-by-row assignment.
fn gather_rows(p2p_21: &[usize], f_1: ArrayView2<'_, f64>) -> Array2<f64> {
    let d = f_1.ncols();
    let mut data = Vec::with_capacity(p2p_21.len() * d);
    for &i in p2p_21 {
        let row = f_1.row(i);
        match row.as_slice() {
            Some(values) => data.extend_from_slice(values),
            None => data.extend(row.iter().copied()),
        }
    }
    Array2::from_shape_vec((p2p_21.len(), d), data).expect("n2 rows of d values")
}

/// `(Pi_21 f_1)^T diag(weights_2) (Pi_21 f_1)` (d x d) for a vertex map,
/// without forming the pull-back: it is `f_1^T H f_1` with H diagonal,
/// `H_ii` the total weight of the vertices of S2 that `p2p_21` sends to i,
/// so only the rows of `f_1` the map hits take part (each once).
///
/// `p2p_21`: n2 entries `< n1`; `f_1`: n1 x d; `weights_2`: n2 finite
/// values `>= 0` (e.g. the lumped areas of S2, or ones).
pub fn pull_back_gram(
    p2p_21: &[usize],
    f_1: ArrayView2<'_, f64>,
    weights_2: &[f64],
) -> Result<Array2<f64>, SpectralError> {
    validate_p2p(p2p_21, f_1.nrows(), "pull_back_gram: p2p_21")?;
    if weights_2.len() != p2p_21.len() {
        return Err(SpectralError::ShapeMismatch(format!(
            "pull_back_gram: {} weights for a map of {} entries (one weight per entry)",
            weights_2.len(),
            p2p_21.len()
        )));
    }
    if let Some(j) = weights_2.iter().position(|w| !(w.is_finite() && *w >= 0.0)) {
        return Err(SpectralError::Numerical(format!(
            "pull_back_gram: weight {j} is {}; weights must be finite and >= 0",
            weights_2[j]
        )));
    }
    let d = f_1.ncols();
    let mut hit_weight = vec![0.0; f_1.nrows()];
    for (&i, &w) in p2p_21.iter().zip(weights_2) {
        hit_weight[i] += w;
    }
    let mut rows = Vec::new();
    for (row, &h) in f_1.rows().into_iter().zip(&hit_weight) {
        if h > 0.0 {
            let scale = h.sqrt();
            rows.extend(row.iter().map(|v| scale * v));
        }
    }
    let hit_rows = rows.len().checked_div(d).unwrap_or(0);
    let weighted = Array2::from_shape_vec((hit_rows, d), rows).expect("whole rows of d values");
    Ok(transpose_times(weighted.view(), weighted.view()))
}

/// Composition of vertex maps: `p2p_31[k] = p2p_21[p2p_32[k]]` (n3 entries,
/// the vertex of S1 for each vertex of S3). `p2p_21` has n2 entries, `p2p_32`
/// n3 entries with values `< n2`.
pub fn compose_p2p(p2p_21: &[usize], p2p_32: &[usize]) -> Result<Vec<usize>, SpectralError> {
    validate_p2p(p2p_32, p2p_21.len(), "compose_p2p: p2p_32")?;
    Ok(p2p_32.iter().map(|&j| p2p_21[j]).collect())
}

/// A vertex-to-point ("precise") map from S2 to the surface of S1: row j
/// sends vertex j of S2 to the point `sum_k weights[j][k] * X1[faces_vertices[j][k]]`
/// on a triangle of S1. As a matrix it is n2 x n1 with three entries a row.
#[derive(Debug, Clone, PartialEq)]
pub struct PrecisePointMap {
    /// Per row (vertex of S2) the three vertices of S1 of its triangle.
    pub faces_vertices: Vec<[usize; 3]>,
    /// Per row the barycentric coordinates (nonnegative, sum 1).
    pub weights: Vec<[f64; 3]>,
}

impl PrecisePointMap {
    /// One-hot weights on the vertices of `p2p_21` (n2 entries): the same map
    /// as the vertex form.
    pub fn from_vertex_map(p2p_21: &[usize]) -> Self {
        PrecisePointMap {
            faces_vertices: p2p_21.iter().map(|&i| [i, i, i]).collect(),
            weights: p2p_21.iter().map(|_| [1.0, 0.0, 0.0]).collect(),
        }
    }

    /// Number of rows n2.
    pub fn n_rows(&self) -> usize {
        self.faces_vertices.len()
    }

    /// For each row the vertex of largest weight (first on ties): the
    /// closest vertex map, n2 entries.
    pub fn to_vertex_map(&self) -> Vec<usize> {
        self.faces_vertices
            .iter()
            .zip(&self.weights)
            .map(|(v, w)| {
                let mut best = 0;
                for k in 1..3 {
                    if w[k] > w[best] {
                        best = k;
                    }
                }
                v[best]
            })
            .collect()
    }

    /// Check lengths, vertex ids `< n1` and finite weights.
    pub fn validate(&self, n1: usize, what: &str) -> Result<(), SpectralError> {
        if self.faces_vertices.len() != self.weights.len() {
            return Err(SpectralError::ShapeMismatch(format!(
                "{what}: {} vertex triples but {} weight triples",
                self.faces_vertices.len(),
                self.weights.len()
            )));
        }
        for (row, tri) in self.faces_vertices.iter().enumerate() {
            if let Some(&index) = tri.iter().find(|&&i| i >= n1) {
                return Err(SpectralError::IndexOutOfRange {
                    what: format!("{what} (row {row})"),
                    index,
                    n_vertices: n1,
                });
            }
        }
        if let Some(row) = self
            .weights
            .iter()
            .position(|w| w.iter().any(|v| !v.is_finite()))
        {
            return Err(SpectralError::Numerical(format!(
                "{what}: row {row} has non-finite weights {:?}",
                self.weights[row]
            )));
        }
        Ok(())
    }
}

/// A map from the vertices of S2 to S1, either form; as a matrix `Pi_21`,
/// n2 x n1.
#[derive(Debug, Clone, PartialEq)]
pub enum PointMap {
    /// Vertex to vertex: `p2p_21`, n2 entries.
    Vertex(Vec<usize>),
    /// Vertex to point on a triangle.
    Precise(PrecisePointMap),
}

impl PointMap {
    /// Number of rows n2 (vertices of S2).
    pub fn n_rows(&self) -> usize {
        match self {
            PointMap::Vertex(p2p) => p2p.len(),
            PointMap::Precise(map) => map.n_rows(),
        }
    }

    /// Check the ids against the n1 vertices of S1.
    pub fn validate(&self, n1: usize, what: &str) -> Result<(), SpectralError> {
        match self {
            PointMap::Vertex(p2p) => validate_p2p(p2p, n1, what),
            PointMap::Precise(map) => map.validate(n1, what),
        }
    }

    /// `Pi_21 f_1`: pull back `f_1` (n1 x d, functions on S1) to S2 (n2 x d).
    pub fn pull_back(&self, f_1: ArrayView2<'_, f64>) -> Result<Array2<f64>, SpectralError> {
        self.validate(f_1.nrows(), "PointMap::pull_back")?;
        match self {
            PointMap::Vertex(p2p) => Ok(gather_rows(p2p, f_1)),
            PointMap::Precise(map) => {
                let mut out = Array2::<f64>::zeros((map.n_rows(), f_1.ncols()));
                for ((mut row, tri), w) in out
                    .rows_mut()
                    .into_iter()
                    .zip(&map.faces_vertices)
                    .zip(&map.weights)
                {
                    for k in 0..3 {
                        row.scaled_add(w[k], &f_1.row(tri[k]));
                    }
                }
                Ok(out)
            }
        }
    }

    /// `Pi_21` as a sparse n2 x n1 matrix in CSC storage (the project's
    /// convention). Repeated vertices in a precise row are summed.
    pub fn to_sparse(&self, n1: usize) -> Result<CsMat<f64>, SpectralError> {
        self.validate(n1, "PointMap::to_sparse")?;
        let n2 = self.n_rows();
        let mut tri = TriMat::new((n2, n1));
        match self {
            PointMap::Vertex(p2p) => {
                for (j, &i) in p2p.iter().enumerate() {
                    tri.add_triplet(j, i, 1.0);
                }
            }
            PointMap::Precise(map) => {
                for (j, (v, w)) in map.faces_vertices.iter().zip(&map.weights).enumerate() {
                    for k in 0..3 {
                        if w[k] != 0.0 {
                            tri.add_triplet(j, v[k], w[k]);
                        }
                    }
                }
            }
        }
        Ok(tri.to_csc())
    }
}

/// `C_12 = Phi_2^T A_2 Pi_21 Phi_1` (k2 x k1) from `p2p_21` (n2 entries, the
/// vertex of S1 for each vertex of S2), `phi_1` (n1 x k1), `phi_2` (n2 x k2)
/// and the diagonal mass of S2 `mass_2` (n2). Pass the first k columns of
/// each basis to get a k2 x k1 map.
pub fn fmap_from_p2p(
    p2p_21: &[usize],
    phi_1: ArrayView2<'_, f64>,
    phi_2: ArrayView2<'_, f64>,
    mass_2: &[f64],
) -> Result<Array2<f64>, SpectralError> {
    check_fmap_inputs(p2p_21.len(), phi_1, phi_2, mass_2)?;
    validate_p2p(p2p_21, phi_1.nrows(), "fmap_from_p2p: p2p_21")?;
    let mut pulled = Array2::<f64>::zeros((p2p_21.len(), phi_1.ncols()));
    for ((mut row, &i), &a) in pulled.rows_mut().into_iter().zip(p2p_21).zip(mass_2) {
        row.scaled_add(a, &phi_1.row(i));
    }
    Ok(transpose_times(phi_2, pulled.view()))
}

/// `C_12 = Phi_2^T A_2 Pi_21 Phi_1` (k2 x k1) for either form of `Pi_21`
/// (n2 rows); shapes as [`fmap_from_p2p`].
pub fn fmap_from_point_map(
    map: &PointMap,
    phi_1: ArrayView2<'_, f64>,
    phi_2: ArrayView2<'_, f64>,
    mass_2: &[f64],
) -> Result<Array2<f64>, SpectralError> {
    match map {
        PointMap::Vertex(p2p_21) => fmap_from_p2p(p2p_21, phi_1, phi_2, mass_2),
        PointMap::Precise(_) => {
            check_fmap_inputs(map.n_rows(), phi_1, phi_2, mass_2)?;
            let mut pulled = map.pull_back(phi_1)?;
            for (mut row, &a) in pulled.rows_mut().into_iter().zip(mass_2) {
                row *= a;
            }
            Ok(transpose_times(phi_2, pulled.view()))
        }
    }
}

fn check_fmap_inputs(
    n_rows: usize,
    phi_1: ArrayView2<'_, f64>,
    phi_2: ArrayView2<'_, f64>,
    mass_2: &[f64],
) -> Result<(), SpectralError> {
    if phi_2.nrows() != n_rows {
        return Err(SpectralError::ShapeMismatch(format!(
            "fmap_from_p2p: the map has {n_rows} rows (one per vertex of S2) but phi_2 has {} rows",
            phi_2.nrows()
        )));
    }
    if mass_2.len() != n_rows {
        return Err(SpectralError::ShapeMismatch(format!(
            "fmap_from_p2p: mass_2 has {} entries but S2 has {n_rows} vertices",
            mass_2.len()
        )));
    }
    if phi_1.nrows() == 0 {
        return Err(SpectralError::InvalidSize(
            "fmap_from_p2p: phi_1 has no rows".into(),
        ));
    }
    Ok(())
}

/// `a^T b` through faer (a: n x ka, b: n x kb -> ka x kb).
fn transpose_times(a: ArrayView2<'_, f64>, b: ArrayView2<'_, f64>) -> Array2<f64> {
    let a_f = faer_view(&a);
    let b_f = faer_view(&b);
    let mut out = faer::Mat::<f64>::zeros(a.ncols(), b.ncols());
    matmul(
        out.as_mut(),
        Accum::Replace,
        a_f.transpose(),
        b_f,
        1.0,
        Par::Seq,
    );
    to_ndarray(out.as_ref())
}

/// `p2p_21` (n2 entries) from `C_12` (k2 x k1) by the orthogonal-coupling
/// nearest neighbour: rows of `Phi_2[:, :k2]` (n2 x k2) matched to rows of
/// `Phi_1[:, :k1] C_12^T` (n1 x k2), as pyFM's `FM_to_p2p`. `phi_1` is
/// n1 x (>= k1), `phi_2` n2 x (>= k2).
pub fn p2p_from_fmap(
    c_12: ArrayView2<'_, f64>,
    phi_1: ArrayView2<'_, f64>,
    phi_2: ArrayView2<'_, f64>,
) -> Result<Vec<usize>, SpectralError> {
    p2p_from_fmap_with(c_12, phi_1, phi_2, &KnnOptions::default())
}

/// [`p2p_from_fmap`] with explicit nearest-neighbour options.
pub fn p2p_from_fmap_with(
    c_12: ArrayView2<'_, f64>,
    phi_1: ArrayView2<'_, f64>,
    phi_2: ArrayView2<'_, f64>,
    options: &KnnOptions,
) -> Result<Vec<usize>, SpectralError> {
    let (k2, k1) = c_12.dim();
    if phi_1.ncols() < k1 || phi_2.ncols() < k2 {
        return Err(SpectralError::InvalidSize(format!(
            "p2p_from_fmap: C_12 is {k2} x {k1} (k2 x k1) but phi_1 has {} columns and phi_2 {} \
             (need at least k1 and k2)",
            phi_1.ncols(),
            phi_2.ncols()
        )));
    }
    let phi_1k = phi_1.slice(s![.., ..k1]);
    let emb_1 = {
        let mut out = faer::Mat::<f64>::zeros(phi_1.nrows(), k2);
        matmul(
            out.as_mut(),
            Accum::Replace,
            faer_view(&phi_1k),
            faer_view(&c_12).transpose(),
            1.0,
            Par::Seq,
        );
        to_ndarray(out.as_ref())
    };
    nearest_neighbors_with(emb_1.view(), phi_2.slice(s![.., ..k2]), options)
}
