//! What `fm eval` writes: the pictures of the errors (curve, per-vertex
//! map) and the text report.

use super::EvalArgs;
use crate::cmd::render::viz_error;
use crate::error::CliError;
use fm_eval::metrics::{cumulative_curve, default_thresholds};
use fm_eval::GroundTruth;
use fm_viz::plot::{self, CurvePlotOptions, ErrorMapOptions};
use fm_viz::RgbImage;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The pictures asked for, checked before anything is computed: each
/// destination's folder exists and the destination is not a folder, and
/// the two differ.
pub(super) fn plot_outputs(args: &EvalArgs) -> Result<Vec<PathBuf>, CliError> {
    let outputs: Vec<PathBuf> = [&args.plot, &args.plot_mesh]
        .into_iter()
        .flatten()
        .cloned()
        .collect();
    if let [a, b] = &outputs[..] {
        if a == b {
            return Err(CliError::Input(format!(
                "--plot and --plot-mesh are both {}: give two different files",
                a.display()
            )));
        }
    }
    for path in &outputs {
        let parent = match path.parent() {
            Some(p) if !p.as_os_str().is_empty() => p,
            _ => Path::new("."),
        };
        if !parent.is_dir() {
            return Err(CliError::Input(format!(
                "{}: cannot write the picture: the folder {} does not exist",
                path.display(),
                parent.display()
            )));
        }
        if path.is_dir() {
            return Err(CliError::Input(format!(
                "{}: is a folder; give a .png file name",
                path.display()
            )));
        }
    }
    Ok(outputs)
}

/// The curve and/or the error map, in the order of [`plot_outputs`], from
/// the accuracy's per-pair `errors` (in the order of `gt`'s pairs, as
/// [`report::evaluate`] keeps them with `keep_errors`).
pub(super) fn draw_pictures(
    args: &EvalArgs,
    src_mesh: &fm_mesh::TriMesh,
    errors: &[f64],
    gt: &GroundTruth,
) -> Result<Vec<RgbImage>, CliError> {
    let (width, height) = args.plot_size;
    let name = |p: &Path| {
        p.file_name().map_or_else(
            || p.display().to_string(),
            |n| n.to_string_lossy().into_owned(),
        )
    };
    let mut pictures = Vec::new();
    if args.plot.is_some() {
        let curve = cumulative_curve(errors, &default_thresholds(args.plot_max, 500));
        let label = format!(
            "{} (mean {:.2})",
            name(&args.pair.map),
            fm_eval::metrics::mean(errors)
        );
        let options = CurvePlotOptions {
            width,
            height,
            title: format!(
                "Cumulative geodesic error: {} -> {}",
                name(&args.pair.src),
                name(&args.pair.tgt)
            ),
            x_max: Some(args.plot_max),
            ..CurvePlotOptions::default()
        };
        let series = plot::Series::new(&label, &curve.thresholds, &curve.fraction);
        pictures.push(plot::plot_cumulative_curves(&[series], &options).map_err(viz_error)?);
    }
    if args.plot_mesh.is_some() {
        let per_vertex =
            plot::vertex_errors(src_mesh.n_vertices(), gt.as_pairs(), errors).map_err(viz_error)?;
        let options = ErrorMapOptions {
            width,
            height,
            views: args.plot_views.0.clone(),
            color_max: args.color_max,
            title: format!(
                "{}: error of each vertex (mean {:.2})",
                name(&args.pair.src),
                fm_eval::metrics::mean(errors)
            ),
            ..ErrorMapOptions::default()
        };
        pictures.push(plot::render_error_map(src_mesh, &per_vertex, &options).map_err(viz_error)?);
    }
    Ok(pictures)
}

/// Write each picture atomically; if one fails, remove those this call
/// created, so a failed run leaves no new file.
pub(super) fn write_pictures(outputs: &[PathBuf], pictures: Vec<RgbImage>) -> Result<(), CliError> {
    let mut created = Vec::new();
    for (path, picture) in outputs.iter().zip(&pictures) {
        let existed = path.exists();
        if let Err(e) = fm_viz::write_png(path, picture) {
            for p in &created {
                let _ = std::fs::remove_file(p);
            }
            return Err(viz_error(e));
        }
        if !existed {
            created.push(path.clone());
        }
    }
    Ok(())
}

pub(super) fn text_report(args: &EvalArgs, m: &fm_eval::Metrics, gt: &GroundTruth) -> String {
    let mut t = String::new();
    let _ = writeln!(
        t,
        "{} -> {}: {} ground-truth pairs ({}), {} geodesics",
        args.pair.src.display(),
        args.pair.tgt.display(),
        m.n_gt_points,
        gt.kind().name(),
        m.geodesics
    );
    let _ = writeln!(
        t,
        "  accuracy           {:10.4}   (x100, lower is better)",
        m.accuracy
    );
    if let Some(a) = m.accuracy_dijkstra {
        let _ = writeln!(t, "  accuracy_dijkstra  {a:10.4}");
    }
    match m.bijectivity {
        Some(b) => {
            let _ = writeln!(t, "  bijectivity        {b:10.4}   (x100, lower is better)");
        }
        None => {
            let _ = writeln!(t, "  bijectivity               -   (give --map-back)");
        }
    }
    let _ = writeln!(
        t,
        "  coverage           {:10.4}   (% of target area)",
        m.coverage
    );
    let _ = writeln!(
        t,
        "  smoothness         {:10.4}   (Dirichlet energy)",
        m.smoothness
    );
    let _ = writeln!(
        t,
        "  smoothness_ratio   {:10.4}   (1 = as smooth as the source)",
        m.smoothness_ratio
    );
    let _ = writeln!(
        t,
        "  conformal          {:10.4}   (median {:.4}; {:.1}% of the source area collapsed)",
        m.conformal,
        m.conformal_median,
        100.0 * m.conformal_collapsed_fraction
    );
    if let Some(s) = m.seconds {
        let _ = writeln!(t, "  seconds            {s:10.3}");
    }
    if let Some(p) = &args.plot {
        let _ = writeln!(t, "  plot               {}", p.display());
    }
    if let Some(p) = &args.plot_mesh {
        let _ = writeln!(t, "  plot_mesh          {}", p.display());
    }
    if let Some(p) = &args.view {
        let _ = writeln!(t, "  view               {}", p.display());
    }
    t
}
