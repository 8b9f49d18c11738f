//! The reduced problem of a mesh: the partition of unity, the Galerkin
//! matrices, the reduced basis against the mesh's own eigenpairs, and the
//! dense map lifted from a reduced one.

use fm_mesh::preprocess::{preprocess, PreprocessOptions};
use fm_mesh::primitives::icosphere;
use fm_mesh::{laplacian, LaplacianKind, TriMesh};
use fm_spectral::eigen::{eigen_basis, EigenOptions};
use fm_spectral::reduced::{lift_map, LiftOptions, ReducedOptions, ReducedSpace};
use fm_spectral::SpectralError;
use ndarray::{Array1, Array2};

/// FAUST_r 041, centered and scaled to unit area.
fn faust() -> TriMesh {
    let mesh = fm_test_support::shared_mesh("data/faust_r/tr_reg_041.off");
    preprocess(&mesh, &PreprocessOptions::default())
        .unwrap()
        .mesh
}

fn space(mesh: &TriMesh, m: usize) -> (fm_mesh::Laplacian, ReducedSpace) {
    let lap = laplacian(mesh, LaplacianKind::Cotan).unwrap();
    let opts = ReducedOptions {
        n_samples: m,
        ..Default::default()
    };
    let space = ReducedSpace::new(mesh, &lap, &opts).unwrap();
    (lap, space)
}

fn pseudo_random(n: usize, seed: u64) -> Array1<f64> {
    let mut state = seed;
    Array1::from_shape_fn(n, |_| {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((state >> 11) as f64 / (1u64 << 53) as f64) - 0.5
    })
}

/// `x^T B y` for a sparse B.
fn form(b: &sprs::CsMat<f64>, x: &Array1<f64>, y: &Array1<f64>) -> f64 {
    let mut acc = 0.0;
    for (col, column) in b.outer_iterator().enumerate() {
        for (row, &v) in column.iter() {
            acc += x[row] * v * y[col];
        }
    }
    acc
}

#[test]
fn the_local_functions_are_a_partition_of_unity() {
    let mesh = faust();
    let (lap, space) = space(&mesh, 400);
    assert_eq!(space.n_samples(), 400);
    assert_eq!(space.interpolation.rows(), mesh.n_vertices());
    for (i, row) in space.interpolation.outer_iterator().enumerate() {
        let sum: f64 = row.data().iter().sum();
        assert!((sum - 1.0).abs() < 1e-12, "row {i} sums to {sum}");
        assert!(row.data().iter().all(|&u| u > 0.0), "row {i}");
        // Every vertex is covered by its own cell's local function.
        assert!(row.indices().contains(&space.cells[i]), "row {i}");
    }
    let per_row = space.interpolation.nnz() as f64 / mesh.n_vertices() as f64;
    assert!(
        (5.0..14.0).contains(&per_row),
        "{per_row} local functions per vertex"
    );
    let area: f64 = lap.mass.iter().sum();
    let lumped: f64 = space.laplacian.mass.iter().sum();
    assert!((lumped - area).abs() < 1e-12 * area);
}

#[test]
fn the_reduced_matrices_are_the_galerkin_forms() {
    let mesh = faust();
    let (lap, space) = space(&mesh, 300);
    let m = space.n_samples();
    let (x, y) = (pseudo_random(m, 1), pseudo_random(m, 2));
    let lift = |c: &Array1<f64>| {
        space
            .lift(c.view().insert_axis(ndarray::Axis(1)))
            .unwrap()
            .column(0)
            .to_owned()
    };
    let (ux, uy) = (lift(&x), lift(&y));
    let w_full = form(&lap.stiffness, &ux, &uy);
    let w_red = form(&space.laplacian.stiffness, &x, &y);
    assert!((w_full - w_red).abs() < 1e-10 * w_full.abs().max(1.0));
    let a_full: f64 = (0..ux.len()).map(|i| ux[i] * lap.mass[i] * uy[i]).sum();
    let a_red = form(&space.consistent_mass, &x, &y);
    assert!((a_full - a_red).abs() < 1e-12 * a_full.abs().max(1e-6));
    // W_r kills constants and is positive semi-definite.
    let ones = Array1::from_elem(m, 1.0);
    for j in 0..m {
        let e = Array1::from_shape_fn(m, |i| if i == j { 1.0 } else { 0.0 });
        assert!(form(&space.laplacian.stiffness, &e, &ones).abs() < 1e-9);
    }
    assert!(form(&space.laplacian.stiffness, &x, &x) > 0.0);
    // Constants lift to constants.
    assert!(lift(&ones).iter().all(|&v| (v - 1.0).abs() < 1e-12));
}

#[test]
fn the_reduced_spectrum_bounds_the_mesh_spectrum_from_above_and_is_close() {
    let mesh = faust();
    let (lap, space) = space(&mesh, 1500);
    let k = 40;
    let exact = eigen_basis(&lap, k, &EigenOptions::default()).unwrap();
    let reduced = space.basis(k, &EigenOptions::default()).unwrap();
    for j in 1..k {
        let (r, e) = (reduced.eigenvalues[j], exact.eigenvalues[j]);
        // Rayleigh-Ritz in span(U): upper bounds.
        assert!(
            r >= e * (1.0 - 1e-9),
            "eigenvalue {j}: reduced {r} below exact {e}"
        );
        assert!(r <= 1.1 * e, "eigenvalue {j}: reduced {r} vs exact {e}");
    }
    // Orthonormal for the lumped reduced mass.
    let psi = &reduced.vectors;
    let a = &space.laplacian.mass;
    for i in 0..k {
        for j in 0..k {
            let g: f64 = (0..psi.nrows())
                .map(|r| psi[[r, i]] * a[r] * psi[[r, j]])
                .sum();
            let target = if i == j { 1.0 } else { 0.0 };
            assert!((g - target).abs() < 1e-9, "gram [{i}, {j}] = {g}");
        }
    }
    // The lifted basis spans the mesh's low eigenfunctions: the singular
    // values of Phi^T A P (P the A-orthonormalized lift) are cosines of
    // the principal angles.
    let lifted = space.lift(psi.view()).unwrap();
    let kk = 20;
    let p = a_orthonormal(&lifted.slice(ndarray::s![.., ..kk]).to_owned(), &lap.mass);
    let phi = exact.vectors.slice(ndarray::s![.., ..kk]);
    let mut cross = Array2::<f64>::zeros((kk, kk));
    for r in 0..phi.nrows() {
        for i in 0..kk {
            for j in 0..kk {
                cross[[i, j]] += phi[[r, i]] * lap.mass[r] * p[[r, j]];
            }
        }
    }
    let mean_cos2 = (&cross * &cross).sum() / kk as f64;
    assert!(mean_cos2 > 0.98, "mean squared cosine {mean_cos2}");
}

/// Gram-Schmidt in the A inner product (columns of `x`).
fn a_orthonormal(x: &Array2<f64>, mass: &[f64]) -> Array2<f64> {
    let mut q = x.clone();
    for j in 0..q.ncols() {
        for i in 0..j {
            let d: f64 = (0..q.nrows())
                .map(|r| q[[r, i]] * mass[r] * q[[r, j]])
                .sum();
            for r in 0..q.nrows() {
                q[[r, j]] -= d * q[[r, i]];
            }
        }
        let norm: f64 = (0..q.nrows())
            .map(|r| q[[r, j]] * mass[r] * q[[r, j]])
            .sum::<f64>()
            .sqrt();
        q.column_mut(j).mapv_inplace(|v| v / norm);
    }
    q
}

#[test]
fn a_renumbered_copy_is_matched_exactly_through_its_samples() {
    let a = icosphere(4).unwrap();
    let n = a.n_vertices();
    // A scrambled numbering: i -> (i * 7919 + 13) mod n is a bijection for prime-free n.
    let perm: Vec<usize> = (0..n).map(|i| (i * 7919 + 13) % n).collect();
    let mut seen = vec![false; n];
    perm.iter().for_each(|&p| seen[p] = true);
    assert!(seen.iter().all(|&s| s), "not a permutation");
    // New vertex i is old vertex perm[i].
    let b = fm_test_support::permuted(&a, &perm);
    let (_, space_a) = space(&a, 150);
    let (_, space_b) = space(&b, 150);
    // The reduced map: each sample of a to the sample of b nearest in 3-D.
    let pos = |m: &TriMesh, v: usize| m.vertices()[v];
    let d2 = |p: [f64; 3], q: [f64; 3]| (0..3).map(|k| (p[k] - q[k]).powi(2)).sum::<f64>();
    let p2p_samples: Vec<usize> = space_a
        .samples
        .iter()
        .map(|&s| {
            (0..space_b.n_samples())
                .min_by(|&x, &y| {
                    d2(pos(&a, s), pos(&b, space_b.samples[x]))
                        .total_cmp(&d2(pos(&a, s), pos(&b, space_b.samples[y])))
                })
                .unwrap()
        })
        .collect();
    let (emb_a, emb_b) = (a.vertex_view(), b.vertex_view());
    let lifted = lift_map(
        &space_a,
        &space_b,
        &p2p_samples,
        emb_a,
        emb_b,
        &LiftOptions::default(),
    )
    .unwrap();
    // Vertex x of a is old vertex x; in b it is new_of_old[x].
    for (x, &y) in lifted.iter().enumerate() {
        assert_eq!(perm[y], x, "vertex {x}");
    }
    // Matching a with itself through the identity gives the identity.
    let identity: Vec<usize> = (0..space_a.n_samples()).collect();
    let same = lift_map(
        &space_a,
        &space_a,
        &identity,
        emb_a,
        emb_a,
        &LiftOptions::default(),
    );
    assert!(same.unwrap().iter().enumerate().all(|(x, &y)| x == y));
}

#[test]
fn bad_sizes_are_errors() {
    let a = icosphere(3).unwrap();
    let (_, s) = space(&a, 60);
    let lap = laplacian(&icosphere(2).unwrap(), LaplacianKind::Cotan).unwrap();
    assert!(matches!(
        ReducedSpace::new(&a, &lap, &ReducedOptions::default()),
        Err(SpectralError::ShapeMismatch(_))
    ));
    let lap = laplacian(&a, LaplacianKind::Cotan).unwrap();
    for opts in [
        ReducedOptions {
            n_samples: 2,
            ..Default::default()
        },
        ReducedOptions {
            support_factor: f64::NAN,
            ..Default::default()
        },
    ] {
        assert!(matches!(
            ReducedSpace::new(&a, &lap, &opts),
            Err(SpectralError::InvalidSize(_))
        ));
    }
    let emb = a.vertex_view();
    let short = vec![0usize; 10];
    assert!(lift_map(&s, &s, &short, emb, emb, &LiftOptions::default()).is_err());
    let out_of_range = vec![60usize; 60];
    assert!(matches!(
        lift_map(&s, &s, &out_of_range, emb, emb, &LiftOptions::default()),
        Err(SpectralError::IndexOutOfRange { .. })
    ));
    assert!(s.lift(Array2::<f64>::zeros((5, 2)).view()).is_err());
}
