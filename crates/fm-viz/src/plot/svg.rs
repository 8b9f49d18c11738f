//! The cumulative-curve chart of [`plot_cumulative_curves`] as a
//! hand-written SVG document: the same layout, colours and labels, with
//! vector lines and text left to the viewer's fonts.
//!
//! Coordinates: SVG user units are the PNG's pixels (x from the left edge,
//! y down from the top edge), and pixel `(i, j)` is the unit square
//! `[i, i + 1] x [j, j + 1]`. A line the PNG draws along pixel column `i`
//! runs through `x = i + 0.5` here, so 1-unit lines cover whole pixels and
//! stay crisp at 100 % zoom.

use super::curves::{curve_points, CurveLayout};
use super::{CurvePlotOptions, Series, BACKGROUND, GRID, INK, PALETTE};
use crate::VizError;
use std::fmt::Write as _;
use std::path::Path;

/// Fonts of the SVG text, best first. Monospace, because common monospace
/// fonts advance 0.6 em per character: at a font size of 10 units per text
/// scale step that is the 6 pixels per character of the PNG's pixel font,
/// so labels measured with [`super::text_width`] (the legend box) fit.
const FONT_FAMILY: &str = "DejaVu Sans Mono, Menlo, Consolas, Liberation Mono, monospace";

/// The cumulative-curve chart of [`plot_cumulative_curves`] for the same
/// `curves` and `options`, as a standalone SVG document (no XML
/// declaration: the text starts with `<svg` and ends with `</svg>\n`).
///
/// What it draws, in order: a white background of `options.width` x
/// `options.height` units; vertical and horizontal grid lines at the axis
/// ticks; the x and y axes with tick marks and their numbers; the x label
/// under the axis, the y label turned to read bottom to top, the title
/// above the plot (none if empty); one `<polyline>` per curve, in curve
/// order and [`PALETTE`] colours, through the curve's points whose
/// coordinates are finite (the others are skipped, as in the PNG), clamped
/// to x in `[0, x_max]` and y in `[0, 1]`; and a boxed legend in the lower
/// right of the plot area, a line sample and the label per curve. Every
/// part is where the PNG puts it (see [`curve_plot_frame`] for the plot
/// area); lines run through pixel centres (see the module doc). A curve
/// with a single drawable point is drawn as a dot: its polyline repeats
/// the point (an SVG polyline of one point shows nothing); one with none
/// gets an empty polyline, so polyline `k` is always curve `k`.
///
/// Text (title, axis labels, curve labels) is escaped for XML (`&`, `<`,
/// `>`, `"`, `'`), and characters XML cannot hold (control characters
/// other than tab and line breaks) become U+FFFD, so any label gives a
/// well-formed document. No number in the document is NaN or infinite.
///
/// Errors: those of [`plot_cumulative_curves`] (no curve, a curve whose two
/// arrays differ in length, a size outside [`MIN_CHART_SIZE`] to
/// [`MAX_IMAGE_SIDE`], an `x_max` that is not a positive finite number).
///
/// [`plot_cumulative_curves`]: super::plot_cumulative_curves
/// [`curve_plot_frame`]: super::curve_plot_frame
/// [`MIN_CHART_SIZE`]: super::MIN_CHART_SIZE
/// [`MAX_IMAGE_SIDE`]: crate::raster::MAX_IMAGE_SIDE
pub fn cumulative_curves_svg(
    curves: &[Series<'_>],
    options: &CurvePlotOptions,
) -> Result<String, VizError> {
    let layout = CurveLayout::new(curves, options, "cumulative_curves_svg")?;
    let frame = layout.frame;
    let si = i64::from(layout.scale);
    let s = layout.scale as f64;
    let (width, height) = (options.width, options.height);
    // The pixel font's capitals are 7 pixels per scale step tall: with the
    // text's top at row `top`, its baseline is at `top + 7 s`.
    let cap = 7.0 * s;
    let pad = 6.0 * s;
    let (left, right) = (frame.left as f64, frame.right as f64);
    let (top, bottom) = (frame.top as f64, frame.bottom as f64);

    let mut svg = String::new();
    // Writing into a String cannot fail, hence the ignored results.
    let _ = writeln!(
        svg,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" viewBox="0 0 {width} {height}">"#
    );
    let _ = writeln!(
        svg,
        r#"<rect x="0" y="0" width="{width}" height="{height}" fill="{}"/>"#,
        hex(BACKGROUND)
    );

    // Grid and tick marks, 1 unit wide like the PNG's 1-pixel lines.
    let _ = writeln!(
        svg,
        r#"<g stroke="{}" stroke-width="1" fill="none">"#,
        hex(GRID)
    );
    let x_ticks = layout.x_ticks();
    let y_ticks = layout.y_ticks();
    for (px, _) in &x_ticks {
        let x = *px as f64 + 0.5;
        line(&mut svg, x, top, x, bottom, None);
    }
    for (py, _) in &y_ticks {
        let y = *py as f64 + 0.5;
        line(&mut svg, left, y, right + 1.0, y, None);
    }
    svg.push_str("</g>\n");
    let _ = writeln!(
        svg,
        r#"<g stroke="{}" stroke-width="1" fill="none">"#,
        hex(INK)
    );
    for (px, _) in &x_ticks {
        let x = *px as f64 + 0.5;
        line(&mut svg, x, bottom, x, bottom + 3.0 * s, None);
    }
    for (py, _) in &y_ticks {
        let y = *py as f64 + 0.5;
        line(&mut svg, left - 3.0 * s, y, left, y, None);
    }
    // Axes, `s` units thick: the y axis ends at the right edge of column
    // `left`, the x axis starts at the top edge of row `bottom`.
    line(
        &mut svg,
        left + 1.0 - s / 2.0,
        top,
        left + 1.0 - s / 2.0,
        bottom + 1.0,
        Some(s),
    );
    line(
        &mut svg,
        left,
        bottom + s / 2.0,
        right + 1.0,
        bottom + s / 2.0,
        Some(s),
    );
    svg.push_str("</g>\n");

    // Text: tick numbers, axis labels, title.
    let _ = writeln!(
        svg,
        r#"<g font-family="{FONT_FAMILY}" font-size="{}" fill="{}">"#,
        num(10.0 * s),
        hex(INK)
    );
    for (px, label) in &x_ticks {
        let y = bottom + 5.0 * s + cap;
        text(&mut svg, *px as f64 + 0.5, y, "middle", label, None);
    }
    for (py, label) in &y_ticks {
        let y = *py as f64 - 3.0 * s + cap;
        text(&mut svg, left - 5.0 * s, y, "end", label, None);
    }
    let mid_x = (left + right + 1.0) / 2.0;
    if !options.x_label.is_empty() {
        let y = f64::from(height) - pad;
        text(&mut svg, mid_x, y, "middle", &options.x_label, None);
    }
    if !options.y_label.is_empty() {
        // Turned a quarter turn counter-clockwise about its anchor: the
        // letters' tops face left, the baseline is `cap` right of the margin.
        let rotate = format!(
            "translate({} {}) rotate(-90)",
            num(pad + cap),
            num((top + bottom + 1.0) / 2.0)
        );
        text(
            &mut svg,
            0.0,
            0.0,
            "middle",
            &options.y_label,
            Some(&rotate),
        );
    }
    if !options.title.is_empty() {
        let x = f64::from(width) / 2.0;
        text(&mut svg, x, pad + cap, "middle", &options.title, None);
    }
    svg.push_str("</g>\n");

    // Curves.
    let line_width = layout.line_width() as f64;
    for (k, curve) in curves.iter().enumerate() {
        let mut points: Vec<(f64, f64)> = curve_points(curve, frame.x_max)
            .map(|(x, y)| {
                let (px, py) = frame.to_point(x, y);
                (px + 0.5, py + 0.5)
            })
            .collect();
        if let [only] = points[..] {
            points.push(only);
        }
        let mut list = String::new();
        for (i, (x, y)) in points.iter().enumerate() {
            if i > 0 {
                list.push(' ');
            }
            let _ = write!(list, "{},{}", num(*x), num(*y));
        }
        let _ = writeln!(
            svg,
            r#"<polyline points="{list}" fill="none" stroke="{}" stroke-width="{}" stroke-linejoin="round" stroke-linecap="round"/>"#,
            hex(PALETTE[k % PALETTE.len()]),
            num(line_width)
        );
    }

    // Legend: the box (a 1-unit border on its outermost pixel ring), then a
    // line sample and the label per curve.
    let legend = layout.legend(curves);
    let _ = writeln!(
        svg,
        r#"<rect x="{}" y="{}" width="{}" height="{}" fill="{}" stroke="{}" stroke-width="1"/>"#,
        num(legend.x0 as f64 + 0.5),
        num(legend.y0 as f64 + 0.5),
        num((legend.width - 1) as f64),
        num((legend.height - 1) as f64),
        hex(BACKGROUND),
        hex(INK)
    );
    let _ = writeln!(
        svg,
        r#"<g font-family="{FONT_FAMILY}" font-size="{}" fill="{}">"#,
        num(10.0 * s),
        hex(INK)
    );
    for (k, curve) in curves.iter().enumerate() {
        let row = legend.row(k);
        let y = row.sample_y as f64 + 0.5;
        let color = hex(PALETTE[k % PALETTE.len()]);
        let _ = writeln!(
            svg,
            r#"<line x1="{}" y1="{}" x2="{}" y2="{}" stroke="{color}" stroke-width="{}"/>"#,
            num(row.sample_x0 as f64 + 0.5),
            num(y),
            num(row.sample_x1 as f64 + 0.5),
            num(y),
            num(line_width)
        );
        let baseline = (row.text_top + 7 * si) as f64;
        text(
            &mut svg,
            row.text_x as f64,
            baseline,
            "start",
            curve.label,
            None,
        );
    }
    svg.push_str("</g>\n</svg>\n");
    Ok(svg)
}

/// Write an SVG `document` (e.g. from [`cumulative_curves_svg`]) to `path`,
/// atomically (a temporary file renamed over `path`: a reader never sees a
/// half-written file, and a failure leaves an existing file as it was).
pub fn write_svg(path: &Path, document: &str) -> Result<(), VizError> {
    fm_mesh::io::write_atomic(path, |out| out.write_all(document.as_bytes()))?;
    Ok(())
}

/// A `<line>` from `(x1, y1)` to `(x2, y2)`; `width` overrides the stroke
/// width of the enclosing group.
fn line(svg: &mut String, x1: f64, y1: f64, x2: f64, y2: f64, width: Option<f64>) {
    let _ = write!(
        svg,
        r#"<line x1="{}" y1="{}" x2="{}" y2="{}""#,
        num(x1),
        num(y1),
        num(x2),
        num(y2)
    );
    if let Some(w) = width {
        let _ = write!(svg, r#" stroke-width="{}""#, num(w));
    }
    svg.push_str("/>\n");
}

/// A `<text>` with its baseline at `y`, anchored at `x` (`anchor`: start,
/// middle or end), optionally transformed.
fn text(svg: &mut String, x: f64, y: f64, anchor: &str, content: &str, transform: Option<&str>) {
    let _ = write!(
        svg,
        r#"<text x="{}" y="{}" text-anchor="{anchor}""#,
        num(x),
        num(y)
    );
    if let Some(t) = transform {
        let _ = write!(svg, r#" transform="{t}""#);
    }
    let _ = writeln!(svg, ">{}</text>", escape_xml(content));
}

/// `#rrggbb` of a colour.
fn hex([r, g, b]: [u8; 3]) -> String {
    format!("#{r:02x}{g:02x}{b:02x}")
}

/// A coordinate with at most two decimals and no trailing zeros. Every
/// caller passes a finite value (the layout is integer pixels and the curve
/// points are finite and clamped); a non-finite one is written as 0 rather
/// than as text an SVG reader rejects.
fn num(value: f64) -> String {
    if !value.is_finite() {
        return "0".into();
    }
    let text = format!("{value:.2}");
    let text = text.trim_end_matches('0').trim_end_matches('.');
    match text {
        "-0" | "" => "0".into(),
        _ => text.into(),
    }
}

/// `text` as XML character data or attribute value: the five special
/// characters as entities, characters XML 1.0 forbids as U+FFFD.
fn escape_xml(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            '\t' | '\n' | '\r' => out.push(c),
            c if (c as u32) < 0x20 || c == '\u{FFFE}' || c == '\u{FFFF}' => out.push('\u{FFFD}'),
            c => out.push(c),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_short_and_finite() {
        assert_eq!(num(12.0), "12");
        assert_eq!(num(12.5), "12.5");
        assert_eq!(num(0.126), "0.13");
        assert_eq!(num(-0.001), "0");
        assert_eq!(num(-3.25), "-3.25");
        assert_eq!(num(0.0), "0");
    }

    #[test]
    fn special_and_forbidden_characters_are_escaped() {
        assert_eq!(
            escape_xml(r#"a<b&"c"'d'>"#),
            "a&lt;b&amp;&quot;c&quot;&apos;d&apos;&gt;"
        );
        assert_eq!(escape_xml("x\u{1}y\tz"), "x\u{FFFD}y\tz");
        assert_eq!(escape_xml("plain é"), "plain é");
        assert_eq!(hex([31, 119, 180]), "#1f77b4");
    }
}
