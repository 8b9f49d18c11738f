//! The damage generators do the damage they name, are deterministic, and
//! carry the clean mesh's vertices over to the damaged mesh; the default
//! preprocessing undoes what can be undone (seams, collapsed faces,
//! duplicates, debris) and maps every damaged vertex back.

use fm_mesh::damage::{damage, Damage, Damaged};
use fm_mesh::geometry::{corner_angles, face_areas, total_area};
use fm_mesh::preprocess::{preprocess, PreprocessOptions, Step};
use fm_mesh::report::MeshReport;
use fm_mesh::topology::{connected_components, mean_edge_length};
use fm_mesh::TriMesh;

/// A FAUST_r shape (a real scan's remeshing, ~5000 vertices).
fn faust() -> TriMesh {
    fm_test_support::shared_mesh("data/faust_r/tr_reg_000.off")
}

fn check_correspondence(clean: &TriMesh, d: &Damaged) {
    assert_eq!(d.clean_of.len(), d.mesh.n_vertices());
    assert_eq!(d.damaged_of.len(), clean.n_vertices());
    assert!(d.clean_of.iter().all(|&c| c < clean.n_vertices()));
    assert!(d.damaged_of.iter().all(|&x| x < d.mesh.n_vertices()));
    // A surviving clean vertex's damaged vertex stands for it.
    for (c, &x) in d.damaged_of.iter().enumerate() {
        if d.clean_of.contains(&c) {
            assert_eq!(d.clean_of[x], c);
        }
    }
}

fn damaged(clean: &TriMesh, kind: &Damage) -> Damaged {
    let d = damage(clean, kind, 11).unwrap_or_else(|e| panic!("{}: {e}", kind.name()));
    check_correspondence(clean, &d);
    d
}

#[test]
fn every_kind_is_deterministic_and_valid_and_seeds_differ() {
    let clean = faust();
    for kind in Damage::catalogue() {
        let a = damaged(&clean, &kind);
        let b = damaged(&clean, &kind);
        assert_eq!(a, b, "{}", kind.name());
        let c = damage(&clean, &kind, 12).unwrap();
        if !matches!(kind, Damage::Scaled { .. }) {
            assert_ne!(a, c, "{}: another seed gives other damage", kind.name());
        }
    }
}

#[test]
fn collapsed_faces_have_zero_area_and_coincident_vertices() {
    let clean = faust();
    let d = damaged(&clean, &Damage::CollapsedFaces { count: 60 });
    assert_eq!(d.mesh.n_vertices(), clean.n_vertices());
    let r = MeshReport::of(&d.mesh);
    // Each collapsed face and its three neighbours across edges.
    assert!(r.n_degenerate_faces >= 60 * 4, "{}", r.n_degenerate_faces);
    // Welding makes each collapsed face one point: 2 vertices merged per face.
    let p = preprocess(&d.mesh, &PreprocessOptions::default()).unwrap();
    assert_eq!(p.n_welded(), 120);
    assert_eq!(p.mesh.n_vertices(), clean.n_vertices() - 120);
    assert_eq!(MeshReport::of(&p.mesh).n_degenerate_faces, 0);
    assert!(p
        .steps
        .iter()
        .any(|s| matches!(s, Step::DroppedDegenerateFaces { collapsed: 240, .. })));
    // Every original vertex still has a processed one.
    assert!((0..d.mesh.n_vertices()).all(|v| p.processed_id(v).is_some()));
}

#[test]
fn holes_and_boundaries_open_the_surface() {
    let clean = faust();
    assert_eq!(MeshReport::of(&clean).n_boundary_loops, 0);
    let holes = damaged(
        &clean,
        &Damage::Holes {
            count: 5,
            faces_each: 12,
        },
    );
    let r = MeshReport::of(&holes.mesh);
    assert_eq!(holes.mesh.n_faces(), clean.n_faces() - 60);
    assert!(
        (1..=5).contains(&r.n_boundary_loops),
        "{}",
        r.n_boundary_loops
    );
    assert!(holes.mesh.n_vertices() < clean.n_vertices());
    let cut = damaged(
        &clean,
        &Damage::Boundary {
            area_fraction: 0.02,
        },
    );
    let removed = 1.0 - total_area(&cut.mesh) / total_area(&clean);
    assert!((0.02..0.021).contains(&removed), "{removed}");
    assert!(MeshReport::of(&cut.mesh).n_boundary_loops >= 1);
    // Surviving vertices keep their positions.
    for (v, &c) in cut.clean_of.iter().enumerate() {
        assert_eq!(cut.mesh.vertices()[v], clean.vertices()[c]);
    }
}

/// Holes and boundaries open the surface but never cut a part of it off:
/// on FAUST_r tr_reg_010, seed 1 once grew the 2% patch of `Boundary`
/// around a thin part and left 440 of the 4919 vertices as a second
/// component (then matched as debris: accuracy 5.39 against 2.39 clean
/// in `crates/fm-cli/tests/damaged_default.rs`).
#[test]
fn holes_and_boundaries_never_cut_a_part_off() {
    let clean = fm_test_support::shared_mesh("data/faust_r/tr_reg_010.off");
    let kinds = [
        Damage::Boundary {
            area_fraction: 0.02,
        },
        Damage::Boundary {
            area_fraction: 0.05,
        },
        Damage::Holes {
            count: 5,
            faces_each: 12,
        },
    ];
    for kind in &kinds {
        for seed in 0..6 {
            let d = damage(&clean, kind, seed).unwrap();
            let pieces = connected_components(&d.mesh).count;
            assert_eq!(
                pieces,
                1,
                "{} seed {seed}: {pieces} components",
                kind.name()
            );
        }
    }
}

#[test]
fn noise_has_the_asked_standard_deviation() {
    let clean = faust();
    let d = damaged(&clean, &Damage::Noise { sigma: 0.1 });
    let h = mean_edge_length(&clean);
    let sq: f64 = d
        .mesh
        .vertices()
        .iter()
        .zip(clean.vertices())
        .flat_map(|(a, b)| (0..3).map(move |k| (a[k] - b[k]).powi(2)))
        .sum();
    let sigma = (sq / (3 * clean.n_vertices()) as f64).sqrt() / h;
    assert!((sigma - 0.1).abs() < 0.005, "{sigma}");
    assert_eq!(d.mesh.faces(), clean.faces());
}

#[test]
fn fins_and_bow_ties_are_non_manifold() {
    let clean = faust();
    let fins = damaged(&clean, &Damage::Fins { count: 10 });
    let r = MeshReport::of(&fins.mesh);
    assert_eq!(r.n_non_manifold_edges, 10);
    assert_eq!(fins.mesh.n_vertices(), clean.n_vertices() + 10);
    let ties = damaged(&clean, &Damage::BowTies { count: 10 });
    let r = MeshReport::of(&ties.mesh);
    assert_eq!((r.n_non_manifold_edges, r.n_non_manifold_vertices), (0, 10));
    assert_eq!(r.n_components, 1);
}

#[test]
fn slivers_are_needles_and_caps() {
    let clean = faust();
    let d = damaged(&clean, &Damage::Slivers { count: 60 });
    let angles = corner_angles(&d.mesh);
    let needles = angles
        .iter()
        .filter(|a| a.iter().any(|&x| x < 0.01))
        .count();
    let caps = angles
        .iter()
        .filter(|a| a.iter().any(|&x| x > std::f64::consts::PI - 0.01))
        .count();
    // 30 needle splits make 2 needles each; 30 caps one each.
    assert!(
        needles >= 60 && caps >= 30,
        "{needles} needles, {caps} caps"
    );
    // The surface is unchanged: same area, still closed and manifold.
    assert!((total_area(&d.mesh) - total_area(&clean)).abs() < 1e-9 * total_area(&clean));
    let r = MeshReport::of(&d.mesh);
    assert!(r.is_closed && r.is_manifold);
}

#[test]
fn welding_undoes_unwelded_seams_exactly() {
    let clean = faust();
    let kind = Damage::UnweldedSeams {
        count: 4,
        radius: 6.0,
        jitter: 0.0,
    };
    let d = damaged(&clean, &kind);
    assert!(d.mesh.n_vertices() > clean.n_vertices());
    assert!(MeshReport::of(&d.mesh).n_boundary_edges > 0);
    let p = preprocess(&d.mesh, &PreprocessOptions::default()).unwrap();
    assert_eq!(p.n_welded(), d.mesh.n_vertices() - clean.n_vertices());
    // The processed faces, in clean ids, are the clean faces.
    let faces: Vec<[usize; 3]> = p
        .mesh
        .faces()
        .iter()
        .map(|f| f.map(|v| d.clean_of[p.original_ids[v]]))
        .collect();
    assert_eq!(faces, clean.faces());
    // Copies moved by a tiny jitter (far below the tolerance) weld too.
    let jittered = damaged(
        &clean,
        &Damage::UnweldedSeams {
            count: 4,
            radius: 6.0,
            jitter: 1e-9,
        },
    );
    let p = preprocess(&jittered.mesh, &PreprocessOptions::default()).unwrap();
    assert_eq!(p.mesh.n_vertices(), clean.n_vertices());
    assert_eq!(MeshReport::of(&p.mesh).n_boundary_edges, 0);
}

#[test]
fn duplicates_and_debris_are_removed_and_mapped_to_their_neighbourhood() {
    let clean = faust();
    let dup = damaged(&clean, &Damage::DuplicateFaces { count: 30 });
    assert_eq!(MeshReport::of(&dup.mesh).n_duplicate_faces, 30);
    let p = preprocess(&dup.mesh, &PreprocessOptions::default()).unwrap();
    assert_eq!(p.mesh.faces(), clean.faces());

    let debris = damaged(
        &clean,
        &Damage::Debris {
            count: 5,
            size: 0.5,
        },
    );
    assert_eq!(connected_components(&debris.mesh).count, 6);
    let p = preprocess(&debris.mesh, &PreprocessOptions::default()).unwrap();
    assert_eq!(p.mesh.n_vertices(), clean.n_vertices());
    assert_eq!(p.n_dropped(), 30);
    assert!(p.warnings().iter().any(|w| w.contains("largest of 6")));
    // A debris vertex stands for the processed vertex nearest to it, which
    // lies within a few edge lengths of the clean vertex it floats above.
    let h = mean_edge_length(&clean);
    let nearest = p.original_to_processed_nearest(&debris.mesh).unwrap();
    for (v, &processed) in nearest.iter().enumerate().skip(clean.n_vertices()) {
        let kept = clean.vertices()[p.original_ids[processed]];
        let anchor = clean.vertices()[debris.clean_of[v]];
        let dist = (0..3)
            .map(|k| (kept[k] - anchor[k]).powi(2))
            .sum::<f64>()
            .sqrt();
        assert!(dist < 4.0 * h, "debris vertex {v}: {dist} vs h = {h}");
    }
}

#[test]
fn scaled_coordinates_preprocess_to_the_same_shape() {
    let clean = faust();
    let reference = preprocess(&clean, &PreprocessOptions::default()).unwrap();
    for kind in Damage::catalogue()
        .into_iter()
        .filter(|k| matches!(k, Damage::Scaled { .. }))
    {
        let d = damaged(&clean, &kind);
        let p = preprocess(&d.mesh, &PreprocessOptions::default()).unwrap();
        assert_eq!(p.mesh.faces(), reference.mesh.faces(), "{}", kind.name());
        for (a, b) in p.mesh.vertices().iter().zip(reference.mesh.vertices()) {
            for k in 0..3 {
                assert!(
                    (a[k] - b[k]).abs() < 1e-8,
                    "{}: {a:?} vs {b:?}",
                    kind.name()
                );
            }
        }
    }
}

#[test]
fn maps_carry_over_through_the_correspondence() {
    let clean = fm_mesh::primitives::icosphere(2).unwrap();
    let d = damaged(
        &clean,
        &Damage::Holes {
            count: 3,
            faces_each: 6,
        },
    );
    // The identity on the damaged mesh, carried to clean ids both ways, is
    // the identity wherever a vertex survived.
    let identity: Vec<usize> = (0..d.mesh.n_vertices()).collect();
    let on_clean = d.image_to_clean(&d.domain_to_clean(&identity));
    for (c, &x) in on_clean.iter().enumerate() {
        if d.clean_of.contains(&c) {
            assert_eq!(x, c);
        }
    }
    assert!(face_areas(&d.mesh).iter().all(|&a| a > 0.0));
}

#[test]
fn bad_sizes_are_errors_not_panics() {
    let clean = fm_mesh::primitives::icosphere(1).unwrap();
    for kind in [
        Damage::Noise { sigma: f64::NAN },
        Damage::Boundary {
            area_fraction: -1.0,
        },
        Damage::CollapsedFaces { count: 10_000 },
        Damage::Boundary { area_fraction: 2.0 },
        Damage::DuplicateFaces { count: 10_000 },
        Damage::Scaled {
            factor: 0.0,
            offset: [0.0; 3],
        },
    ] {
        assert!(damage(&clean, &kind, 1).is_err(), "{kind:?}");
    }
}

#[test]
fn the_report_detects_each_kind_it_can() {
    let clean = faust();
    let r = MeshReport::of(&clean);
    assert_eq!(
        (
            r.n_coincident_vertices,
            r.n_collapsed_faces,
            r.n_debris_components
        ),
        (0, 0, 0)
    );
    let report = |kind: Damage| MeshReport::of(&damaged(&clean, &kind).mesh);
    let r = report(Damage::CollapsedFaces { count: 60 });
    assert_eq!((r.n_coincident_vertices, r.n_seam_vertices), (120, 0));
    assert_eq!(r.n_collapsed_faces, 240);
    let seams = damaged(
        &clean,
        &Damage::UnweldedSeams {
            count: 4,
            radius: 6.0,
            jitter: 0.0,
        },
    );
    let r = MeshReport::of(&seams.mesh);
    let copies = seams.mesh.n_vertices() - clean.n_vertices();
    assert_eq!(
        (r.n_coincident_vertices, r.n_seam_vertices),
        (copies, copies)
    );
    assert_eq!(r.n_collapsed_faces, 0);
    let r = report(Damage::Debris {
        count: 5,
        size: 0.5,
    });
    assert_eq!((r.n_debris_components, r.n_debris_vertices), (5, 30));
    let r = report(Damage::Slivers { count: 60 });
    // 30 edge splits make 60 slivers (a needle or, when the split corner's
    // angle exceeds 60 degrees, a cap) and 30 inserted vertices 30 caps.
    assert!(
        r.n_needles + r.n_caps >= 90 && r.n_caps >= 30,
        "{} {}",
        r.n_needles,
        r.n_caps
    );
    assert!(r.warnings().iter().any(|w| w.contains("needle triangles")));
}
