//! The reduced problem of a large mesh: a few thousand well-spread samples,
//! compact local functions around them, and a small eigenproblem (Magnet &
//! Ovsjanikov 2023, "Scalable and Efficient Functional Map Computations on
//! Dense Meshes"); `docs/large_meshes.md` says why this and not another
//! reduction, with the measurements.
//!
//! For a mesh with n vertices, stiffness W and lumped mass A:
//!
//! 1. m samples by geodesic farthest-point sampling
//!    ([`fm_mesh::geodesic::farthest_point_sampling`]);
//! 2. one local function per sample, `u_j(x) = chi(d(x, s_j) / rho)` with
//!    `chi(t) = 1 - 3 t^2 + 2 t^3` (smooth, 0 from `t = 1` on), `d` the
//!    edge-graph distance and `rho = support_factor * sqrt(area / (pi m))`,
//!    then normalized so that every vertex's weights sum to 1 (a partition
//!    of unity): the **interpolation** `U` (n x m, about 9 entries a row);
//! 3. the Galerkin reductions `W_r = U^T W U` and `M_r = U^T A U` (m x m,
//!    sparse); `W_r` is again positive semi-definite with rows summing to 0
//!    (U reproduces constants);
//! 4. the **basis**: the smallest eigenpairs of `W_r psi = lambda M_r psi`
//!    (the Rayleigh-Ritz approximation of the mesh's eigenpairs in the span
//!    of the local functions: every eigenvalue is an upper bound of the
//!    mesh's), made orthonormal for the lumped reduced mass
//!    `a_r = U^T A 1` by a Cholesky (Gram-Schmidt) step that keeps the span
//!    of every leading set of columns.
//!
//! The reduced problem is then an ordinary [`Laplacian`] on m "vertices"
//! (`W_r`, `a_r`) with a basis that is `a_r`-orthonormal, so every solver
//! that runs on a mesh's Laplacian and basis runs on it unchanged. Why the
//! lumped mass outside the eigenproblem: the consistent `M_r` is needed to
//! get the eigenfunctions right (with `a_r` in the eigenproblem the local
//! functions' near-dependence produces spurious low modes), but the
//! solvers treat coefficients as values at the samples, and those are
//! weighted by `a_r` (the area each local function stands for).
//!
//! A function with coefficients `c` (m) on the samples is the function
//! `U c` on the mesh ([`ReducedSpace::lift`]); a reduced pointwise map is
//! made dense by [`lift_map`].

mod lift;

pub use lift::{lift_map, LiftOptions};

use crate::basis::Basis;
use crate::eigen::{eigen_basis_mass_matrix, normalize_signs, EigenOptions};
use crate::{Shape, SpectralError};
use faer::Side;
use fm_mesh::geodesic::{distances_within, farthest_point_sampling};
use fm_mesh::{Laplacian, TriMesh};
use ndarray::{Array2, ArrayView2};
use sprs::CsMat;

/// How [`ReducedSpace::new`] builds a reduced problem.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReducedOptions {
    /// The number of samples m (and of local functions). Default 3000.
    pub n_samples: usize,
    /// The support radius of the local functions in units of the mean
    /// sample radius `sqrt(area / (pi m))`: 3 (the paper's `dist_ratio`),
    /// so that each vertex lies in the support of about 9 of them.
    pub support_factor: f64,
}

impl Default for ReducedOptions {
    fn default() -> Self {
        ReducedOptions {
            n_samples: 3000,
            support_factor: 3.0,
        }
    }
}

/// The reduced problem of one mesh (see the module documentation).
#[derive(Debug, Clone)]
pub struct ReducedSpace {
    /// The m sample vertices, in farthest-point order.
    pub samples: Vec<usize>,
    /// n entries: the sample (index into `samples`) nearest to each vertex
    /// along the edges: the vertex's cell.
    pub cells: Vec<usize>,
    /// For each sample, the samples whose cells touch its cell (share an
    /// edge of the mesh), ascending, itself excluded.
    pub cell_neighbors: Vec<Vec<usize>>,
    /// The support radius `rho` of the local functions.
    pub radius: f64,
    /// `U`, n x m, CSR: row i holds the weights of vertex i's local
    /// functions, non-negative, summing to 1.
    pub interpolation: CsMat<f64>,
    /// `W_r = U^T W U` (m x m, CSC) and the lumped reduced mass
    /// `a_r = U^T A 1` (m entries, summing to the area).
    pub laplacian: Laplacian,
    /// The consistent reduced mass `M_r = U^T A U` (m x m, CSC).
    pub consistent_mass: CsMat<f64>,
}

impl ReducedSpace {
    /// Build the reduced problem of `mesh` with its `laplacian` (W n x n
    /// CSC, A n entries).
    ///
    /// Errors: a Laplacian of another size, `n_samples < 3` or a
    /// non-positive / non-finite `support_factor`, a mesh with more
    /// connected components than samples (a component without a sample has
    /// no local function; keep the largest component or ask for more
    /// samples).
    pub fn new(
        mesh: &TriMesh,
        laplacian: &Laplacian,
        opts: &ReducedOptions,
    ) -> Result<ReducedSpace, SpectralError> {
        ReducedSpace::with_seeds(mesh, laplacian, opts, &[])
    }

    /// [`ReducedSpace::new`] with `seeds` (vertex ids, e.g. landmarks)
    /// taken as the first samples, in their order (repeats once), before
    /// the farthest points: sample j is then exactly `seeds[j]` and each
    /// seed is its own cell, so landmarks pinned on the reduced problem
    /// are the user's vertices. Errors: as `new`, and a seed out of range.
    pub fn with_seeds(
        mesh: &TriMesh,
        laplacian: &Laplacian,
        opts: &ReducedOptions,
        seeds: &[usize],
    ) -> Result<ReducedSpace, SpectralError> {
        let n = mesh.n_vertices();
        if laplacian.mass.len() != n || laplacian.stiffness.rows() != n {
            return Err(SpectralError::ShapeMismatch(format!(
                "ReducedSpace::new: the Laplacian is for {} vertices but the mesh has {n}",
                laplacian.mass.len()
            )));
        }
        if opts.n_samples < 3 {
            return Err(SpectralError::InvalidSize(format!(
                "ReducedOptions::n_samples is {}; a reduced problem needs at least 3 samples \
                 (a few thousand are typical)",
                opts.n_samples
            )));
        }
        if !(opts.support_factor.is_finite() && opts.support_factor > 0.0) {
            return Err(SpectralError::InvalidSize(format!(
                "ReducedOptions::support_factor is {}; it must be a positive number (3 is the \
                 paper's choice)",
                opts.support_factor
            )));
        }
        let fps = farthest_point_sampling(mesh, opts.n_samples, seeds)?;
        if let Some(v) = fps.nearest.iter().position(|&c| c == usize::MAX) {
            return Err(SpectralError::InvalidSize(format!(
                "ReducedSpace::new: vertex {v} is in a connected component without a sample: \
                 the mesh has more components than the {} samples asked for; keep the largest \
                 component or ask for more samples",
                opts.n_samples
            )));
        }
        let m = fps.vertices.len();
        let area: f64 = laplacian.mass.iter().sum();
        let radius = opts.support_factor * (area / (std::f64::consts::PI * m as f64)).sqrt();
        let local = distances_within(mesh, &fps.vertices, radius)?;
        let interpolation = partition_of_unity(n, &local, radius, &fps.nearest);
        let (stiffness, consistent_mass, mass) = galerkin(&interpolation, laplacian);
        let cell_neighbors = cell_adjacency(mesh, &fps.nearest, m);
        Ok(ReducedSpace {
            samples: fps.vertices,
            cells: fps.nearest,
            cell_neighbors,
            radius,
            interpolation,
            laplacian: Laplacian {
                stiffness,
                mass,
                kind: laplacian.kind,
            },
            consistent_mass,
        })
    }

    /// The number of samples m.
    pub fn n_samples(&self) -> usize {
        self.samples.len()
    }

    /// The number of vertices n of the mesh it reduces.
    pub fn n_vertices(&self) -> usize {
        self.cells.len()
    }

    /// The positions of the samples, m x 3 (rows of `points`, n x 3).
    pub fn sample_points(&self, points: ArrayView2<'_, f64>) -> Array2<f64> {
        Array2::from_shape_fn((self.samples.len(), points.ncols()), |(j, d)| {
            points[[self.samples[j], d]]
        })
    }

    /// The reduced basis of `k` functions on the samples: eigenvalues of
    /// the consistent problem `W_r psi = lambda M_r psi` ascending, vectors
    /// m x k orthonormal for the lumped mass `a_r` (`psi^T diag(a_r) psi =
    /// I`), column j in the span of the first j + 1 eigenvectors; signs as
    /// [`crate::eigen`].
    ///
    /// Errors: those of [`eigen_basis_mass_matrix`] (k too close to m:
    /// use more samples).
    pub fn basis(&self, k: usize, opts: &EigenOptions) -> Result<Basis, SpectralError> {
        let consistent =
            eigen_basis_mass_matrix(&self.laplacian.stiffness, &self.consistent_mass, k, opts)?;
        let vectors = orthonormalize_flag(consistent.vectors, &self.laplacian.mass)?;
        Basis::new(consistent.eigenvalues, vectors)
    }

    /// The mesh on the samples (m vertices at the samples' positions on
    /// `mesh`, the mesh this space reduces): a triangle for every three
    /// cells that meet at a face of `mesh` (the dual of the cells,
    /// oriented as that face, each vertex set once). It gives the reduced
    /// problem its positions and the edges of the energies that need them;
    /// it may have small non-manifold parts, nothing computes its own
    /// Laplacian.
    pub fn sample_mesh(&self, mesh: &TriMesh) -> Result<TriMesh, SpectralError> {
        let vertices: Vec<[f64; 3]> = self.samples.iter().map(|&v| mesh.vertices()[v]).collect();
        let mut seen = std::collections::HashSet::new();
        let mut faces = Vec::new();
        for f in mesh.faces() {
            let t = f.map(|v| self.cells[v]);
            if t[0] == t[1] || t[1] == t[2] || t[0] == t[2] {
                continue;
            }
            let mut key = t;
            key.sort_unstable();
            if seen.insert(key) {
                faces.push(t);
            }
        }
        Ok(TriMesh::new(vertices, faces)?)
    }

    /// The reduced problem as a [`Shape`]: [`ReducedSpace::sample_mesh`],
    /// the reduced Laplacian (`W_r`, `a_r`) and the reduced basis of `k`
    /// functions ([`ReducedSpace::basis`]), so that every initialization
    /// and solver that runs on a shape runs on the reduced problem. Its
    /// vertex j is sample j.
    pub fn shape(
        &self,
        mesh: &TriMesh,
        k: usize,
        opts: &EigenOptions,
    ) -> Result<Shape, SpectralError> {
        let basis = self.basis(k, opts)?;
        Shape::with_operators(self.sample_mesh(mesh)?, self.laplacian.clone(), basis, opts)
    }

    /// The functions `U c` on the mesh (n x d) of the coefficients `c`
    /// (m x d) on the samples.
    pub fn lift(&self, coefficients: ArrayView2<'_, f64>) -> Result<Array2<f64>, SpectralError> {
        if coefficients.nrows() != self.n_samples() {
            return Err(SpectralError::ShapeMismatch(format!(
                "ReducedSpace::lift: {} rows of coefficients for {} samples (they must be m x d)",
                coefficients.nrows(),
                self.n_samples()
            )));
        }
        let d = coefficients.ncols();
        let mut out = Array2::<f64>::zeros((self.n_vertices(), d));
        for (i, row) in self.interpolation.outer_iterator().enumerate() {
            let mut target = out.row_mut(i);
            for (j, &u) in row.iter() {
                target.scaled_add(u, &coefficients.row(j));
            }
        }
        Ok(out)
    }
}

/// `U` (n x m, CSR) from each sample's `(vertex, distance)` list: weights
/// `chi(d / radius)`, rows normalized to sum 1. A vertex no support reaches
/// (only possible when the farthest-point covering radius exceeds
/// `radius`) takes weight 1 on its own cell's sample.
fn partition_of_unity(
    n: usize,
    local: &[Vec<(usize, f64)>],
    radius: f64,
    cells: &[usize],
) -> CsMat<f64> {
    let chi = |t: f64| 1.0 - t * t * (3.0 - 2.0 * t);
    let mut counts = vec![0usize; n + 1];
    for list in local {
        for &(v, d) in list {
            if d < radius {
                counts[v + 1] += 1;
            }
        }
    }
    // Room for the fallback entry of a vertex no support reaches.
    for c in counts.iter_mut().skip(1) {
        *c = (*c).max(1);
    }
    let mut indptr = counts;
    for v in 0..n {
        indptr[v + 1] += indptr[v];
    }
    let nnz = indptr[n];
    let mut indices = vec![0usize; nnz];
    let mut data = vec![0.0f64; nnz];
    let mut fill = indptr.clone();
    // Samples in ascending order, so each row's columns come out sorted.
    for (j, list) in local.iter().enumerate() {
        for &(v, d) in list {
            if d < radius {
                indices[fill[v]] = j;
                data[fill[v]] = chi(d / radius);
                fill[v] += 1;
            }
        }
    }
    for v in 0..n {
        if fill[v] == indptr[v] {
            indices[fill[v]] = cells[v];
            data[fill[v]] = 1.0;
            fill[v] += 1;
        }
        let row = indptr[v]..indptr[v + 1];
        let sum: f64 = data[row.clone()].iter().sum();
        for x in &mut data[row] {
            *x /= sum;
        }
    }
    CsMat::new((n, local.len()), indptr, indices, data)
}

/// `(U^T W U, U^T A U, U^T A 1)` for `U` n x m CSR.
fn galerkin(u: &CsMat<f64>, laplacian: &Laplacian) -> (CsMat<f64>, CsMat<f64>, Vec<f64>) {
    // W is symmetric: its CSC storage read as CSR is W itself.
    let w_csr = laplacian.stiffness.transpose_view().to_owned();
    let ut = u.transpose_view().to_csr();
    let wu = &w_csr * u;
    let stiffness = (&ut * &wu).to_csc();
    let mut au = u.clone();
    for (i, mut row) in au.outer_iterator_mut().enumerate() {
        for (_, x) in row.iter_mut() {
            *x *= laplacian.mass[i];
        }
    }
    let consistent = (&ut * &au).to_csc();
    let mut lumped = vec![0.0; u.cols()];
    for (i, row) in u.outer_iterator().enumerate() {
        for (j, &x) in row.iter() {
            lumped[j] += laplacian.mass[i] * x;
        }
    }
    (symmetrized(stiffness), symmetrized(consistent), lumped)
}

/// `(a + a^T) / 2`: the products are symmetric up to rounding; the
/// factorizations read one triangle, the checks of other crates both.
fn symmetrized(a: CsMat<f64>) -> CsMat<f64> {
    let at = a.transpose_view().to_csc();
    let sum = &a + &at;
    sum.map(|x| 0.5 * x)
}

/// For each sample, the samples whose cells share an edge with its cell.
fn cell_adjacency(mesh: &TriMesh, cells: &[usize], m: usize) -> Vec<Vec<usize>> {
    let mut pairs: Vec<(usize, usize)> = Vec::new();
    for f in mesh.faces() {
        for k in 0..3 {
            let (a, b) = (cells[f[k]], cells[f[(k + 1) % 3]]);
            if a != b {
                pairs.push((a, b));
                pairs.push((b, a));
            }
        }
    }
    pairs.sort_unstable();
    pairs.dedup();
    let mut out = vec![Vec::new(); m];
    for (a, b) in pairs {
        out[a].push(b);
    }
    out
}

/// `psi R^{-T}` for the Cholesky factor R of `psi^T diag(mass) psi = R R^T`
/// (k x k): orthonormal for `diag(mass)`, column j a combination of the
/// first j + 1 columns of `psi` with a positive weight on column j.
fn orthonormalize_flag(psi: Array2<f64>, mass: &[f64]) -> Result<Array2<f64>, SpectralError> {
    let (m, k) = psi.dim();
    let mut gram = faer::Mat::<f64>::zeros(k, k);
    for (row, &a) in psi.rows().into_iter().zip(mass) {
        for j in 0..k {
            let x = a * row[j];
            for i in j..k {
                gram[(i, j)] += x * row[i];
            }
        }
    }
    let llt = gram.llt(Side::Lower).map_err(|e| {
        SpectralError::Numerical(format!(
            "the reduced basis is degenerate for the lumped reduced mass ({e:?}); use more samples"
        ))
    })?;
    let l = llt.L();
    // Row r of the result solves out_r L^T = psi_r, i.e. L out_r^T = psi_r^T.
    let mut rhs = faer::Mat::<f64>::from_fn(k, m, |j, r| psi[[r, j]]);
    faer::linalg::triangular_solve::solve_lower_triangular_in_place(
        l,
        rhs.as_mut(),
        faer::Par::Seq,
    );
    let mut out = Array2::from_shape_fn((m, k), |(r, j)| rhs[(j, r)]);
    normalize_signs(&mut out);
    Ok(out)
}
