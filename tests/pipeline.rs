//! The whole pipeline through the `fmkit` facade, as a user of the library
//! runs it: two meshes and landmarks into `Matcher::run` (shapes,
//! initialization, solve, maps in original vertex ids), then the maps
//! evaluated against ground truth. Each layer has its own tests; these check what only the
//! layers together can get wrong: map directions, original vs processed
//! vertex ids, and that the smooth method improves on what it starts from.
//!
//! Data: the bundled creature pair (`fixtures/pair`, 2636 vertices each,
//! with a dense ground truth `gt_a_to_b.txt`).

use fmkit::eval::{evaluate, GroundTruth, MetricOptions, Metrics};
use fmkit::matching::{
    InitMethod, MatchOptions, MatchOutcome, MatchRequest, Matcher, MeshSource, NoProgress,
    SolverConfig,
};
use fmkit::mesh::io::{ids, read_mesh, IdBase};
use fmkit::mesh::TriMesh;
use fmkit::spectral::maps::fmap_from_p2p;
use fmkit::spectral::{Shape, ShapeOptions};
use std::path::{Path, PathBuf};

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("fixtures/pair")
        .join(name)
}

fn mesh(name: &str) -> TriMesh {
    read_mesh(&fixture(name)).unwrap_or_else(|e| panic!("{e}"))
}

/// The landmark lines "a b" of the fixture (original ids of A and B).
fn landmarks() -> Vec<(usize, usize)> {
    ids::read_pairs(&fixture("landmarks.txt"), IdBase::Zero, 2636, 2636).unwrap()
}

/// A basis of 60 functions keeps the tests quick; the presets' schedules
/// are cut short (k up to 40).
fn options(preset: &str) -> MatchOptions {
    let mut config = SolverConfig::preset(preset).unwrap();
    config.nit = (40 - config.k_init) / config.step.max(1);
    assert!(*config.k_schedule().last().unwrap() <= 40);
    MatchOptions {
        n_eigen: 60,
        ..MatchOptions::with_config(config)
    }
}

/// Landmark init then `preset` on `mesh_a` -> `mesh_b`, whose landmark
/// lines are `marks` (original ids).
fn run(mesh_a: TriMesh, mesh_b: TriMesh, marks: &[(usize, usize)], preset: &str) -> MatchOutcome {
    let request = MatchRequest {
        source: MeshSource::Mesh {
            mesh: mesh_a,
            name: "a".into(),
        },
        target: MeshSource::Mesh {
            mesh: mesh_b,
            name: "b".into(),
        },
        init: InitMethod::landmarks(marks.to_vec()),
        options: options(preset),
    };
    Matcher::run(&request, &mut NoProgress).unwrap()
}

/// `||x||_A = sqrt(sum_v mass[v] x[v]^2)`.
fn a_norm(x: &ndarray::Array1<f64>, mass: &[f64]) -> f64 {
    x.iter()
        .zip(mass)
        .map(|(v, m)| m * v * v)
        .sum::<f64>()
        .sqrt()
}

/// The fixture's ground truth: for each vertex of A its vertex of B.
fn gt_a_to_b() -> Vec<usize> {
    let path = fixture("gt_a_to_b.txt");
    let map = ids::read_map(&path, IdBase::Zero, 2636, 2636, ("source", "target")).unwrap();
    map.into_vec()
}

fn metrics(map_12: &[usize], map_21: &[usize]) -> Metrics {
    let (a, b) = (mesh("creature_a.off"), mesh("creature_b.off"));
    let gt = GroundTruth::read_map(
        &fixture("gt_a_to_b.txt"),
        IdBase::Zero,
        a.n_vertices(),
        b.n_vertices(),
    )
    .unwrap();
    let options = MetricOptions {
        curve_steps: 0,
        ..MetricOptions::default()
    };
    let opts = ShapeOptions::default();
    let (src, tgt) = (Shape::new(a, &opts).unwrap(), Shape::new(b, &opts).unwrap());
    evaluate(&src, &tgt, map_12, Some(map_21), &gt, &options).unwrap()
}

/// The ground truth scores zero error, and the smooth method, from a
/// 5-landmark start, ends far closer to it than the start and at least as
/// close as ZoomOut from the same start, with a smoother map.
#[test]
fn dirichlet_improves_on_its_start_and_on_zoomout() {
    let marks = landmarks();
    let smooth = run(
        mesh("creature_a.off"),
        mesh("creature_b.off"),
        &marks,
        "dirichlet",
    );
    let zoomout = run(
        mesh("creature_a.off"),
        mesh("creature_b.off"),
        &marks,
        "zoomout",
    );
    let (s1, s2) = (&smooth.source, &smooth.target);
    let gt_12 = gt_a_to_b();
    let mut gt_21 = vec![usize::MAX; gt_12.len()];
    for (a, &b) in gt_12.iter().enumerate() {
        gt_21[b] = a;
    }
    assert!(
        gt_21.iter().all(|&a| a != usize::MAX),
        "the GT is a bijection"
    );
    let exact = metrics(&gt_12, &gt_21);
    assert!(exact.accuracy.abs() < 1e-12 && exact.bijectivity.unwrap().abs() < 1e-12);
    assert!((exact.coverage - 100.0).abs() < 1e-9);

    let start = &smooth.initial;
    let init = metrics(
        s1.map_to_original(&start.p2p_12, s2).unwrap().as_slice(),
        s2.map_to_original(&start.p2p_21, s1).unwrap().as_slice(),
    );
    let metrics_of = |o: &MatchOutcome| metrics(o.src_to_tgt.as_slice(), o.tgt_to_src.as_slice());
    let (dirichlet, zoomout) = (metrics_of(&smooth), metrics_of(&zoomout));
    assert!(
        dirichlet.accuracy < 0.2 * init.accuracy,
        "dirichlet {} vs init {}",
        dirichlet.accuracy,
        init.accuracy
    );
    assert!(
        dirichlet.accuracy <= zoomout.accuracy,
        "dirichlet {} vs zoomout {}",
        dirichlet.accuracy,
        zoomout.accuracy
    );
    assert!(dirichlet.smoothness_ratio < zoomout.smoothness_ratio);
    assert!(dirichlet.coverage > 85.0, "coverage {}", dirichlet.coverage);
}

/// Original ids survive preprocessing: a source with an unreferenced vertex
/// in front (dropped by preprocessing, shifting every original id by one)
/// gives the same maps, expressed in the shifted ids, as the plain source.
#[test]
fn maps_refer_to_original_ids_whatever_preprocessing_drops() {
    let marks = landmarks();
    let plain = mesh("creature_a.off");
    let n1 = plain.n_vertices();
    let (vertices, faces) = plain.clone().into_parts();
    // Far away, so that it would move the centering if it were used.
    let mut padded_vertices = vec![[50.0, -20.0, 7.0]];
    padded_vertices.extend(vertices);
    let padded_faces: Vec<[usize; 3]> = faces
        .iter()
        .map(|f| [f[0] + 1, f[1] + 1, f[2] + 1])
        .collect();
    let padded = TriMesh::new(padded_vertices, padded_faces).unwrap();
    let shifted_marks: Vec<(usize, usize)> = marks.iter().map(|&(a, b)| (a + 1, b)).collect();

    let plain = run(plain, mesh("creature_b.off"), &marks, "zoomout");
    let padded = run(padded, mesh("creature_b.off"), &shifted_marks, "zoomout");
    assert_eq!(padded.source.n_original(), n1 + 1);
    assert_eq!(padded.source.n_vertices(), n1);

    // One entry per original vertex, the dropped one included.
    let padded_12 = padded.src_to_tgt.as_slice();
    assert_eq!(padded.src_to_tgt.n_from(), n1 + 1);
    assert_eq!(&padded_12[1..], plain.src_to_tgt.as_slice());
    // Images on the padded source are shifted ids, never the dropped vertex.
    let shifted: Vec<usize> = plain.tgt_to_src.iter().map(|a| a + 1).collect();
    assert_eq!(padded.tgt_to_src.as_slice(), shifted.as_slice());
    assert_eq!(padded.tgt_to_src.n_to(), n1 + 1);
    assert!(padded.tgt_to_src.iter().all(|a| a != 0));
}

/// `C_12` (k2 x k1), built from `p2p_21` (a vertex of S1 for each vertex of
/// S2), moves functions from S1 to S2: on the ground truth, a smooth
/// function on S1 (a coordinate, projected on the first k functions) comes
/// out on S2 as its pull-back through the map, up to the part of that
/// pull-back outside the first k functions of S2.
#[test]
fn fmap_12_from_p2p_21_transfers_functions_from_source_to_target() {
    let opts = ShapeOptions::default();
    let s1 = Shape::new(mesh("creature_a.off"), &opts).unwrap();
    let s2 = Shape::new(mesh("creature_b.off"), &opts).unwrap();
    let p2p_12 = s1.map_from_original(&gt_a_to_b(), &s2, "gt").unwrap();
    let mut p2p_21 = vec![usize::MAX; s2.n_vertices()];
    for (a, b) in p2p_12.iter().enumerate() {
        p2p_21[b] = a;
    }
    assert!(
        p2p_21.iter().all(|&a| a != usize::MAX),
        "the GT is a bijection"
    );
    let k = 30;
    let (basis_1, basis_2) = (s1.basis(k).unwrap(), s2.basis(k).unwrap());
    let (phi_1, phi_2) = (basis_1.truncated(k).unwrap(), basis_2.truncated(k).unwrap());
    let (mass_1, mass_2) = (s1.mass().unwrap(), s2.mass().unwrap());
    let c_12 = fmap_from_p2p(&p2p_21, phi_1, phi_2, mass_2).unwrap();
    assert_eq!(c_12.dim(), (k, k));

    // f = phi_1 a, a = the A_1-projection of S1's height on phi_1.
    let height = s1.points().column(1).to_owned();
    let weighted = &height * &ndarray::ArrayView1::from(mass_1);
    let a = phi_1.t().dot(&weighted);
    let f = phi_1.dot(&a);
    let transferred = phi_2.dot(&c_12.dot(&a));
    // (Pi_21 f)(v) = f(p2p_21[v]).
    let pulled = ndarray::Array1::from_iter(p2p_21.iter().map(|&i| f[i]));
    let error = a_norm(&(&transferred - &pulled), mass_2) / a_norm(&pulled, mass_2);
    assert!(error < 0.05, "relative transfer error {error}");
    // C_21, from the map of the other direction, brings the transferred
    // coefficients back: C_21 C_12 is about the identity on them.
    let c_21 = fmap_from_p2p(p2p_12.as_slice(), phi_2, phi_1, mass_1).unwrap();
    let round_trip_f = phi_1.dot(&c_21.dot(&c_12.dot(&a)));
    let round_trip = a_norm(&(&round_trip_f - &f), mass_1) / a_norm(&f, mass_1);
    assert!(round_trip < 0.02, "round trip error {round_trip}");
}
