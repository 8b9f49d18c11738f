//! Initialization, shapes and the solver's input checks on the bundled
//! creature mesh (a few thousand vertices) with small bases.

mod common;

use common::*;
use fm_match::init::{self, DeriveMissing, LandmarkInitOptions};
use fm_match::{solve, InitialMaps, MatchError, Shape, ShapeOptions};
use fm_mesh::{TriMesh, VertexMapError};

fn creature() -> TriMesh {
    read(&repo("fixtures/pair/creature_a.off"))
}

#[test]
fn landmark_errors_name_the_pair_and_the_count() {
    let s = shape(creature(), 20);
    let n = s.n_vertices();
    let opts = LandmarkInitOptions::default();
    let e = init::from_landmarks(&s, &s, &[(0, 0), (1, 1), (2, n)], &opts).unwrap_err();
    assert!(
        matches!(
            e,
            MatchError::LandmarkOutOfRange {
                pair: 2,
                shape: "target",
                ..
            }
        ),
        "{e}"
    );
    assert!(e.to_string().contains("landmark pair 2"), "{e}");
    let e = init::from_landmarks(&s, &s, &[(n + 5, 0), (1, 1), (2, 2)], &opts).unwrap_err();
    assert!(
        matches!(
            e,
            MatchError::LandmarkOutOfRange {
                pair: 0,
                shape: "source",
                ..
            }
        ),
        "{e}"
    );
    // Repeats do not count: two distinct pairs are too few.
    let e = init::from_landmarks(&s, &s, &[(0, 0), (1, 1), (0, 0), (1, 1)], &opts).unwrap_err();
    assert!(
        matches!(
            e,
            MatchError::TooFewLandmarks {
                given: 2,
                needed: 3
            }
        ),
        "{e}"
    );
    let e = init::from_landmarks(&s, &s, &[], &opts).unwrap_err();
    assert!(
        matches!(e, MatchError::TooFewLandmarks { given: 0, .. }),
        "{e}"
    );
    // A fit larger than any basis of the mesh (one function per vertex).
    let n = s.n_vertices();
    let mut big = opts.clone();
    big.fit.fmap_size = n + 1;
    let e = init::from_landmarks(&s, &s, &[(0, 0), (1, 1), (2, 2)], &big).unwrap_err();
    assert!(
        matches!(
            e,
            MatchError::BasisTooSmall { k, basis_k, .. } if k == n + 1 && basis_k == n
        ),
        "{e}"
    );
}

#[test]
fn the_landmark_fit_is_equivariant_under_vertex_renumbering() {
    let (s1, s2, perm, inv) = renumbered_pair(&creature(), 3, 20);
    let lm: Vec<(usize, usize)> = [10, 700, 1400, 2100, 2500]
        .iter()
        .map(|&i| (i, i))
        .collect();
    let lm_perm: Vec<(usize, usize)> = lm.iter().map(|&(i, _)| (i, inv[i])).collect();
    let opts = LandmarkInitOptions::default();
    let same = init::from_landmarks(&s1, &s1, &lm, &opts).unwrap();
    let renumbered = init::from_landmarks(&s1, &s2, &lm_perm, &opts).unwrap();
    // Identical descriptors on both sides: the 5 x 5 fit is the identity up to the basis signs.
    let identity: Vec<usize> = (0..s1.n_vertices()).collect();
    assert!(agreement(&same.p2p_12, &identity) > 0.99);
    let expected_12: Vec<usize> = same.p2p_12.iter().map(|&j| inv[j]).collect();
    let expected_21: Vec<usize> = perm.iter().map(|&i| same.p2p_21[i]).collect();
    assert!(agreement(&renumbered.p2p_12, &expected_12) > 0.99);
    assert!(agreement(&renumbered.p2p_21, &expected_21) > 0.99);
}

#[test]
fn the_wks_init_of_a_shape_with_itself_is_near_the_identity() {
    let s = shape(creature(), 40);
    let maps = init::from_wks(&s, &s, &Default::default()).unwrap();
    let identity: Vec<usize> = (0..s.n_vertices()).collect();
    assert!(agreement(&maps.p2p_12, &identity) > 0.9);
    assert!(agreement(&maps.p2p_21, &identity) > 0.9);
}

#[test]
fn from_map_derives_the_missing_direction_and_checks_its_input() {
    let (s1, s2, perm, inv) = renumbered_pair(&creature(), 8, 30);
    // p2p_12 = inv (vertex i of S1 is vertex inv[i] of S2); the inverse is perm.
    let near = init::from_map(&s1, &s2, Some(&inv), None, DeriveMissing::NearestImage).unwrap();
    assert_eq!(near.p2p_21, perm);
    assert_eq!(near.p2p_12, inv);
    let spectral = init::from_map(
        &s1,
        &s2,
        None,
        Some(&perm),
        DeriveMissing::Spectral { k: 30 },
    )
    .unwrap();
    assert!(agreement(&spectral.p2p_12, &inv) > 0.95);

    let e =
        init::from_map(&s1, &s2, Some(&inv[1..]), None, DeriveMissing::NearestImage).unwrap_err();
    assert!(
        matches!(e, MatchError::Map(VertexMapError::Length { .. })),
        "{e}"
    );
    let mut bad = inv.clone();
    bad[17] = s2.n_vertices();
    let e = init::from_map(&s1, &s2, Some(&bad), None, DeriveMissing::NearestImage).unwrap_err();
    assert!(
        matches!(
            e,
            MatchError::Map(VertexMapError::OutOfRange { position: 17, .. })
        ),
        "{e}"
    );
    assert!(init::from_map(&s1, &s2, None, None, DeriveMissing::NearestImage).is_err());
    let e = init::from_map(
        &s1,
        &s2,
        Some(&inv),
        None,
        DeriveMissing::Spectral {
            k: s1.n_vertices() + 1,
        },
    )
    .unwrap_err();
    assert!(matches!(e, MatchError::BasisTooSmall { .. }), "{e}");
}

#[test]
fn gt_blur_keeps_the_identity_and_blurs_a_real_ground_truth() {
    let s = shape(creature(), 30);
    let identity: Vec<usize> = (0..s.n_vertices()).collect();
    // C = Phi^T A Phi = I at every size: the identity survives any blur.
    for k in [4, 30] {
        let blur = init::gt_blur(&s, &s, Some(&identity), None, k).unwrap();
        assert!(agreement(&blur.p2p_21, &identity) > 0.99, "k={k}");
        assert!(agreement(&blur.p2p_12, &identity) > 0.99, "k={k}");
    }
    // A larger k than the basis computed so far grows the basis.
    init::gt_blur(&s, &s, Some(&identity), None, 31).unwrap();
    assert_eq!(s.computed_basis().unwrap().k(), 31);
    assert!(matches!(
        init::gt_blur(&s, &s, Some(&identity), None, s.n_vertices() + 1),
        Err(MatchError::BasisTooSmall { .. })
    ));
    // The bundled pair (a re-posed, near-isometric copy): a coarser blur
    // loses more of the truth.
    let b = shape(read(&repo("fixtures/pair/creature_b.off")), 30);
    let gt_12 = read_map(&repo("fixtures/pair/gt_a_to_b.txt"));
    let gt_21 = inverse_permutation(&gt_12);
    let fine = init::gt_blur(&s, &b, Some(&gt_12), Some(&gt_21), 30).unwrap();
    let coarse = init::gt_blur(&s, &b, Some(&gt_12), Some(&gt_21), 6).unwrap();
    let (a_fine, a_coarse) = (
        agreement(&fine.p2p_12, &gt_12),
        agreement(&coarse.p2p_12, &gt_12),
    );
    assert!(
        a_fine > a_coarse + 0.05,
        "fine {a_fine:.3} vs coarse {a_coarse:.3}"
    );
    assert!(a_coarse < 0.5, "coarse {a_coarse:.3}");
}

#[test]
fn the_solver_rejects_bad_input_without_panicking() {
    let s = shape(creature(), 30);
    let n = s.n_vertices();
    let identity: Vec<usize> = (0..n).collect();
    let ok = InitialMaps {
        p2p_12: identity.clone(),
        p2p_21: identity.clone(),
    };
    let config = short("dirichlet");
    // Wrong lengths and ids.
    let short_map = InitialMaps {
        p2p_12: identity[1..].to_vec(),
        p2p_21: identity.clone(),
    };
    let e = solve(&s, &s, &short_map, &config, &mut fm_match::NoProgress).unwrap_err();
    assert!(
        matches!(e, MatchError::Map(VertexMapError::Length { .. }))
            && e.to_string().contains("p2p_12"),
        "{e}"
    );
    let mut bad = ok.clone();
    bad.p2p_21[5] = n;
    let e = solve(&s, &s, &bad, &config, &mut fm_match::NoProgress).unwrap_err();
    assert!(
        matches!(
            e,
            MatchError::Map(VertexMapError::OutOfRange { position: 5, .. })
        ),
        "{e}"
    );
    // A schedule above any basis of the mesh.
    let mut too_far = config.clone();
    too_far.k_max = Some(n + 1);
    let e = solve(&s, &s, &ok, &too_far, &mut fm_match::NoProgress).unwrap_err();
    assert!(
        e.to_string().starts_with(&format!(
            "k={} exceeds the largest basis K={n} of the source",
            n + 1
        )),
        "{e}"
    );
    // An invalid configuration.
    let mut broken = config.clone();
    broken.n_inner = 0;
    assert!(matches!(
        solve(&s, &s, &ok, &broken, &mut fm_match::NoProgress),
        Err(MatchError::Config(_))
    ));
}

#[test]
fn a_basis_larger_than_the_mesh_is_an_error() {
    let tiny = fm_mesh::primitives::tetrahedron();
    let s = Shape::new(tiny, &ShapeOptions::default()).unwrap();
    let e = s.basis(5).unwrap_err();
    assert!(
        e.to_string().contains("k = 5") && e.to_string().contains("n = 4"),
        "{e}"
    );
    assert_eq!(s.basis(4).unwrap().k(), 4);
}

#[test]
fn unreferenced_vertices_map_through_their_nearest_kept_vertex() {
    let mesh = creature();
    let (mut vertices, faces) = mesh.clone().into_parts();
    let n = vertices.len();
    // Two vertices no face uses, next to vertices 0 and 100.
    vertices.push([vertices[0][0] + 1e-4, vertices[0][1], vertices[0][2]]);
    vertices.push([vertices[100][0], vertices[100][1] - 1e-4, vertices[100][2]]);
    let s2 = shape(TriMesh::new(vertices, faces).unwrap(), 20);
    let s1 = shape(mesh, 20);
    assert_eq!((s2.n_original(), s2.n_vertices()), (n + 2, n));
    let identity: Vec<usize> = (0..n).collect();
    // In original ids, the map from the larger mesh sends the extras like 0 and 100.
    let back = s2.map_to_original(&identity, &s1).unwrap();
    assert_eq!((back.n_from(), back.n_to()), (n + 2, n));
    assert_eq!((back[n], back[n + 1]), (0, 100));
    // A map given on the larger mesh's original ids comes back on its processed ids.
    let mut given = (0..n).collect::<Vec<usize>>();
    given.extend([0, 100]);
    let processed = s2.map_from_original(&given, &s1, "test map").unwrap();
    assert_eq!(processed.as_slice(), identity.as_slice());
    let onto: Vec<usize> = (0..n).map(|i| if i == 7 { n + 1 } else { i }).collect();
    // Pointing at a dropped target vertex goes to its nearest kept vertex (100).
    assert_eq!(s1.map_from_original(&onto, &s2, "onto").unwrap()[7], 100);
    assert!(matches!(
        s1.map_from_original(&given, &s2, "wrong length"),
        Err(VertexMapError::Length { .. })
    ));
}

#[test]
fn progress_records_every_inner_iteration_with_growing_gamma() {
    let s = shape(creature(), 30);
    let identity: Vec<usize> = (0..s.n_vertices()).collect();
    let init = InitialMaps {
        p2p_12: identity.clone(),
        p2p_21: identity,
    };
    let mut config = short("rhm");
    config.precise_final = true;
    let mut seen = Vec::new();
    let r = solve(
        &s,
        &s,
        &init,
        &config,
        &mut |rec: &fm_match::IterationRecord| seen.push(rec.clone()),
    )
    .unwrap();
    assert_eq!(seen, r.iterations);
    assert_eq!(seen.len(), 5 * 2);
    let ks: Vec<usize> = seen.iter().map(|r| r.k).collect();
    assert_eq!(ks, vec![10, 10, 15, 15, 20, 20, 25, 25, 30, 30]);
    let gammas: Vec<f64> = seen.iter().map(|r| r.gamma.unwrap()).collect();
    assert!((gammas[0] - 0.15).abs() < 1e-12 && (gammas[9] - 1.5).abs() < 1e-12);
    assert!(gammas.windows(2).all(|w| w[1] >= w[0]));
    let names: Vec<&str> = seen[0].energies.iter().map(|(n, _)| n.as_str()).collect();
    for expected in [
        "rhm_21",
        "rhm_12",
        "coupling_21",
        "bijectivity_12",
        "primal_coupling_21",
    ] {
        assert!(names.contains(&expected), "{names:?}");
    }
    assert!(seen
        .iter()
        .all(|r| r.energies.iter().all(|(_, v)| v.is_finite() && *v >= 0.0)));
    assert_eq!(r.c_12.dim(), (30, 30));
    assert_eq!(r.y_21.as_ref().unwrap().dim(), (s.n_vertices(), 3));
    // The precise maps: barycentric rows, and on the identity mostly the vertex itself.
    let precise = r.precise_21.as_ref().unwrap();
    assert_eq!(precise.n_rows(), s.n_vertices());
    assert!(precise
        .weights
        .iter()
        .all(|w| (w.iter().sum::<f64>() - 1.0).abs() < 1e-9));
    let rounded = precise.to_vertex_map();
    assert!(agreement(&rounded, &r.p2p_21) > 0.9);
}
