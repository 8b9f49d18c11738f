//! Charts drawn in software into an [`RgbImage`]: cumulative error curves
//! (axes, ticks, tick labels, axis labels, legend) and the per-vertex error
//! map (a mesh rendered in heat-map colours beside a colour bar). The curve
//! chart is also written as an SVG document with the same layout
//! ([`cumulative_curves_svg`]), whose text the viewer's fonts draw.
//!
//! Text comes from a built-in 5 x 7 pixel font, so the pictures need no
//! font library and are identical on every machine. Coordinates are pixels,
//! x from the left edge, y from the top edge.

mod font;
mod svg;

pub use svg::{cumulative_curves_svg, write_svg};

use super::colors::{viridis, UNMATCHED_GREY};
use super::image::RgbImage;
use super::raster::{render_view, RenderOptions, View, MAX_IMAGE_SIDE};
use super::{check_len, VizError};
use crate::metrics::CumulativeCurve;
use fm_mesh::TriMesh;

/// Curve colours, in curve order (matplotlib's "tab10").
pub const PALETTE: [[u8; 3]; 8] = [
    [31, 119, 180],
    [255, 127, 14],
    [44, 160, 44],
    [214, 39, 40],
    [148, 103, 189],
    [140, 86, 75],
    [227, 119, 194],
    [23, 190, 207],
];

/// Background of every chart.
pub const BACKGROUND: [u8; 3] = [255, 255, 255];
/// Colour of text, axes and ticks.
pub const INK: [u8; 3] = [20, 20, 20];
/// Colour of grid lines.
const GRID: [u8; 3] = [225, 225, 225];

/// Smallest chart accepted: room for the labels around a useful plot area.
pub const MIN_CHART_SIZE: (u32, u32) = (240, 180);

/// How [`plot_cumulative_curves`] draws.
#[derive(Debug, Clone, PartialEq)]
pub struct CurvePlotOptions {
    /// Image width in pixels (default 800).
    pub width: u32,
    /// Image height in pixels (default 560).
    pub height: u32,
    /// Line above the chart; empty for none.
    pub title: String,
    /// Label under the x axis.
    pub x_label: String,
    /// Label along the y axis.
    pub y_label: String,
    /// Right end of the x axis; `None`: the largest threshold of the curves.
    pub x_max: Option<f64>,
}

impl Default for CurvePlotOptions {
    fn default() -> Self {
        CurvePlotOptions {
            width: 800,
            height: 560,
            title: "Cumulative geodesic error".into(),
            x_label: "geodesic error (x100, units of sqrt(area))".into(),
            y_label: "fraction of ground-truth points".into(),
            x_max: None,
        }
    }
}

/// The plot area of a chart and its data-to-pixel mapping.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlotFrame {
    /// Pixel column of x = 0.
    pub left: i64,
    /// Pixel column of x = `x_max`.
    pub right: i64,
    /// Pixel row of y = [`Y_TOP`] (the top of the plot area).
    pub top: i64,
    /// Pixel row of y = 0.
    pub bottom: i64,
    /// Data value at the right end of the x axis.
    pub x_max: f64,
}

/// The y axis runs from 0 to this, a little above 1 so a curve at 1 is not
/// drawn over the top of the frame.
pub const Y_TOP: f64 = 1.05;

impl PlotFrame {
    /// The pixel of data point `(x, y)` (not clipped): [`Self::to_point`]
    /// rounded.
    pub fn to_pixel(&self, x: f64, y: f64) -> (i64, i64) {
        let (px, py) = self.to_point(x, y);
        (px.round() as i64, py.round() as i64)
    }

    /// Data point `(x, y)` in continuous pixel coordinates (not rounded,
    /// not clipped): x = 0 at column `left`, `x_max` at `right`; y = 0 at
    /// row `bottom`, [`Y_TOP`] at `top`.
    pub fn to_point(&self, x: f64, y: f64) -> (f64, f64) {
        let px = self.left as f64 + x / self.x_max * (self.right - self.left) as f64;
        let py = self.bottom as f64 - y / Y_TOP * (self.bottom - self.top) as f64;
        (px, py)
    }
}

/// Text size factor for an image: font pixels of 2 x 2 on pictures whose
/// smaller side is at least 480 pixels, 1 x 1 below.
fn text_scale(width: u32, height: u32) -> u32 {
    if width.min(height) >= 480 {
        2
    } else {
        1
    }
}

/// The plot area [`plot_cumulative_curves`] uses for `options`.
pub fn curve_plot_frame(options: &CurvePlotOptions, x_max: f64) -> PlotFrame {
    let s = i64::from(text_scale(options.width, options.height));
    let line = 7 * s;
    let pad = 6 * s;
    let y_labels = ticks(0.0, 1.0, 5);
    let y_label_width = y_labels
        .iter()
        .map(|&v| text_width(&format_tick(v, 0.2), s as u32))
        .max()
        .unwrap_or(0) as i64;
    let title_height = if options.title.is_empty() {
        0
    } else {
        line + pad
    };
    let tick = 3 * s;
    PlotFrame {
        left: pad + line + pad + y_label_width + tick + pad,
        // Room for half of the last x tick label.
        right: i64::from(options.width) - 2 * pad - 2 * 6 * s,
        top: pad + title_height + pad,
        bottom: i64::from(options.height) - (tick + pad + line + pad + line + pad),
        x_max,
    }
}

/// A chart of cumulative error curves: for each `(label, curve)`, the
/// fraction of points (y, 0 to 1) whose error is at most x (x from 0 to
/// `x_max`), as a polyline through `(thresholds[i], fraction[i])` in
/// [`PALETTE`] colour order, over a grid at the axis ticks, with a legend of
/// the labels in the lower right (where a useful curve is not). Points with
/// a non-finite coordinate are skipped; the others are clamped to the plot
/// area. [`cumulative_curves_svg`] draws the same chart as an SVG document.
///
/// Errors: no curve, a curve whose two arrays differ in length, a size
/// under [`MIN_CHART_SIZE`] or above [`MAX_IMAGE_SIDE`], an `x_max` that is
/// not a positive finite number.
pub fn plot_cumulative_curves(
    curves: &[(String, CumulativeCurve)],
    options: &CurvePlotOptions,
) -> Result<RgbImage, VizError> {
    let layout = CurveLayout::new(curves, options, "plot_cumulative_curves")?;
    let frame = layout.frame;
    let s = layout.scale;
    let si = i64::from(s);
    let mut image = RgbImage::filled(options.width, options.height, BACKGROUND);

    // Grid, ticks and their labels.
    for (px, label) in layout.x_ticks() {
        fill_rect(&mut image, px, frame.top, px + 1, frame.bottom, GRID);
        fill_rect(
            &mut image,
            px,
            frame.bottom,
            px + 1,
            frame.bottom + 3 * si,
            INK,
        );
        let w = i64::from(text_width(&label, s));
        draw_text(
            &mut image,
            px - w / 2,
            frame.bottom + 5 * si,
            &label,
            s,
            INK,
        );
    }
    for (py, label) in layout.y_ticks() {
        fill_rect(&mut image, frame.left, py, frame.right + 1, py + 1, GRID);
        fill_rect(&mut image, frame.left - 3 * si, py, frame.left, py + 1, INK);
        let w = i64::from(text_width(&label, s));
        draw_text(
            &mut image,
            frame.left - 5 * si - w,
            py - 3 * si,
            &label,
            s,
            INK,
        );
    }
    // Axes.
    fill_rect(
        &mut image,
        frame.left - si + 1,
        frame.top,
        frame.left + 1,
        frame.bottom + 1,
        INK,
    );
    fill_rect(
        &mut image,
        frame.left,
        frame.bottom,
        frame.right + 1,
        frame.bottom + si,
        INK,
    );
    // Axis labels and title.
    let pad = 6 * si;
    let xl = i64::from(text_width(&options.x_label, s));
    draw_text(
        &mut image,
        (frame.left + frame.right - xl) / 2,
        i64::from(options.height) - pad - 7 * si,
        &options.x_label,
        s,
        INK,
    );
    let yl = i64::from(text_width(&options.y_label, s));
    draw_text_up(
        &mut image,
        pad,
        (frame.top + frame.bottom + yl) / 2,
        &options.y_label,
        s,
        INK,
    );
    if !options.title.is_empty() {
        let tw = i64::from(text_width(&options.title, s));
        draw_text(
            &mut image,
            (i64::from(options.width) - tw) / 2,
            pad,
            &options.title,
            s,
            INK,
        );
    }

    // Curves, clipped to the plot area.
    let line_width = layout.line_width();
    for (k, (_, curve)) in curves.iter().enumerate() {
        let color = PALETTE[k % PALETTE.len()];
        let points: Vec<(i64, i64)> = curve_points(curve, frame.x_max)
            .map(|(x, y)| frame.to_pixel(x, y))
            .collect();
        for pair in points.windows(2) {
            draw_line(&mut image, pair[0], pair[1], line_width, color);
        }
        if let [only] = points[..] {
            draw_line(&mut image, only, only, line_width, color);
        }
    }

    // Legend: a line sample and the label per curve, boxed.
    let legend = layout.legend(curves);
    let (x0, y0) = (legend.x0, legend.y0);
    fill_rect(
        &mut image,
        x0,
        y0,
        x0 + legend.width,
        y0 + legend.height,
        INK,
    );
    fill_rect(
        &mut image,
        x0 + 1,
        y0 + 1,
        x0 + legend.width - 1,
        y0 + legend.height - 1,
        BACKGROUND,
    );
    for (k, (label, _)) in curves.iter().enumerate() {
        let color = PALETTE[k % PALETTE.len()];
        let row = legend.row(k);
        draw_line(
            &mut image,
            (row.sample_x0, row.sample_y),
            (row.sample_x1, row.sample_y),
            line_width,
            color,
        );
        draw_text(&mut image, row.text_x, row.text_top, label, s, INK);
    }
    Ok(image)
}

/// The checked inputs and layout a cumulative-curve chart is drawn with,
/// shared by the PNG ([`plot_cumulative_curves`]) and the SVG
/// ([`cumulative_curves_svg`]) so both put every part at the same pixel.
struct CurveLayout {
    frame: PlotFrame,
    /// Text size factor ([`text_scale`]).
    scale: u32,
}

impl CurveLayout {
    /// Check `curves` and `options` (see [`plot_cumulative_curves`] for the
    /// errors; `caller` names the function in their messages) and lay out
    /// the chart.
    fn new(
        curves: &[(String, CumulativeCurve)],
        options: &CurvePlotOptions,
        caller: &str,
    ) -> Result<CurveLayout, VizError> {
        check_chart_size(options.width, options.height)?;
        if curves.is_empty() {
            return Err(VizError::InvalidArgument(format!(
                "{caller}: no curve to draw"
            )));
        }
        for (label, curve) in curves {
            check_len(
                curve.fraction.len(),
                curve.thresholds.len(),
                &format!("curve '{label}': fractions"),
                "one fraction per threshold",
            )?;
        }
        let x_max = match options.x_max {
            Some(x) => x,
            None => curves
                .iter()
                .filter_map(|(_, c)| c.thresholds.last().copied())
                .filter(|x| x.is_finite())
                .fold(0.0, f64::max),
        };
        if !(x_max > 0.0 && x_max.is_finite()) {
            return Err(VizError::InvalidArgument(format!(
                "{caller}: the x axis must end at a positive finite error, not {x_max} \
                 (give x_max, or curves with a positive threshold)"
            )));
        }
        Ok(CurveLayout {
            frame: curve_plot_frame(options, x_max),
            scale: text_scale(options.width, options.height),
        })
    }

    /// Pixel column and label of each x tick.
    fn x_ticks(&self) -> Vec<(i64, String)> {
        let step = tick_step(self.frame.x_max, 6);
        ticks(0.0, self.frame.x_max, 6)
            .into_iter()
            .map(|x| (self.frame.to_pixel(x, 0.0).0, format_tick(x, step)))
            .collect()
    }

    /// Pixel row and label of each y tick (0 to 1 by 0.2).
    fn y_ticks(&self) -> Vec<(i64, String)> {
        ticks(0.0, 1.0, 5)
            .into_iter()
            .map(|y| (self.frame.to_pixel(0.0, y).1, format_tick(y, 0.2)))
            .collect()
    }

    /// Thickness of the curves in pixels.
    fn line_width(&self) -> i64 {
        i64::from(self.scale) + 1
    }

    /// The legend box of `curves`, in the lower right of the plot area.
    fn legend(&self, curves: &[(String, CumulativeCurve)]) -> Legend {
        let si = i64::from(self.scale);
        let pad = 6 * si;
        let sample = 16 * si;
        let row_height = 11 * si;
        let widest = curves
            .iter()
            .map(|(label, _)| text_width(label, self.scale))
            .max()
            .unwrap_or(0) as i64;
        let width = pad + sample + pad + widest + pad;
        let height = pad + row_height * curves.len() as i64 - 4 * si + pad;
        Legend {
            x0: self.frame.right - pad - width,
            y0: self.frame.bottom - pad - height,
            width,
            height,
            pad,
            sample,
            row_height,
            scale: si,
        }
    }
}

/// The legend box of a curve chart (pixels; its border is the outermost
/// pixel ring of the box).
struct Legend {
    x0: i64,
    y0: i64,
    width: i64,
    height: i64,
    pad: i64,
    sample: i64,
    row_height: i64,
    scale: i64,
}

/// Where the `k`-th legend entry goes.
struct LegendRow {
    /// The line sample runs from `sample_x0` to `sample_x1` on row `sample_y`.
    sample_x0: i64,
    sample_x1: i64,
    sample_y: i64,
    /// Top-left corner of the label (the top of its capitals).
    text_x: i64,
    text_top: i64,
}

impl Legend {
    fn row(&self, k: usize) -> LegendRow {
        let text_top = self.y0 + self.pad + self.row_height * k as i64;
        LegendRow {
            sample_x0: self.x0 + self.pad,
            sample_x1: self.x0 + self.pad + self.sample,
            sample_y: text_top + 3 * self.scale,
            text_x: self.x0 + self.pad + self.sample + self.pad,
            text_top,
        }
    }
}

/// The data points of `curve` a chart draws, in order: those with finite
/// coordinates, clamped to the plot area (x to `[0, x_max]`, y to `[0, 1]`).
fn curve_points(curve: &CumulativeCurve, x_max: f64) -> impl Iterator<Item = (f64, f64)> + '_ {
    curve
        .thresholds
        .iter()
        .zip(&curve.fraction)
        .filter(|(x, y)| x.is_finite() && y.is_finite())
        .map(move |(&x, &y)| (x.clamp(0.0, x_max), y.clamp(0.0, 1.0)))
}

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

/// The scale an error map uses for `color_max` and these errors: the value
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

/// A picture of per-vertex errors: `mesh` (n vertices) in each view, left
/// to right, shaded, coloured `viridis(error / color_max)` (dark purple 0,
/// yellow at `color_max` and above) and [`UNMATCHED_GREY`] where the error
/// is NaN (no ground truth); on the right a colour bar with ticks, captioned
/// "error x100" above and a grey swatch "no GT" below. `vertex_errors`: n
/// entries, e.g. from [`vertex_errors`].
///
/// Errors: a count that is not n, no view, a size under [`MIN_CHART_SIZE`]
/// or above [`MAX_IMAGE_SIDE`], bad render options.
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
    let colors = super::colors::error_colors(vertex_errors, color_max);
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

fn check_chart_size(width: u32, height: u32) -> Result<(), VizError> {
    let (min_w, min_h) = MIN_CHART_SIZE;
    if width < min_w || height < min_h || width > MAX_IMAGE_SIDE || height > MAX_IMAGE_SIDE {
        return Err(VizError::InvalidArgument(format!(
            "chart size {width} x {height}: the width must be {min_w} to {MAX_IMAGE_SIDE} pixels and \
             the height {min_h} to {MAX_IMAGE_SIDE}"
        )));
    }
    Ok(())
}

/// Width in pixels of `text` drawn at `scale` (characters advance 6 font
/// pixels; no trailing gap).
pub fn text_width(text: &str, scale: u32) -> u32 {
    let n = text.chars().count() as u32;
    (6 * n).saturating_sub(1) * scale
}

/// Draw `text` with its top-left corner at `(x, y)`, each font pixel a
/// `scale` x `scale` square (capitals are `7 * scale` pixels tall; g, p, q,
/// y reach `2 * scale` lower); parts outside the image are dropped.
pub fn draw_text(image: &mut RgbImage, x: i64, y: i64, text: &str, scale: u32, color: [u8; 3]) {
    let s = i64::from(scale.max(1));
    for (k, c) in text.chars().enumerate() {
        let gx = x + 6 * s * k as i64;
        let drop = i64::from(font::descent(c));
        for (row, bits) in font::glyph(c).iter().enumerate() {
            for col in 0..font::GLYPH_W {
                if bits >> (font::GLYPH_W - 1 - col) & 1 == 1 {
                    let px = gx + s * i64::from(col);
                    let py = y + s * (row as i64 + drop);
                    fill_rect(image, px, py, px + s, py + s, color);
                }
            }
        }
    }
}

/// Draw `text` turned a quarter turn counter-clockwise (reading bottom to
/// top), its baseline side at the left: the first character's lower-left
/// corner is at `(x, y)`.
fn draw_text_up(image: &mut RgbImage, x: i64, y: i64, text: &str, scale: u32, color: [u8; 3]) {
    let s = i64::from(scale.max(1));
    for (k, c) in text.chars().enumerate() {
        let along = 6 * s * k as i64;
        let drop = i64::from(font::descent(c));
        for (row, bits) in font::glyph(c).iter().enumerate() {
            for col in 0..font::GLYPH_W {
                if bits >> (font::GLYPH_W - 1 - col) & 1 == 1 {
                    // Glyph (col, row) -> image (row, -col): a rotation by +90 degrees.
                    let px = x + s * (row as i64 + drop);
                    let py = y - along - s * (i64::from(col) + 1);
                    fill_rect(image, px, py, px + s, py + s, color);
                }
            }
        }
    }
}

/// Fill the pixels `x0..x1` x `y0..y1`, clipped to the image.
fn fill_rect(image: &mut RgbImage, x0: i64, y0: i64, x1: i64, y1: i64, color: [u8; 3]) {
    let (w, h) = (i64::from(image.width()), i64::from(image.height()));
    for y in y0.max(0)..y1.min(h) {
        for x in x0.max(0)..x1.min(w) {
            image.put(x as u32, y as u32, color);
        }
    }
}

/// A straight line `width` pixels thick from `a` to `b` (both ends drawn).
fn draw_line(image: &mut RgbImage, a: (i64, i64), b: (i64, i64), width: i64, color: [u8; 3]) {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let steps = dx.abs().max(dy.abs()).max(1);
    let lo = (width - 1) / 2;
    for i in 0..=steps {
        let x = a.0 + (dx * i + steps / 2 * dx.signum()) / steps;
        let y = a.1 + (dy * i + steps / 2 * dy.signum()) / steps;
        fill_rect(image, x - lo, y - lo, x - lo + width, y - lo + width, color);
    }
}

/// A "nice" tick spacing (1, 2 or 5 times a power of ten) giving about
/// `target` intervals over `[0, range]`.
fn tick_step(range: f64, target: usize) -> f64 {
    let raw = range / target.max(1) as f64;
    if !(raw > 0.0 && raw.is_finite()) {
        return 1.0;
    }
    let magnitude = 10f64.powf(raw.log10().floor());
    let normalized = raw / magnitude;
    let factor = [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .find(|&f| f >= normalized - 1e-9)
        .unwrap_or(10.0);
    factor * magnitude
}

/// The multiples of [`tick_step`] in `[lo, hi]`.
fn ticks(lo: f64, hi: f64, target: usize) -> Vec<f64> {
    let step = tick_step(hi - lo, target);
    let first = (lo / step - 1e-9).ceil() as i64;
    let last = (hi / step + 1e-9).floor() as i64;
    (first..=last).map(|i| i as f64 * step).collect()
}

/// A tick value with as many decimals as the step needs.
fn format_tick(value: f64, step: f64) -> String {
    let decimals = if step >= 1.0 {
        0
    } else {
        (-step.log10().floor()) as usize
    };
    let text = format!("{value:.decimals$}");
    match text.strip_prefix('-') {
        Some(rest) if rest.bytes().all(|b| b == b'0' || b == b'.') => rest.to_string(),
        _ => text,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::metrics::{cumulative_curve, default_thresholds};

    fn count(image: &RgbImage, color: [u8; 3]) -> usize {
        image
            .as_raw()
            .chunks(3)
            .filter(|p| *p == color.as_slice())
            .count()
    }

    #[test]
    fn ticks_are_round_and_cover_the_range() {
        assert_eq!(ticks(0.0, 25.0, 6), vec![0.0, 5.0, 10.0, 15.0, 20.0, 25.0]);
        let y = ticks(0.0, 1.0, 5);
        assert_eq!(y.len(), 6);
        assert!((y[5] - 1.0).abs() < 1e-12);
        assert_eq!(format_tick(y[1], 0.2), "0.2");
        assert_eq!(format_tick(10.0, 2.0), "10");
        assert_eq!(format_tick(-0.0, 0.5), "0.0");
        assert_eq!(tick_step(0.3, 5), 0.1);
        assert_eq!(tick_step(0.2, 4), 0.05);
        assert_eq!(format_tick(0.05, 0.05), "0.05");
    }

    #[test]
    fn text_is_drawn_where_asked_and_as_wide_as_measured() {
        let mut image = RgbImage::filled(100, 30, BACKGROUND);
        draw_text(&mut image, 10, 5, "AbH", 2, INK);
        let inked: Vec<(u32, u32)> = (0..30)
            .flat_map(|y| (0..100).map(move |x| (x, y)))
            .filter(|&(x, y)| image.get(x, y) == Some(INK))
            .collect();
        assert!(!inked.is_empty());
        let (min_x, max_x) = (
            inked.iter().map(|p| p.0).min().unwrap(),
            inked.iter().map(|p| p.0).max().unwrap(),
        );
        let (min_y, max_y) = (
            inked.iter().map(|p| p.1).min().unwrap(),
            inked.iter().map(|p| p.1).max().unwrap(),
        );
        assert_eq!((min_x, min_y), (10, 5));
        assert_eq!(max_x + 1, 10 + text_width("AbH", 2));
        assert_eq!(max_y + 1, 5 + 14);
        // Turned text: as tall as the straight text is wide, ending above (x, y).
        let mut up = RgbImage::filled(30, 100, BACKGROUND);
        draw_text_up(&mut up, 5, 90, "AbH", 2, INK);
        let rows: Vec<u32> = (0..100)
            .filter(|&y| (0..30).any(|x| up.get(x, y) == Some(INK)))
            .collect();
        assert_eq!(rows.last().unwrap() - rows[0] + 1, text_width("AbH", 2));
        assert_eq!(*rows.last().unwrap(), 89);
    }

    #[test]
    fn a_perfect_curve_runs_along_one_from_zero_and_a_ramp_climbs() {
        let options = CurvePlotOptions::default();
        let thresholds = default_thresholds(25.0, 250);
        let perfect = cumulative_curve(&vec![0.0; 50], &thresholds);
        assert!(perfect.fraction.iter().all(|&f| f == 1.0));
        let image =
            plot_cumulative_curves(&[("perfect (mean 0.00)".into(), perfect)], &options).unwrap();
        assert_eq!((image.width(), image.height()), (800, 560));
        let frame = curve_plot_frame(&options, 25.0);
        let blue = PALETTE[0];
        // Along y = 1 from x = 0 to the end of the axis...
        for i in 0..=20 {
            let (px, py) = frame.to_pixel(25.0 * i as f64 / 20.0, 1.0);
            assert_eq!(image.get(px as u32, py as u32), Some(blue), "x step {i}");
        }
        // ... and nowhere in the body of the plot (the legend is low right).
        for i in 1..=9 {
            let (px, py) = frame.to_pixel(5.0, i as f64 / 10.0);
            assert_ne!(image.get(px as u32, py as u32), Some(blue));
        }
        // Labels, ticks and axes are drawn.
        assert!(count(&image, INK) > 2000);

        let errors: Vec<f64> = (0..1000).map(|i| i as f64 / 1000.0 * 20.0).collect();
        let ramp = cumulative_curve(&errors, &thresholds);
        let image = plot_cumulative_curves(
            &[("a".into(), perfect_clone()), ("b".into(), ramp)],
            &options,
        )
        .unwrap();
        let orange = PALETTE[1];
        // Half the points are at or below 10.
        let (px, py) = frame.to_pixel(10.0, 0.5);
        let near = (-3..=3).any(|d| image.get(px as u32, (py + d) as u32) == Some(orange));
        assert!(near, "the ramp passes through (10, 0.5)");
        assert!(count(&image, PALETTE[0]) > 0);
    }

    fn perfect_clone() -> CumulativeCurve {
        cumulative_curve(&[0.0], &default_thresholds(25.0, 10))
    }

    #[test]
    fn bad_curve_inputs_are_errors() {
        let options = CurvePlotOptions::default();
        assert!(plot_cumulative_curves(&[], &options).is_err());
        let ragged = CumulativeCurve {
            thresholds: vec![0.0, 1.0],
            fraction: vec![1.0],
        };
        assert!(matches!(
            plot_cumulative_curves(&[("r".into(), ragged)], &options),
            Err(VizError::WrongLength { .. })
        ));
        let curve = cumulative_curve(&[0.0], &[0.0, 1.0]);
        let tiny = CurvePlotOptions {
            width: 100,
            ..options.clone()
        };
        assert!(plot_cumulative_curves(&[("c".into(), curve.clone())], &tiny).is_err());
        let zero = CurvePlotOptions {
            x_max: Some(0.0),
            ..options
        };
        assert!(plot_cumulative_curves(&[("c".into(), curve)], &zero).is_err());
    }

    fn square() -> TriMesh {
        TriMesh::new(
            vec![
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [1.0, 1.0, 0.0],
                [0.0, 1.0, 0.0],
                [0.5, 0.5, 0.1],
            ],
            vec![[0, 1, 4], [1, 2, 4], [2, 3, 4], [3, 0, 4]],
        )
        .unwrap()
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
        let image = render_error_map(&mesh, &[0.0; 5], &options).unwrap();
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
        let errors = [f64::NAN, f64::NAN, f64::NAN, f64::NAN, f64::NAN];
        let image = render_error_map(&mesh, &errors, &options).unwrap();
        let layout = error_map_layout(&options);
        let mesh_pixels: Vec<[u8; 3]> = (0..layout.mesh_width)
            .flat_map(|x| (0..200).map(move |y| (x, y)))
            .filter_map(|(x, y)| image.get(x, y))
            .filter(|&p| p != BACKGROUND)
            .collect();
        assert!(mesh_pixels.len() > 1000);
        assert!(mesh_pixels.iter().all(|&p| p == UNMATCHED_GREY));
        let image = render_error_map(&mesh, &[50.0; 5], &options).unwrap();
        let yellow = (0..layout.mesh_width)
            .flat_map(|x| (0..200).map(move |y| (x, y)))
            .filter(|&(x, y)| image.get(x, y) == Some(viridis(1.0)))
            .count();
        assert!(yellow > 1000);
        assert!(render_error_map(&mesh, &[0.0; 4], &options).is_err());
        let no_view = ErrorMapOptions {
            views: vec![],
            ..options
        };
        assert!(render_error_map(&mesh, &[0.0; 5], &no_view).is_err());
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
