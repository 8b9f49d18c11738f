//! Cumulative error curves per method, as SVG (title, axis labels and a
//! legend) and PNG.
//!
//! The PNG carries no text: plotters' bitmap backend needs a font library
//! (system fonts via font-kit, or an embedded font) to draw text, and this
//! project takes none. The PNG draws the same curves in the same colours,
//! with grid lines at every 5 units of error and every 10% of points; the
//! SVG beside it, and `summary.md`, name the colours.

use fm_eval::metrics::CumulativeCurve;
use plotters::prelude::*;
use std::path::Path;

const SIZE: (u32, u32) = (800, 560);

/// Distinct colours, in method order (the legend of the SVG).
const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];

/// Write `base.svg` and `base.png`: one curve per `(method, curve)`.
pub fn write_curves(
    curves: &[(String, CumulativeCurve)],
    base: &Path,
    title: &str,
) -> Result<(), String> {
    let x_max = curves
        .iter()
        .filter_map(|(_, c)| c.thresholds.last().copied())
        .fold(1.0f64, f64::max);
    let svg_path = base.with_extension("svg");
    {
        let root = SVGBackend::new(&svg_path, SIZE).into_drawing_area();
        draw(&root, curves, x_max, Some(title))
            .map_err(|e| format!("{}: {e}", svg_path.display()))?;
        root.present()
            .map_err(|e| format!("{}: {e}", svg_path.display()))?;
    }
    let png_path = base.with_extension("png");
    let mut pixels = vec![0u8; (SIZE.0 * SIZE.1 * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut pixels, SIZE).into_drawing_area();
        draw(&root, curves, x_max, None).map_err(|e| format!("{}: {e}", png_path.display()))?;
        root.present()
            .map_err(|e| format!("{}: {e}", png_path.display()))?;
    }
    write_png(&png_path, &pixels, SIZE)
}

/// Draw the chart; text (title, labels, legend) only when `title` is given.
fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    curves: &[(String, CumulativeCurve)],
    x_max: f64,
    title: Option<&str>,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(err)?;
    let mut builder = ChartBuilder::on(root);
    builder.margin(20);
    if let Some(title) = title {
        builder
            .caption(
                format!("Cumulative geodesic error: {title}"),
                ("sans-serif", 22),
            )
            .x_label_area_size(45)
            .y_label_area_size(55);
    }
    let mut chart = builder
        .build_cartesian_2d(0.0..x_max, 0.0..1.0)
        .map_err(err)?;
    if title.is_some() {
        chart
            .configure_mesh()
            .x_desc("geodesic error (x100, unit area)")
            .y_desc("fraction of ground-truth points")
            .draw()
            .map_err(err)?;
    } else {
        // Grid lines only: drawing tick labels would need a font.
        let grey = RGBColor(220, 220, 220);
        let mut x = 0.0;
        while x <= x_max + 1e-9 {
            chart
                .draw_series(LineSeries::new([(x, 0.0), (x, 1.0)], grey))
                .map_err(err)?;
            x += 5.0;
        }
        for i in 0..=10 {
            let y = i as f64 / 10.0;
            chart
                .draw_series(LineSeries::new([(0.0, y), (x_max, y)], grey))
                .map_err(err)?;
        }
    }
    for (i, (method, curve)) in curves.iter().enumerate() {
        let color = PALETTE[i % PALETTE.len()];
        let points: Vec<(f64, f64)> = curve
            .thresholds
            .iter()
            .copied()
            .zip(curve.fraction.iter().copied())
            .collect();
        let series = chart
            .draw_series(LineSeries::new(points, color.stroke_width(2)))
            .map_err(err)?;
        if title.is_some() {
            series.label(method.as_str()).legend(move |(x, y)| {
                PathElement::new([(x, y), (x + 20, y)], color.stroke_width(2))
            });
        }
    }
    if title.is_some() {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(err)?;
    }
    Ok(())
}

fn write_png(path: &Path, rgb: &[u8], (w, h): (u32, u32)) -> Result<(), String> {
    let file = std::fs::File::create(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut encoder = png::Encoder::new(std::io::BufWriter::new(file), w, h);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    let mut writer = encoder
        .write_header()
        .map_err(|e| format!("{}: {e}", path.display()))?;
    writer
        .write_image_data(rgb)
        .map_err(|e| format!("{}: {e}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_an_svg_with_a_legend_and_a_decodable_png() {
        let dir = tempfile::tempdir().unwrap();
        let curve = |shift: f64| CumulativeCurve {
            thresholds: (0..=20).map(|i| i as f64).collect(),
            fraction: (0..=20)
                .map(|i| ((i as f64 - shift) / 10.0).clamp(0.0, 1.0))
                .collect(),
        };
        let curves = vec![
            ("rhm".to_string(), curve(0.0)),
            ("zoomout".to_string(), curve(5.0)),
        ];
        let base = dir.path().join("curves");
        write_curves(&curves, &base, "test").unwrap();
        let svg = std::fs::read_to_string(base.with_extension("svg")).unwrap();
        assert!(svg.contains("rhm") && svg.contains("zoomout") && svg.contains("<svg"));
        let decoder = png::Decoder::new(std::io::BufReader::new(
            std::fs::File::open(base.with_extension("png")).unwrap(),
        ));
        let mut reader = decoder.read_info().unwrap();
        let mut buf = vec![0; reader.output_buffer_size().unwrap()];
        let info = reader.next_frame(&mut buf).unwrap();
        assert_eq!((info.width, info.height), SIZE);
        // The first palette colour (the first method's curve) is drawn.
        let c = PALETTE[0];
        assert!(buf.chunks(3).any(|p| p == [c.0, c.1, c.2]));
    }
}
