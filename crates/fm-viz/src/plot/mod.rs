//! Charts drawn in software into an [`RgbImage`]: cumulative error curves
//! (axes, ticks, tick labels, axis labels, legend) and the per-vertex error
//! map (a mesh rendered in heat-map colours beside a colour bar). The curve
//! chart is also written as an SVG document with the same layout
//! ([`cumulative_curves_svg`]), whose text the viewer's fonts draw.
//!
//! Text comes from a built-in 5 x 7 pixel font, so the pictures need no
//! font library and are identical on every machine. Coordinates are pixels,
//! x from the left edge, y from the top edge.
//!
//! - `curves`: the cumulative-curve chart as a picture and its layout
//!   (shared with `svg`);
//! - `error_map`: the per-vertex error picture and its colour bar;
//! - `draw`: text, rectangles, lines and axis ticks on an [`RgbImage`];
//! - `font`: the pixel font; `svg`: the SVG document.
//!
//! [`RgbImage`]: crate::RgbImage

mod curves;
mod draw;
mod error_map;
mod font;
mod svg;

pub use crate::colors::resolve_color_max;
pub use curves::{
    curve_plot_frame, plot_cumulative_curves, CurvePlotOptions, PlotFrame, Series, Y_TOP,
};
pub use draw::{draw_text, text_width};
pub use error_map::{
    error_map_layout, render_error_map, vertex_errors, ErrorMapLayout, ErrorMapOptions,
};
pub use svg::{cumulative_curves_svg, write_svg};

use crate::raster::MAX_IMAGE_SIDE;
use crate::VizError;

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

/// Text size factor for an image: font pixels of 2 x 2 on pictures whose
/// smaller side is at least 480 pixels, 1 x 1 below.
fn text_scale(width: u32, height: u32) -> u32 {
    if width.min(height) >= 480 {
        2
    } else {
        1
    }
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
