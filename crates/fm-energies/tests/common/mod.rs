//! Shared test fixtures: generated meshes, a seeded random generator,
//! random A-orthonormal bases and dense references.
#![allow(dead_code)]

use fm_mesh::primitives::icosphere_flat_subdivided;
use fm_mesh::{laplacian, Laplacian, LaplacianKind, TriMesh};
use ndarray::Array2;

/// splitmix64: deterministic, dependency-free.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Rng(seed)
    }
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [-1, 1).
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }
    pub fn matrix(&mut self, rows: usize, cols: usize) -> Array2<f64> {
        Array2::from_shape_fn((rows, cols), |_| self.uniform())
    }
    pub fn map(&mut self, len: usize, n_target: usize) -> Vec<usize> {
        (0..len).map(|_| self.below(n_target)).collect()
    }
    /// A random permutation of 0..n (Fisher-Yates).
    pub fn permutation(&mut self, n: usize) -> Vec<usize> {
        let mut p: Vec<usize> = (0..n).collect();
        for i in (1..n).rev() {
            let j = self.below(i + 1);
            p.swap(i, j);
        }
        p
    }
}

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
        .map(|j| {
            if (rng.uniform() + 1.0) / 2.0 < p {
                rng.below(n)
            } else {
                j
            }
        })
        .collect()
}

pub fn points(mesh: &TriMesh) -> Array2<f64> {
    mesh.vertex_view().to_owned()
}
