//! `fm render`: a picture of a correspondence. The source is coloured by
//! position, the colours travel to the target along the map, and both are
//! drawn side by side (source left, target right), one row per view.

use crate::error::CliError;
use crate::output::{emit, print_json};
use fm_mesh::io::{ids, IdBase};
use fm_viz::{self as viz, View};
use std::path::{Path, PathBuf};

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
    /// Source mesh (.off, .obj or .ply).
    pub src: PathBuf,
    /// Target mesh.
    pub tgt: PathBuf,
    /// Source-to-target map as `fm match` writes src_to_tgt.txt: one 0-based
    /// target id per line, a line per source vertex.
    #[arg(long, value_name = "FILE")]
    pub map: PathBuf,
    /// Target-to-source map (tgt_to_src.txt): colours the target exactly by
    /// pulling the source colours back, with no grey holes.
    #[arg(long, value_name = "FILE")]
    pub map_back: Option<PathBuf>,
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
    let src = fm_mesh::io::read_mesh(&args.src)?;
    let tgt = fm_mesh::io::read_mesh(&args.tgt)?;
    let maps = read_pair_maps(&args.map, args.map_back.as_deref(), &src, &tgt)?;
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

/// The maps of a pair, in the meshes' own vertex ids.
pub(crate) struct PairMaps {
    /// n_src entries: the target vertex of each source vertex.
    pub p2p_12: Vec<usize>,
    /// n_tgt entries: the source vertex of each target vertex, if given.
    pub p2p_21: Option<Vec<usize>>,
}

impl PairMaps {
    /// Target vertices that carry no colour of their own: with a map back,
    /// none; otherwise those no source vertex is sent to.
    pub fn unreached_targets(&self, n_tgt: usize) -> usize {
        if self.p2p_21.is_some() {
            return 0;
        }
        let mut hit = vec![false; n_tgt];
        for &j in &self.p2p_12 {
            hit[j] = true;
        }
        hit.iter().filter(|&&h| !h).count()
    }
}

/// Read `map` (src_to_tgt: a line per source vertex, 0-based target ids)
/// and optionally `map_back` (tgt_to_src), checked against the meshes;
/// errors name the file and line.
pub(crate) fn read_pair_maps(
    map: &Path,
    map_back: Option<&Path>,
    src: &fm_mesh::TriMesh,
    tgt: &fm_mesh::TriMesh,
) -> Result<PairMaps, CliError> {
    let (n_src, n_tgt) = (src.n_vertices(), tgt.n_vertices());
    let roles = ("source", "target");
    let p2p_12 = ids::read_map(map, IdBase::Zero, n_src, n_tgt, roles)?.into_vec();
    let p2p_21 = match map_back {
        Some(path) => {
            let back = ids::read_map(path, IdBase::Zero, n_tgt, n_src, ("target", "source"))?;
            Some(back.into_vec())
        }
        None => None,
    };
    Ok(PairMaps { p2p_12, p2p_21 })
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
