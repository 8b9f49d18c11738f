//! The cumulative-curve chart as a picture ([`plot_cumulative_curves`]) and
//! the layout it shares with the SVG document of `svg`.

use super::draw::{
    draw_line, draw_text, draw_text_up, fill_rect, format_tick, text_width, tick_step, ticks,
};
use super::{check_chart_size, text_scale, BACKGROUND, GRID, INK, PALETTE};
use crate::image::RgbImage;
use crate::{check_len, VizError};

/// One labelled curve of a cumulative error chart, borrowed from whoever
/// computed it (e.g. an `fm_eval::metrics::CumulativeCurve`):
/// `fraction[i]` of the points have an error at most `thresholds[i]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Series<'a> {
    /// The legend entry.
    pub label: &'a str,
    /// Ascending thresholds (x, in error units).
    pub thresholds: &'a [f64],
    /// One fraction (y, 0 to 1) per threshold.
    pub fraction: &'a [f64],
}

impl<'a> Series<'a> {
    /// The curve `label` through `(thresholds[i], fraction[i])`.
    pub fn new(label: &'a str, thresholds: &'a [f64], fraction: &'a [f64]) -> Series<'a> {
        Series {
            label,
            thresholds,
            fraction,
        }
    }
}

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
///
/// [`MIN_CHART_SIZE`]: super::MIN_CHART_SIZE
/// [`MAX_IMAGE_SIDE`]: crate::raster::MAX_IMAGE_SIDE
/// [`cumulative_curves_svg`]: super::cumulative_curves_svg
pub fn plot_cumulative_curves(
    curves: &[Series<'_>],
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
    for (k, curve) in curves.iter().enumerate() {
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
    for (k, curve) in curves.iter().enumerate() {
        let color = PALETTE[k % PALETTE.len()];
        let row = legend.row(k);
        draw_line(
            &mut image,
            (row.sample_x0, row.sample_y),
            (row.sample_x1, row.sample_y),
            line_width,
            color,
        );
        draw_text(&mut image, row.text_x, row.text_top, curve.label, s, INK);
    }
    Ok(image)
}

/// The checked inputs and layout a cumulative-curve chart is drawn with,
/// shared by the PNG ([`plot_cumulative_curves`]) and the SVG
/// ([`cumulative_curves_svg`]) so both put every part at the same pixel.
pub(super) struct CurveLayout {
    pub(super) frame: PlotFrame,
    /// Text size factor ([`text_scale`]).
    pub(super) scale: u32,
}

impl CurveLayout {
    /// Check `curves` and `options` (see [`plot_cumulative_curves`] for the
    /// errors; `caller` names the function in their messages) and lay out
    /// the chart.
    pub(super) fn new(
        curves: &[Series<'_>],
        options: &CurvePlotOptions,
        caller: &str,
    ) -> Result<CurveLayout, VizError> {
        check_chart_size(options.width, options.height)?;
        if curves.is_empty() {
            return Err(VizError::InvalidArgument(format!(
                "{caller}: no curve to draw"
            )));
        }
        for curve in curves {
            check_len(
                curve.fraction.len(),
                curve.thresholds.len(),
                &format!("curve '{}': fractions", curve.label),
                "one fraction per threshold",
            )?;
        }
        let x_max = match options.x_max {
            Some(x) => x,
            None => curves
                .iter()
                .filter_map(|c| c.thresholds.last().copied())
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
    pub(super) fn x_ticks(&self) -> Vec<(i64, String)> {
        let step = tick_step(self.frame.x_max, 6);
        ticks(0.0, self.frame.x_max, 6)
            .into_iter()
            .map(|x| (self.frame.to_pixel(x, 0.0).0, format_tick(x, step)))
            .collect()
    }

    /// Pixel row and label of each y tick (0 to 1 by 0.2).
    pub(super) fn y_ticks(&self) -> Vec<(i64, String)> {
        ticks(0.0, 1.0, 5)
            .into_iter()
            .map(|y| (self.frame.to_pixel(0.0, y).1, format_tick(y, 0.2)))
            .collect()
    }

    /// Thickness of the curves in pixels.
    pub(super) fn line_width(&self) -> i64 {
        i64::from(self.scale) + 1
    }

    /// The legend box of `curves`, in the lower right of the plot area.
    pub(super) fn legend(&self, curves: &[Series<'_>]) -> Legend {
        let si = i64::from(self.scale);
        let pad = 6 * si;
        let sample = 16 * si;
        let row_height = 11 * si;
        let widest = curves
            .iter()
            .map(|c| text_width(c.label, self.scale))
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
pub(super) struct Legend {
    pub(super) x0: i64,
    pub(super) y0: i64,
    pub(super) width: i64,
    pub(super) height: i64,
    pub(super) pad: i64,
    pub(super) sample: i64,
    pub(super) row_height: i64,
    pub(super) scale: i64,
}

/// Where the `k`-th legend entry goes.
pub(super) struct LegendRow {
    /// The line sample runs from `sample_x0` to `sample_x1` on row `sample_y`.
    pub(super) sample_x0: i64,
    pub(super) sample_x1: i64,
    pub(super) sample_y: i64,
    /// Top-left corner of the label (the top of its capitals).
    pub(super) text_x: i64,
    pub(super) text_top: i64,
}

impl Legend {
    pub(super) fn row(&self, k: usize) -> LegendRow {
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
pub(super) fn curve_points<'a>(
    curve: &Series<'a>,
    x_max: f64,
) -> impl Iterator<Item = (f64, f64)> + 'a {
    curve
        .thresholds
        .iter()
        .zip(curve.fraction)
        .filter(|(x, y)| x.is_finite() && y.is_finite())
        .map(move |(&x, &y)| (x.clamp(0.0, x_max), y.clamp(0.0, 1.0)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use fm_eval::metrics::{cumulative_curve, default_thresholds, CumulativeCurve};

    /// The chart's view of an evaluation curve.
    fn series<'a>(label: &'a str, curve: &'a CumulativeCurve) -> Series<'a> {
        Series::new(label, &curve.thresholds, &curve.fraction)
    }

    fn count(image: &RgbImage, color: [u8; 3]) -> usize {
        image
            .as_raw()
            .chunks(3)
            .filter(|p| *p == color.as_slice())
            .count()
    }

    #[test]
    fn a_perfect_curve_runs_along_one_from_zero_and_a_ramp_climbs() {
        let options = CurvePlotOptions::default();
        let thresholds = default_thresholds(25.0, 250);
        let perfect = cumulative_curve(&vec![0.0; 50], &thresholds);
        assert!(perfect.fraction.iter().all(|&f| f == 1.0));
        let image =
            plot_cumulative_curves(&[series("perfect (mean 0.00)", &perfect)], &options).unwrap();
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
            &[series("a", &perfect_clone()), series("b", &ramp)],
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
            plot_cumulative_curves(&[series("r", &ragged)], &options),
            Err(VizError::WrongLength { .. })
        ));
        let curve = cumulative_curve(&[0.0], &[0.0, 1.0]);
        let tiny = CurvePlotOptions {
            width: 100,
            ..options.clone()
        };
        assert!(plot_cumulative_curves(&[series("c", &curve)], &tiny).is_err());
        let zero = CurvePlotOptions {
            x_max: Some(0.0),
            ..options
        };
        assert!(plot_cumulative_curves(&[series("c", &curve)], &zero).is_err());
    }
}
