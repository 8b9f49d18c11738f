//! Orientation operators in a spectral basis (Ren, Poulenard, Wonka &
//! Ovsjanikov 2018, "Continuous and orientation-preserving correspondences
//! via functional maps").
//!
//! For a function f on a surface, the operator `g -> <n x grad f, grad g>`
//! (the derivative of g along the rotated gradient of f) is expressed in an
//! A-orthonormal basis `Phi` (#V by k) as the k x k matrix
//!
//! `O_f = Phi^T M_f Phi`, `M_f[i, j] = integral of hat_i <n x grad f, grad hat_j>`
//!
//! (`fm_mesh::gradient::orientation_weak_form`). On a closed mesh `O_f` is
//! exactly antisymmetric. A functional map `C_12` (k2 x k1) of an
//! orientation-preserving correspondence commutes with the operators of
//! corresponding descriptors, `C_12 O_f1 = O_f2 C_12`; an
//! orientation-reversing one (a mirror image) anticommutes,
//! `C_12 O_f1 = -O_f2 C_12`, because mirroring flips `n x grad f`.
//!
//! The sign of `n` follows the face winding. [`outward_sign`] is +1 when a
//! mesh's faces wind counter-clockwise seen from outside (positive signed
//! volume) and -1 otherwise; [`orientation_operators`] multiplies by it, so
//! the operators of two meshes are comparable whatever their winding
//! conventions, and a mirrored mesh gives the negated operators.

use crate::SpectralError;
use fm_mesh::geometry::{face_areas, face_normals};
use fm_mesh::gradient::{hat_gradients, signed_volume};
use fm_mesh::TriMesh;
use ndarray::{Array2, ArrayView1, ArrayView2};
use rayon::prelude::*;

/// +1 if the mesh's faces wind counter-clockwise seen from outside (its
/// signed volume, taken about its area-weighted centroid, is >= 0), else -1.
pub fn outward_sign(mesh: &TriMesh) -> f64 {
    let c = fm_mesh::geometry::area_weighted_centroid(mesh);
    let shifted: Vec<[f64; 3]> = mesh
        .vertices()
        .iter()
        .map(|p| [p[0] - c[0], p[1] - c[1], p[2] - c[2]])
        .collect();
    let centered = TriMesh::new(shifted, mesh.faces().to_vec()).expect("same faces, finite");
    if signed_volume(&centered) >= 0.0 {
        1.0
    } else {
        -1.0
    }
}

/// The orientation operator `O_f` (k x k, see the module docs) of each
/// column `f` of `functions` (#V by p), in the basis `phi` (#V by k),
/// times `sign` (use [`outward_sign`] of the mesh).
///
/// Returns p matrices; `O[a, b]` is the coefficient on `phi_a` of the
/// (projected) derivative of `phi_b` along `n x grad f`. Cost: one pass
/// over the faces and one #V x k x k product per function.
///
/// Errors: `phi` or `functions` without one row per vertex, non-finite
/// values, `sign` not +1 or -1.
pub fn orientation_operators(
    mesh: &TriMesh,
    phi: ArrayView2<'_, f64>,
    functions: ArrayView2<'_, f64>,
    sign: f64,
) -> Result<Vec<Array2<f64>>, SpectralError> {
    let n = mesh.n_vertices();
    for (what, rows) in [("phi", phi.nrows()), ("functions", functions.nrows())] {
        if rows != n {
            return Err(SpectralError::ShapeMismatch(format!(
                "orientation_operators: {what} has {rows} rows but the mesh has {n} vertices"
            )));
        }
    }
    if sign != 1.0 && sign != -1.0 {
        return Err(SpectralError::InvalidSize(format!(
            "orientation_operators: sign must be +1 or -1, got {sign}"
        )));
    }
    if functions.iter().chain(phi.iter()).any(|v| !v.is_finite()) {
        return Err(SpectralError::InvalidSize(
            "orientation_operators: phi and the functions must be finite".into(),
        ));
    }
    let hats = hat_gradients(mesh);
    let normals = face_normals(mesh);
    let areas = face_areas(mesh);
    let phi_c = phi.as_standard_layout();
    let columns: Vec<ArrayView1<'_, f64>> = functions.columns().into_iter().collect();
    Ok(columns
        .par_iter()
        .map(|f| {
            let y = weak_form_times_basis(mesh, &hats, &normals, &areas, *f, phi_c.view());
            let mut op = phi_c.t().dot(&y);
            op *= sign;
            op
        })
        .collect())
}

/// `M_f Phi` (#V by k), face by face: on face F the row vector
/// `r = sum_j area/3 <n x grad f, grad hat_j> Phi[j, :]` is added to the
/// rows of F's three vertices.
fn weak_form_times_basis(
    mesh: &TriMesh,
    hats: &[[[f64; 3]; 3]],
    normals: &[[f64; 3]],
    areas: &[f64],
    f: ArrayView1<'_, f64>,
    phi: ArrayView2<'_, f64>,
) -> Array2<f64> {
    let k = phi.ncols();
    let mut y = Array2::<f64>::zeros((mesh.n_vertices(), k));
    let mut r = vec![0.0; k];
    for (((face, hat), n), &area) in mesh.faces().iter().zip(hats).zip(normals).zip(areas) {
        let mut grad = [0.0; 3];
        for (c, h) in hat.iter().enumerate() {
            for d in 0..3 {
                grad[d] += f[face[c]] * h[d];
            }
        }
        // X = n x grad f.
        let x = [
            n[1] * grad[2] - n[2] * grad[1],
            n[2] * grad[0] - n[0] * grad[2],
            n[0] * grad[1] - n[1] * grad[0],
        ];
        r.iter_mut().for_each(|v| *v = 0.0);
        for (c, h) in hat.iter().enumerate() {
            let w = area / 3.0 * (x[0] * h[0] + x[1] * h[1] + x[2] * h[2]);
            if w != 0.0 {
                for (acc, &p) in r.iter_mut().zip(phi.row(face[c])) {
                    *acc += w * p;
                }
            }
        }
        for &v in face {
            for (out, &add) in y.row_mut(v).iter_mut().zip(&r) {
                *out += add;
            }
        }
    }
    y
}

/// `sum over pairs of ||C O_1 - O_2 C||_F^2` for `c` (k2 x k1) and operator
/// pairs `(O_1, O_2)` (k1 x k1, k2 x k2, leading blocks used when larger):
/// 0 for a map that commutes with every pair. Errors on mismatched sizes.
pub fn commutator_energy(
    c: ArrayView2<'_, f64>,
    pairs: &[(Array2<f64>, Array2<f64>)],
) -> Result<f64, SpectralError> {
    let (k2, k1) = c.dim();
    let mut total = 0.0;
    for (o1, o2) in pairs {
        if o1.nrows() < k1 || o1.ncols() < k1 || o2.nrows() < k2 || o2.ncols() < k2 {
            return Err(SpectralError::ShapeMismatch(format!(
                "commutator_energy: C is {k2} x {k1} but the operators are {:?} and {:?}",
                o1.dim(),
                o2.dim()
            )));
        }
        let o1 = o1.slice(ndarray::s![..k1, ..k1]);
        let o2 = o2.slice(ndarray::s![..k2, ..k2]);
        let r = c.dot(&o1) - o2.dot(&c);
        total += r.iter().map(|v| v * v).sum::<f64>();
    }
    Ok(total)
}
