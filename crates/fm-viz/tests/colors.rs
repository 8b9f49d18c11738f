//! Colours: the position colouring, its transfer along maps, colour maps,
//! and the coloured PLY files.

use fm_mesh::primitives::{self, Diagonals};
use fm_mesh::TriMesh;
use fm_viz::colors::{
    error_colors, field_colors, field_ranges, label_colors, pair_colors, push_colors,
    source_colors, transfer_colors, viridis, UNMATCHED_GREY,
};
use fm_viz::{write_colored_pair, VizError};
use ndarray::array;

/// A bumpy n x n grid in the xy plane (z varies), 2 (n-1)^2 triangles.
fn grid(n: usize) -> TriMesh {
    let side = (n - 1) as f64;
    let flat = primitives::grid(n, n, [0.0; 2], [side, 0.5 * side], Diagonals::Uniform).unwrap();
    let (mut vertices, faces) = flat.into_parts();
    for p in &mut vertices {
        p[2] = (0.7 * p[0]).sin() + 0.3 * p[1];
    }
    TriMesh::new(vertices, faces).unwrap()
}

fn luminance(c: [u8; 3]) -> f64 {
    0.2126 * f64::from(c[0]) + 0.7152 * f64::from(c[1]) + 0.0722 * f64::from(c[2])
}

#[test]
fn source_colors_follow_each_coordinate_monotonically_and_span_the_box() {
    let mesh = grid(9);
    let colors = source_colors(&mesh);
    assert_eq!(colors.len(), mesh.n_vertices());
    let v = mesh.vertices();
    for d in 0..3 {
        let mut order: Vec<usize> = (0..v.len()).collect();
        order.sort_by(|&a, &b| v[a][d].total_cmp(&v[b][d]));
        for w in order.windows(2) {
            assert!(
                colors[w[0]][d] <= colors[w[1]][d],
                "channel {d} must grow with coordinate {d}"
            );
        }
        // The extremes of each axis get the extremes of the channel range.
        assert_eq!(colors[order[0]][d], 15, "channel {d} minimum");
        assert_eq!(
            colors[*order.last().unwrap()][d],
            240,
            "channel {d} maximum"
        );
    }
}

#[test]
fn source_colors_do_not_depend_on_position_or_scale() {
    let mesh = grid(6);
    let moved: Vec<[f64; 3]> = mesh
        .vertices()
        .iter()
        .map(|p| [3.0 * p[0] - 7.0, 3.0 * p[1] + 2.0, 3.0 * p[2] + 100.0])
        .collect();
    let moved = TriMesh::new(moved, mesh.faces().to_vec()).unwrap();
    assert_eq!(source_colors(&mesh), source_colors(&moved));
}

#[test]
fn flat_axis_gets_the_middle_of_the_channel_range() {
    let mesh = TriMesh::new(
        vec![[0.0, 0.0, 5.0], [1.0, 0.0, 5.0], [0.0, 1.0, 5.0]],
        vec![[0, 1, 2]],
    )
    .unwrap();
    for c in source_colors(&mesh) {
        // 255 * 0.5, rounded either way.
        assert!((127..=128).contains(&c[2]), "{c:?}");
    }
}

#[test]
fn transfer_colors_pulls_back_and_greys_missing_matches() {
    let src = vec![[1, 2, 3], [4, 5, 6], [7, 8, 9]];
    let p2p_21 = vec![Some(2), None, Some(0), Some(2)];
    let out = transfer_colors(&src, &p2p_21).unwrap();
    assert_eq!(out, vec![[7, 8, 9], UNMATCHED_GREY, [1, 2, 3], [7, 8, 9]]);
    let identity: Vec<Option<usize>> = (0..3).map(Some).collect();
    assert_eq!(transfer_colors(&src, &identity).unwrap(), src);
    let err = transfer_colors(&src, &[Some(0), Some(3)]).unwrap_err();
    assert!(
        matches!(
            err,
            VizError::IndexOutOfRange {
                entry: 1,
                index: 3,
                ..
            }
        ),
        "{err}"
    );
}

#[test]
fn push_colors_averages_the_sources_of_each_target_and_greys_holes() {
    let src = vec![[10, 0, 255], [20, 100, 0], [0, 0, 0]];
    // Sources 0 and 1 land on target 2, source 2 on target 0; target 1 is a hole.
    let out = push_colors(&src, &[2, 2, 0], 3).unwrap();
    assert_eq!(out, vec![[0, 0, 0], UNMATCHED_GREY, [15, 50, 128]]);
    // A bijection moves every colour to its image.
    let perm = [2, 0, 1];
    let moved = push_colors(&src, &perm, 3).unwrap();
    for (i, &j) in perm.iter().enumerate() {
        assert_eq!(moved[j], src[i]);
    }
    assert!(matches!(
        push_colors(&src, &[0, 1], 3),
        Err(VizError::WrongLength {
            found: 2,
            expected: 3,
            ..
        })
    ));
    assert!(matches!(
        push_colors(&src, &[0, 1, 3], 3),
        Err(VizError::IndexOutOfRange { entry: 2, .. })
    ));
}

#[test]
fn pair_colors_pull_back_when_the_target_to_source_map_is_given() {
    let mesh = grid(4);
    let n = mesh.n_vertices();
    let reversed: Vec<usize> = (0..n).rev().collect();
    let (src, tgt) = pair_colors(&mesh, &mesh, &reversed, Some(&reversed)).unwrap();
    for j in 0..n {
        assert_eq!(tgt[j], src[n - 1 - j]);
    }
    // Without p2p_21 the push of a bijection is the same picture.
    let (_, pushed) = pair_colors(&mesh, &mesh, &reversed, None).unwrap();
    assert_eq!(pushed, tgt);
}

#[test]
fn viridis_is_dark_to_bright_with_its_published_endpoints() {
    assert_eq!(viridis(0.0), [68, 1, 84]);
    assert_eq!(viridis(1.0), [253, 231, 37]);
    assert_eq!(viridis(0.5), [33, 145, 140]);
    assert_eq!(viridis(-3.0), viridis(0.0));
    assert_eq!(viridis(7.0), viridis(1.0));
    assert_eq!(viridis(f64::NAN), UNMATCHED_GREY);
    let samples: Vec<f64> = (0..=200)
        .map(|k| luminance(viridis(k as f64 / 200.0)))
        .collect();
    for w in samples.windows(2) {
        assert!(
            w[1] >= w[0] - 0.6,
            "luminance must not decrease: {} -> {}",
            w[0],
            w[1]
        );
    }
    assert!(samples[200] - samples[0] > 150.0);
}

#[test]
fn error_colors_scale_by_max_and_auto_scale() {
    let errors = [0.0, 0.5, 1.0, 2.0, f64::NAN, -1.0];
    let c = error_colors(&errors, 1.0);
    assert_eq!(c[0], viridis(0.0));
    assert_eq!(c[1], viridis(0.5));
    assert_eq!(c[2], viridis(1.0));
    assert_eq!(c[3], viridis(1.0), "errors above max saturate");
    assert_eq!(c[4], UNMATCHED_GREY);
    assert_eq!(c[5], viridis(0.0));
    let auto = error_colors(&errors, 0.0);
    assert_eq!(
        auto[3],
        viridis(1.0),
        "auto scale: the largest error is the top"
    );
    assert_eq!(auto[2], viridis(0.5));
    assert!(error_colors(&[0.0, 0.0], f64::NAN)
        .iter()
        .all(|&c| c == viridis(0.0)));
}

#[test]
fn label_colors_are_stable_and_distinct_for_neighbouring_ids() {
    let labels = [Some(0), Some(1), Some(2), Some(3), Some(1), None, Some(-4)];
    let c = label_colors(&labels);
    assert_eq!(c[1], c[4]);
    assert_eq!(c[5], UNMATCHED_GREY);
    for a in 0..4 {
        for b in a + 1..4 {
            let distance: i32 = (0..3)
                .map(|k| (i32::from(c[a][k]) - i32::from(c[b][k])).abs())
                .sum();
            assert!(
                distance > 40,
                "labels {a} and {b} look alike: {:?} {:?}",
                c[a],
                c[b]
            );
        }
    }
}

#[test]
fn field_colors_normalize_by_the_given_ranges() {
    let scalar = array![[1.0], [3.0], [2.0], [f64::NAN]];
    let ranges = field_ranges(scalar.view());
    assert_eq!(ranges, vec![(1.0, 3.0)]);
    let c = field_colors(scalar.view(), &ranges).unwrap();
    assert_eq!(
        c,
        vec![viridis(0.0), viridis(1.0), viridis(0.5), UNMATCHED_GREY]
    );
    let uv = array![[0.0, 10.0], [1.0, 20.0]];
    let c = field_colors(uv.view(), &field_ranges(uv.view())).unwrap();
    assert_eq!(c, vec![[0, 0, 128], [255, 255, 128]]);
    assert!(field_colors(uv.view(), &[(0.0, 1.0)]).is_err());
}

#[test]
fn colored_pair_files_read_back_with_their_colours() {
    let src = grid(5);
    let tgt = grid(4);
    let p2p_12: Vec<usize> = (0..src.n_vertices())
        .map(|i| i % tgt.n_vertices())
        .collect();
    let (src_colors, tgt_colors) = pair_colors(&src, &tgt, &p2p_12, None).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("nested/colors");
    let (src_path, tgt_path) =
        write_colored_pair(&out, &src, &src_colors, &tgt, &tgt_colors).unwrap();
    assert_eq!(src_path, out.join("src_colored.ply"));
    assert_eq!(tgt_path, out.join("tgt_colored.ply"));
    for (path, mesh, colors) in [
        (&src_path, &src, &src_colors),
        (&tgt_path, &tgt, &tgt_colors),
    ] {
        let (read, read_colors) = fm_mesh::io::read_mesh_with_colors(path).unwrap();
        assert_eq!(read.n_vertices(), mesh.n_vertices());
        assert_eq!(read.faces(), mesh.faces());
        assert_eq!(read_colors.as_deref(), Some(colors.as_slice()));
    }
    let header = std::fs::read(&src_path).unwrap();
    let header = String::from_utf8_lossy(&header[..200]);
    assert!(header.contains("binary_little_endian"), "{header}");
    assert!(header.contains("uchar red"), "{header}");
    // A colour list of the wrong length writes nothing.
    let fresh = dir.path().join("fresh");
    assert!(write_colored_pair(&fresh, &src, &tgt_colors, &tgt, &tgt_colors).is_err());
    assert!(!fresh.exists());
}
