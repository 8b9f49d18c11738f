//! The arguments of `fm match` as the library's request: the solver
//! options and the initialization, every input file read by
//! `fm_mesh::io::ids` and checked against the meshes before anything is
//! computed.

use super::MatchArgs;
use crate::error::CliError;
use fm_match::init::DeriveMissing;
use fm_match::pipeline::resolve_config;
use fm_match::{InitMethod, LargeMeshOptions, MatchError, MatchOptions, ReducedMode};
use fm_mesh::io::{ids, IdBase};
use fm_mesh::MeshError;

fn input(message: impl Into<String>) -> CliError {
    CliError::Input(message.into())
}

/// The CLI's error for a library error: mesh and spectral errors keep
/// their type, everything else is bad input.
pub(crate) fn match_error(e: MatchError) -> CliError {
    match e {
        MatchError::Mesh(m) => CliError::Mesh(m),
        MatchError::Spectral(s) => CliError::Spectral(s),
        other => CliError::Input(other.to_string()),
    }
}

/// An id-file error, with the flag that switches the file's id base when
/// the error suggests the other base.
pub(crate) fn id_error(e: MeshError, flag: &str) -> CliError {
    match e {
        MeshError::IdOutOfRange {
            suggest: Some(base),
            ..
        } => {
            let advice = match base {
                IdBase::One => format!("add {flag}"),
                IdBase::Zero => format!("drop {flag}"),
            };
            input(format!("{e} ({advice})"))
        }
        other => CliError::Mesh(other),
    }
}

/// The options from --preset, --config, --laplacian, -k and --reduce*, validated.
pub(super) fn options(args: &MatchArgs) -> Result<MatchOptions, CliError> {
    let config =
        resolve_config(args.preset.as_deref(), args.config.as_deref()).map_err(match_error)?;
    let mut large = LargeMeshOptions {
        mode: match args.reduce.as_str() {
            "always" => ReducedMode::Always,
            "never" => ReducedMode::Never,
            _ => ReducedMode::Auto,
        },
        threshold: args.reduce_threshold,
        ..LargeMeshOptions::default()
    };
    large.reduced.n_samples = args.samples;
    let options = MatchOptions {
        config,
        laplacian: args.laplacian,
        n_eigen: args.n_eigen,
        large,
        ..MatchOptions::default()
    };
    options.validate().map_err(match_error)?;
    Ok(options)
}

/// The initialization the arguments ask for (ids of the meshes as given,
/// `n_src` and `n_tgt` vertices): `--init`, else landmarks when
/// --landmarks is given, a map when --init-map(-back) is, the landmark-free
/// start otherwise.
pub(super) fn init_method(
    args: &MatchArgs,
    n_src: usize,
    n_tgt: usize,
) -> Result<InitMethod, CliError> {
    let has_map = args.init_map.is_some() || args.init_map_back.is_some();
    let kind = args.init.as_deref().unwrap_or(if args.landmarks.is_some() {
        "landmarks"
    } else if has_map {
        "map"
    } else {
        "landmark_free"
    });
    if kind != "landmarks" && args.landmarks.is_some() {
        return Err(input(format!(
            "--landmarks is only used with --init landmarks (got --init {kind})"
        )));
    }
    if kind != "map" && has_map {
        return Err(input(format!(
            "--init-map / --init-map-back are only used with --init map (got --init {kind})"
        )));
    }
    let base = IdBase::from_one_based(args.one_based);
    let method = match kind {
        "landmarks" => {
            let path = args
                .landmarks
                .as_ref()
                .ok_or_else(|| input("--init landmarks needs --landmarks FILE"))?;
            let pairs = ids::read_pairs(path, base, n_src, n_tgt)
                .map_err(|e| id_error(e, "--one-based"))?;
            let method = InitMethod::landmarks(pairs);
            method
                .check(n_src, n_tgt)
                .map_err(|e| input(format!("{}: {e}", path.display())))?;
            method
        }
        "wks" => InitMethod::wks(),
        "landmark_free" => InitMethod::landmark_free(),
        _ => {
            if !has_map {
                return Err(input(
                    "--init map needs --init-map FILE and/or --init-map-back FILE",
                ));
            }
            let read = |path: &Option<std::path::PathBuf>, n_from, n_to, roles| match path {
                Some(p) => ids::read_map(p, base, n_from, n_to, roles)
                    .map(Some)
                    .map_err(|e| id_error(e, "--one-based")),
                None => Ok(None),
            };
            InitMethod::Maps {
                src_to_tgt: read(&args.init_map, n_src, n_tgt, ("source", "target"))?,
                tgt_to_src: read(&args.init_map_back, n_tgt, n_src, ("target", "source"))?,
                derive: DeriveMissing::NearestImage,
            }
        }
    };
    Ok(method)
}
