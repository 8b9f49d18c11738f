//! # fm-test-support
//!
//! Helpers shared by the workspace's tests, benches and examples (a
//! dev-dependency only, never published). It owns:
//! - [`Rng`]: the seeded generator (`fm_mesh::rng::SplitMix64`, re-exported);
//! - paths: [`repo_path`], [`fixture_path`], [`shared_path`] (the data set
//!   beside the checkout, `../shared`; a missing file is a failure that says
//!   what is missing, never a skip), the same as strings ([`repo_arg`],
//!   [`shared_arg`]) and the meshes and maps read from them ([`read_map`],
//!   [`fixture_pair`]: the bundled pair and its ground truth);
//! - [`three_pages`]: a small non-manifold fixture;
//! - [`dir_entries`]: what a folder holds, sorted;
//! - [`random_matrix`]: a seeded random matrix; [`align_column_signs`] of
//!   two bases through a correspondence;
//! - permutations: [`permutation`], [`inverse_permutation`], [`permuted`]
//!   (a mesh with its vertices renumbered) and [`agreement`];
//! - [`cpu_seconds`]: this process's CPU time, for examples that print
//!   their own timings.
//!
//! Generated shapes with known geometry are public API of
//! `fm_mesh::primitives`; the bundled pair is [`fixture_mesh`]`("pair/creature_a.off")`.

use fm_mesh::TriMesh;
use std::path::{Path, PathBuf};

pub use fm_mesh::rng::SplitMix64 as Rng;

/// The repository's root (the folder of the workspace `Cargo.toml`).
fn repo_root() -> &'static Path {
    // This crate is `<repo>/crates/fm-test-support`.
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
}

/// `rel` inside the repository (`repo_path("docs/cli.md")`).
pub fn repo_path(rel: &str) -> PathBuf {
    repo_root().join(rel)
}

/// `rel` inside the repository's `fixtures/` (`fixture_path("pair/landmarks.txt")`).
pub fn fixture_path(rel: &str) -> PathBuf {
    repo_root().join("fixtures").join(rel)
}

/// `rel` inside the shared data set, the folder `shared` beside the
/// checkout (`shared_path("data/faust_r/tr_reg_041.off")`).
///
/// Panics, naming the path, when it does not exist: the tests that read it
/// need it (CI has it), so its absence is a failure, not a reason to skip.
pub fn shared_path(rel: &str) -> PathBuf {
    let path = repo_root().join("../shared").join(rel);
    assert!(
        path.exists(),
        "{}: missing. These tests read the shared data set, the folder `shared` \
         beside the checkout (../shared/data/MANIFEST.md lists it); put it there",
        path.display()
    );
    path
}

/// [`repo_path`] as a string (for command lines and `&str` APIs).
pub fn repo_arg(rel: &str) -> String {
    repo_path(rel).to_string_lossy().into_owned()
}

/// [`shared_path`] as a string (for command lines and `&str` APIs).
pub fn shared_arg(rel: &str) -> String {
    shared_path(rel).to_string_lossy().into_owned()
}

/// The mesh at `path`; panics with the path and the reader's error.
pub fn read_mesh(path: &Path) -> TriMesh {
    fm_mesh::io::read_mesh(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The mesh `rel` of the shared data set (`shared_mesh("data/faust_r/tr_reg_000.off")`).
pub fn shared_mesh(rel: &str) -> TriMesh {
    read_mesh(&shared_path(rel))
}

/// The mesh `rel` of the repository's `fixtures/`.
pub fn fixture_mesh(rel: &str) -> TriMesh {
    read_mesh(&fixture_path(rel))
}

/// The 0-based map file at `path`: `n_from` lines, each a vertex of the mesh
/// of `n_to` vertices it points into (`fm_mesh::io::ids::read_map`); panics
/// with the reader's error.
pub fn read_map(path: &Path, n_from: usize, n_to: usize) -> Vec<usize> {
    let roles = ("source", "target");
    fm_mesh::io::ids::read_map(path, fm_mesh::io::IdBase::Zero, n_from, n_to, roles)
        .unwrap_or_else(|e| panic!("{e}"))
        .into_vec()
}

/// The bundled pair `fixtures/pair/creature_a.off`, `creature_b.off` and its
/// ground truth `p2p_12` (`gt_a_to_b.txt`: for each vertex of a, its vertex
/// of b).
pub fn fixture_pair() -> (TriMesh, TriMesh, Vec<usize>) {
    let (a, b) = (
        fixture_mesh("pair/creature_a.off"),
        fixture_mesh("pair/creature_b.off"),
    );
    let p2p_12 = read_map(
        &fixture_path("pair/gt_a_to_b.txt"),
        a.n_vertices(),
        b.n_vertices(),
    );
    (a, b, p2p_12)
}

/// A book of three pages: the triangles `[0, 1, 2]`, `[1, 0, 3]`, `[0, 1, 4]`
/// on the spine `(0, 0, 0)` - `(1, 0, 0)`, their tips `(0.5, 1, 0)`,
/// `(0.5, -1, 0)` and `(0.5, 0, 1)`: the smallest non-manifold edge (three
/// faces on 0-1), no angle above 90 degrees.
pub fn three_pages() -> TriMesh {
    let spine = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]];
    let tips = [[0.5, 1.0, 0.0], [0.5, -1.0, 0.0], [0.5, 0.0, 1.0]];
    let faces = vec![[0, 1, 2], [1, 0, 3], [0, 1, 4]];
    TriMesh::new([spine.as_slice(), &tips].concat(), faces).expect("a valid book")
}

/// The text of `path`; panics with the path and the error.
pub fn read_text(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The names of the entries of the folder `dir`, sorted (to see what a
/// write left behind).
pub fn dir_entries(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

/// A `rows x cols` matrix of entries uniform in `[-0.5, 0.5)`, fixed by
/// `seed` (a fresh generator's [`Rng::matrix`], halved).
pub fn random_matrix(rows: usize, cols: usize, seed: u64) -> ndarray::Array2<f64> {
    Rng::new(seed).matrix(rows, cols) * 0.5
}

/// Flips the columns of `phi_2` (n2 x k) whose sign disagrees with
/// `phi_1`'s (n1 x k, at least k columns) through the corresponding vertices
/// `(gt_1[i], gt_2[i])`: eigenvectors are defined up to sign, and matched
/// bases should agree on a ground-truth correspondence.
pub fn align_column_signs(
    phi_1: ndarray::ArrayView2<f64>,
    phi_2: &mut ndarray::Array2<f64>,
    (gt_1, gt_2): (&[usize], &[usize]),
) {
    for col in 0..phi_2.ncols() {
        let agreement: f64 = gt_1
            .iter()
            .zip(gt_2)
            .map(|(&a, &b)| phi_1[[a, col]] * phi_2[[b, col]])
            .sum();
        if agreement < 0.0 {
            phi_2.column_mut(col).mapv_inplace(|v| -v);
        }
    }
}

/// A fixed random permutation of `0..n` for `seed`.
pub fn permutation(n: usize, seed: u64) -> Vec<usize> {
    Rng::new(seed).permutation(n)
}

/// The inverse of the permutation `p`: `inverse[p[i]] = i`.
pub fn inverse_permutation(p: &[usize]) -> Vec<usize> {
    let mut inverse = vec![0; p.len()];
    for (i, &j) in p.iter().enumerate() {
        inverse[j] = i;
    }
    inverse
}

/// `mesh` with its vertices renumbered: vertex `q` of the result is vertex
/// `old_of_new[q]` of `mesh` (faces relabelled), the same surface. The
/// pointwise map result -> mesh is `old_of_new`; mesh -> result is its
/// [`inverse_permutation`].
pub fn permuted(mesh: &TriMesh, old_of_new: &[usize]) -> TriMesh {
    let new_of_old = inverse_permutation(old_of_new);
    let vertices = old_of_new.iter().map(|&old| mesh.vertices()[old]).collect();
    let faces = mesh
        .faces()
        .iter()
        .map(|f| f.map(|old| new_of_old[old]))
        .collect();
    TriMesh::new(vertices, faces).expect("a permutation of a valid mesh is valid")
}

/// Fraction of the entries where the maps `a` and `b` agree (same length).
pub fn agreement(a: &[usize], b: &[usize]) -> f64 {
    assert_eq!(a.len(), b.len(), "the maps must have the same length");
    a.iter().zip(b).filter(|(x, y)| x == y).count() as f64 / a.len().max(1) as f64
}

/// CPU seconds (user + system, all threads) of this process so far, from
/// `/proc/self/stat` (Linux; NaN elsewhere): on a shared machine CPU time
/// is a steadier measure than wall time (examples and benches that print
/// their own timings).
pub fn cpu_seconds() -> f64 {
    let Ok(stat) = std::fs::read_to_string("/proc/self/stat") else {
        return f64::NAN;
    };
    // Fields after the parenthesized command name; utime and stime are the
    // 14th and 15th fields of the whole line, in clock ticks (100 per second
    // on Linux).
    let after = stat.rsplit(')').next().unwrap_or("");
    let fields: Vec<&str> = after.split_whitespace().collect();
    let ticks = |i: usize| fields.get(i).and_then(|v| v.parse::<f64>().ok());
    match (ticks(11), ticks(12)) {
        (Some(u), Some(s)) => (u + s) / 100.0,
        _ => f64::NAN,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_permuted_mesh_is_the_same_surface_and_inverts() {
        let mesh = fm_mesh::primitives::icosphere(1).unwrap();
        let p = permutation(mesh.n_vertices(), 5);
        let q = inverse_permutation(&p);
        assert!(p.iter().enumerate().all(|(i, &j)| q[j] == i));
        let shuffled = permuted(&mesh, &p);
        for (new, &old) in p.iter().enumerate() {
            assert_eq!(shuffled.vertices()[new], mesh.vertices()[old]);
        }
        let area = |m: &TriMesh| fm_mesh::geometry::total_area(m);
        assert!((area(&shuffled) - area(&mesh)).abs() < 1e-12);
        assert_eq!(permuted(&shuffled, &q), mesh);
        assert_eq!(agreement(&p, &p), 1.0);
    }

    #[test]
    fn paths_lead_to_the_repository_and_the_shared_data() {
        assert!(repo_path("Cargo.toml").is_file());
        assert!(fixture_path("pair").is_dir());
        assert!(shared_path("data/MANIFEST.md").is_file());
        let missing = std::panic::catch_unwind(|| shared_path("data/no_such_file.off"));
        let message = *missing.unwrap_err().downcast::<String>().unwrap();
        assert!(
            message.contains("no_such_file.off") && message.contains("shared"),
            "{message}"
        );
    }
}
