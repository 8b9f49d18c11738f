//! Reading and writing triangle meshes: OFF, OBJ and PLY.
//!
//! Readers keep the file's vertex order and every vertex (ground truth is
//! given by vertex index), split polygons into triangle fans, and return
//! typed errors naming the file and the line (text) or element (binary). They
//! accept "hard but valid" meshes as they are (unreferenced vertices,
//! duplicate or zero-area faces, non-manifold edges: see
//! [`crate::report::MeshReport`]) and never panic, whatever the bytes. A
//! count declared in a header is never trusted for allocation.
//!
//! Writers go through [`write_atomic`]; text formats write the shortest
//! decimal that parses back to the same f64, so a round trip is exact.
//!
//! [`ids`] reads and writes every text file of vertex ids (landmark pairs,
//! maps, `.vts`) and the dense matrices of functional maps, with one comment
//! rule.

mod assemble;
mod atomic;
pub mod ids;
mod lines;
mod obj;
mod off;
mod ply;

pub use atomic::{abandon_pending_writes, write_atomic};
pub use ids::IdBase;
pub use obj::parse_obj;
pub use off::parse_off;
pub use ply::{parse_ply, PlyEncoding};

use crate::{MeshError, TriMesh};
use std::fs::File;
use std::io::BufReader;
use std::path::Path;

/// A mesh and, when the file has a colour for every vertex, one `[r, g, b]`
/// byte triple per vertex (#V entries).
pub type MeshWithColors = (TriMesh, Option<Vec<[u8; 3]>>);

/// A mesh file format, chosen by file extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MeshFormat {
    /// `.off`: Geomview OFF (ASCII).
    Off,
    /// `.obj`: Wavefront OBJ (geometry only).
    Obj,
    /// `.ply`: Stanford PLY (ASCII or binary).
    Ply,
}

impl MeshFormat {
    /// The format of `path` from its extension (`.off`, `.obj`, `.ply`, any
    /// case); [`MeshError::UnsupportedFormat`] otherwise.
    pub fn from_path(path: &Path) -> Result<MeshFormat, MeshError> {
        let extension = path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase());
        match extension.as_deref() {
            Some("off") => Ok(MeshFormat::Off),
            Some("obj") => Ok(MeshFormat::Obj),
            Some("ply") => Ok(MeshFormat::Ply),
            _ => Err(MeshError::UnsupportedFormat {
                path: path.to_path_buf(),
            }),
        }
    }
}

/// Read the mesh at `path` (format from the extension): #V vertices in file
/// order and #F triangles (polygons fan-triangulated), 0-based.
pub fn read_mesh(path: &Path) -> Result<TriMesh, MeshError> {
    read_mesh_with_colors(path).map(|(mesh, _)| mesh)
}

/// Read the mesh at `path` and its per-vertex colours when the file has them
/// for every vertex (COFF; PLY `red green blue`; OBJ `v x y z r g b`): one
/// `[r, g, b]` byte triple per vertex, #V entries.
pub fn read_mesh_with_colors(path: &Path) -> Result<MeshWithColors, MeshError> {
    let format = MeshFormat::from_path(path)?;
    let io_error = |source| MeshError::Io {
        path: path.to_path_buf(),
        source,
    };
    match format {
        MeshFormat::Off => parse_off(BufReader::new(File::open(path).map_err(io_error)?), path),
        MeshFormat::Obj => parse_obj(BufReader::new(File::open(path).map_err(io_error)?), path),
        MeshFormat::Ply => parse_ply(&std::fs::read(path).map_err(io_error)?, path),
    }
}

/// Write `mesh` to `path` (format from the extension; PLY as binary little
/// endian), atomically. `colors`: optional per-vertex `[r, g, b]`, exactly
/// #V entries (written as COFF, OBJ `v x y z r g b` in 0-1, PLY uchar
/// `red green blue`).
pub fn write_mesh(
    path: &Path,
    mesh: &TriMesh,
    colors: Option<&[[u8; 3]]>,
) -> Result<(), MeshError> {
    match MeshFormat::from_path(path)? {
        MeshFormat::Off => {
            check_colors(mesh, colors)?;
            write_atomic(path, |out| off::write_off(out, mesh, colors))
        }
        MeshFormat::Obj => {
            check_colors(mesh, colors)?;
            write_atomic(path, |out| obj::write_obj(out, mesh, colors))
        }
        MeshFormat::Ply => write_ply(path, mesh, colors, PlyEncoding::default()),
    }
}

/// Write `mesh` to `path` as PLY in the given `encoding` (whatever the
/// extension), atomically. `colors`: optional per-vertex `[r, g, b]`, #V entries.
pub fn write_ply(
    path: &Path,
    mesh: &TriMesh,
    colors: Option<&[[u8; 3]]>,
    encoding: PlyEncoding,
) -> Result<(), MeshError> {
    check_colors(mesh, colors)?;
    write_atomic(path, |out| ply::write_ply_to(out, mesh, colors, encoding))
}

fn check_colors(mesh: &TriMesh, colors: Option<&[[u8; 3]]>) -> Result<(), MeshError> {
    match colors {
        Some(colors) if colors.len() != mesh.n_vertices() => Err(MeshError::ColorCountMismatch {
            n_colors: colors.len(),
            n_vertices: mesh.n_vertices(),
        }),
        _ => Ok(()),
    }
}
