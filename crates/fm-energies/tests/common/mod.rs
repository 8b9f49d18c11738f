//! Shared test fixtures: generated meshes, the seeded random generator,
//! random A-orthonormal bases and dense references.
#![allow(dead_code)]

use fm_mesh::primitives::icosphere_flat_subdivided;
use fm_mesh::{laplacian, Laplacian, LaplacianKind, TriMesh};
use ndarray::{Array2, ArrayView2};

/// The workspace's seeded generator (`uniform` in `[0, 1)`, `symmetric`
/// in `[-1, 1)`).
pub use fm_test_support::Rng;

/// Icosahedron subdivided `levels` times, projected on the unit sphere
/// (12, 42, 162, 642 vertices), then radially deformed by `bump`
/// (`r = 1 + bump * f(p)`) so it is not a sphere.
pub fn bumpy_sphere(levels: usize, bump: f64) -> TriMesh {
    let (mut v, f) = icosphere_flat_subdivided(levels).unwrap().into_parts();
    for u in &mut v {
        let r = 1.0 + bump * ((3.0 * u[0]).sin() * (2.0 * u[1]).cos() + 0.5 * u[2] * u[2]);
        *u = [r * u[0], r * 1.3 * u[1], r * 0.8 * u[2]];
    }
    TriMesh::new(v, f).unwrap()
}

pub fn cotan(mesh: &TriMesh) -> Laplacian {
    laplacian(mesh, LaplacianKind::Cotan).unwrap()
}

/// [`bumpy_sphere`] with its cotangent Laplacian: the deformed shape S2 of
/// most energy tests.
pub fn bumpy_with_cotan(levels: usize, bump: f64) -> (TriMesh, Laplacian) {
    let mesh = bumpy_sphere(levels, bump);
    let lap = cotan(&mesh);
    (mesh, lap)
}

/// The mesh with vertex `perm[i]` of the result at the position of vertex
/// `i` of `mesh` (faces relabelled): the same surface, vertices reordered.
/// Returns the new mesh; `perm` maps old ids to new ids.
pub fn permuted(mesh: &TriMesh, perm: &[usize]) -> TriMesh {
    let mut v = vec![[0.0; 3]; mesh.n_vertices()];
    for (old, &new) in perm.iter().enumerate() {
        v[new] = mesh.vertices()[old];
    }
    let f = mesh.faces().iter().map(|t| t.map(|i| perm[i])).collect();
    TriMesh::new(v, f).unwrap()
}

/// A random n x k basis, orthonormal for the diagonal mass `mass`
/// (`Phi^T A Phi = I`), by Cholesky of the Gram matrix.
pub fn random_basis(rng: &mut Rng, mass: &[f64], k: usize) -> Array2<f64> {
    let n = mass.len();
    let m = rng.matrix(n, k);
    let gram = faer::Mat::<f64>::from_fn(k, k, |a, b| {
        (0..n).map(|i| m[[i, a]] * mass[i] * m[[i, b]]).sum()
    });
    let l = gram.llt(faer::Side::Lower).unwrap();
    let l_factor = l.L().to_owned();
    // Phi = M L^{-T}: solve L Phi^T = M^T.
    let mut phi_t = faer::Mat::<f64>::from_fn(k, n, |a, i| m[[i, a]]);
    faer::linalg::triangular_solve::solve_lower_triangular_in_place(
        l_factor.as_ref(),
        phi_t.as_mut(),
        faer::Par::Seq,
    );
    Array2::from_shape_fn((n, k), |(i, a)| phi_t[(a, i)])
}

/// Dense copy of a sprs matrix (tests only: small n).
pub fn dense(m: &sprs::CsMat<f64>) -> faer::Mat<f64> {
    let mut out = faer::Mat::<f64>::zeros(m.rows(), m.cols());
    for (v, (r, c)) in m.iter() {
        out[(r, c)] += *v;
    }
    out
}

/// `sum (a - b)^2` over all entries.
pub fn sq_dist(a: &Array2<f64>, b: &Array2<f64>) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum()
}

/// Max absolute entry difference.
pub fn max_abs_diff(a: &Array2<f64>, b: &Array2<f64>) -> f64 {
    assert_eq!(a.dim(), b.dim());
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

pub fn max_abs(a: &Array2<f64>) -> f64 {
    a.iter().map(|x| x.abs()).fold(0.0, f64::max)
}

/// `Pi a` for a vertex map.
pub fn gather(a: &Array2<f64>, map: &[usize]) -> Array2<f64> {
    Array2::from_shape_fn((map.len(), a.ncols()), |(j, c)| a[[map[j], c]])
}

/// A noisy version of the identity map on n vertices: each entry replaced,
/// with probability `p`, by a random vertex.
pub fn noisy_identity(rng: &mut Rng, n: usize, p: f64) -> Vec<usize> {
    (0..n)
        .map(|j| if rng.uniform() < p { rng.below(n) } else { j })
        .collect()
}

pub fn points(mesh: &TriMesh) -> Array2<f64> {
    mesh.vertex_view().to_owned()
}

/// A noisy map S2 -> S1 roughly following the geometry (n2 entries): for
/// each vertex of `s2` its nearest vertex of `s1` by position, replaced with
/// probability `p` by a random vertex of `s1`.
pub fn noisy_nearest_map(rng: &mut Rng, s1: &TriMesh, s2: &TriMesh, p: f64) -> Vec<usize> {
    let base = fm_spectral::knn::nearest_neighbors(points(s1).view(), points(s2).view()).unwrap();
    noisy_identity(rng, s2.n_vertices(), p)
        .iter()
        .enumerate()
        .map(|(j, &v)| {
            if v == j {
                base[j]
            } else {
                rng.below(s1.n_vertices())
            }
        })
        .collect()
}

/// Asserts that `x` minimizes the quadratic `f` with a zero gradient: for
/// each `eps`, `trials` random perturbations `delta` (entries uniform in
/// `[-eps, eps)`) give `f(x +- delta) >= f(x)`, and the first-order change
/// `f(x + delta) - f(x - delta)` is below 1e-6 of the second-order one.
pub fn assert_quadratic_minimum(
    rng: &mut Rng,
    x: &Array2<f64>,
    f: impl Fn(ArrayView2<f64>) -> f64,
    eps: &[f64],
    trials: usize,
) {
    let at_x = f(x.view());
    let (rows, cols) = x.dim();
    for &eps in eps {
        for _ in 0..trials {
            let delta = rng.matrix(rows, cols) * eps;
            let (plus, minus) = (f((x + &delta).view()), f((x - &delta).view()));
            assert!(
                plus >= at_x && minus >= at_x,
                "eps {eps}: {plus} / {minus} < {at_x}"
            );
            assert!(
                (plus - minus).abs() < 1e-6 * (plus + minus - 2.0 * at_x),
                "gradient not ~0 at eps {eps}"
            );
        }
    }
}
