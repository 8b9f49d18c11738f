//! Shared helpers of the fm-match integration tests.
#![allow(dead_code)]

use fm_energies::smooth::ShellsParams;
use fm_match::{Shape, ShapeOptions, SolverConfig};
use fm_mesh::TriMesh;
use std::path::Path;

/// A path inside the repository.
pub fn repo(rel: &str) -> String {
    format!("{}/../../{rel}", env!("CARGO_MANIFEST_DIR"))
}

/// A path inside the shared data folder (a sibling of the repository).
pub fn shared(rel: &str) -> String {
    format!("{}/../../../shared/{rel}", env!("CARGO_MANIFEST_DIR"))
}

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

/// A fixed pseudo-random permutation of 0..n.
pub fn permutation(n: usize, seed: u64) -> Vec<usize> {
    let mut state = seed;
    let mut p: Vec<usize> = (0..n).collect();
    for i in (1..n).rev() {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let j = ((state >> 33) as usize) % (i + 1);
        p.swap(i, j);
    }
    p
}

/// The mesh with vertex q of the result being vertex `perm[q]` of `mesh`.
pub fn permuted(mesh: &TriMesh, perm: &[usize]) -> TriMesh {
    let mut inverse = vec![0; perm.len()];
    for (q, &old) in perm.iter().enumerate() {
        inverse[old] = q;
    }
    let vertices = perm.iter().map(|&old| mesh.vertices()[old]).collect();
    let faces = mesh
        .faces()
        .iter()
        .map(|f| [inverse[f[0]], inverse[f[1]], inverse[f[2]]])
        .collect();
    TriMesh::new(vertices, faces).unwrap()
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
