//! The SVG cumulative-curve chart read back with a small tag parser: a
//! well-formed document of the requested size, one polyline per curve with
//! its points inside the plot area, cumulative curves climbing, labels
//! escaped, no non-finite numbers, and the same inputs refused as the PNG.

use fm_eval::metrics::{cumulative_curve, default_thresholds, CumulativeCurve};
use fm_viz::plot::{
    cumulative_curves_svg, curve_plot_frame, plot_cumulative_curves, write_svg, CurvePlotOptions,
    Series, PALETTE,
};
use fm_viz::VizError;

/// The chart's view of labelled evaluation curves.
fn series(curves: &[(String, CumulativeCurve)]) -> Vec<Series<'_>> {
    curves
        .iter()
        .map(|(label, c)| Series::new(label, &c.thresholds, &c.fraction))
        .collect()
}

/// One tag of the document: its name, attributes (values still escaped)
/// and kind.
#[derive(Debug)]
struct Tag {
    name: String,
    attributes: Vec<(String, String)>,
    closing: bool,
    self_closing: bool,
}

impl Tag {
    fn attribute(&self, name: &str) -> Option<&str> {
        self.attributes
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.as_str())
    }
}

/// The tags of `svg` in order, checking on the way that `<` only opens
/// tags, attribute values are quoted and contain no `<`, and every opened
/// element is closed in order (a stack); panics with the offending text.
fn parse_tags(svg: &str) -> Vec<Tag> {
    let mut tags = Vec::new();
    let mut stack: Vec<String> = Vec::new();
    let mut rest = svg;
    while let Some(open) = rest.find('<') {
        assert!(
            !rest[..open].contains('>'),
            "a bare '>' in text: {:?}",
            &rest[..open]
        );
        let after = &rest[open + 1..];
        let end = tag_end(after).unwrap_or_else(|| panic!("unterminated tag: {after:.60}"));
        let inner = &after[..end];
        rest = &after[end + 1..];
        let tag = parse_tag(inner);
        if tag.closing {
            let top = stack.pop();
            assert_eq!(
                top.as_deref(),
                Some(tag.name.as_str()),
                "misnested </{}>",
                tag.name
            );
        } else if !tag.self_closing {
            stack.push(tag.name.clone());
        }
        tags.push(tag);
        if stack.is_empty() {
            assert!(
                rest.trim().is_empty(),
                "text after the root element: {rest:.60}"
            );
        }
    }
    assert!(stack.is_empty(), "unclosed elements: {stack:?}");
    tags
}

/// The index of the `>` ending a tag whose text starts at `s` (outside
/// quoted attribute values).
fn tag_end(s: &str) -> Option<usize> {
    let mut quoted = false;
    for (i, c) in s.char_indices() {
        match c {
            '"' => quoted = !quoted,
            '<' => panic!("'<' inside a tag: {s:.60}"),
            '>' if !quoted => return Some(i),
            _ => {}
        }
    }
    None
}

fn parse_tag(inner: &str) -> Tag {
    let (closing, inner) = match inner.strip_prefix('/') {
        Some(r) => (true, r),
        None => (false, inner),
    };
    let (self_closing, inner) = match inner.strip_suffix('/') {
        Some(r) => (true, r),
        None => (false, inner),
    };
    let mut parts = inner.trim().splitn(2, char::is_whitespace);
    let name = parts.next().unwrap().to_string();
    assert!(
        !name.is_empty() && name.chars().all(|c| c.is_ascii_alphanumeric()),
        "bad tag name {name:?}"
    );
    let mut attributes = Vec::new();
    let mut rest = parts.next().unwrap_or("").trim();
    while !rest.is_empty() {
        let eq = rest
            .find("=\"")
            .unwrap_or_else(|| panic!("unquoted attribute: {rest}"));
        let key = rest[..eq].trim().to_string();
        let value_start = eq + 2;
        let len = rest[value_start..].find('"').unwrap();
        attributes.push((key, rest[value_start..value_start + len].to_string()));
        rest = rest[value_start + len + 1..].trim_start();
    }
    assert!(!(closing && self_closing));
    Tag {
        name,
        attributes,
        closing,
        self_closing,
    }
}

/// The `(x, y)` pairs of a `points` attribute.
fn points(list: &str) -> Vec<(f64, f64)> {
    list.split_whitespace()
        .map(|pair| {
            let (x, y) = pair.split_once(',').expect("x,y");
            (x.parse().unwrap(), y.parse().unwrap())
        })
        .collect()
}

fn polylines(tags: &[Tag]) -> Vec<Vec<(f64, f64)>> {
    tags.iter()
        .filter(|t| t.name == "polyline" && !t.closing)
        .map(|t| points(t.attribute("points").expect("a points attribute")))
        .collect()
}

fn options() -> CurvePlotOptions {
    CurvePlotOptions {
        x_max: Some(20.0),
        ..CurvePlotOptions::default()
    }
}

/// Three curves of errors spread differently over `[0, 20]`.
fn three_curves() -> Vec<(String, CumulativeCurve)> {
    let thresholds = default_thresholds(20.0, 100);
    let spread = |scale: f64| -> Vec<f64> { (0..500).map(|i| (i as f64 / 25.0) * scale).collect() };
    vec![
        ("rhm".into(), cumulative_curve(&spread(0.3), &thresholds)),
        (
            "zoomout".into(),
            cumulative_curve(&spread(0.7), &thresholds),
        ),
        ("nn".into(), cumulative_curve(&spread(1.5), &thresholds)),
    ]
}

#[test]
fn the_document_is_well_formed_and_as_large_as_asked() {
    for (width, height) in [(800, 560), (300, 200), (1000, 1000)] {
        let options = CurvePlotOptions {
            width,
            height,
            ..options()
        };
        let svg = cumulative_curves_svg(&series(&three_curves()), &options).unwrap();
        assert!(svg.starts_with("<svg"), "{:.40}", svg);
        assert!(svg.trim_end().ends_with("</svg>"));
        let tags = parse_tags(&svg);
        let root = &tags[0];
        assert_eq!(root.name, "svg");
        assert_eq!(root.attribute("width"), Some(width.to_string().as_str()));
        assert_eq!(root.attribute("height"), Some(height.to_string().as_str()));
        assert_eq!(
            root.attribute("viewBox"),
            Some(format!("0 0 {width} {height}").as_str())
        );
        assert_eq!(root.attribute("xmlns"), Some("http://www.w3.org/2000/svg"));
        let count = |name: &str| tags.iter().filter(|t| t.name == name && !t.closing).count();
        // Ticks and their numbers, grid lines, axis labels, title and legend.
        assert!(count("line") >= 20, "{} lines", count("line"));
        // x ticks 0, 5, ..., 20; y ticks 0, 0.2, ..., 1; title, axis labels; legend.
        assert_eq!(count("text"), 5 + 6 + 3 + 3);
        for label in [
            "rhm",
            "zoomout",
            "nn",
            "0.2",
            "1.0",
            "10",
            "20",
            &options.title,
            &options.x_label,
            &options.y_label,
        ] {
            assert!(
                svg.contains(&format!(">{label}</text>")),
                "no text {label:?}"
            );
        }
    }
}

#[test]
fn one_polyline_per_curve_in_the_palette_and_inside_the_plot_area() {
    let curves = three_curves();
    let options = options();
    let svg = cumulative_curves_svg(&series(&curves), &options).unwrap();
    let tags = parse_tags(&svg);
    let lines = polylines(&tags);
    assert_eq!(lines.len(), curves.len());
    let frame = curve_plot_frame(&options, 20.0);
    for ((label, curve), line) in curves.iter().zip(&lines) {
        assert_eq!(line.len(), curve.thresholds.len(), "curve {label}");
        for &(x, y) in line {
            // The plot area: pixel columns left..=right, rows top..=bottom.
            assert!(
                x >= frame.left as f64 && x <= (frame.right + 1) as f64,
                "{label}: x {x} outside {}..{}",
                frame.left,
                frame.right + 1
            );
            assert!(
                y >= frame.top as f64 && y <= (frame.bottom + 1) as f64,
                "{label}: y {y} outside {}..{}",
                frame.top,
                frame.bottom + 1
            );
        }
        // Cumulative: x goes right while y (down in SVG) never goes down.
        for pair in line.windows(2) {
            assert!(pair[1].0 > pair[0].0, "{label}: x not increasing");
            assert!(
                pair[1].1 <= pair[0].1,
                "{label}: the curve drops at {pair:?}"
            );
        }
    }
    // The first curve reaches 1 by x = 20 * 0.3 = 6 and ends at y = 1
    // (coordinates have two decimals).
    let (_, y_one) = frame.to_point(0.0, 1.0);
    assert!((lines[0].last().unwrap().1 - (y_one + 0.5)).abs() < 0.006);
    let strokes: Vec<&str> = tags
        .iter()
        .filter(|t| t.name == "polyline")
        .map(|t| t.attribute("stroke").unwrap())
        .collect();
    for (k, stroke) in strokes.iter().enumerate() {
        let [r, g, b] = PALETTE[k];
        assert_eq!(*stroke, format!("#{r:02x}{g:02x}{b:02x}"));
    }
    // The legend samples use the same colours.
    for stroke in &strokes {
        let samples = tags
            .iter()
            .filter(|t| t.name == "line" && t.attribute("stroke") == Some(stroke))
            .count();
        assert_eq!(samples, 1, "legend sample of {stroke}");
    }
}

#[test]
fn labels_are_escaped() {
    let thresholds = default_thresholds(10.0, 20);
    let curve = cumulative_curve(&[1.0, 2.0, 3.0], &thresholds);
    let options = CurvePlotOptions {
        title: "<title> & 'more'".into(),
        ..options()
    };
    let curves = vec![
        (r#"a<b&"c""#.to_string(), curve.clone()),
        ("x\u{7}y".to_string(), curve),
    ];
    let svg = cumulative_curves_svg(&series(&curves), &options).unwrap();
    parse_tags(&svg);
    assert!(svg.contains(">a&lt;b&amp;&quot;c&quot;</text>"));
    assert!(svg.contains(">&lt;title&gt; &amp; &apos;more&apos;</text>"));
    assert!(svg.contains(">x\u{FFFD}y</text>"));
    assert!(!svg.contains("a<b") && !svg.contains('\u{7}'));
}

#[test]
fn non_finite_values_never_reach_the_document() {
    let curves = vec![
        (
            "holes".to_string(),
            CumulativeCurve {
                thresholds: vec![0.0, 1.0, f64::NAN, 3.0, 4.0, f64::INFINITY, 6.0],
                fraction: vec![0.1, f64::NAN, 0.5, 0.6, f64::NEG_INFINITY, 0.9, 1.0],
            },
        ),
        (
            "single".to_string(),
            CumulativeCurve {
                thresholds: vec![f64::NAN, 2.0],
                fraction: vec![0.5, 0.7],
            },
        ),
        (
            "none".to_string(),
            CumulativeCurve {
                thresholds: vec![f64::NAN],
                fraction: vec![1.0],
            },
        ),
    ];
    // Without x_max the axis ends at the largest finite last threshold.
    let options = CurvePlotOptions {
        x_max: None,
        ..options()
    };
    let svg = cumulative_curves_svg(&series(&curves), &options).unwrap();
    let lower = svg.to_lowercase();
    assert!(!lower.contains("nan") && !lower.contains("inf"), "{svg}");
    let lines = polylines(&parse_tags(&svg));
    // Points with a non-finite coordinate are skipped, as in the PNG.
    assert_eq!(lines[0].len(), 3);
    // A single point is drawn as a dot: the polyline repeats it.
    assert_eq!(lines[1].len(), 2);
    assert_eq!(lines[1][0], lines[1][1]);
    assert!(lines[2].is_empty());
    // Values beyond the axes are clamped into the plot area.
    let frame = curve_plot_frame(&options, 6.0);
    let clamped = vec![(
        "wild".to_string(),
        CumulativeCurve {
            thresholds: vec![-5.0, 1.0, 100.0],
            fraction: vec![-1.0, 0.5, 7.0],
        },
    )];
    let fixed = CurvePlotOptions {
        x_max: Some(6.0),
        ..options
    };
    let svg = cumulative_curves_svg(&series(&clamped), &fixed).unwrap();
    let line = &polylines(&parse_tags(&svg))[0];
    let (x0, y0) = frame.to_point(0.0, 0.0);
    let (x1, y1) = frame.to_point(6.0, 1.0);
    let close =
        |a: (f64, f64), b: (f64, f64)| (a.0 - b.0).abs() < 0.006 && (a.1 - b.1).abs() < 0.006;
    assert!(close(line[0], (x0 + 0.5, y0 + 0.5)), "{:?}", line[0]);
    assert!(close(line[2], (x1 + 0.5, y1 + 0.5)), "{:?}", line[2]);
}

#[test]
fn bad_inputs_are_refused_as_by_the_png() {
    let options = options();
    let ragged = vec![(
        "r".to_string(),
        CumulativeCurve {
            thresholds: vec![0.0, 1.0],
            fraction: vec![1.0],
        },
    )];
    assert!(matches!(
        cumulative_curves_svg(&series(&ragged), &options),
        Err(VizError::WrongLength { .. })
    ));
    assert!(cumulative_curves_svg(&[], &options).is_err());
    let good = three_curves();
    for bad in [
        CurvePlotOptions {
            width: 100,
            ..options.clone()
        },
        CurvePlotOptions {
            x_max: Some(f64::NAN),
            ..options.clone()
        },
        CurvePlotOptions {
            x_max: Some(-1.0),
            ..options.clone()
        },
    ] {
        assert!(
            cumulative_curves_svg(&series(&good), &bad).is_err(),
            "{bad:?}"
        );
        assert!(
            plot_cumulative_curves(&series(&good), &bad).is_err(),
            "{bad:?}"
        );
    }
}

#[test]
fn the_file_is_written_whole_and_replaced() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("curves.svg");
    let svg = cumulative_curves_svg(&series(&three_curves()), &options()).unwrap();
    write_svg(&path, "old").unwrap();
    write_svg(&path, &svg).unwrap();
    assert_eq!(std::fs::read_to_string(&path).unwrap(), svg);
    // Only the file itself is left in the directory (no temporary file).
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    let missing = dir.path().join("no such dir").join("curves.svg");
    assert!(write_svg(&missing, &svg).is_err());
}
