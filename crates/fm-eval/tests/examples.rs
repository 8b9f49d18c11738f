//! The crate's example runs its own code here (the example file is
//! compiled in as a module): on the bundled pair with no arguments, and on
//! generated pairs whose answers are known (a permuted copy of a mesh).

#[allow(dead_code)]
#[path = "../examples/evaluate_map.rs"]
mod evaluate_map;

use fm_mesh::io::write_mesh;
use fm_mesh::primitives::icosphere;
use fm_mesh::TriMesh;
use std::path::Path;

/// `mesh` with vertex `i` renumbered `perm[i]`.
fn permuted(mesh: &TriMesh, perm: &[usize]) -> TriMesh {
    fm_test_support::permuted(mesh, &fm_test_support::inverse_permutation(perm))
}

/// A fixed permutation of 0..n.
fn shuffle(n: usize) -> Vec<usize> {
    fm_test_support::permutation(n, 0x2545_f491_4f6c_dd1d)
}

fn write_ids(path: &Path, ids: &[usize]) {
    std::fs::write(
        path,
        ids.iter().map(|i| format!("{i}\n")).collect::<String>(),
    )
    .unwrap();
}

fn arg(path: &Path) -> String {
    path.to_str().unwrap().to_string()
}

/// A source mesh, its permuted copy as target and the permutation as the
/// source-to-target map (`shuffle`) and its inverse, as files in `dir`:
/// the paths of a.off, b.off, map_12.txt, map_21.txt.
fn permuted_pair(dir: &Path, mesh: &TriMesh) -> [String; 4] {
    let perm = shuffle(mesh.n_vertices());
    let mut inverse = vec![0; perm.len()];
    for (i, &j) in perm.iter().enumerate() {
        inverse[j] = i;
    }
    let paths = ["a.off", "b.off", "map_12.txt", "map_21.txt"].map(|f| dir.join(f));
    write_mesh(&paths[0], mesh, None).unwrap();
    write_mesh(&paths[1], &permuted(mesh, &perm), None).unwrap();
    write_ids(&paths[2], &perm);
    write_ids(&paths[3], &inverse);
    paths.map(|p| arg(&p))
}

/// The true map of a permuted copy is perfect: no error, no round-trip
/// error, every target vertex hit, exactly as smooth as the source.
#[test]
fn evaluate_map_scores_the_true_map_of_a_permuted_copy_perfectly() {
    let dir = tempfile::tempdir().unwrap();
    let [a, b, map_12, map_21] = permuted_pair(dir.path(), &icosphere(2).unwrap());
    let m = evaluate_map::run(&[a, b, map_12.clone(), map_12, map_21]).unwrap();
    assert!(m.accuracy.abs() < 1e-9, "{m:?}");
    assert!(m.bijectivity.unwrap().abs() < 1e-9, "{m:?}");
    assert!((m.coverage - 100.0).abs() < 1e-9, "{m:?}");
    assert!((m.smoothness_ratio - 1.0).abs() < 1e-9, "{m:?}");
}

/// Without a map, the example's baseline (nearest vertex in 3D) on the
/// permuted copy finds the permutation itself.
#[test]
fn the_nearest_vertex_baseline_recovers_a_permutation() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = icosphere(2).unwrap();
    let [_, b, _, _] = permuted_pair(dir.path(), &mesh);
    let src = fm_spectral::Shape::new(mesh.clone(), &fm_spectral::ShapeOptions::default()).unwrap();
    let tgt = fm_spectral::Shape::new(
        fm_mesh::io::read_mesh(Path::new(&b)).unwrap(),
        &fm_spectral::ShapeOptions::default(),
    )
    .unwrap();
    let baseline = evaluate_map::nearest_vertex_map(&src, &tgt).unwrap();
    assert_eq!(baseline, shuffle(mesh.n_vertices()));
}

/// The bundled pair, no arguments: the 3D baseline is imperfect but sane
/// (its counts depend on the fixture, so only ranges are checked).
#[test]
fn evaluate_map_runs_on_the_bundled_pair() {
    let m = evaluate_map::run(&[]).unwrap();
    assert!(m.accuracy.is_finite() && m.accuracy > 0.0, "{m:?}");
    assert!(m.bijectivity.is_some_and(|b| b.is_finite() && b >= 0.0));
    assert!(m.coverage > 0.0 && m.coverage <= 100.0 + 1e-9, "{m:?}");
    assert!(m.smoothness.is_finite() && m.smoothness > 0.0, "{m:?}");
    assert!(m.n_gt_points > 0);
}
