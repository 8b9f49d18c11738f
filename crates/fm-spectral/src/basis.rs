//! The spectral basis of a shape: the first K generalized eigenpairs of
//! `W phi = lambda A phi`, and the maps between functions on the vertices and
//! their coefficients in that basis.

use crate::SpectralError;
use ndarray::{s, Array2, ArrayView2};

/// The K smallest eigenpairs of `W phi = lambda A phi` of one shape.
///
/// Invariants (established by [`Basis::new`] and the solvers of
/// [`crate::eigen`]): `eigenvalues` has K entries in ascending order,
/// `vectors` is n x K, and its columns are A-orthonormal
/// (`Phi^T A Phi = I`), column `j` belonging to `eigenvalues[j]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Basis {
    /// The K eigenvalues, ascending (the first is ~0 on a connected shape).
    pub eigenvalues: Vec<f64>,
    /// The eigenvectors, n x K, A-orthonormal: `Phi^T A Phi = I`.
    pub vectors: Array2<f64>,
}

impl Basis {
    /// Wrap `eigenvalues` (K) and `vectors` (n x K, column j for eigenvalue j).
    ///
    /// Checks the shapes, finiteness and the ascending order; A-orthonormality
    /// is the caller's promise (it needs the mass to check).
    pub fn new(eigenvalues: Vec<f64>, vectors: Array2<f64>) -> Result<Self, SpectralError> {
        if vectors.ncols() != eigenvalues.len() {
            return Err(SpectralError::ShapeMismatch(format!(
                "Basis::new: {} eigenvalues but the vector matrix has {} columns (it must be n x K)",
                eigenvalues.len(),
                vectors.ncols()
            )));
        }
        if let Some(j) = eigenvalues.iter().position(|x| !x.is_finite()) {
            return Err(SpectralError::Numerical(format!(
                "Basis::new: eigenvalue {j} is {}",
                eigenvalues[j]
            )));
        }
        if let Some(j) = (1..eigenvalues.len()).find(|&j| eigenvalues[j] < eigenvalues[j - 1]) {
            return Err(SpectralError::InvalidSize(format!(
                "Basis::new: eigenvalues must be ascending, but eigenvalue {j} ({}) is below eigenvalue {} ({})",
                eigenvalues[j],
                j - 1,
                eigenvalues[j - 1]
            )));
        }
        if vectors.iter().any(|x| !x.is_finite()) {
            return Err(SpectralError::Numerical(
                "Basis::new: the eigenvector matrix has a non-finite entry".into(),
            ));
        }
        Ok(Basis {
            eigenvalues,
            vectors,
        })
    }

    /// The number of eigenpairs K.
    pub fn k(&self) -> usize {
        self.eigenvalues.len()
    }

    /// The number of vertices n (rows of the vectors).
    pub fn n(&self) -> usize {
        self.vectors.nrows()
    }

    fn check_k(&self, what: &str, k: usize) -> Result<(), SpectralError> {
        if k > self.k() {
            return Err(SpectralError::InvalidSize(format!(
                "{what}: asked for the first {k} basis functions but the basis has only K = {} (compute a larger basis)",
                self.k()
            )));
        }
        Ok(())
    }

    /// The first `k` eigenvectors, an n x k view (`Phi_k`). Error if `k > K`.
    pub fn truncated(&self, k: usize) -> Result<ArrayView2<'_, f64>, SpectralError> {
        self.check_k("Basis::truncated", k)?;
        Ok(self.vectors.slice(s![.., ..k]))
    }

    /// The first `k` eigenvalues. Error if `k > K`.
    pub fn eigenvalues_truncated(&self, k: usize) -> Result<&[f64], SpectralError> {
        self.check_k("Basis::eigenvalues_truncated", k)?;
        Ok(&self.eigenvalues[..k])
    }

    /// The coefficients of the functions `f` (n x d, one function per column)
    /// in the first `k` basis functions: `Phi_k^T A f` (k x d), with `mass`
    /// the n diagonal entries of `A`.
    pub fn project(
        &self,
        f: ArrayView2<'_, f64>,
        mass: &[f64],
        k: usize,
    ) -> Result<Array2<f64>, SpectralError> {
        self.check_k("Basis::project", k)?;
        let n = self.n();
        if f.nrows() != n {
            return Err(SpectralError::ShapeMismatch(format!(
                "Basis::project: the functions have {} rows but the basis has n = {n} vertices (f must be n x d)",
                f.nrows()
            )));
        }
        if mass.len() != n {
            return Err(SpectralError::ShapeMismatch(format!(
                "Basis::project: the mass has {} entries but the basis has n = {n} vertices",
                mass.len()
            )));
        }
        let mut weighted = f.to_owned();
        for (mut row, &a) in weighted.rows_mut().into_iter().zip(mass) {
            row *= a;
        }
        Ok(self.vectors.slice(s![.., ..k]).t().dot(&weighted))
    }

    /// The functions (n x d) with coefficients `coeffs` (k x d) in the first
    /// k basis functions: `Phi_k coeffs`. Error if `k > K`.
    pub fn reconstruct(&self, coeffs: ArrayView2<'_, f64>) -> Result<Array2<f64>, SpectralError> {
        let k = coeffs.nrows();
        self.check_k("Basis::reconstruct", k)?;
        Ok(self.vectors.slice(s![.., ..k]).dot(&coeffs))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndarray::array;

    #[test]
    fn new_rejects_mismatched_and_unsorted_input() {
        let v = Array2::<f64>::zeros((3, 2));
        assert!(matches!(
            Basis::new(vec![0.0], v.clone()),
            Err(SpectralError::ShapeMismatch(_))
        ));
        assert!(matches!(
            Basis::new(vec![1.0, 0.0], v.clone()),
            Err(SpectralError::InvalidSize(_))
        ));
        assert!(Basis::new(vec![0.0, 1.0], v).is_ok());
    }

    #[test]
    fn shape_errors_do_not_panic() {
        let b = Basis::new(vec![0.0, 1.0], array![[1.0, 0.0], [0.0, 1.0], [0.0, 0.0]]).unwrap();
        assert!(b.truncated(3).is_err());
        let f = Array2::<f64>::zeros((2, 1));
        assert!(matches!(
            b.project(f.view(), &[1.0; 3], 1),
            Err(SpectralError::ShapeMismatch(_))
        ));
        let f = Array2::<f64>::zeros((3, 1));
        assert!(b.project(f.view(), &[1.0; 2], 1).is_err());
        assert!(b.project(f.view(), &[1.0; 3], 3).is_err());
        assert!(b.reconstruct(Array2::<f64>::zeros((3, 1)).view()).is_err());
    }
}
