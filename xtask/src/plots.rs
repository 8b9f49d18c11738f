//! Cumulative error curves per method, as SVG (plotters: title, axis labels
//! and a legend, text left to the viewer's fonts) and PNG (the library's
//! `fm_eval::viz::plot`, with its built-in pixel font: the same curves,
//! colours, labels and legend).

use fm_eval::metrics::CumulativeCurve;
use fm_eval::viz::plot;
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
        draw(&root, curves, x_max, title).map_err(|e| format!("{}: {e}", svg_path.display()))?;
        root.present()
            .map_err(|e| format!("{}: {e}", svg_path.display()))?;
    }
    let png_path = base.with_extension("png");
    let options = plot::CurvePlotOptions {
        width: SIZE.0,
        height: SIZE.1,
        title: format!("Cumulative geodesic error: {title}"),
        x_label: "geodesic error (x100, unit area)".into(),
        x_max: Some(x_max),
        ..plot::CurvePlotOptions::default()
    };
    let image = plot::plot_cumulative_curves(curves, &options)
        .map_err(|e| format!("{}: {e}", png_path.display()))?;
    fm_eval::viz::write_png(&png_path, &image).map_err(|e| e.to_string())
}

/// Draw the chart with its title, axis labels and legend.
fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    curves: &[(String, CumulativeCurve)],
    x_max: f64,
    title: &str,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(err)?;
    let mut chart = ChartBuilder::on(root)
        .margin(20)
        .caption(
            format!("Cumulative geodesic error: {title}"),
            ("sans-serif", 22),
        )
        .x_label_area_size(45)
        .y_label_area_size(55)
        .build_cartesian_2d(0.0..x_max, 0.0..1.0)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("geodesic error (x100, unit area)")
        .y_desc("fraction of ground-truth points")
        .draw()
        .map_err(err)?;
    for (i, (method, curve)) in curves.iter().enumerate() {
        let color = PALETTE[i % PALETTE.len()];
        let points: Vec<(f64, f64)> = curve
            .thresholds
            .iter()
            .copied()
            .zip(curve.fraction.iter().copied())
            .collect();
        chart
            .draw_series(LineSeries::new(points, color.stroke_width(2)))
            .map_err(err)?
            .label(method.as_str())
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], color.stroke_width(2)));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::LowerRight)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(err)?;
    Ok(())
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
