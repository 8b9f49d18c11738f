//! The scaling curve of docs/performance.md ("Large meshes"): user CPU
//! seconds and peak memory of `fm match` against the vertex count, both
//! axes logarithmic, as an SVG (fm-viz's palette and atomic writer).
//!
//! Input: a whitespace-separated table, one line per run, `vertices
//! cpu_seconds peak_mb` (`#` starts a comment).
//!
//! ```text
//! cargo run --release -p fm-viz --example scaling_plot -- docs/img/scaling.txt docs/img/scaling.svg
//! ```

use fm_viz::plot::{write_svg, INK, PALETTE};
use std::fmt::Write as _;
use std::path::Path;

const WIDTH: f64 = 720.0;
const HEIGHT: f64 = 440.0;
const LEFT: f64 = 70.0;
const RIGHT: f64 = 640.0;
const TOP: f64 = 50.0;
const BOTTOM: f64 = 380.0;

fn hex(c: [u8; 3]) -> String {
    format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2])
}

/// Decades `[lo, hi]` (powers of ten) around the positive `values`.
fn decades(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values.fold((f64::INFINITY, 0.0f64), |(a, b), v| (a.min(v), b.max(v)));
    (
        lo.log10().floor(),
        hi.log10().ceil().max(lo.log10().floor() + 1.0),
    )
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [input, output] = args.as_slice() else {
        return Err("usage: scaling_plot TABLE.txt OUT.svg".into());
    };
    let mut rows: Vec<[f64; 3]> = Vec::new();
    for (i, line) in std::fs::read_to_string(input)?.lines().enumerate() {
        let line = line.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let v: Vec<f64> = line
            .split_whitespace()
            .map(str::parse)
            .collect::<Result<_, _>>()
            .map_err(|e| format!("{input}:{}: {e}", i + 1))?;
        match v.as_slice() {
            &[n, cpu, mb] if n > 0.0 && cpu > 0.0 && mb > 0.0 => rows.push([n, cpu, mb]),
            _ => {
                return Err(format!(
                    "{input}:{}: expected three positive numbers: vertices cpu_seconds peak_mb",
                    i + 1
                )
                .into())
            }
        }
    }
    if rows.is_empty() {
        return Err(format!("{input}: no rows").into());
    }
    let (x0, x1) = decades(rows.iter().map(|r| r[0]));
    // One y axis for seconds and megabytes: both are drawn on the decades
    // spanning all values, labelled "s or MB".
    let (y0, y1) = decades(rows.iter().flat_map(|r| [r[1], r[2]]));
    let px = |n: f64| LEFT + (n.log10() - x0) / (x1 - x0) * (RIGHT - LEFT);
    let py = |v: f64| BOTTOM - (v.log10() - y0) / (y1 - y0) * (BOTTOM - TOP);
    let ink = hex(INK);
    let mut svg = String::new();
    let _ = writeln!(
        svg,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{WIDTH}" height="{HEIGHT}" viewBox="0 0 {WIDTH} {HEIGHT}" font-family="monospace" font-size="12">"#
    );
    let _ = writeln!(
        svg,
        r#"<rect width="{WIDTH}" height="{HEIGHT}" fill="white"/>"#
    );
    let _ = writeln!(
        svg,
        r#"<text x="{LEFT}" y="30" fill="{ink}" font-size="14">fm match, one thread: user CPU and peak memory against vertices</text>"#
    );
    for d in (x0 as i32)..=(x1 as i32) {
        let x = px(10f64.powi(d));
        let _ = writeln!(
            svg,
            r##"<line x1="{x:.1}" y1="{TOP}" x2="{x:.1}" y2="{BOTTOM}" stroke="#dddddd"/><text x="{x:.1}" y="{:.1}" fill="{ink}" text-anchor="middle">1e{d}</text>"##,
            BOTTOM + 16.0
        );
    }
    for d in (y0 as i32)..=(y1 as i32) {
        let y = py(10f64.powi(d));
        let _ = writeln!(
            svg,
            r##"<line x1="{LEFT}" y1="{y:.1}" x2="{RIGHT}" y2="{y:.1}" stroke="#dddddd"/><text x="{:.1}" y="{:.1}" fill="{ink}" text-anchor="end">1e{d}</text>"##,
            LEFT - 6.0,
            y + 4.0
        );
    }
    let _ = writeln!(
        svg,
        r#"<text x="{:.1}" y="{:.1}" fill="{ink}" text-anchor="middle">vertices per shape</text>"#,
        (LEFT + RIGHT) / 2.0,
        BOTTOM + 36.0
    );
    let _ = writeln!(
        svg,
        r#"<text transform="translate(18 {:.1}) rotate(-90)" fill="{ink}" text-anchor="middle">seconds or MB</text>"#,
        (TOP + BOTTOM) / 2.0
    );
    for (s, (label, col)) in [("user CPU (s)", 1), ("peak RSS (MB)", 2)]
        .into_iter()
        .enumerate()
    {
        let color = hex(PALETTE[s]);
        let points: Vec<String> = rows
            .iter()
            .map(|r| format!("{:.1},{:.1}", px(r[0]), py(r[col])))
            .collect();
        let _ = writeln!(
            svg,
            r#"<polyline points="{}" fill="none" stroke="{color}" stroke-width="2"/>"#,
            points.join(" ")
        );
        for r in &rows {
            let _ = writeln!(
                svg,
                r#"<circle cx="{:.1}" cy="{:.1}" r="3" fill="{color}"/>"#,
                px(r[0]),
                py(r[col])
            );
        }
        let y = TOP + 14.0 + 18.0 * s as f64;
        let _ = writeln!(
            svg,
            r#"<line x1="{:.1}" y1="{y:.1}" x2="{:.1}" y2="{y:.1}" stroke="{color}" stroke-width="2"/><text x="{:.1}" y="{:.1}" fill="{ink}">{label}</text>"#,
            LEFT + 12.0,
            LEFT + 36.0,
            LEFT + 42.0,
            y + 4.0
        );
    }
    svg.push_str("</svg>\n");
    write_svg(Path::new(output), &svg)?;
    println!("{output}: {} points", rows.len());
    Ok(())
}
