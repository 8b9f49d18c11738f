//! `fmkit.evaluate` (the metrics of `fm eval --json`) and `fmkit.render`
//! (the picture of `fm render`), each the same library calls as the CLI's.

use crate::arrays;
use crate::errors::{eval_error, no_panic, viz_error};
use crate::matching::json_to_py;
use crate::mesh::tri_mesh_of;
use fm_eval::{report, GeodesicMethod, GroundTruth, MetricOptions};
use fm_spectral::{Shape, ShapeOptions};
use fm_viz::View;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use std::path::PathBuf;
use std::time::Instant;

/// The one ground truth among the arguments (original ids).
fn ground_truth(gt: GroundTruthArgs<'_, '_>, n_src: usize, n_tgt: usize) -> PyResult<GroundTruth> {
    let given = [
        gt.map.is_some(),
        gt.src.is_some() || gt.tgt.is_some(),
        gt.pairs.is_some(),
        gt.identity,
    ];
    match given.iter().filter(|&&g| g).count() {
        0 => {
            return Err(PyValueError::new_err(
                "no ground truth given: pass gt_map=, gt_src= and gt_tgt=, gt_pairs= or \
                 gt_identity=True",
            ))
        }
        1 => {}
        _ => {
            return Err(PyValueError::new_err(
                "give one ground truth: gt_map, gt_src/gt_tgt, gt_pairs or gt_identity",
            ))
        }
    }
    let gt = if gt.identity {
        GroundTruth::identity(n_src, n_tgt)
    } else if let Some(map) = gt.map {
        GroundTruth::from_map(&arrays::ids_1d(map, "gt_map")?, n_src, n_tgt)
    } else if let Some(pairs) = gt.pairs {
        GroundTruth::from_pairs(arrays::pairs_2d(pairs, "gt_pairs")?, n_src, n_tgt)
    } else {
        let (Some(src), Some(tgt)) = (gt.src, gt.tgt) else {
            return Err(PyValueError::new_err(
                "template correspondences need both gt_src and gt_tgt (row k of each is the \
                 same template point)",
            ));
        };
        GroundTruth::from_vts_lines(
            &arrays::ids_1d(src, "gt_src")?,
            &arrays::ids_1d(tgt, "gt_tgt")?,
            n_src,
            n_tgt,
        )
    };
    gt.map_err(eval_error)
}

struct GroundTruthArgs<'a, 'py> {
    map: Option<&'a Bound<'py, PyAny>>,
    src: Option<&'a Bound<'py, PyAny>>,
    tgt: Option<&'a Bound<'py, PyAny>>,
    pairs: Option<&'a Bound<'py, PyAny>>,
    identity: bool,
}

/// The metrics of a map against ground truth: the dict `fm eval --json`
/// prints.
#[pyfunction]
#[pyo3(
    signature = (src, tgt, src_to_tgt, tgt_to_src = None, gt_src = None, gt_tgt = None, gt_map = None, *, gt_pairs = None, gt_identity = false, geodesics = "heat".to_string(), also_dijkstra = false),
    text_signature = "(src, tgt, src_to_tgt, tgt_to_src=None, gt_src=None, gt_tgt=None, gt_map=None, *, gt_pairs=None, gt_identity=False, geodesics='heat', also_dijkstra=False)"
)]
#[allow(clippy::too_many_arguments)]
pub fn evaluate<'py>(
    py: Python<'py>,
    src: &Bound<'py, PyAny>,
    tgt: &Bound<'py, PyAny>,
    src_to_tgt: &Bound<'py, PyAny>,
    tgt_to_src: Option<&Bound<'py, PyAny>>,
    gt_src: Option<&Bound<'py, PyAny>>,
    gt_tgt: Option<&Bound<'py, PyAny>>,
    gt_map: Option<&Bound<'py, PyAny>>,
    gt_pairs: Option<&Bound<'py, PyAny>>,
    gt_identity: bool,
    geodesics: String,
    also_dijkstra: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let start = Instant::now();
    let geodesics: GeodesicMethod = geodesics.parse().map_err(PyValueError::new_err)?;
    let (src_mesh, tgt_mesh) = (tri_mesh_of(src, "src")?, tri_mesh_of(tgt, "tgt")?);
    let (n_src, n_tgt) = (src_mesh.n_vertices(), tgt_mesh.n_vertices());
    let map_12 = arrays::ids_1d(src_to_tgt, "src_to_tgt")?;
    let map_21 = match tgt_to_src.filter(|m| !m.is_none()) {
        Some(m) => Some(arrays::ids_1d(m, "tgt_to_src")?),
        None => None,
    };
    let gt = ground_truth(
        GroundTruthArgs {
            map: gt_map.filter(|g| !g.is_none()),
            src: gt_src.filter(|g| !g.is_none()),
            tgt: gt_tgt.filter(|g| !g.is_none()),
            pairs: gt_pairs.filter(|g| !g.is_none()),
            identity: gt_identity,
        },
        n_src,
        n_tgt,
    )?;
    let opts = MetricOptions {
        geodesics,
        also_dijkstra,
        curve_steps: 0,
        ..MetricOptions::default()
    };
    let metrics = no_panic(|| {
        py.detach(|| {
            let shape_opts = ShapeOptions::default();
            let src = Shape::new(src_mesh, &shape_opts)?;
            let tgt = Shape::new(tgt_mesh, &shape_opts)?;
            report::evaluate(&src, &tgt, &map_12, map_21.as_deref(), &gt, &opts)
        })
        .map_err(eval_error)
    })?;
    let mut metrics = metrics;
    metrics.seconds = Some(start.elapsed().as_secs_f64());
    let mut value = report::to_json(&metrics);
    value["ground_truth"] = gt.kind().name().into();
    json_to_py(py, &value)
}

/// Draw source and target side by side, coloured by the map, and write
/// the PNG of `fm render`.
#[pyfunction]
#[pyo3(
    signature = (src, tgt, src_to_tgt, path, tgt_to_src = None, *, views = "front".to_string(), size = (1200, 600)),
    text_signature = "(src, tgt, src_to_tgt, path, tgt_to_src=None, *, views='front', size=(1200, 600))"
)]
#[allow(clippy::too_many_arguments)]
pub fn render(
    py: Python<'_>,
    src: &Bound<'_, PyAny>,
    tgt: &Bound<'_, PyAny>,
    src_to_tgt: &Bound<'_, PyAny>,
    path: PathBuf,
    tgt_to_src: Option<&Bound<'_, PyAny>>,
    views: String,
    size: (u32, u32),
) -> PyResult<()> {
    let views = View::parse_list(&views).map_err(viz_error)?;
    let (width, height) = size;
    if width == 0 || height == 0 || width.max(height) > fm_viz::raster::MAX_IMAGE_SIDE {
        return Err(PyValueError::new_err(format!(
            "size {width}x{height}: each side must be 1 to {} pixels",
            fm_viz::raster::MAX_IMAGE_SIDE
        )));
    }
    let (src, tgt) = (tri_mesh_of(src, "src")?, tri_mesh_of(tgt, "tgt")?);
    let p2p_12 = arrays::ids_1d(src_to_tgt, "src_to_tgt")?;
    let p2p_21 = match tgt_to_src.filter(|m| !m.is_none()) {
        Some(m) => Some(arrays::ids_1d(m, "tgt_to_src")?),
        None => None,
    };
    no_panic(|| {
        py.detach(|| {
            let (src_colors, tgt_colors) =
                fm_viz::colors::pair_colors(&src, &tgt, &p2p_12, p2p_21.as_deref())?;
            let image =
                fm_viz::render_pair(&src, &src_colors, &tgt, &tgt_colors, &views, width, height)?;
            fm_viz::write_png(&path, &image)
        })
        .map_err(viz_error)
    })
}
