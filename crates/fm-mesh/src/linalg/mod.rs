//! Zero-copy bridges between the interchange types that cross crate
//! boundaries (ndarray `Array2`, sprs `CsMat` in CSC storage) and faer, which
//! does the computing inside every crate, and the one sparse SPD
//! factorization every crate uses ([`sparse_cholesky`]). See
//! `docs/architecture.md`.

pub mod sparse_cholesky;

pub use sparse_cholesky::{CholeskyPattern, SpdFactor};

use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::MatRef;
use ndarray::{Array2, ArrayView2};
use sprs::CsMat;

/// A faer view of an ndarray matrix, whatever its strides (no copy).
pub fn faer_view<'a>(a: &'a ArrayView2<'_, f64>) -> MatRef<'a, f64> {
    let (nrows, ncols) = a.dim();
    let strides = a.strides();
    // SAFETY: the pointer, shape and element strides come from a live ndarray
    // view that outlives the returned reference.
    unsafe { MatRef::from_raw_parts(a.as_ptr(), nrows, ncols, strides[0], strides[1]) }
}

/// Copy a faer matrix into a row-major ndarray.
pub fn to_ndarray(m: MatRef<'_, f64>) -> Array2<f64> {
    Array2::from_shape_fn((m.nrows(), m.ncols()), |(i, j)| m[(i, j)])
}

/// Copy an ndarray matrix into an owned faer matrix.
pub fn to_faer(a: &ArrayView2<'_, f64>) -> faer::Mat<f64> {
    faer_view(a).to_owned()
}

/// A faer view of a sprs matrix stored in CSC order (no copy).
///
/// Panics if `m` is in CSR storage; every sparse matrix this project
/// produces is CSC (see [`crate::laplacian`](mod@crate::laplacian)). Use [`csc`] to convert.
pub fn faer_sparse_view(m: &CsMat<f64>) -> SparseColMatRef<'_, usize, f64> {
    assert!(m.is_csc(), "faer_sparse_view needs CSC storage");
    let symbolic = SymbolicSparseColMatRef::new_checked(
        m.rows(),
        m.cols(),
        m.indptr().into_raw_storage(),
        None,
        m.indices(),
    );
    SparseColMatRef::new(symbolic, m.data())
}

/// The same matrix in CSC storage (a copy only when it was CSR).
pub fn csc(m: CsMat<f64>) -> CsMat<f64> {
    if m.is_csc() {
        m
    } else {
        m.to_csc()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn faer_view_respects_row_major_and_transposed_layouts() {
        let a = ndarray::array![[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]];
        let v = a.view();
        let f = faer_view(&v);
        assert_eq!(f[(1, 2)], 6.0);
        let t = a.t();
        let ft = faer_view(&t);
        assert_eq!(ft[(2, 1)], 6.0);
        assert_eq!(to_ndarray(ft), t.to_owned());
    }

    #[test]
    fn sparse_view_matches_entries() {
        let mut tri = sprs::TriMat::new((3, 3));
        tri.add_triplet(0, 0, 2.0);
        tri.add_triplet(2, 1, -1.0);
        tri.add_triplet(1, 2, 5.0);
        let m: CsMat<f64> = tri.to_csc();
        let f = faer_sparse_view(&m);
        let dense = f.to_dense();
        assert_eq!(dense[(2, 1)], -1.0);
        assert_eq!(dense[(1, 2)], 5.0);
        assert_eq!(dense[(0, 0)], 2.0);
    }
}
