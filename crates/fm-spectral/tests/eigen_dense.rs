//! The dense reference solver against closed-form spectra.

mod eigen_support;

use eigen_support::*;
use fm_mesh::laplacian::cotan_laplacian;
use fm_spectral::eigen::{dense_eigen, eigen_basis, EigenOptions};

#[test]
fn dense_sphere_has_the_spherical_harmonic_spectrum() {
    let mesh = icosphere(3, [0.0; 3]);
    let lap = cotan_laplacian(&mesh);
    let basis = dense_eigen(&lap, 25).unwrap();
    assert!(basis.eigenvalues[0].abs() < 1e-8);
    let mut j = 0;
    for l in 0..5usize {
        let exact = (l * (l + 1)) as f64;
        for _ in 0..2 * l + 1 {
            let got = basis.eigenvalues[j];
            assert!(
                (got - exact).abs() <= 0.03 * exact.max(1.0) + 1e-8,
                "eigenvalue {j}: {got} vs l(l+1) = {exact}"
            );
            j += 1;
        }
    }
    assert!(orthonormality_error(basis.vectors.view(), &lap.mass) < 1e-10);
    assert!(max_relative_residual(&lap, &basis.eigenvalues, basis.vectors.view()) < 1e-9);
}

/// Groups of indices whose eigenvalues agree to `rel` (a numerically
/// degenerate eigenspace, whose basis is arbitrary).
fn clusters(eigenvalues: &[f64], rel: f64) -> Vec<std::ops::Range<usize>> {
    let mut out = Vec::new();
    let mut start = 0;
    for j in 1..=eigenvalues.len() {
        let close = j < eigenvalues.len()
            && (eigenvalues[j] - eigenvalues[j - 1]).abs() <= rel * eigenvalues[j].abs().max(1.0);
        if !close {
            out.push(start..j);
            start = j;
        }
    }
    out
}

/// The two bases span the same eigenspaces: `M = Phi_1^T A Phi_2` is
/// block diagonal over the clusters with orthogonal diagonal blocks, i.e.
/// the spectral projectors of every cluster agree.
fn assert_same_eigenspaces(
    lap: &fm_mesh::Laplacian,
    lanczos: &fm_spectral::basis::Basis,
    dense: &fm_spectral::basis::Basis,
    tol: f64,
) {
    let k = lanczos.k();
    let mut weighted = dense.vectors.clone();
    for (mut row, &a) in weighted.rows_mut().into_iter().zip(&lap.mass) {
        row *= a;
    }
    let m = lanczos.vectors.t().dot(&weighted);
    let groups = clusters(&dense.eigenvalues, 1e-6);
    let group_of = |i: usize| groups.iter().position(|g| g.contains(&i)).unwrap();
    for i in 0..k {
        for j in 0..k {
            if group_of(i) != group_of(j) {
                assert!(
                    m[[i, j]].abs() < tol,
                    "vector {i} of Lanczos overlaps dense vector {j} of another eigenvalue: {}",
                    m[[i, j]]
                );
            }
        }
    }
    for g in &groups {
        let block = m.slice(ndarray::s![g.clone(), g.clone()]);
        let gram = block.t().dot(&block);
        for ((i, j), &x) in gram.indexed_iter() {
            let target = if i == j { 1.0 } else { 0.0 };
            assert!(
                (x - target).abs() < tol,
                "eigenspace {g:?} differs between the solvers"
            );
        }
    }
}

fn assert_same_eigenvalues(got: &[f64], expected: &[f64]) {
    for (j, (&x, &y)) in got.iter().zip(expected).enumerate() {
        assert!(
            (x - y).abs() <= 1e-8 * y.abs().max(1.0),
            "eigenvalue {j}: Lanczos {x} vs dense {y}"
        );
    }
}

#[test]
fn lanczos_equals_dense_on_the_sphere_up_to_rotations_in_eigenspaces() {
    let mesh = icosphere(3, [0.0; 3]);
    let lap = cotan_laplacian(&mesh);
    // 49 = l <= 6; the dense value 50 (l = 7) is far above, so no cluster is cut.
    let k = 49;
    let dense = dense_eigen(&lap, k + 1).unwrap();
    assert!(dense.eigenvalues[k] > 1.2 * dense.eigenvalues[k - 1]);
    let dense = dense_eigen(&lap, k).unwrap();
    let lanczos = eigen_basis(&lap, k, &EigenOptions::default()).unwrap();
    assert_same_eigenvalues(&lanczos.eigenvalues, &dense.eigenvalues);
    assert_same_eigenspaces(&lap, &lanczos, &dense, 1e-6);
}

/// A bumpy sphere has simple eigenvalues, so both solvers must return the
/// same vectors, sign convention included.
#[test]
fn lanczos_equals_dense_vector_by_vector_on_a_bumpy_sphere() {
    let sphere = icosphere(3, [0.0; 3]);
    let bumpy: Vec<[f64; 3]> = sphere
        .vertices()
        .iter()
        .map(|&[x, y, z]| {
            let r = 1.0 + 0.15 * (3.0 * x).sin() * (2.0 * y + 0.5).cos() + 0.1 * z * z * z;
            [r * x * 1.3, r * y, r * z * 0.8]
        })
        .collect();
    let mesh = fm_mesh::TriMesh::new(bumpy, sphere.faces().to_vec()).unwrap();
    let lap = cotan_laplacian(&mesh);
    let k = 60;
    let dense = dense_eigen(&lap, k).unwrap();
    let lanczos = eigen_basis(&lap, k, &EigenOptions::default()).unwrap();
    assert_same_eigenvalues(&lanczos.eigenvalues, &dense.eigenvalues);
    let groups = clusters(&dense.eigenvalues, 1e-4);
    assert_eq!(
        groups.len(),
        k,
        "the bumpy sphere should have a simple spectrum"
    );
    for j in 0..k {
        let (a, b) = (lanczos.vectors.column(j), dense.vectors.column(j));
        let scale = b.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let diff = a
            .iter()
            .zip(b)
            .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
        assert!(
            diff < 1e-6 * scale,
            "eigenvector {j} differs by {diff} (scale {scale})"
        );
    }
}

/// Ten disjoint spheres of different radii: ten zero eigenvalues, more
/// than the block size, then the l = 1 triples 2 / r^2.
#[test]
fn lanczos_resolves_more_zero_modes_than_its_block_size() {
    let mut mesh = icosphere(2, [0.0; 3]);
    for c in 1..10 {
        let r = 1.0 + 0.15 * c as f64;
        let s = icosphere(2, [0.0; 3]);
        let v = s
            .vertices()
            .iter()
            .map(|p| [r * p[0] + 4.0 * c as f64, r * p[1], r * p[2]])
            .collect();
        mesh = union(
            &mesh,
            &fm_mesh::TriMesh::new(v, s.faces().to_vec()).unwrap(),
        );
    }
    let lap = cotan_laplacian(&mesh);
    let k = 25;
    let opts = EigenOptions::default();
    assert!(opts.block_size < 10);
    let dense = dense_eigen(&lap, k + 1).unwrap();
    assert!(dense.eigenvalues[k] - dense.eigenvalues[k - 1] > 1e-3);
    let dense = dense_eigen(&lap, k).unwrap();
    let lanczos = eigen_basis(&lap, k, &opts).unwrap();
    for j in 0..10 {
        assert!(
            lanczos.eigenvalues[j].abs() < 1e-8,
            "{:?}",
            lanczos.eigenvalues
        );
    }
    // The largest sphere (r = 2.35) has the smallest nonzero value, 2 / r^2 = 0.36.
    assert!(lanczos.eigenvalues[10] > 0.3, "{:?}", lanczos.eigenvalues);
    assert_same_eigenvalues(&lanczos.eigenvalues, &dense.eigenvalues);
    assert_same_eigenspaces(&lap, &lanczos, &dense, 1e-6);
}

/// With k close to n there is no room for a Krylov basis: small meshes
/// fall back to the dense solver, up to k = n.
#[test]
fn k_close_to_n_falls_back_to_the_dense_solver() {
    let mesh = icosphere(1, [0.0; 3]);
    let lap = cotan_laplacian(&mesh);
    let n = mesh.n_vertices();
    for k in [n - 2, n] {
        let lanczos = eigen_basis(&lap, k, &EigenOptions::default()).unwrap();
        let dense = dense_eigen(&lap, k).unwrap();
        assert_eq!(lanczos, dense);
        assert_eq!(lanczos.k(), k);
        assert!(orthonormality_error(lanczos.vectors.view(), &lap.mass) < 1e-10);
    }
}
