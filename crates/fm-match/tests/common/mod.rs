//! Shared helpers of the fm-match integration tests.
#![allow(dead_code, unused_imports)]

use fm_energies::smooth::ShellsParams;
use fm_match::{Shape, ShapeOptions, SolverConfig};
use fm_mesh::TriMesh;
use std::path::Path;

pub use fm_test_support::{inverse_permutation, permutation, permuted};
/// Paths inside the repository and the shared data set (a missing shared
/// file fails the test, naming it).
pub use fm_test_support::{repo_arg as repo, shared_arg as shared};

pub fn read(path: &str) -> TriMesh {
    fm_mesh::io::read_mesh(Path::new(path)).unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// A shape (cotan Laplacian) with its basis of `n_eigen` functions computed.
pub fn shape(mesh: TriMesh, n_eigen: usize) -> Shape {
    let shape = Shape::new(mesh, &ShapeOptions::default()).unwrap();
    shape.basis(n_eigen).unwrap();
    shape
}

/// A map file: one 0-based id per line (any count, ids unchecked).
pub fn read_map(path: &str) -> Vec<usize> {
    fm_mesh::io::ids::read_column(Path::new(path))
        .unwrap_or_else(|e| panic!("{e}"))
        .into_iter()
        .map(|(_, id)| usize::try_from(id).unwrap())
        .collect()
}

/// Landmark pairs "i j" (0-based, ids unchecked).
pub fn read_landmarks(path: &str) -> Vec<(usize, usize)> {
    let any = usize::MAX;
    fm_mesh::io::ids::read_pairs(Path::new(path), fm_mesh::io::IdBase::Zero, any, any)
        .unwrap_or_else(|e| panic!("{e}"))
}

/// A preset with a short schedule (k = 10..30) for small meshes and bases
/// of 30 functions.
pub fn short(name: &str) -> SolverConfig {
    let mut c = SolverConfig::preset(name).unwrap();
    c.k_init = 10;
    c.step = 5;
    c.nit = 4;
    c.n_inner = c.n_inner.min(2);
    if let Some(sm) = c.smooth.as_mut() {
        if let Some(shells) = sm.energy_params::<ShellsParams>() {
            let k = 20;
            sm.energy = std::sync::Arc::new(ShellsParams {
                k,
                ..shells.clone()
            });
        }
    }
    c
}

/// Fraction of entries where `a` and `b` agree.
pub fn agreement(a: &[usize], b: &[usize]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter().zip(b).filter(|(x, y)| x == y).count() as f64 / a.len() as f64
}

/// Dirichlet energy of the map `p2p_12` (n1 entries): `tr(Y^T W_1 Y)` with
/// `Y = X_2[p2p_12]` (W_1 the source's stiffness, X_2 target coordinates).
pub fn dirichlet_energy(shape_1: &Shape, shape_2: &Shape, p2p_12: &[usize]) -> f64 {
    let x2 = shape_2.points();
    let w = &shape_1.laplacian().unwrap().stiffness;
    let mut e = 0.0;
    for (col, column) in w.outer_iterator().enumerate() {
        for (row, &value) in column.iter() {
            let (a, b) = (x2.row(p2p_12[row]), x2.row(p2p_12[col]));
            e += value * a.dot(&b);
        }
    }
    e
}

/// Percentage of the target's area whose vertices `p2p_12` hits.
pub fn coverage(shape_2: &Shape, p2p_12: &[usize]) -> f64 {
    let mut hit = vec![false; shape_2.n_vertices()];
    for &j in p2p_12 {
        hit[j] = true;
    }
    let mass = shape_2.mass().unwrap();
    let total: f64 = mass.iter().sum();
    100.0
        * hit
            .iter()
            .zip(mass)
            .filter(|(h, _)| **h)
            .map(|(_, a)| a)
            .sum::<f64>()
        / total
}

/// `mesh` and a copy with its vertex ids shuffled (`permutation(n, seed)`,
/// see `fm_test_support::permuted`), as shapes with bases of `n_eigen`
/// functions: `(s1, s2, perm, inverse)`, where vertex q of S2 is vertex
/// `perm[q]` of S1, so the true p2p_21 is `perm` and p2p_12 is `inverse`.
pub fn renumbered_pair(
    mesh: &TriMesh,
    seed: u64,
    n_eigen: usize,
) -> (Shape, Shape, Vec<usize>, Vec<usize>) {
    let perm = permutation(mesh.n_vertices(), seed);
    let inverse = inverse_permutation(&perm);
    let s1 = shape(mesh.clone(), n_eigen);
    let s2 = shape(permuted(mesh, &perm), n_eigen);
    (s1, s2, perm, inverse)
}
