//! The per-vertex error picture ([`render_error_map`]): a mesh in heat-map
//! colours, one cell per view, beside a colour bar.

use super::draw::{draw_text, fill_rect, format_tick, text_width, tick_step, ticks};
use super::{check_chart_size, text_scale, INK};
use crate::colors::{error_colors, resolve_color_max, viridis, UNMATCHED_GREY};
use crate::image::RgbImage;
use crate::raster::{render_view, RenderOptions, View};
use crate::{check_len, VizError};
use fm_mesh::TriMesh;

/// How [`render_error_map`] draws.
#[derive(Debug, Clone, PartialEq)]
pub struct ErrorMapOptions {
    /// Image width in pixels, colour bar included (default 1200).
    pub width: u32,
    /// Image height in pixels (default 600).
    pub height: u32,
    /// The views, drawn left to right (default front, back).
    pub views: Vec<View>,
    /// The error drawn yellow (viridis 1), and every error above it (x100
    /// units, default 10, as `fm demo`); a value that is not positive and
    /// finite means the largest finite error.
    pub color_max: f64,
    /// Line above the pictures; empty for none.
    pub title: String,
    /// Light, supersampling and background of the mesh pictures.
    pub render: RenderOptions,
}

impl Default for ErrorMapOptions {
    fn default() -> Self {
        ErrorMapOptions {
            width: 1200,
            height: 600,
            views: vec![View::Front, View::Back],
            color_max: 10.0,
            title: String::new(),
            render: RenderOptions::default(),
        }
    }
}

/// Where [`render_error_map`] puts its parts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ErrorMapLayout {
    /// First row of the mesh pictures (under the title).
    pub mesh_top: u32,
    /// The mesh pictures cover columns `0..mesh_width`, one view per
    /// `mesh_width / n_views` columns; the colour bar panel is right of it.
    pub mesh_width: u32,
}

/// The layout of [`render_error_map`] for `options`.
pub fn error_map_layout(options: &ErrorMapOptions) -> ErrorMapLayout {
    let s = text_scale(options.width, options.height);
    let mesh_top = if options.title.is_empty() {
        0
    } else {
        7 * s + 12 * s
    };
    ErrorMapLayout {
        mesh_top,
        mesh_width: options.width.saturating_sub(colorbar_panel_width(s)),
    }
}

/// The colour bar panel: the bar, its tick labels (at most 5 characters)
/// and the captions above and below, with margins.
fn colorbar_panel_width(s: u32) -> u32 {
    6 * s + 12 * s + 3 * s + 3 * s + text_width("00000", s) + 6 * s
}

/// A picture of per-vertex errors: `mesh` (n vertices) in each view, left
/// to right, shaded, coloured `viridis(error / color_max)` (dark purple 0,
/// yellow at `color_max` and above) and [`UNMATCHED_GREY`] where the error
/// is NaN (no ground truth); on the right a colour bar with ticks, captioned
/// "error x100" above and a grey swatch "no GT" below. `vertex_errors`: n
/// entries, e.g. from [`vertex_errors`].
///
/// Errors: a count that is not n, no view, a size under [`MIN_CHART_SIZE`]
/// or above [`MAX_IMAGE_SIDE`], bad render options.
///
/// [`MIN_CHART_SIZE`]: super::MIN_CHART_SIZE
/// [`MAX_IMAGE_SIDE`]: crate::raster::MAX_IMAGE_SIDE
pub fn render_error_map(
    mesh: &TriMesh,
    vertex_errors: &[f64],
    options: &ErrorMapOptions,
) -> Result<RgbImage, VizError> {
    check_len(
        vertex_errors.len(),
        mesh.n_vertices(),
        "render_error_map: vertex errors",
        "one error per mesh vertex (NaN for none)",
    )?;
    check_chart_size(options.width, options.height)?;
    if options.views.is_empty() {
        return Err(VizError::InvalidArgument(
            "render_error_map: no view to draw".into(),
        ));
    }
    let layout = error_map_layout(options);
    let n_views = options.views.len() as u32;
    let cell_w = layout.mesh_width / n_views;
    let cell_h = options.height - layout.mesh_top;
    if cell_w == 0 || cell_h == 0 {
        return Err(VizError::InvalidArgument(format!(
            "render_error_map: {} x {} leaves no room for {n_views} views beside the colour bar",
            options.width, options.height
        )));
    }
    let color_max = resolve_color_max(vertex_errors, options.color_max);
    let colors = error_colors(vertex_errors, color_max);
    let s = text_scale(options.width, options.height);
    let si = i64::from(s);
    let mut image = RgbImage::filled(options.width, options.height, options.render.background);
    for (k, &view) in options.views.iter().enumerate() {
        let picture = render_view(mesh, &colors, view, cell_w, cell_h, &options.render)?;
        let x0 = k as u32 * cell_w;
        for y in 0..picture.height() {
            for x in 0..picture.width() {
                if let Some(c) = picture.get(x, y) {
                    image.put(x0 + x, layout.mesh_top + y, c);
                }
            }
        }
    }
    if !options.title.is_empty() {
        // A title too wide for the pictures is drawn at half size.
        let ts = if text_width(&options.title, s) > layout.mesh_width {
            1
        } else {
            s
        };
        let w = i64::from(text_width(&options.title, ts));
        let x = (i64::from(layout.mesh_width) - w).max(0) / 2;
        draw_text(&mut image, x, 6 * si, &options.title, ts, INK);
    }

    // The colour bar: viridis from 0 (bottom) to color_max (top).
    let line = 7 * si;
    let pad = 6 * si;
    let bar_x0 = i64::from(layout.mesh_width) + pad;
    let bar_x1 = bar_x0 + 12 * si;
    let bar_top = i64::from(layout.mesh_top) + pad + 2 * line + 3 * si + pad;
    let swatch = 12 * si;
    let bar_bottom = i64::from(options.height) - pad - line - pad - swatch - pad;
    if bar_bottom - bar_top < 4 * line {
        return Ok(image);
    }
    draw_text(
        &mut image,
        bar_x0,
        i64::from(layout.mesh_top) + pad,
        "error",
        s,
        INK,
    );
    draw_text(
        &mut image,
        bar_x0,
        i64::from(layout.mesh_top) + pad + line + 3 * si,
        "x100",
        s,
        INK,
    );
    let span = (bar_bottom - bar_top) as f64;
    for y in bar_top..bar_bottom {
        let t = (bar_bottom - 1 - y) as f64 / (span - 1.0).max(1.0);
        fill_rect(&mut image, bar_x0, y, bar_x1, y + 1, viridis(t));
    }
    let step = tick_step(color_max, 5);
    for &v in &ticks(0.0, color_max, 5) {
        let y = bar_bottom - 1 - (v / color_max * (span - 1.0)).round() as i64;
        fill_rect(&mut image, bar_x1, y, bar_x1 + 3 * si, y + 1, INK);
        let label = format_tick(v, step);
        draw_text(&mut image, bar_x1 + 6 * si, y - 3 * si, &label, s, INK);
    }
    let swatch_top = bar_bottom + pad;
    fill_rect(
        &mut image,
        bar_x0,
        swatch_top,
        bar_x1,
        swatch_top + swatch,
        UNMATCHED_GREY,
    );
    draw_text(
        &mut image,
        bar_x0,
        swatch_top + swatch + pad,
        "no GT",
        s,
        INK,
    );
    Ok(image)
}

/// Per vertex of the source (n_src entries), the mean error of its
/// ground-truth pairs, NaN for a vertex without any: `gt_pairs` are
/// `(source vertex, target vertex)` pairs and `pair_errors` their errors,
/// one per pair in the same order (as `metrics::geodesic_errors` returns
/// them: the error of source vertex x is `d_tgt(T(x), gt(x))`).
pub fn vertex_errors(
    n_src: usize,
    gt_pairs: &[(usize, usize)],
    pair_errors: &[f64],
) -> Result<Vec<f64>, VizError> {
    check_len(
        pair_errors.len(),
        gt_pairs.len(),
        "vertex_errors: pair errors",
        "one error per ground-truth pair",
    )?;
    let mut sums = vec![(0.0, 0usize); n_src];
    for (entry, (&(a, _), &e)) in gt_pairs.iter().zip(pair_errors).enumerate() {
        let slot = sums.get_mut(a).ok_or(VizError::IndexOutOfRange {
            what: "vertex_errors: ground-truth pairs".into(),
            entry,
            index: a,
            role: "source",
            n_vertices: n_src,
        })?;
        slot.0 += e;
        slot.1 += 1;
    }
    Ok(sums
        .iter()
        .map(|&(sum, n)| if n > 0 { sum / n as f64 } else { f64::NAN })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plot::BACKGROUND;
    use fm_mesh::primitives::{grid, Diagonals};

    /// The unit square as a 3 x 3 grid (9 vertices, 8 faces facing +z).
    fn square() -> TriMesh {
        grid(3, 3, [0.0; 2], [1.0; 2], Diagonals::Uniform).unwrap()
    }

    /// Flat light and no supersampling: every mesh pixel is exactly a
    /// vertex colour or a blend of the colours of one face.
    fn flat() -> RenderOptions {
        RenderOptions {
            ambient: 1.0,
            diffuse: 0.0,
            supersample: 1,
            ..RenderOptions::default()
        }
    }

    #[test]
    fn zero_errors_paint_the_mesh_in_the_zero_colour_only() {
        let mesh = square();
        let options = ErrorMapOptions {
            width: 600,
            height: 400,
            views: vec![View::Front],
            title: "errors".into(),
            render: flat(),
            ..ErrorMapOptions::default()
        };
        let image = render_error_map(&mesh, &[0.0; 9], &options).unwrap();
        assert_eq!((image.width(), image.height()), (600, 400));
        let layout = error_map_layout(&options);
        assert!(layout.mesh_width > 400 && layout.mesh_width < 600);
        let zero = viridis(0.0);
        let mut painted = 0;
        for y in layout.mesh_top..400 {
            for x in 0..layout.mesh_width {
                let p = image.get(x, y).unwrap();
                if p != BACKGROUND {
                    assert_eq!(p, zero, "pixel ({x}, {y})");
                    painted += 1;
                }
            }
        }
        assert!(painted > 20_000, "the square fills its cell: {painted}");
        // The colour bar spans the map: both ends and grey are right of the meshes.
        let bar: Vec<[u8; 3]> = (layout.mesh_width..600)
            .flat_map(|x| (0..400).map(move |y| (x, y)))
            .filter_map(|(x, y)| image.get(x, y))
            .collect();
        for c in [viridis(0.0), viridis(1.0), UNMATCHED_GREY, INK] {
            assert!(bar.contains(&c), "colour bar lacks {c:?}");
        }
    }

    #[test]
    fn missing_and_large_errors_get_grey_and_yellow() {
        let mesh = square();
        let options = ErrorMapOptions {
            width: 300,
            height: 200,
            views: vec![View::Front, View::Back],
            render: flat(),
            ..ErrorMapOptions::default()
        };
        let errors = [f64::NAN; 9];
        let image = render_error_map(&mesh, &errors, &options).unwrap();
        let layout = error_map_layout(&options);
        let mesh_pixels: Vec<[u8; 3]> = (0..layout.mesh_width)
            .flat_map(|x| (0..200).map(move |y| (x, y)))
            .filter_map(|(x, y)| image.get(x, y))
            .filter(|&p| p != BACKGROUND)
            .collect();
        assert!(mesh_pixels.len() > 1000);
        assert!(mesh_pixels.iter().all(|&p| p == UNMATCHED_GREY));
        let image = render_error_map(&mesh, &[50.0; 9], &options).unwrap();
        let yellow = (0..layout.mesh_width)
            .flat_map(|x| (0..200).map(move |y| (x, y)))
            .filter(|&(x, y)| image.get(x, y) == Some(viridis(1.0)))
            .count();
        assert!(yellow > 1000);
        assert!(render_error_map(&mesh, &[0.0; 8], &options).is_err());
        let no_view = ErrorMapOptions {
            views: vec![],
            ..options
        };
        assert!(render_error_map(&mesh, &[0.0; 9], &no_view).is_err());
    }

    #[test]
    fn vertex_errors_average_the_pairs_of_each_source_vertex() {
        let v = vertex_errors(4, &[(0, 1), (2, 0), (2, 3)], &[1.0, 2.0, 4.0]).unwrap();
        assert_eq!(v[0], 1.0);
        assert!(v[1].is_nan() && v[3].is_nan());
        assert_eq!(v[2], 3.0);
        assert!(vertex_errors(2, &[(5, 0)], &[1.0]).is_err());
        assert!(vertex_errors(2, &[(0, 0)], &[]).is_err());
        assert_eq!(resolve_color_max(&[1.0, 3.0, f64::NAN], 0.0), 3.0);
        assert_eq!(resolve_color_max(&[1.0], 10.0), 10.0);
        assert_eq!(resolve_color_max(&[0.0], f64::NAN), 1.0);
    }
}
