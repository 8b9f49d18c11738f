//! Collecting the vertices and polygons a reader parses into a validated
//! [`TriMesh`], with every error located in the file (line or element).

use super::{DroppedFace, DroppedFaces, MeshFile};
use crate::{MeshError, TriMesh};
use std::path::{Path, PathBuf};

/// The most elements reserved up front from a count declared in a header.
/// Beyond it vectors grow as data actually arrives, so a header claiming
/// billions of vertices cannot make us allocate before the data proves it.
pub(crate) const PREALLOC_CAP: usize = 1 << 16;

/// Capacity to reserve for `declared` elements (see [`PREALLOC_CAP`]).
pub(crate) fn capped(declared: u64) -> usize {
    declared.min(PREALLOC_CAP as u64) as usize
}

/// Where an element was read: a text line (1-based) or a binary record.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Place {
    Line(usize),
    Binary,
}

impl Place {
    /// Attach the file (and line) to a validation error.
    pub(crate) fn locate(self, path: &Path, error: MeshError) -> MeshError {
        match self {
            Place::Line(line) => MeshError::AtLine {
                path: path.to_path_buf(),
                line,
                source: Box::new(error),
            },
            Place::Binary => error.in_file(path),
        }
    }

    /// A syntax / structure error at this place.
    pub(crate) fn syntax_error(self, path: &Path, message: String) -> MeshError {
        match self {
            Place::Line(line) => MeshError::Parse {
                path: path.to_path_buf(),
                line,
                message,
            },
            Place::Binary => MeshError::Format {
                path: path.to_path_buf(),
                message,
            },
        }
    }
}

/// Vertices, optional raw colours and fan-triangulated polygons of one file.
pub(crate) struct MeshBuilder {
    path: PathBuf,
    vertices: Vec<[f64; 3]>,
    /// Colour components as written in the file (0-255 or 0-1, decided at the end).
    colors: Vec<[f64; 3]>,
    faces: Vec<[usize; 3]>,
    n_polygons: usize,
    dropped: DroppedFaces,
}

impl MeshBuilder {
    pub(crate) fn new(path: &Path, declared_vertices: u64, declared_faces: u64) -> Self {
        MeshBuilder {
            path: path.to_path_buf(),
            vertices: Vec::with_capacity(capped(declared_vertices)),
            colors: Vec::new(),
            faces: Vec::with_capacity(capped(declared_faces)),
            n_polygons: 0,
            dropped: DroppedFaces::default(),
        }
    }

    pub(crate) fn path(&self) -> &Path {
        &self.path
    }

    pub(crate) fn n_vertices(&self) -> usize {
        self.vertices.len()
    }

    pub(crate) fn n_polygons(&self) -> usize {
        self.n_polygons
    }

    /// Add vertex `self.n_vertices()`; NaN / infinite coordinates are rejected here,
    /// where the line is still known.
    pub(crate) fn push_vertex(
        &mut self,
        position: [f64; 3],
        place: Place,
    ) -> Result<(), MeshError> {
        let vertex = self.vertices.len();
        if let Some(axis) = position.iter().position(|c| !c.is_finite()) {
            return Err(place.locate(
                &self.path,
                MeshError::NonFiniteCoordinate {
                    vertex,
                    axis,
                    value: position[axis],
                },
            ));
        }
        self.vertices.push(position);
        Ok(())
    }

    /// Colour of the vertex pushed last, in the file's units.
    pub(crate) fn push_color(&mut self, rgb: [f64; 3]) {
        if self.colors.len() + 1 == self.vertices.len() {
            self.colors.push(rgb);
        }
    }

    /// Whether every colour component lies in `[0, 1]` (a hint that the file
    /// uses unit-interval colours rather than bytes).
    pub(crate) fn colors_within_unit_interval(&self) -> bool {
        self.colors
            .iter()
            .flatten()
            .all(|&c| (0.0..=1.0).contains(&c))
    }

    /// Check one 0-based vertex index of polygon `self.n_polygons()` against the
    /// vertices read so far.
    pub(crate) fn check_index(&self, index: i64, place: Place) -> Result<usize, MeshError> {
        match usize::try_from(index) {
            Ok(vertex) if vertex < self.vertices.len() => Ok(vertex),
            _ => Err(place.locate(
                &self.path,
                MeshError::FaceIndexOutOfRange {
                    face: self.n_polygons,
                    index,
                    n_vertices: self.vertices.len(),
                },
            )),
        }
    }

    /// Add a polygon (0-based vertex ids, already range-checked) as the triangle
    /// fan `(p0, p_i, p_i+1)`. A polygon with fewer than 3 vertices is an error
    /// (a syntax error, not a shape). A fan triangle using a vertex twice
    /// (`f 1 2 2`, or `f 1 2 2 3`'s first triangle) is a segment or a point:
    /// exporters write them for collapsed edges, `TriMesh` cannot hold them,
    /// and they have no area, so they are dropped and counted in
    /// [`DroppedFaces`] (the vertices keep their ids).
    pub(crate) fn push_polygon(
        &mut self,
        polygon: &[usize],
        place: Place,
    ) -> Result<(), MeshError> {
        let face = self.n_polygons;
        if polygon.len() < 3 {
            return Err(place.syntax_error(
                &self.path,
                format!(
                    "face {face} has {} vertices; a face needs at least 3",
                    polygon.len()
                ),
            ));
        }
        for pair in polygon[1..].windows(2) {
            let (a, b, c) = (polygon[0], pair[0], pair[1]);
            if a == b || a == c || b == c {
                self.dropped.record(DroppedFace {
                    face,
                    line: match place {
                        Place::Line(line) => Some(line),
                        Place::Binary => None,
                    },
                    corners: [a, b, c],
                });
            } else {
                self.faces.push([a, b, c]);
            }
        }
        self.n_polygons += 1;
        Ok(())
    }

    /// Validate into a [`TriMesh`]; colours are returned only when every vertex
    /// has one. `unit_colors`: the colour components are in `[0, 1]` (else 0-255).
    pub(crate) fn finish(self, unit_colors: bool) -> Result<MeshFile, MeshError> {
        if self.faces.is_empty() {
            if let Some(first) = self.dropped.first {
                // Say why there is no face left, rather than "no faces".
                return Err(MeshError::Format {
                    path: self.path,
                    message: format!(
                        "every face uses a vertex twice (the first: {}), so there is no surface; \
                         check the file's face lines",
                        first.describe()
                    ),
                });
            }
        }
        let colors = (!self.colors.is_empty() && self.colors.len() == self.vertices.len())
            .then(|| colors_to_bytes(&self.colors, unit_colors));
        let mesh = TriMesh::new(self.vertices, self.faces).map_err(|e| e.in_file(&self.path))?;
        Ok(MeshFile {
            mesh,
            colors,
            dropped: self.dropped,
        })
    }
}

/// Round colour components to bytes; out-of-range values saturate (colours are
/// decoration, not geometry, so they never fail a read).
fn colors_to_bytes(raw: &[[f64; 3]], unit: bool) -> Vec<[u8; 3]> {
    let scale = if unit { 255.0 } else { 1.0 };
    raw.iter()
        .map(|rgb| rgb.map(|c| (c * scale).round().clamp(0.0, 255.0) as u8))
        .collect()
}
