//! Cumulative error curves per method, as SVG and PNG, both drawn by the
//! library's `fm_viz::plot` with one layout: the SVG's text is left
//! to the viewer's fonts, the PNG's is the built-in pixel font.

use fm_eval::metrics::CumulativeCurve;
use fm_viz::plot;
use std::path::Path;

const SIZE: (u32, u32) = (800, 560);

/// Write `base.svg` and `base.png`: one curve per `(method, curve)`, the
/// same chart in both (the x axis to the largest threshold, at least 1).
pub fn write_curves(
    curves: &[(String, CumulativeCurve)],
    base: &Path,
    title: &str,
) -> Result<(), String> {
    let x_max = curves
        .iter()
        .filter_map(|(_, c)| c.thresholds.last().copied())
        .filter(|x| x.is_finite())
        .fold(1.0f64, f64::max);
    let options = plot::CurvePlotOptions {
        width: SIZE.0,
        height: SIZE.1,
        title: format!("Cumulative geodesic error: {title}"),
        x_label: "geodesic error (x100, unit area)".into(),
        x_max: Some(x_max),
        ..plot::CurvePlotOptions::default()
    };
    let series: Vec<plot::Series> = curves
        .iter()
        .map(|(method, c)| plot::Series::new(method, &c.thresholds, &c.fraction))
        .collect();
    let svg_path = base.with_extension("svg");
    let svg = plot::cumulative_curves_svg(&series, &options)
        .map_err(|e| format!("{}: {e}", svg_path.display()))?;
    plot::write_svg(&svg_path, &svg).map_err(|e| e.to_string())?;
    let png_path = base.with_extension("png");
    let image = plot::plot_cumulative_curves(&series, &options)
        .map_err(|e| format!("{}: {e}", png_path.display()))?;
    fm_viz::write_png(&png_path, &image).map_err(|e| e.to_string())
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
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
        assert!(svg.contains(">rhm</text>") && svg.contains(">zoomout</text>"));
        assert!(svg.contains(">Cumulative geodesic error: test</text>"));
        assert_eq!(svg.matches("<polyline ").count(), 2);
        let decoder = png::Decoder::new(std::io::BufReader::new(
            std::fs::File::open(base.with_extension("png")).unwrap(),
        ));
        let mut reader = decoder.read_info().unwrap();
        let mut buf = vec![0; reader.output_buffer_size().unwrap()];
        let info = reader.next_frame(&mut buf).unwrap();
        assert_eq!((info.width, info.height), SIZE);
        // The first palette colour (the first method's curve) is drawn.
        let c = plot::PALETTE[0];
        assert!(buf.chunks(3).any(|p| p == c));
    }
}
