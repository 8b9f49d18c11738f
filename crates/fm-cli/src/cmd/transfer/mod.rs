//! `fm transfer`: carry a per-vertex field (scalars, vectors such as UVs, or
//! integer segmentation labels) from the source to the target along a map.

mod field;

use crate::cmd::pair::PairArgs;
use crate::cmd::render::viz_error;
use crate::error::CliError;
use crate::output::{emit, print_json};
use field::{format_field, read_field, Field, Transferred};
use fm_viz::{self as viz, transfer::Unhit};
use std::fmt::Write as _;
use std::path::PathBuf;

/// Arguments of `fm transfer`.
#[derive(Debug, clap::Args)]
#[command(after_help = "\
The field file has one row per source vertex (blank lines and lines starting
with # are skipped), each row the same number of whitespace-separated numbers.
A single column of integers is read as labels (segmentation ids), anything
else as a continuous field; --kind overrides the guess.

How values move (S = source, T = target):
  with --map-back   exact pull-back: T vertex j takes the row of S vertex
                    tgt_to_src[j]; labels are copied
  with --map only   push-forward: T vertex j takes the mean of the rows of
                    the S vertices sent to j (labels: the most frequent, ties
                    to the smaller id); T vertices no S vertex reaches take
                    the value of the nearest reached T vertex along the
                    mesh edges (--unhit nearest) or nan (--unhit nan)
The output has one row per target vertex, values written so they parse back
exactly; a missing value is written nan.

--colors DIR writes DIR/src_colored.ply and DIR/tgt_colored.ply (binary PLY
with per-vertex red/green/blue; MeshLab, Blender): by default the position
colouring carried along the map (as fm render), with --color-by field the
field itself (labels: one hue per id; one column: viridis over the source's
range; two or more: the first three columns as red, green, blue).

Example (after `fm demo`, which writes fm-demo/):
  fm transfer fm-demo/creature_a.off fm-demo/creature_b.off --map fm-demo/src_to_tgt.txt \\
      --field fm-demo/labels_a.txt -o labels_b.txt --colors seg --color-by field")]
pub struct TransferArgs {
    #[command(flatten)]
    pub pair: PairArgs,
    /// The source field: one row per source vertex.
    #[arg(long, value_name = "FILE")]
    pub field: PathBuf,
    /// Write the target field here (one row per target vertex); stdout
    /// otherwise.
    #[arg(short = 'o', long = "output", value_name = "OUT")]
    pub output: Option<PathBuf>,
    /// How to read the field: auto (labels if one integer column), labels,
    /// continuous.
    #[arg(long, default_value = "auto", value_parser = ["auto", "labels", "continuous"])]
    pub kind: String,
    /// Target vertices reached by no source vertex (only without
    /// --map-back): nearest (the nearest reached vertex's value) or nan.
    #[arg(long, default_value = "nearest", value_parser = ["nearest", "nan"])]
    pub unhit: String,
    /// Also write DIR/src_colored.ply and DIR/tgt_colored.ply.
    #[arg(long, value_name = "DIR")]
    pub colors: Option<PathBuf>,
    /// What --colors shows: coords (the position colouring carried along
    /// the map) or field.
    #[arg(long, default_value = "coords", value_parser = ["coords", "field"])]
    pub color_by: String,
    /// Print a JSON summary on stdout (needs -o, so the field does not mix
    /// with it).
    #[arg(long, requires = "output")]
    pub json: bool,
}

/// Read everything, transfer, then write the outputs.
pub fn run(args: &TransferArgs) -> Result<(), CliError> {
    let (src, tgt, maps) = args.pair.read()?;
    let field = read_field(&args.field, src.n_vertices(), &args.kind)?;
    let unhit = if args.unhit == "nan" {
        Unhit::Missing
    } else {
        Unhit::NearestHit
    };
    let out = match (&field, &maps.p2p_21) {
        (Field::Continuous(f), Some(p2p_21)) => {
            Transferred::Continuous(viz::transfer_field(f.view(), p2p_21).map_err(viz_error)?)
        }
        (Field::Continuous(f), None) => Transferred::Continuous(
            viz::push_field(f.view(), &maps.p2p_12, &tgt, unhit).map_err(viz_error)?,
        ),
        (Field::Labels(l), Some(p2p_21)) => Transferred::Labels(
            viz::transfer_labels(l, p2p_21)
                .map_err(viz_error)?
                .into_iter()
                .map(Some)
                .collect(),
        ),
        (Field::Labels(l), None) => {
            Transferred::Labels(viz::push_labels(l, &maps.p2p_12, &tgt, unhit).map_err(viz_error)?)
        }
    };
    let text = format_field(&out);
    let colored = match &args.colors {
        Some(dir) => {
            let (src_colors, tgt_colors) = match args.color_by.as_str() {
                "field" => field_colors(&field, &out)?,
                _ => viz::colors::pair_colors(&src, &tgt, &maps.p2p_12, maps.p2p_21.as_deref())
                    .map_err(viz_error)?,
            };
            Some(
                viz::write_colored_pair(dir, &src, &src_colors, &tgt, &tgt_colors)
                    .map_err(viz_error)?,
            )
        }
        None => None,
    };
    let (kind, n_cols, n_missing) = match &out {
        Transferred::Continuous(f) => (
            "continuous",
            f.ncols(),
            f.rows()
                .into_iter()
                .filter(|r| r.iter().any(|v| v.is_nan()))
                .count(),
        ),
        Transferred::Labels(l) => ("labels", 1, l.iter().filter(|l| l.is_none()).count()),
    };
    let method = if maps.p2p_21.is_some() {
        "pull-back along --map-back"
    } else {
        "push-forward along --map"
    };
    let unreached = maps.unreached_targets(tgt.n_vertices());
    let Some(output) = &args.output else {
        emit(&text)?;
        if let Some((a, b)) = &colored {
            crate::output::note(&format!("fm: wrote {} and {}", a.display(), b.display()));
        }
        return Ok(());
    };
    fm_mesh::io::write_atomic(output, |w| w.write_all(text.as_bytes()))?;
    if args.json {
        return print_json(&serde_json::json!({
            "output": output.display().to_string(),
            "kind": kind,
            "rows": tgt.n_vertices(),
            "columns": n_cols,
            "method": if maps.p2p_21.is_some() { "pull_back" } else { "push_forward" },
            "tgt_unreached": unreached,
            "unhit": args.unhit,
            "missing_rows": n_missing,
            "colors": colored.as_ref().map(|(a, b)| vec![a.display().to_string(), b.display().to_string()]),
        }));
    }
    let mut summary = String::new();
    let _ = writeln!(
        summary,
        "wrote {}: {} rows (one per target vertex) x {n_cols} column(s), {kind}, {method}",
        output.display(),
        tgt.n_vertices()
    );
    if unreached > 0 {
        let fill = if unhit == Unhit::Missing {
            "written nan"
        } else {
            "filled from the nearest reached vertex"
        };
        let _ = writeln!(
            summary,
            "  {unreached} target vertices are reached by no source vertex: {fill}"
        );
    }
    if n_missing > 0 {
        let _ = writeln!(summary, "  {n_missing} rows have no value (nan)");
    }
    if let Some((a, b)) = &colored {
        let _ = writeln!(summary, "wrote {} and {}", a.display(), b.display());
    }
    emit(&summary)
}

/// Colours of the field on both shapes, with the source's normalization.
fn field_colors(field: &Field, out: &Transferred) -> Result<fm_viz::colors::PairColors, CliError> {
    Ok(match (field, out) {
        (Field::Labels(src), Transferred::Labels(tgt)) => {
            let src: Vec<Option<i64>> = src.iter().map(|&l| Some(l)).collect();
            (viz::label_colors(&src), viz::label_colors(tgt))
        }
        (Field::Continuous(src), Transferred::Continuous(tgt)) => {
            let ranges = viz::field_ranges(src.view());
            (
                viz::field_colors(src.view(), &ranges).map_err(viz_error)?,
                viz::field_colors(tgt.view(), &ranges).map_err(viz_error)?,
            )
        }
        _ => unreachable!("a field keeps its kind through the transfer"),
    })
}
