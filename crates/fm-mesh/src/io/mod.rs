//! Reading and writing triangle meshes: OFF, OBJ and PLY.
//!
//! Readers keep the file's vertex order and every vertex (ground truth is
//! given by vertex index), split polygons into triangle fans, and return
//! typed errors naming the file and the line (text) or element (binary). They
//! accept "hard but valid" meshes as they are (unreferenced vertices,
//! duplicate or zero-area faces, non-manifold edges: see
//! [`crate::report::MeshReport`]) and never panic, whatever the bytes. A
//! count declared in a header is never trusted for allocation. The one
//! thing they leave out is a triangle that uses a vertex twice (`f 1 2 2`):
//! it is not a triangle, and [`MeshFile::dropped`] says where it was.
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

/// What a reader returns: the mesh, its colours, and the faces it dropped.
#[derive(Debug, Clone, PartialEq)]
pub struct MeshFile {
    /// #V vertices in file order (every one, referenced or not) and #F
    /// triangles, 0-based.
    pub mesh: TriMesh,
    /// One `[r, g, b]` byte triple per vertex (#V entries) when the file
    /// has a colour for every vertex.
    pub colors: Option<Vec<[u8; 3]>>,
    /// The file's triangles that use a vertex twice, left out of `mesh`.
    pub dropped: DroppedFaces,
}

impl MeshFile {
    /// What the reader changed, in words (empty when the file is read as
    /// it is): the sentences `fm info` prints and `fm match` puts in
    /// `summary.json`.
    pub fn warnings(&self) -> Vec<String> {
        self.dropped.warning().into_iter().collect()
    }
}

/// Triangles (of the file's fan-triangulated polygons) that use a vertex
/// twice: `f 1 2 2` in OBJ, `3 0 1 1` in OFF or PLY. Such a "triangle" is a
/// segment or a point with no area; exporters write them for edges they
/// collapsed. The reader leaves them out of the mesh and every vertex keeps
/// its id (one that only they used becomes unreferenced, and matching gives
/// it the match of its nearest vertex).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct DroppedFaces {
    /// How many triangles were left out.
    pub n_triangles: usize,
    /// The first one, to point the user at the file.
    pub first: Option<DroppedFace>,
}

/// Where a dropped triangle was in the file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DroppedFace {
    /// The face (polygon) of the file, 0-based, in file order.
    pub face: usize,
    /// Its 1-based line, for text formats.
    pub line: Option<usize>,
    /// Its three corners, 0-based vertex ids (two are equal).
    pub corners: [usize; 3],
}

impl DroppedFaces {
    pub(crate) fn record(&mut self, face: DroppedFace) {
        self.n_triangles += 1;
        self.first.get_or_insert(face);
    }

    /// The sentence saying what was dropped, or `None` when nothing was.
    pub fn warning(&self) -> Option<String> {
        let first = self.first?;
        Some(format!(
            "dropped {} face triangle(s) that use a vertex twice (segments or points, no area; \
             the first: {}); vertex ids are the file's",
            self.n_triangles,
            first.describe()
        ))
    }
}

impl DroppedFace {
    /// "face 7 (line 12), vertices 1 2 2 (0-based)".
    pub(crate) fn describe(&self) -> String {
        let [a, b, c] = self.corners;
        match self.line {
            Some(line) => format!(
                "face {} on line {line}, vertices {a} {b} {c} (0-based)",
                self.face
            ),
            None => format!("face {}, vertices {a} {b} {c} (0-based)", self.face),
        }
    }
}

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
/// order and #F triangles (polygons fan-triangulated), 0-based. Triangles
/// that use a vertex twice are left out; [`read_mesh_file`] says which.
pub fn read_mesh(path: &Path) -> Result<TriMesh, MeshError> {
    read_mesh_file(path).map(|file| file.mesh)
}

/// Read the mesh at `path` and its per-vertex colours when the file has them
/// for every vertex (COFF; PLY `red green blue`; OBJ `v x y z r g b`): one
/// `[r, g, b]` byte triple per vertex, #V entries.
pub fn read_mesh_with_colors(path: &Path) -> Result<MeshWithColors, MeshError> {
    read_mesh_file(path).map(|file| (file.mesh, file.colors))
}

/// Read the mesh at `path` with its colours and what the reader left out
/// (see [`MeshFile`]).
pub fn read_mesh_file(path: &Path) -> Result<MeshFile, MeshError> {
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
