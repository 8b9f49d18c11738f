//! The coloured pair as mesh files that MeshLab, Blender or any PLY viewer
//! opens: binary PLY with per-vertex `uchar red green blue`.

use crate::{check_len, VizError};
use fm_mesh::TriMesh;
use std::path::{Path, PathBuf};

/// File name of the coloured source in the output folder.
pub const SRC_COLORED: &str = "src_colored.ply";
/// File name of the coloured target in the output folder.
pub const TGT_COLORED: &str = "tgt_colored.ply";

/// Write `dir/src_colored.ply` (`src` with `src_colors`, n1 entries) and
/// `dir/tgt_colored.ply` (`tgt` with `tgt_colors`, n2 entries), each
/// atomically, creating `dir` if needed. Returns the two paths (source,
/// target). Colours are checked before anything is written.
pub fn write_colored_pair(
    dir: &Path,
    src: &TriMesh,
    src_colors: &[[u8; 3]],
    tgt: &TriMesh,
    tgt_colors: &[[u8; 3]],
) -> Result<(PathBuf, PathBuf), VizError> {
    check_len(
        src_colors.len(),
        src.n_vertices(),
        "write_colored_pair: source colours",
        "one colour per source vertex",
    )?;
    check_len(
        tgt_colors.len(),
        tgt.n_vertices(),
        "write_colored_pair: target colours",
        "one colour per target vertex",
    )?;
    std::fs::create_dir_all(dir).map_err(|source| fm_mesh::MeshError::Io {
        path: dir.to_path_buf(),
        source,
    })?;
    let src_path = dir.join(SRC_COLORED);
    let tgt_path = dir.join(TGT_COLORED);
    fm_mesh::io::write_mesh(&src_path, src, Some(src_colors))?;
    fm_mesh::io::write_mesh(&tgt_path, tgt, Some(tgt_colors))?;
    Ok((src_path, tgt_path))
}
