//! Transfer a texture along a map: give the source per-vertex texture
//! coordinates (UV, a planar projection), push them to the target along the
//! source-to-target map with `fm_viz::transfer`, colour both shapes
//! by their UV (red = u, green = v, darkened on the squares of a
//! checkerboard, so stretches and tears of the map show) and write the two
//! coloured PLY files for MeshLab or Blender.
//!
//! `cargo run -p fm-viz --example transfer_texture -- [OUT_DIR [A.off B.off MAP_12.txt]]`
//!
//! `MAP_12.txt`: one 0-based target id per source vertex (the
//! `src_to_tgt.txt` of `fm match`). Without arguments: the bundled pair in
//! `fixtures/pair` and its ground-truth map, written to
//! `std::env::temp_dir()/fm_transfer_texture`.

use fm_mesh::io::{ids, read_mesh, IdBase};
use fm_mesh::TriMesh;
use fm_viz::transfer::{push_field, Unhit};
use fm_viz::{field_colors, field_ranges, write_colored_pair};
use ndarray::{Array2, ArrayView2};
use std::error::Error;
use std::path::PathBuf;

/// Squares of the checkerboard along each texture axis.
const CHECKS: f64 = 8.0;

fn main() -> Result<(), Box<dyn Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (src_ply, tgt_ply) = run(&args)?;
    println!("wrote {}\n  and {}", src_ply.display(), tgt_ply.display());
    Ok(())
}

/// Read the pair and map named by `args` (or the bundled defaults, see the
/// top of the file), transfer the texture and write the coloured PLY files;
/// returns their paths (source, target).
pub fn run(args: &[String]) -> Result<(PathBuf, PathBuf), Box<dyn Error>> {
    let fixture = |name: &str| fm_test_support::fixture_path(&format!("pair/{name}"));
    let path =
        |k: usize, default: &str| args.get(k).map_or_else(|| fixture(default), PathBuf::from);
    let out_dir = args.first().map_or_else(
        || std::env::temp_dir().join("fm_transfer_texture"),
        PathBuf::from,
    );
    let src = read_mesh(&path(1, "creature_a.off"))?;
    let tgt = read_mesh(&path(2, "creature_b.off"))?;
    let p2p_12 = ids::read_map(
        &path(3, "gt_a_to_b.txt"),
        IdBase::Zero,
        src.n_vertices(),
        tgt.n_vertices(),
        ("source", "target"),
    )?
    .into_vec();

    let uv_src = planar_uv(&src);
    // Each target vertex gets the mean UV of the source vertices mapped to
    // it; one that none maps to, the UV of its nearest hit neighbour.
    let uv_tgt = push_field(uv_src.view(), &p2p_12, &tgt, Unhit::NearestHit)?;

    // The source's UV range for both shapes: equal UVs get equal colours.
    let ranges = field_ranges(uv_src.view());
    let src_colors = checkered(
        uv_src.view(),
        &field_colors(uv_src.view(), &ranges)?,
        &ranges,
    );
    let tgt_colors = checkered(
        uv_tgt.view(),
        &field_colors(uv_tgt.view(), &ranges)?,
        &ranges,
    );
    Ok(write_colored_pair(
        &out_dir,
        &src,
        &src_colors,
        &tgt,
        &tgt_colors,
    )?)
}

/// n x 2 texture coordinates: the vertex positions projected on the plane
/// of the mesh's two longest bounding-box sides.
pub fn planar_uv(mesh: &TriMesh) -> Array2<f64> {
    let v = mesh.vertices();
    let extent = |d: usize| {
        let (lo, hi) = v
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                (lo.min(p[d]), hi.max(p[d]))
            });
        hi - lo
    };
    let mut axes = [0, 1, 2];
    axes.sort_by(|&a, &b| extent(b).total_cmp(&extent(a)));
    Array2::from_shape_fn((v.len(), 2), |(i, c)| v[i][axes[c]])
}

/// `colors` halved in brightness on every other square of a `CHECKS x
/// CHECKS` checkerboard over the UV `ranges`.
fn checkered(uv: ArrayView2<'_, f64>, colors: &[[u8; 3]], ranges: &[(f64, f64)]) -> Vec<[u8; 3]> {
    let square = |x: f64, (lo, hi): (f64, f64)| {
        ((x - lo) / (hi - lo).max(f64::MIN_POSITIVE) * CHECKS).floor() as i64
    };
    uv.rows()
        .into_iter()
        .zip(colors)
        .map(|(row, &c)| {
            if (square(row[0], ranges[0]) + square(row[1], ranges[1])).rem_euclid(2) == 0 {
                c
            } else {
                c.map(|x| x / 2)
            }
        })
        .collect()
}
