//! Per-vertex colours, `[r, g, b]` bytes: the position colouring of a
//! source shape, its transfer to a target along a map, and colour maps for
//! errors, scalar fields and labels.
//!
//! The position colouring is the usual one for correspondences (pyFM's
//! `visu`): each coordinate normalized to the bounding box becomes a
//! channel, x -> red, y -> green, z -> blue. It is smooth, differs at any two
//! distant points, and a good map shows the same gradients on both shapes.

use crate::{check_len, check_map, VizError};
use fm_mesh::geometry::bounding_box;
use fm_mesh::TriMesh;
use ndarray::ArrayView2;

/// The colour of a vertex that has no value: a target vertex no source
/// vertex maps to, a NaN error, a missing label.
pub const UNMATCHED_GREY: [u8; 3] = [128, 128, 128];

/// Channel range of [`source_colors`] as fractions of 255: kept off 0 and 1
/// so no vertex is drawn pure white (the render background) or pure black.
const POSITION_LOW: f64 = 0.06;
const POSITION_HIGH: f64 = 0.94;

/// The position colouring of `mesh`, #V colours: channel `d` of vertex `i`
/// is `255 * (0.06 + 0.88 * t)` with `t = (x_i[d] - min_d) / (max_d - min_d)`
/// over the bounding box of all vertices (`t = 0.5` on a flat axis), so
/// the box corner `(min x, min y, min z)` is near black, `(max, max, max)`
/// near white, and each channel spans the same range whatever the scale.
pub fn source_colors(mesh: &TriMesh) -> Vec<[u8; 3]> {
    let bbox = bounding_box(mesh);
    mesh.vertices()
        .iter()
        .map(|p| {
            std::array::from_fn(|d| {
                let extent = bbox.max[d] - bbox.min[d];
                let t = if extent > 0.0 && extent.is_finite() {
                    ((p[d] - bbox.min[d]) / extent).clamp(0.0, 1.0)
                } else {
                    0.5
                };
                to_byte(POSITION_LOW + (POSITION_HIGH - POSITION_LOW) * t)
            })
        })
        .collect()
}

/// Pull colours back along a target-to-source map: for target vertex `j`,
/// `src_colors[p2p_21[j]]`, or [`UNMATCHED_GREY`] where `p2p_21[j]` is
/// `None`. `src_colors`: n1 entries; `p2p_21`: n2 entries (the source
/// vertex of each target vertex, `None` for "no match"). Returns n2 colours.
///
/// For a full map `p2p_21: &[usize]` pass
/// `&p2p_21.iter().map(|&i| Some(i)).collect::<Vec<_>>()`; with a validity
/// mask, `Some(i)` only where the mask is set.
pub fn transfer_colors(
    src_colors: &[[u8; 3]],
    p2p_21: &[Option<usize>],
) -> Result<Vec<[u8; 3]>, VizError> {
    p2p_21
        .iter()
        .enumerate()
        .map(|(entry, &i)| match i {
            None => Ok(UNMATCHED_GREY),
            Some(i) => src_colors.get(i).copied().ok_or(VizError::IndexOutOfRange {
                what: "transfer_colors: p2p_21".into(),
                entry,
                index: i,
                role: "source",
                n_vertices: src_colors.len(),
            }),
        })
        .collect()
}

/// Push colours forward along a source-to-target map: each target vertex
/// gets the mean (per channel, rounded) of the colours of the source vertices
/// that `p2p_12` sends to it, and [`UNMATCHED_GREY`] if there are none, so a
/// picture shows the map's holes in coverage. `src_colors` and `p2p_12`: n1
/// entries (the target vertex of each source vertex, `< n_tgt`). Returns
/// `n_tgt` colours.
pub fn push_colors(
    src_colors: &[[u8; 3]],
    p2p_12: &[usize],
    n_tgt: usize,
) -> Result<Vec<[u8; 3]>, VizError> {
    check_len(
        p2p_12.len(),
        src_colors.len(),
        "push_colors: p2p_12",
        "one entry per source vertex",
    )?;
    check_map(p2p_12, n_tgt, "push_colors: p2p_12", "target")?;
    let mut sums = vec![[0u64; 3]; n_tgt];
    let mut counts = vec![0u64; n_tgt];
    for (color, &j) in src_colors.iter().zip(p2p_12) {
        for c in 0..3 {
            sums[j][c] += u64::from(color[c]);
        }
        counts[j] += 1;
    }
    Ok(sums
        .iter()
        .zip(&counts)
        .map(|(sum, &count)| match count {
            0 => UNMATCHED_GREY,
            // Rounded integer mean: (2 sum + count) / (2 count).
            _ => std::array::from_fn(|c| ((2 * sum[c] + count) / (2 * count)) as u8),
        })
        .collect())
}

/// Viridis control points (matplotlib's colour map at t = 0, 0.1, ..., 1).
/// Perceptually uniform, lightness increasing from dark purple to yellow,
/// readable in grey scale and by colour-blind viewers.
const VIRIDIS: [[u8; 3]; 11] = [
    [68, 1, 84],
    [72, 36, 117],
    [65, 68, 135],
    [53, 95, 141],
    [42, 120, 142],
    [33, 145, 140],
    [34, 168, 132],
    [68, 191, 112],
    [122, 209, 81],
    [189, 223, 38],
    [253, 231, 37],
];

/// The viridis colour of `t` in `[0, 1]` (clamped; NaN gives
/// [`UNMATCHED_GREY`]), linear between the 11 control points.
pub fn viridis(t: f64) -> [u8; 3] {
    if t.is_nan() {
        return UNMATCHED_GREY;
    }
    let x = t.clamp(0.0, 1.0) * (VIRIDIS.len() - 1) as f64;
    let k = (x.floor() as usize).min(VIRIDIS.len() - 2);
    let w = x - k as f64;
    std::array::from_fn(|c| {
        let a = f64::from(VIRIDIS[k][c]);
        let b = f64::from(VIRIDIS[k + 1][c]);
        (a + w * (b - a)).round() as u8
    })
}

/// Heat-map colours of per-vertex errors: `viridis(error / max)`, so 0 is
/// dark purple and `max` and above are yellow; negative errors clamp to 0,
/// NaN errors are [`UNMATCHED_GREY`]. Pass the same `max` for pictures
/// that are to be compared. A `max` that is not a positive finite number
/// means "auto": the largest finite error (everything dark purple if that
/// is 0 or there is none), see [`resolve_color_max`].
pub fn error_colors(errors: &[f64], max: f64) -> Vec<[u8; 3]> {
    let scale = resolve_color_max(errors, max);
    errors.iter().map(|&e| viridis(e / scale)).collect()
}

/// The error drawn yellow for `color_max` and these errors: the value
/// itself if positive and finite, else the largest finite error (1 if none
/// is positive).
pub fn resolve_color_max(errors: &[f64], color_max: f64) -> f64 {
    if color_max > 0.0 && color_max.is_finite() {
        return color_max;
    }
    let largest = errors
        .iter()
        .copied()
        .filter(|e| e.is_finite())
        .fold(0.0, f64::max);
    if largest > 0.0 {
        largest
    } else {
        1.0
    }
}

/// Per column of `field` (n x d), the smallest and largest finite value
/// (`(0, 0)` for a column with none): the normalization of
/// [`field_colors`]. Compute it on the source field and use it for both
/// shapes so equal values get equal colours.
pub fn field_ranges(field: ArrayView2<'_, f64>) -> Vec<(f64, f64)> {
    field
        .columns()
        .into_iter()
        .map(|column| {
            let (lo, hi) = column
                .iter()
                .copied()
                .filter(|v| v.is_finite())
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                    (lo.min(v), hi.max(v))
                });
            if lo <= hi {
                (lo, hi)
            } else {
                (0.0, 0.0)
            }
        })
        .collect()
}

/// Colours of a continuous per-vertex field (n x d; `ranges`: d entries from
/// [`field_ranges`]), n colours. One column: viridis of the value
/// normalized to its range. Two or more (e.g. UVs, positions): the first
/// three columns, each normalized to its range, as red, green, blue (blue
/// 0.5 for two columns). A row with a non-finite value among the columns
/// used is [`UNMATCHED_GREY`].
pub fn field_colors(
    field: ArrayView2<'_, f64>,
    ranges: &[(f64, f64)],
) -> Result<Vec<[u8; 3]>, VizError> {
    check_len(
        ranges.len(),
        field.ncols(),
        "field_colors: ranges",
        "one (min, max) per field column",
    )?;
    if field.ncols() == 0 {
        return Err(VizError::InvalidArgument(
            "field_colors: the field has no columns".into(),
        ));
    }
    let normalized = |v: f64, (lo, hi): (f64, f64)| {
        if hi > lo {
            ((v - lo) / (hi - lo)).clamp(0.0, 1.0)
        } else {
            0.5
        }
    };
    let used = field.ncols().min(3);
    Ok(field
        .rows()
        .into_iter()
        .map(|row| {
            if row.iter().take(used).any(|v| !v.is_finite()) {
                return UNMATCHED_GREY;
            }
            if used == 1 {
                return viridis(normalized(row[0], ranges[0]));
            }
            std::array::from_fn(|c| {
                if c < used {
                    to_byte(normalized(row[c], ranges[c]))
                } else {
                    to_byte(0.5)
                }
            })
        })
        .collect())
}

/// Colours of integer labels (segmentations), one per entry: distinct hues
/// for nearby ids (hue = fractional part of `id * golden ratio`, saturation
/// 0.65, value 0.9), the same colour for the same id in every call; `None`
/// is [`UNMATCHED_GREY`].
pub fn label_colors(labels: &[Option<i64>]) -> Vec<[u8; 3]> {
    const GOLDEN: f64 = 0.618_033_988_749_894_9;
    labels
        .iter()
        .map(|label| match label {
            None => UNMATCHED_GREY,
            Some(id) => {
                // i64 -> f64 loses digits only past 2^53; the hue stays valid.
                let hue = (*id as f64 * GOLDEN).rem_euclid(1.0);
                hsv_to_rgb(hue, 0.65, 0.9)
            }
        })
        .collect()
}

fn hsv_to_rgb(hue: f64, saturation: f64, value: f64) -> [u8; 3] {
    let h = hue * 6.0;
    let sector = (h.floor() as i64).rem_euclid(6);
    let f = h - h.floor();
    let p = value * (1.0 - saturation);
    let q = value * (1.0 - saturation * f);
    let t = value * (1.0 - saturation * (1.0 - f));
    let (r, g, b) = match sector {
        0 => (value, t, p),
        1 => (q, value, p),
        2 => (p, value, t),
        3 => (p, q, value),
        4 => (t, p, value),
        _ => (value, p, q),
    };
    [to_byte(r), to_byte(g), to_byte(b)]
}

fn to_byte(x: f64) -> u8 {
    (255.0 * x.clamp(0.0, 1.0)).round() as u8
}

/// Per-vertex colours of a source (n1) and a target (n2) mesh.
pub type PairColors = (Vec<[u8; 3]>, Vec<[u8; 3]>);

/// The colours of a correspondence picture: the position colouring of
/// `src` (n1 entries) and its transfer to `tgt` (n2 entries), pulled back
/// along `p2p_21` (n2 entries, the source vertex of each target vertex)
/// when given (exact, every target vertex coloured), else pushed along
/// `p2p_12` (n1 entries, the target vertex of each source vertex) with
/// [`push_colors`] (target vertices no source vertex hits are
/// [`UNMATCHED_GREY`]).
pub fn pair_colors(
    src: &TriMesh,
    tgt: &TriMesh,
    p2p_12: &[usize],
    p2p_21: Option<&[usize]>,
) -> Result<PairColors, VizError> {
    let src_colors = source_colors(src);
    check_len(
        p2p_12.len(),
        src.n_vertices(),
        "pair_colors: p2p_12",
        "one entry per source vertex",
    )?;
    check_map(p2p_12, tgt.n_vertices(), "pair_colors: p2p_12", "target")?;
    let tgt_colors = match p2p_21 {
        Some(p2p_21) => {
            check_len(
                p2p_21.len(),
                tgt.n_vertices(),
                "pair_colors: p2p_21",
                "one entry per target vertex",
            )?;
            let full: Vec<Option<usize>> = p2p_21.iter().map(|&i| Some(i)).collect();
            transfer_colors(&src_colors, &full)?
        }
        None => push_colors(&src_colors, p2p_12, tgt.n_vertices())?,
    };
    Ok((src_colors, tgt_colors))
}
