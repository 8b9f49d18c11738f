//! Evaluation tables: one [`ResultRow`] per pair x method, written as CSV,
//! and summaries in the seed's layout (methods as rows; accuracy,
//! bijectivity, coverage, smoothness, conformal, seconds as columns) as
//! Markdown and JSON. With groups (DeformingThings4D categories) there is
//! also one table per metric with the groups as columns (the seed's Tables
//! 1-4).

use crate::metrics::CumulativeCurve;
use crate::{EvalError, Metrics};
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::Path;

/// The result of one method on one pair.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ResultRow {
    /// Dataset name.
    pub dataset: String,
    /// Source and target shape names.
    pub src: String,
    pub tgt: String,
    /// Table column (DeformingThings4D category), if any.
    pub group: Option<String>,
    /// `init` (the initial map itself) or a solver preset.
    pub method: String,
    /// The initialization (`landmarks`, `wks`, `gt-blur:10`).
    pub init: String,
    /// See [`Metrics`].
    pub accuracy: f64,
    pub accuracy_dijkstra: Option<f64>,
    pub bijectivity: Option<f64>,
    pub coverage: f64,
    pub smoothness: f64,
    pub smoothness_ratio: f64,
    pub conformal: f64,
    pub conformal_median: f64,
    pub conformal_collapsed_fraction: f64,
    pub n_gt_points: usize,
    /// Wall seconds of the method (the initialization for `init`, the
    /// solver for the others; preprocessing apart).
    pub seconds: f64,
    /// Wall seconds of preprocessing both shapes (Laplacian + eigenbasis).
    pub preprocess_seconds: f64,
    /// Cumulative curve: `curve_counts[i]` of the `n_gt_points` have an
    /// error `<= curve_thresholds[i]`.
    pub curve_thresholds: Vec<f64>,
    pub curve_counts: Vec<usize>,
}

impl ResultRow {
    /// A row from a pair's [`Metrics`] (with its curve).
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        dataset: &str,
        src: &str,
        tgt: &str,
        group: Option<&str>,
        method: &str,
        init: &str,
        metrics: &Metrics,
        preprocess_seconds: f64,
    ) -> ResultRow {
        let (curve_thresholds, curve_counts) = match &metrics.curve {
            Some(c) => (
                c.thresholds.clone(),
                c.fraction
                    .iter()
                    .map(|f| (f * metrics.n_gt_points as f64).round() as usize)
                    .collect(),
            ),
            None => (Vec::new(), Vec::new()),
        };
        ResultRow {
            dataset: dataset.into(),
            src: src.into(),
            tgt: tgt.into(),
            group: group.map(str::to_string),
            method: method.into(),
            init: init.into(),
            accuracy: metrics.accuracy,
            accuracy_dijkstra: metrics.accuracy_dijkstra,
            bijectivity: metrics.bijectivity,
            coverage: metrics.coverage,
            smoothness: metrics.smoothness,
            smoothness_ratio: metrics.smoothness_ratio,
            conformal: metrics.conformal,
            conformal_median: metrics.conformal_median,
            conformal_collapsed_fraction: metrics.conformal_collapsed_fraction,
            n_gt_points: metrics.n_gt_points,
            seconds: metrics.seconds.unwrap_or(f64::NAN),
            preprocess_seconds,
            curve_thresholds,
            curve_counts,
        }
    }
}

/// The CSV header of [`write_csv`].
pub const CSV_HEADER: &str = "dataset,src,tgt,group,method,init,accuracy,accuracy_dijkstra,bijectivity,coverage,smoothness,smoothness_ratio,conformal,conformal_median,conformal_collapsed_fraction,n_gt_points,seconds,preprocess_seconds";

/// The rows as CSV (one line per row, [`CSV_HEADER`] first; empty cells for
/// missing values; curves left out).
pub fn to_csv(rows: &[ResultRow]) -> String {
    let opt = |v: Option<f64>| v.map(|x| x.to_string()).unwrap_or_default();
    let quote = |s: &str| {
        if s.contains([',', '"', '\n']) {
            format!("\"{}\"", s.replace('"', "\"\""))
        } else {
            s.to_string()
        }
    };
    let mut out = String::from(CSV_HEADER);
    out.push('\n');
    for r in rows {
        let _ = writeln!(
            out,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            quote(&r.dataset),
            quote(&r.src),
            quote(&r.tgt),
            quote(r.group.as_deref().unwrap_or("")),
            quote(&r.method),
            quote(&r.init),
            r.accuracy,
            opt(r.accuracy_dijkstra),
            opt(r.bijectivity),
            r.coverage,
            r.smoothness,
            r.smoothness_ratio,
            r.conformal,
            r.conformal_median,
            r.conformal_collapsed_fraction,
            r.n_gt_points,
            r.seconds,
            r.preprocess_seconds
        );
    }
    out
}

/// Write [`to_csv`] to `path`.
pub fn write_csv(rows: &[ResultRow], path: &Path) -> Result<(), EvalError> {
    std::fs::write(path, to_csv(rows)).map_err(|e| EvalError::Io {
        path: path.to_path_buf(),
        source: e,
    })
}

/// Means of one method's rows (over pairs; NaN when no row has the value).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MethodSummary {
    pub method: String,
    pub n_pairs: usize,
    pub accuracy: f64,
    pub bijectivity: f64,
    pub coverage: f64,
    pub smoothness: f64,
    pub smoothness_ratio: f64,
    pub conformal: f64,
    pub conformal_median: f64,
    pub conformal_collapsed_fraction: f64,
    pub seconds: f64,
}

/// The methods in order of first appearance.
pub fn methods(rows: &[ResultRow]) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for r in rows {
        if !out.contains(&r.method) {
            out.push(r.method.clone());
        }
    }
    out
}

/// The groups in order of first appearance (empty when no row has one).
pub fn groups(rows: &[ResultRow]) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for g in rows.iter().filter_map(|r| r.group.as_ref()) {
        if !out.contains(g) {
            out.push(g.clone());
        }
    }
    out
}

fn mean_of(values: impl Iterator<Item = f64>) -> f64 {
    let (sum, n) = values
        .filter(|v| !v.is_nan())
        .fold((0.0, 0usize), |(s, n), v| (s + v, n + 1));
    if n == 0 {
        f64::NAN
    } else {
        sum / n as f64
    }
}

/// Per-method means over `rows`, methods in order of first appearance.
pub fn summarize(rows: &[ResultRow]) -> Vec<MethodSummary> {
    methods(rows)
        .into_iter()
        .map(|method| {
            let of: Vec<&ResultRow> = rows.iter().filter(|r| r.method == method).collect();
            let m = |f: &dyn Fn(&ResultRow) -> f64| mean_of(of.iter().map(|r| f(r)));
            MethodSummary {
                n_pairs: of.len(),
                accuracy: m(&|r| r.accuracy),
                bijectivity: m(&|r| r.bijectivity.unwrap_or(f64::NAN)),
                coverage: m(&|r| r.coverage),
                smoothness: m(&|r| r.smoothness),
                smoothness_ratio: m(&|r| r.smoothness_ratio),
                conformal: m(&|r| r.conformal),
                conformal_median: m(&|r| r.conformal_median),
                conformal_collapsed_fraction: m(&|r| r.conformal_collapsed_fraction),
                seconds: m(&|r| r.seconds),
                method,
            }
        })
        .collect()
}

/// The cumulative error curve of all GT points of `method`'s rows pooled
/// (rows must share thresholds; rows without a curve are skipped).
pub fn pooled_curve(rows: &[ResultRow], method: &str) -> Option<CumulativeCurve> {
    let of: Vec<&ResultRow> = rows
        .iter()
        .filter(|r| r.method == method && !r.curve_counts.is_empty())
        .collect();
    let first = of.first()?;
    let thresholds = first.curve_thresholds.clone();
    let mut counts = vec![0usize; thresholds.len()];
    let mut total = 0usize;
    for r in of.iter().filter(|r| r.curve_thresholds == thresholds) {
        for (c, &k) in counts.iter_mut().zip(&r.curve_counts) {
            *c += k;
        }
        total += r.n_gt_points;
    }
    Some(CumulativeCurve {
        thresholds,
        fraction: counts
            .iter()
            .map(|&c| c as f64 / total.max(1) as f64)
            .collect(),
    })
}

fn cell(v: f64, digits: usize) -> String {
    if v.is_nan() {
        "-".into()
    } else {
        format!("{v:.digits$}")
    }
}

/// The Markdown summary: the overall table (methods as rows), then, when
/// the rows have groups, one table per metric with groups as columns.
pub fn summary_markdown(rows: &[ResultRow], title: &str) -> String {
    let mut md = String::new();
    let _ = writeln!(md, "# {title}\n");
    let n_pairs = {
        let mut pairs: Vec<(&str, &str)> = rows
            .iter()
            .map(|r| (r.src.as_str(), r.tgt.as_str()))
            .collect();
        pairs.sort_unstable();
        pairs.dedup();
        pairs.len()
    };
    let inits: Vec<&str> = {
        let mut v: Vec<&str> = rows.iter().map(|r| r.init.as_str()).collect();
        v.sort_unstable();
        v.dedup();
        v
    };
    let _ = writeln!(
        md,
        "{n_pairs} pairs, init {}. Means over pairs. acc, bij: geodesic error x100 (unit area; lower is better); \
         cov: % of target area hit (higher is better); smooth: Dirichlet energy (ratio to the identity's); \
         conf: area-weighted mean sigma_max/sigma_min over non-collapsed faces (collapsed area %); \
         s: seconds of the method (preprocessing apart).\n",
        inits.join(", ")
    );
    md.push_str("| method | pairs | accuracy | bijectivity | coverage | smoothness (ratio) | conformal (collapsed %) | seconds |\n");
    md.push_str("|---|---|---|---|---|---|---|---|\n");
    for s in summarize(rows) {
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {} ({}) | {} ({}) | {} |",
            s.method,
            s.n_pairs,
            cell(s.accuracy, 2),
            cell(s.bijectivity, 2),
            cell(s.coverage, 1),
            cell(s.smoothness, 2),
            cell(s.smoothness_ratio, 2),
            cell(s.conformal, 2),
            cell(100.0 * s.conformal_collapsed_fraction, 1),
            cell(s.seconds, 1)
        );
    }
    let groups = groups(rows);
    if groups.len() > 1 {
        type Pick = fn(&MethodSummary) -> f64;
        let metrics: [(&str, Pick, usize); 5] = [
            ("Accuracy", |s| s.accuracy, 2),
            ("Bijectivity", |s| s.bijectivity, 2),
            ("Coverage (%)", |s| s.coverage, 1),
            ("Smoothness (Dirichlet energy)", |s| s.smoothness, 2),
            ("Conformal distortion", |s| s.conformal, 2),
        ];
        for (name, pick, digits) in metrics {
            let _ = writeln!(md, "\n## {name}\n");
            let _ = writeln!(md, "| method | {} |", groups.join(" | "));
            let _ = writeln!(md, "|---|{}", "---|".repeat(groups.len()));
            let per_group: Vec<Vec<MethodSummary>> =
                groups.iter().map(|g| summarize_group(rows, g)).collect();
            for method in methods(rows) {
                let cells: Vec<String> = per_group
                    .iter()
                    .map(|ss| {
                        ss.iter()
                            .find(|s| s.method == method)
                            .map(|s| cell(pick(s), digits))
                            .unwrap_or_else(|| "-".into())
                    })
                    .collect();
                let _ = writeln!(md, "| {method} | {} |", cells.join(" | "));
            }
        }
    }
    md
}

/// [`summarize`] of the rows of `group`.
fn summarize_group(rows: &[ResultRow], group: &str) -> Vec<MethodSummary> {
    let sub: Vec<ResultRow> = rows
        .iter()
        .filter(|r| r.group.as_deref() == Some(group))
        .cloned()
        .collect();
    summarize(&sub)
}

/// The JSON summary: per-method means overall and per group, and the
/// pooled cumulative curves.
pub fn summary_json(rows: &[ResultRow]) -> serde_json::Value {
    let groups = groups(rows);
    let per_group: serde_json::Map<String, serde_json::Value> = groups
        .iter()
        .map(|g| {
            let summary = summarize_group(rows, g);
            (
                g.clone(),
                serde_json::to_value(summary).expect("serializable"),
            )
        })
        .collect();
    let curves: serde_json::Map<String, serde_json::Value> = methods(rows)
        .into_iter()
        .filter_map(|m| {
            pooled_curve(rows, &m).map(|c| (m, serde_json::to_value(c).expect("serializable")))
        })
        .collect();
    serde_json::json!({
        "n_rows": rows.len(),
        "methods": summarize(rows),
        "groups": per_group,
        "curves": curves,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(method: &str, group: Option<&str>, accuracy: f64, counts: Vec<usize>) -> ResultRow {
        ResultRow {
            dataset: "d".into(),
            src: "a".into(),
            tgt: format!("b{accuracy}"),
            group: group.map(str::to_string),
            method: method.into(),
            init: "landmarks".into(),
            accuracy,
            accuracy_dijkstra: None,
            bijectivity: if method == "init" { None } else { Some(1.0) },
            coverage: 50.0,
            smoothness: 2.5,
            smoothness_ratio: 1.25,
            conformal: 2.0,
            conformal_median: 1.5,
            conformal_collapsed_fraction: 0.2,
            n_gt_points: 4,
            seconds: 3.0,
            preprocess_seconds: 1.0,
            curve_thresholds: vec![0.0, 1.0],
            curve_counts: counts,
        }
    }

    #[test]
    fn summaries_average_per_method_and_pool_curves() {
        let rows = vec![
            row("init", Some("x"), 10.0, vec![0, 2]),
            row("rhm", Some("x"), 2.0, vec![1, 4]),
            row("rhm", Some("y"), 4.0, vec![3, 4]),
        ];
        let s = summarize(&rows);
        assert_eq!(s.len(), 2);
        assert_eq!(
            (s[1].method.as_str(), s[1].n_pairs, s[1].accuracy),
            ("rhm", 2, 3.0)
        );
        assert!(s[0].bijectivity.is_nan());
        let c = pooled_curve(&rows, "rhm").unwrap();
        assert_eq!(c.fraction, vec![0.5, 1.0]);
        let md = summary_markdown(&rows, "T");
        assert!(md.contains("| rhm | 2 | 3.00 |"), "{md}");
        assert!(
            md.contains("## Accuracy") && md.contains("| method | x | y |"),
            "{md}"
        );
        assert!(md.contains("| init | 10.00 | - |"), "{md}");
        let csv = to_csv(&rows);
        assert_eq!(csv.lines().count(), 4);
        assert!(csv
            .lines()
            .nth(1)
            .unwrap()
            .starts_with("d,a,b10,x,init,landmarks,10,,,50"));
        let json = summary_json(&rows);
        assert_eq!(json["methods"][1]["accuracy"], 3.0);
        assert_eq!(json["curves"]["rhm"]["fraction"][0], 0.5);
    }
}
