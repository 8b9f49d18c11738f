//! Running `fm match`: inputs, the library's `Matcher`, then the outputs
//! (maps and summary from `MatchOutcome`, the coloured meshes and pictures,
//! the metrics against a ground truth).

use super::inputs::{self, match_error};
use super::MatchArgs;
use crate::cmd::render::viz_error;
use crate::error::CliError;
use crate::output::{self, print_json};
use crate::progress::BarProgress;
use fm_match::{MatchOutcome, MatchRequest, Matcher, MeshSource, Shape};
use fm_mesh::TriMesh;
use serde_json::{json, Value};
use std::path::{Path, PathBuf};
use std::time::Instant;

fn read_mesh(path: &Path) -> Result<TriMesh, CliError> {
    Ok(fm_mesh::io::read_mesh(path)?)
}

/// The `-v` notes on a shape: what preprocessing dropped, stage timings.
fn shape_details(role: &str, path: &Path, shape: &Shape) {
    let dropped = shape.n_original() - shape.n_vertices();
    let timings = shape.timings();
    let k = shape.computed_basis().map_or(0, |b| b.k());
    output::detail(&format!(
        "fm match: {role} {}: {} vertices, {} used ({dropped} dropped by preprocessing), centered and \
         scaled to unit area; preprocess {:.3} s, Laplacian {:.3} s, basis ({k} eigenpairs) {:.3} s",
        path.display(),
        shape.n_original(),
        shape.n_vertices(),
        timings.preprocess,
        timings.laplacian,
        timings.basis,
    ));
}

/// Run `fm match`.
pub fn run(args: &MatchArgs) -> Result<(), CliError> {
    let start = Instant::now();
    // 1. Everything that can be checked without the meshes.
    let options = inputs::options(args)?;
    if let Some(dir) = &args.out {
        if dir.exists() && !dir.is_dir() {
            return Err(CliError::Input(format!(
                "{}: exists and is not a directory",
                dir.display()
            )));
        }
    }
    // 2. The meshes and every input file, checked against them.
    let t = Instant::now();
    let (src, tgt) = (read_mesh(&args.src)?, read_mesh(&args.tgt)?);
    let load_seconds = t.elapsed().as_secs_f64();
    let (n_src, n_tgt) = (src.n_vertices(), tgt.n_vertices());
    let init = inputs::init_method(args, n_src, n_tgt)?;
    let ground_truth = args.gt.load(n_src, n_tgt)?;
    let views = match &args.render {
        Some(_) => fm_viz::View::parse_list(&args.views).map_err(viz_error)?,
        None => Vec::new(),
    };

    // 3. Compute.
    output::detail(&format!(
        "fm match: read {} and {} ({n_src} and {n_tgt} vertices) in {load_seconds:.3} s",
        args.src.display(),
        args.tgt.display()
    ));
    let config = &options.config;
    let steps = (config.nit + 1) * config.n_inner;
    let mut bar = BarProgress::new("fm match", &config.preset, steps);
    let mesh_source = |mesh, path: &Path| MeshSource::Mesh {
        mesh,
        name: path.display().to_string(),
    };
    let request = MatchRequest {
        source: mesh_source(src, &args.src),
        target: mesh_source(tgt, &args.tgt),
        init,
        options,
    };
    let outcome = Matcher::run(&request, &mut bar);
    bar.finish();
    let mut outcome = outcome.map_err(match_error)?;
    outcome.timings.load = load_seconds;
    shape_details("source", &args.src, &outcome.source);
    shape_details("target", &args.tgt, &outcome.target);
    output::detail(&format!(
        "fm match: initial maps ({}) in {:.3} s",
        outcome.init_kind, outcome.timings.init
    ));
    output::detail(&format!(
        "fm match: {} solve: {} iterations, k {} -> {}, in {:.3} s",
        outcome.config.preset,
        outcome.result.iterations.len(),
        outcome.config.k_init,
        outcome.config.max_k(),
        outcome.timings.solve
    ));
    for warning in &outcome.warnings {
        output::note(&format!("fm match: {warning}"));
    }

    // 4. Results in original ids.
    let t = Instant::now();
    let mut outputs = Vec::new();
    if let Some(dir) = &args.out {
        outputs.extend(outcome.write_maps(dir).map_err(match_error)?);
    }
    if args.colors || args.render.is_some() {
        outputs.extend(write_pictures(args, &outcome, &views)?);
    }
    if let Some(html) = &args.view {
        let pair = fm_viz::ViewerPair {
            p2p_12: Some(outcome.src_to_tgt.as_slice()),
            p2p_21: Some(outcome.tgt_to_src.as_slice()),
            ..fm_viz::ViewerPair::new(outcome.source.original(), outcome.target.original())
        };
        crate::cmd::view::write_page(html, &args.src, &args.tgt, pair)?;
        outputs.push(html.clone());
    }
    let write_seconds = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let metrics = match &ground_truth {
        Some(gt) => fm_eval::metrics_json(
            &outcome.source,
            &outcome.target,
            &outcome.result.p2p_12,
            &outcome.result.p2p_21,
            gt,
            &fm_eval::MetricOptions::default(),
        )
        .map_err(|e| CliError::Input(e.to_string()))?,
        None => Value::Null,
    };
    let eval_seconds = t.elapsed().as_secs_f64();
    output::detail(&format!(
        "fm match: wrote {} files in {write_seconds:.3} s",
        outputs.len()
    ));
    if ground_truth.is_some() {
        output::detail(&format!(
            "fm match: metrics against the ground truth in {eval_seconds:.3} s"
        ));
    }
    let mut summary = outcome.summary();
    summary["seconds"]["write"] = json!(write_seconds);
    summary["seconds"]["eval"] = json!(eval_seconds);
    summary["seconds"]["total"] = json!(start.elapsed().as_secs_f64());
    summary["metrics"] = metrics;
    summary["outputs"] = json!(outputs
        .iter()
        .map(|p| p.display().to_string())
        .collect::<Vec<_>>());
    if let Some(dir) = &args.out {
        MatchOutcome::write_summary(dir, &summary).map_err(match_error)?;
    }
    if args.json {
        print_json(&summary)?;
    } else {
        output::note(&format!(
            "fm match: {} {} -> {} ({} -> {} vertices) in {:.2} s{}",
            outcome.config.preset,
            args.src.display(),
            args.tgt.display(),
            n_src,
            n_tgt,
            start.elapsed().as_secs_f64(),
            match &args.out {
                Some(dir) => format!("; results in {}", dir.display()),
                None => String::from(" (no -o DIR: nothing written)"),
            }
        ));
    }
    Ok(())
}

/// `--colors` (coloured meshes in the output folder) and `--render` (a
/// PNG of the pair): the paths written.
fn write_pictures(
    args: &MatchArgs,
    outcome: &MatchOutcome,
    views: &[fm_viz::View],
) -> Result<Vec<PathBuf>, CliError> {
    let (mesh_1, mesh_2) = (outcome.source.original(), outcome.target.original());
    let (src_colors, tgt_colors) = fm_viz::colors::pair_colors(
        mesh_1,
        mesh_2,
        outcome.src_to_tgt.as_slice(),
        Some(outcome.tgt_to_src.as_slice()),
    )
    .map_err(viz_error)?;
    let mut written = Vec::new();
    if let (true, Some(dir)) = (args.colors, &args.out) {
        let (a, b) = fm_viz::write_colored_pair(dir, mesh_1, &src_colors, mesh_2, &tgt_colors)
            .map_err(viz_error)?;
        written.extend([a, b]);
    }
    if let Some(png) = &args.render {
        let image = fm_viz::render_pair(
            mesh_1,
            &src_colors,
            mesh_2,
            &tgt_colors,
            views,
            1200,
            600 * views.len() as u32,
        )
        .map_err(viz_error)?;
        fm_viz::write_png(png, &image).map_err(viz_error)?;
        written.push(png.clone());
    }
    Ok(written)
}
