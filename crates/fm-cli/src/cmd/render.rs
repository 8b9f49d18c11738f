//! `fm render`: a picture of a correspondence. The source is coloured by
//! position, the colours travel to the target along the map, and both are
//! drawn side by side (source left, target right), one row per view.

use crate::cmd::pair::PairArgs;
use crate::error::CliError;
use crate::output::{emit, print_json};
use fm_viz::{self as viz, View};
use std::path::PathBuf;

/// Arguments of `fm render`.
#[derive(Debug, clap::Args)]
#[command(after_help = "\
Colours: the source is coloured by position (x -> red, y -> green, z -> blue,
normalized to its bounding box); the target takes, for each of its vertices,
the colour of its source vertex (with --map-back), or else the mean colour of
the source vertices --map sends to it. Target vertices no source vertex
reaches are grey (128, 128, 128): grey patches are holes in the map's coverage.

Views: front (camera on +z, +y up), back, left (camera on -x), right, top
(camera on +y), bottom, or AZIMUTH:ELEVATION in degrees (e.g. 45:30). Each
view is a row; each mesh is fitted to its own cell.

Example (after `fm demo`, which writes fm-demo/):
  fm render fm-demo/creature_a.off fm-demo/creature_b.off \\
      --map fm-demo/src_to_tgt.txt -o pair.png --views front,back --size 1200x1200")]
pub struct RenderArgs {
    #[command(flatten)]
    pub pair: PairArgs,
    /// The PNG file to write.
    #[arg(short = 'o', long = "output", value_name = "OUT.png")]
    pub output: PathBuf,
    /// Comma-separated views, one image row each.
    #[arg(long, value_name = "LIST", default_value = "front", value_parser = parse_views)]
    pub views: ViewList,
    /// Image size in pixels, WIDTHxHEIGHT.
    #[arg(long, value_name = "WxH", default_value = "1200x600", value_parser = parse_size)]
    pub size: (u32, u32),
    /// Print a JSON summary on stdout instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Read both meshes and the maps, colour, render and write the PNG. Every
/// input is read and checked before anything is written.
pub fn run(args: &RenderArgs) -> Result<(), CliError> {
    let start = std::time::Instant::now();
    let (src, tgt, maps) = args.pair.read()?;
    let (src_colors, tgt_colors) =
        viz::colors::pair_colors(&src, &tgt, &maps.p2p_12, maps.p2p_21.as_deref())
            .map_err(viz_error)?;
    let (width, height) = args.size;
    let views = &args.views.0;
    let image = viz::render_pair(&src, &src_colors, &tgt, &tgt_colors, views, width, height)
        .map_err(viz_error)?;
    viz::write_png(&args.output, &image).map_err(viz_error)?;
    crate::output::detail(&format!(
        "fm render: {} views, {width} x {height}, in {:.3} s",
        views.len(),
        start.elapsed().as_secs_f64()
    ));
    let unreached = maps.unreached_targets(tgt.n_vertices());
    let view_names: Vec<String> = views.iter().map(View::name).collect();
    if args.json {
        return print_json(&serde_json::json!({
            "output": args.output.display().to_string(),
            "width": width,
            "height": height,
            "views": view_names,
            "src_vertices": src.n_vertices(),
            "tgt_vertices": tgt.n_vertices(),
            "tgt_unreached": unreached,
        }));
    }
    let mut text = format!(
        "wrote {} ({width} x {height}; rows: {}; left: source, right: target)\n",
        args.output.display(),
        view_names.join(", ")
    );
    if unreached > 0 {
        text.push_str(&format!(
            "  {unreached} of {} target vertices are reached by no source vertex: drawn grey\n",
            tgt.n_vertices()
        ));
    }
    emit(&text)
}

/// A library error of the visualization layer as a CLI error.
pub(crate) fn viz_error(e: viz::VizError) -> CliError {
    match e {
        viz::VizError::Mesh(m) => CliError::Mesh(m),
        other => CliError::Input(other.to_string()),
    }
}

/// The parsed `--views` list (a newtype, so clap takes the whole list as
/// one value).
#[derive(Debug, Clone, PartialEq)]
pub struct ViewList(pub Vec<View>);

/// `--views`: a comma-separated list of view names.
pub(crate) fn parse_views(text: &str) -> Result<ViewList, String> {
    View::parse_list(text)
        .map(ViewList)
        .map_err(|e| e.to_string())
}

/// `--size`: `WIDTHxHEIGHT`, both positive.
pub(crate) fn parse_size(text: &str) -> Result<(u32, u32), String> {
    let bad = || format!("'{text}' is not a size: use WIDTHxHEIGHT in pixels, e.g. 1200x600");
    let (w, h) = text.trim().split_once(['x', 'X']).ok_or_else(bad)?;
    let w: u32 = w.trim().parse().map_err(|_| bad())?;
    let h: u32 = h.trim().parse().map_err(|_| bad())?;
    if w == 0 || h == 0 || w > viz::raster::MAX_IMAGE_SIDE || h > viz::raster::MAX_IMAGE_SIDE {
        return Err(format!(
            "size {w}x{h}: each side must be 1 to {} pixels",
            viz::raster::MAX_IMAGE_SIDE
        ));
    }
    Ok((w, h))
}
