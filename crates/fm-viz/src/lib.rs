//! # fm-viz
//!
//! Seeing a correspondence: colours that follow a map, fields carried along
//! it, and headless pictures of a pair. It takes plain arrays (meshes,
//! `&[usize]` maps, per-vertex values) and depends only on `fm-mesh`, so
//! any layer or binary can draw; metrics and ground truth stay in
//! `fm-eval`. It owns:
//!
//! - [`colors`]: a smooth colour per source vertex from its position, the
//!   same colours carried to the target along a map, heat-map and label
//!   colours;
//! - [`transfer`]: per-vertex fields (scalars, vectors such as UVs, integer
//!   labels) moved from the source to the target;
//! - [`raster`]: a CPU rasterizer (z-buffer, Gouraud-shaded Lambert light,
//!   orthographic cameras) laying out views x meshes in one image;
//! - [`image`]: the RGB image type and PNG files;
//! - [`plot`]: charts with text (cumulative error curves, as a picture or
//!   an SVG document) and the per-vertex error map with its colour bar;
//! - [`export`]: the coloured pair as PLY files for MeshLab or Blender;
//! - [`viewer`]: the pair as one self-contained interactive HTML page
//!   (WebGL, cameras in sync, colourings carried along the map, picking).
//!
//! Directions, as everywhere in the project (S1 = source, S2 = target):
//! `p2p_21` has n2 entries, the source vertex of each target vertex; it
//! *pulls back* a source field exactly, `f_2 = Pi_21 f_1`. `p2p_12` (the
//! CLI's `src_to_tgt.txt`) has n1 entries, the target vertex of each source
//! vertex; moving a field with it means *pushing* values forward, which
//! leaves target vertices that no source vertex hits: the functions taking
//! `p2p_12` say what those get.
//!
//! ```
//! use fm_viz::{pair_colors, render_pair, View};
//! let a = fm_mesh::primitives::icosphere(1).unwrap();
//! let p2p_12: Vec<usize> = (0..a.n_vertices()).collect();
//! let (src_colors, tgt_colors) = pair_colors(&a, &a, &p2p_12, None).unwrap();
//! let image = render_pair(&a, &src_colors, &a, &tgt_colors, &[View::Front], 200, 100).unwrap();
//! assert_eq!((image.width(), image.height()), (200, 100));
//! ```

pub mod colors;
pub mod export;
pub mod image;
pub mod plot;
pub mod raster;
pub mod transfer;
pub mod viewer;

pub use colors::{
    error_colors, field_colors, field_ranges, label_colors, pair_colors, push_colors,
    source_colors, transfer_colors, viridis, UNMATCHED_GREY,
};
pub use export::{write_colored_pair, SRC_COLORED, TGT_COLORED};
pub use image::{read_png, write_png, RgbImage};
pub use raster::{render_grid, render_pair, render_view, Camera, RenderOptions, View};
pub use transfer::{
    hit_mask, nearest_hit, push_field, push_labels, transfer_field, transfer_field_masked,
    transfer_labels, Unhit,
};
pub use viewer::{viewer_html, write_viewer, Coloring, ViewerPair};

use std::path::PathBuf;

/// What can go wrong when colouring, transferring or rendering.
///
/// Messages name the argument (or file) at fault and what was expected.
#[derive(Debug, thiserror::Error)]
pub enum VizError {
    /// A per-vertex array whose length does not match its mesh or map.
    #[error("{what}: {found} entries, but {expected} are needed ({why})")]
    WrongLength {
        what: String,
        found: usize,
        expected: usize,
        why: String,
    },
    /// A map entry that is not a vertex of the mesh it points into.
    #[error("{what}: entry {entry} is vertex {index}, but the {role} mesh has only {n_vertices} vertices")]
    IndexOutOfRange {
        what: String,
        /// 0-based position in the map.
        entry: usize,
        index: usize,
        /// "source" or "target".
        role: &'static str,
        n_vertices: usize,
    },
    /// A parameter outside what is allowed (a view name, an image size...).
    #[error("{0}")]
    InvalidArgument(String),
    /// Writing a mesh file (or any error from the mesh layer).
    #[error(transparent)]
    Mesh(#[from] fm_mesh::MeshError),
    /// A PNG file that cannot be read or written.
    #[error("{path}: {message}")]
    Png { path: PathBuf, message: String },
}

/// Check `map` (one entry per vertex of its domain) points into a mesh of
/// `n_image` vertices ([`fm_mesh::vertex_map::check_ids`]); `what` and
/// `role` ("source"/"target", the image's role) name it in the error.
pub(crate) fn check_map(
    map: &[usize],
    n_image: usize,
    what: &str,
    role: &'static str,
) -> Result<(), VizError> {
    fm_mesh::vertex_map::check_ids(what, map, n_image).map_err(|e| match e {
        fm_mesh::VertexMapError::OutOfRange {
            what, position, id, ..
        } => VizError::IndexOutOfRange {
            what,
            entry: position,
            index: id,
            role,
            n_vertices: n_image,
        },
        other => VizError::InvalidArgument(other.to_string()),
    })
}

/// Check a per-vertex array has `expected` entries.
pub(crate) fn check_len(
    found: usize,
    expected: usize,
    what: &str,
    why: &str,
) -> Result<(), VizError> {
    if found == expected {
        Ok(())
    } else {
        Err(VizError::WrongLength {
            what: what.to_string(),
            found,
            expected,
            why: why.to_string(),
        })
    }
}
