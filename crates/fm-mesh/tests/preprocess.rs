//! Recorded preprocessing: unit area, centering, and the way back to the
//! user's vertex ids and coordinates.

use fm_mesh::geometry::{area_weighted_centroid, total_area};
use fm_mesh::preprocess::{preprocess, PreprocessOptions, Preprocessed, Step};
use fm_mesh::primitives::{tetrahedron, uv_sphere};
use fm_mesh::{MeshError, TriMesh};
use std::f64::consts::TAU;

/// A bumpy, off-centre closed surface (a sphere of `n` x `m` latitude-longitude
/// quads with a radial bump), so nothing comes out right by symmetry.
fn bumpy_sphere(n: usize, m: usize, offset: [f64; 3]) -> TriMesh {
    let (mut v, f) = uv_sphere(m, n).unwrap().into_parts();
    let south = v.len() - 1;
    for (k, p) in v.iter_mut().enumerate() {
        // The poles stay on the unit sphere; ring vertices get the bump of
        // their colatitude and longitude.
        if k != 0 && k != south {
            let theta = std::f64::consts::PI * (1 + (k - 1) / m) as f64 / n as f64;
            let phi = TAU * ((k - 1) % m) as f64 / m as f64;
            let r = 1.0 + 0.3 * (3.0 * phi).sin() * theta.sin() + 0.2 * theta.cos();
            *p = [r * p[0], 1.7 * r * p[1], r * p[2]];
        }
        *p = std::array::from_fn(|d| p[d] + offset[d]);
    }
    TriMesh::new(v, f).unwrap()
}

fn tetrahedron_at(c: [f64; 3], s: f64) -> TriMesh {
    let (v, f) = tetrahedron().into_parts();
    let v = v
        .into_iter()
        .map(|p| std::array::from_fn(|d| c[d] + s * p[d]))
        .collect();
    TriMesh::new(v, f).unwrap()
}

/// Interleave a big surface, a small far-away tetrahedron, and unused
/// vertices, so kept ids are not a prefix. Returns the mesh and, per
/// original vertex, whether it belongs to the big surface.
/// [`messy_mesh`] and its preprocessing with the default options but
/// `largest_component`.
fn preprocessed_messy_mesh(largest_component: bool) -> (TriMesh, Vec<bool>, Preprocessed) {
    let (mesh, is_big) = messy_mesh();
    let opts = PreprocessOptions {
        largest_component,
        ..PreprocessOptions::default()
    };
    let p = preprocess(&mesh, &opts).unwrap();
    (mesh, is_big, p)
}

fn messy_mesh() -> (TriMesh, Vec<bool>) {
    let (bv, bf) = bumpy_sphere(8, 10, [3.0, -1.0, 2.0]).into_parts();
    let (tv, tf) = tetrahedron_at([10.0, 0.0, 0.0], 0.2).into_parts();
    // Layout: every 7th slot is a tetrahedron vertex (4 of them), two
    // unused vertices, the rest big-surface vertices in order.
    let total = bv.len() + tv.len() + 2;
    let mut of_big = vec![usize::MAX; bv.len()];
    let mut of_tet = vec![usize::MAX; tv.len()];
    let mut v = Vec::with_capacity(total);
    let mut is_big = Vec::with_capacity(total);
    let (mut bi, mut ti, mut unused) = (0, 0, 0);
    for slot in 0..total {
        if slot % 7 == 3 && ti < tv.len() {
            of_tet[ti] = slot;
            v.push(tv[ti]);
            ti += 1;
            is_big.push(false);
        } else if (slot == 5 || slot == 40) && unused < 2 {
            v.push([3.0 + slot as f64 * 0.01, -1.0, 2.5]);
            unused += 1;
            is_big.push(false);
        } else {
            of_big[bi] = slot;
            v.push(bv[bi]);
            bi += 1;
            is_big.push(true);
        }
    }
    assert_eq!((bi, ti, unused), (bv.len(), tv.len(), 2));
    let mut f: Vec<[usize; 3]> = Vec::new();
    // Interleave faces too.
    for (k, t) in bf.iter().enumerate() {
        f.push(t.map(|i| of_big[i]));
        if k < tf.len() {
            f.push(tf[k].map(|i| of_tet[i]));
        }
    }
    (TriMesh::new(v, f).unwrap(), is_big)
}

fn assert_normalized(p: &Preprocessed) {
    assert!((total_area(&p.mesh) - 1.0).abs() < 1e-12);
    let c = area_weighted_centroid(&p.mesh);
    assert!(c.iter().all(|x| x.abs() < 1e-12), "centroid {c:?}");
}

fn assert_maps_back(p: &Preprocessed, original: &TriMesh) {
    let scale_of_original = total_area(original).sqrt();
    for (i, &o) in p.original_ids.iter().enumerate() {
        let back = p.to_original_positions(p.mesh.vertices()[i]);
        let want = original.vertices()[o];
        for d in 0..3 {
            assert!(
                (back[d] - want[d]).abs() < 1e-12 * (1.0 + want[d].abs() + scale_of_original),
                "vertex {i} (original {o}): {back:?} vs {want:?}"
            );
        }
        assert_eq!(p.processed_id(o), Some(i));
    }
}

#[test]
fn default_preprocessing_gives_unit_area_and_zero_centroid() {
    let mesh = bumpy_sphere(12, 16, [5.0, -3.0, 7.0]);
    let p = preprocess(&mesh, &PreprocessOptions::default()).unwrap();
    assert_normalized(&p);
    // Nothing to drop: ids are the identity and faces are unchanged.
    assert_eq!(p.original_ids, (0..mesh.n_vertices()).collect::<Vec<_>>());
    assert_eq!(p.mesh.faces(), mesh.faces());
    assert_eq!(p.n_original, mesh.n_vertices());
    assert_maps_back(&p, &mesh);
    assert_eq!(p.steps.len(), 2);
    assert!(matches!(p.steps[0], Step::Centered { translation } if translation == p.translation));
    assert!(matches!(p.steps[1], Step::Scaled { factor } if factor == p.scale));
    let c = area_weighted_centroid(&mesh);
    for (t, c) in p.translation.iter().zip(c) {
        assert!((t + c).abs() < 1e-12);
    }
    assert!((p.scale - 1.0 / total_area(&mesh).sqrt()).abs() < 1e-15);
    // Processed and original coordinates are related by the recorded transform.
    for (q, o) in p.mesh.vertices().iter().zip(mesh.vertices()) {
        let fwd = p.to_processed_positions(*o);
        for d in 0..3 {
            assert!((fwd[d] - q[d]).abs() < 1e-12);
        }
    }
}

#[test]
fn ids_map_back_after_dropping_unused_vertices_and_a_small_component() {
    let (mesh, is_big, p) = preprocessed_messy_mesh(true);
    assert_normalized(&p);
    let expected_ids: Vec<usize> = (0..mesh.n_vertices()).filter(|&v| is_big[v]).collect();
    assert_eq!(p.original_ids, expected_ids);
    assert_maps_back(&p, &mesh);
    // Processed faces, read in original ids, are the big surface's faces in order.
    let big_faces: Vec<[usize; 3]> = mesh
        .faces()
        .iter()
        .copied()
        .filter(|f| is_big[f[0]])
        .collect();
    let mapped: Vec<[usize; 3]> = p
        .mesh
        .faces()
        .iter()
        .map(|f| f.map(|i| p.original_ids[i]))
        .collect();
    assert_eq!(mapped, big_faces);
    // Dropped vertices have no processed id.
    for v in (0..mesh.n_vertices()).filter(|&v| !is_big[v]) {
        assert_eq!(p.processed_id(v), None);
    }
    assert_eq!(p.processed_id(mesh.n_vertices()), None);
    assert_eq!(
        p.steps[..2],
        [
            Step::DroppedUnreferenced { count: 2 },
            Step::KeptLargestComponent {
                dropped_vertices: 4,
                dropped_faces: 4,
                components: 2
            }
        ]
    );
}

#[test]
fn only_dropping_unused_vertices_keeps_the_small_component() {
    let (mesh, _, p) = preprocessed_messy_mesh(false);
    assert_eq!(p.mesh.n_vertices(), mesh.n_vertices() - 2);
    assert_eq!(p.mesh.n_faces(), mesh.n_faces());
    assert_eq!(p.processed_id(5), None);
    assert_eq!(p.processed_id(40), None);
    assert_normalized(&p);
    assert_maps_back(&p, &mesh);
}

#[test]
fn largest_component_is_chosen_by_area_not_vertex_count() {
    // A big tetrahedron (4 vertices) and a small, finely meshed sphere.
    let (mut v, mut f) = bumpy_sphere(10, 10, [0.0; 3]).into_parts();
    for p in &mut v {
        *p = p.map(|x| 0.01 * x);
    }
    let (tv, tf) = tetrahedron_at([5.0, 5.0, 5.0], 3.0).into_parts();
    let base = v.len();
    v.extend(tv);
    f.extend(tf.iter().map(|t| t.map(|i| i + base)));
    let mesh = TriMesh::new(v, f).unwrap();
    let opts = PreprocessOptions {
        largest_component: true,
        ..PreprocessOptions::default()
    };
    let p = preprocess(&mesh, &opts).unwrap();
    assert_eq!(p.original_ids, (base..base + 4).collect::<Vec<_>>());
    assert_normalized(&p);
}

#[test]
fn nearest_kept_maps_every_original_vertex_to_its_closest_kept_one() {
    let (mesh, is_big, p) = preprocessed_messy_mesh(true);
    let nearest = p.original_to_processed_nearest(&mesh).unwrap();
    assert_eq!(nearest.len(), mesh.n_vertices());
    let v = mesh.vertices();
    let d2 = |a: [f64; 3], b: [f64; 3]| (0..3).map(|d| (a[d] - b[d]).powi(2)).sum::<f64>();
    for o in 0..mesh.n_vertices() {
        let got = nearest[o];
        assert_eq!(got, p.nearest_kept(&mesh, o).unwrap());
        if is_big[o] {
            assert_eq!(Some(got), p.processed_id(o));
        } else {
            let best = p
                .original_ids
                .iter()
                .map(|&k| d2(v[k], v[o]))
                .fold(f64::INFINITY, f64::min);
            assert_eq!(d2(v[p.original_ids[got]], v[o]), best, "vertex {o}");
        }
    }
    // A mesh of the wrong size is refused, not indexed out of bounds.
    let other = tetrahedron_at([0.0; 3], 1.0);
    assert!(matches!(
        p.original_to_processed_nearest(&other),
        Err(MeshError::InvalidArgument(_))
    ));
    assert!(p.nearest_kept(&mesh, mesh.n_vertices()).is_err());
}

#[test]
fn nothing_dropped_maps_ids_to_themselves() {
    let mesh = bumpy_sphere(6, 8, [1.0, 2.0, 3.0]);
    let opts = PreprocessOptions {
        largest_component: true,
        ..PreprocessOptions::default()
    };
    let p = preprocess(&mesh, &opts).unwrap();
    let identity: Vec<usize> = (0..mesh.n_vertices()).collect();
    assert_eq!(p.original_ids, identity);
    assert_eq!(p.original_to_processed_nearest(&mesh).unwrap(), identity);
    assert!(p
        .steps
        .iter()
        .all(|s| matches!(s, Step::Centered { .. } | Step::Scaled { .. })));
}

#[test]
fn result_does_not_depend_on_scale_or_position() {
    let mesh = bumpy_sphere(10, 12, [0.4, -0.2, 0.1]);
    let reference = preprocess(&mesh, &PreprocessOptions::default()).unwrap();
    for (s, t) in [(1e6, [0.0; 3]), (1e-6, [0.0; 3]), (1.0, [1e3, -5e2, 2e3])] {
        let moved = TriMesh::new(
            mesh.vertices()
                .iter()
                .map(|p| std::array::from_fn(|d| s * p[d] + t[d]))
                .collect(),
            mesh.faces().to_vec(),
        )
        .unwrap();
        let p = preprocess(&moved, &PreprocessOptions::default()).unwrap();
        assert_normalized(&p);
        // Translation far from the origin costs digits in the input itself.
        let tol = if t == [0.0; 3] { 1e-12 } else { 1e-9 };
        for (a, b) in p.mesh.vertices().iter().zip(reference.mesh.vertices()) {
            for d in 0..3 {
                assert!((a[d] - b[d]).abs() < tol, "scale {s}: {a:?} vs {b:?}");
            }
        }
        assert!((p.scale * s - reference.scale).abs() < 1e-12 * reference.scale);
        assert_maps_back(&p, &moved);
    }
}

#[test]
fn disabled_steps_leave_coordinates_alone() {
    let mesh = bumpy_sphere(5, 6, [2.0, 0.0, 0.0]);
    let opts = PreprocessOptions {
        center: false,
        unit_area: false,
        ..PreprocessOptions::keep_everything()
    };
    let p = preprocess(&mesh, &opts).unwrap();
    assert_eq!(p.mesh, mesh);
    assert_eq!((p.translation, p.scale), ([0.0; 3], 1.0));
    assert!(p.steps.is_empty());
    // Unused vertices survive when not asked to drop them.
    let (mut v, f) = mesh.clone().into_parts();
    v.push([9.0, 9.0, 9.0]);
    let with_unused = TriMesh::new(v, f).unwrap();
    let p = preprocess(
        &with_unused,
        &PreprocessOptions {
            drop_unreferenced: false,
            largest_component: false,
            ..PreprocessOptions::default()
        },
    )
    .unwrap();
    assert_eq!(p.mesh.n_vertices(), with_unused.n_vertices());
    assert_normalized(&p);
}

#[test]
fn zero_area_mesh_is_a_typed_error() {
    // All faces on one line.
    let mesh = TriMesh::new(
        vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [2.0, 0.0, 0.0],
            [3.0, 0.0, 0.0],
        ],
        vec![[0, 1, 2], [1, 2, 3]],
    )
    .unwrap();
    let err = preprocess(&mesh, &PreprocessOptions::default()).unwrap_err();
    assert!(matches!(err, MeshError::DegenerateArea { area } if area == 0.0));
    assert!(err.to_string().contains("degenerate"));
    // Centering alone still works (plain vertex mean).
    let p = preprocess(
        &mesh,
        &PreprocessOptions {
            unit_area: false,
            ..PreprocessOptions::default()
        },
    )
    .unwrap();
    assert_eq!(p.translation, [-1.5, 0.0, 0.0]);
}

/// Two triangles of a square written with their own copies of the shared
/// diagonal (an unwelded seam), the copies `gap` apart.
fn split_square(gap: f64) -> TriMesh {
    TriMesh::new(
        vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
            [gap, 0.0, 0.0],
            [1.0, 1.0, gap],
        ],
        vec![[0, 1, 2], [4, 5, 3]],
    )
    .unwrap()
}

#[test]
fn welding_joins_copies_within_the_relative_tolerance_only() {
    let near = split_square(1e-8);
    let p = preprocess(&near, &PreprocessOptions::default()).unwrap();
    assert_eq!(p.original_ids, vec![0, 1, 2, 3]);
    assert_eq!(p.mesh.faces(), &[[0, 1, 2], [0, 2, 3]]);
    // The copies take their cluster's processed vertex.
    assert_eq!((p.processed_id(4), p.processed_id(5)), (Some(0), Some(2)));
    assert_eq!(p.n_welded(), 2);
    let Step::Welded { tolerance, .. } = p.steps[0] else {
        panic!("{:?}", p.steps)
    };
    // Relative to the bounding-box diagonal, sqrt(2) here.
    assert!((tolerance - 1e-6 * 2.0f64.sqrt()).abs() < 1e-12);
    assert!(p.warnings()[0].contains("welded 2 coincident vertices"));
    // Copies farther apart than the tolerance stay apart (two components:
    // the largest, by area then vertex count, is kept).
    let far = split_square(1e-3);
    let p = preprocess(&far, &PreprocessOptions::default()).unwrap();
    assert_eq!(p.n_welded(), 0);
    assert_eq!(p.mesh.n_faces(), 1);
    // No welding at all when asked.
    let p = preprocess(
        &near,
        &PreprocessOptions {
            weld_tolerance: None,
            largest_component: false,
            ..PreprocessOptions::default()
        },
    )
    .unwrap();
    assert_eq!(p.mesh.n_vertices(), 6);
    assert!(p.warnings().is_empty());
    for bad in [-1.0, f64::NAN, f64::INFINITY] {
        let opts = PreprocessOptions {
            weld_tolerance: Some(bad),
            ..PreprocessOptions::default()
        };
        assert!(matches!(
            preprocess(&near, &opts),
            Err(MeshError::InvalidArgument(_))
        ));
    }
}

/// Two closed surfaces touching at one point: the coincident vertices lie
/// inside intact surfaces (no boundary, no collapsed face), a self-contact
/// such as a hand resting on a thigh, so welding must keep them apart.
#[test]
fn coincident_vertices_of_intact_surfaces_are_not_welded() {
    let first = tetrahedron_at([0.0, 0.0, 0.0], 1.0);
    let touch = first.vertices()[0];
    let second = tetrahedron_at([0.0; 3], 1.0);
    let shift: [f64; 3] = std::array::from_fn(|d| 2.0 * touch[d]);
    // The second tetrahedron is the first reflected through its vertex 0,
    // so the two meet exactly at that vertex and nowhere else.
    let second_vertices: Vec<[f64; 3]> = second
        .vertices()
        .iter()
        .map(|p| std::array::from_fn(|d| shift[d] - p[d]))
        .collect();
    let mut vertices = first.vertices().to_vec();
    vertices.extend(second_vertices);
    let mut faces = first.faces().to_vec();
    // Reflection reverses orientation: swap two corners to keep it outward.
    faces.extend(
        second
            .faces()
            .iter()
            .map(|&[a, b, c]| [a + 4, c + 4, b + 4]),
    );
    let mesh = TriMesh::new(vertices, faces).unwrap();
    assert_eq!(mesh.vertices()[0], mesh.vertices()[4]);
    let opts = PreprocessOptions {
        largest_component: false,
        ..PreprocessOptions::default()
    };
    let p = preprocess(&mesh, &opts).unwrap();
    assert_eq!(p.n_welded(), 0, "{:?}", p.steps);
    assert_eq!(p.mesh.n_vertices(), 8);
    assert_eq!(p.mesh.n_faces(), 8);
    // The same contact with one tetrahedron torn open at the contact point
    // (a face removed: its vertex 0 now lies on a boundary) is a seam to weld.
    let mut torn_faces = mesh.faces().to_vec();
    let at_contact = torn_faces.iter().position(|f| f.contains(&4)).unwrap();
    torn_faces.remove(at_contact);
    let torn = TriMesh::new(mesh.vertices().to_vec(), torn_faces).unwrap();
    let p = preprocess(&torn, &opts).unwrap();
    assert_eq!(p.n_welded(), 1, "{:?}", p.steps);
    assert_eq!(p.processed_id(4), p.processed_id(0));
}

#[test]
fn a_mesh_whose_faces_all_collapse_is_a_typed_error() {
    let mesh = TriMesh::new(
        vec![[0.0; 3], [0.0; 3], [0.0; 3], [1.0, 0.0, 0.0]],
        vec![[0, 1, 2], [0, 1, 3]],
    )
    .unwrap();
    assert!(matches!(
        preprocess(&mesh, &PreprocessOptions::default()),
        Err(MeshError::DegenerateArea { .. })
    ));
}
