//! The Wavefront OBJ format, geometry only, read and written by hand.
//!
//! Read: `v x y z [w]` and `v x y z r g b` (vertex colours, 0-1 or 0-255),
//! `f` with `v`, `v/vt`, `v/vt/vn` or `v//vn` references, 1-based or negative
//! (relative to the last vertex defined), polygons split into triangle fans,
//! every object / group merged into one mesh, `\` line continuations, `#`
//! comments. Everything else (`vt`, `vn`, `o`, `g`, `s`, `usemtl`, `l`, `p`,
//! ...) is ignored.
//!
//! Why not `tobj`: with `single_index` it renumbers vertices in order of first
//! use per object, drops unreferenced vertices and duplicates a vertex used
//! with different texture / normal ids. Shape-matching ground truth is given by
//! vertex index, so the file's vertex order must survive reading.

use super::assemble::{MeshBuilder, Place};
use super::lines::Lines;
use super::MeshFile;
use crate::{MeshError, TriMesh};
use std::io::{BufRead, Write};
use std::path::Path;

/// A face corner that referred to a vertex not defined yet at its line;
/// checked once the whole file has been read (forward references).
struct ForwardReference {
    face: usize,
    line: usize,
    one_based: i64,
}

/// Parse an OBJ file from `reader`; `path` is only used in error messages.
///
/// Returns the mesh (vertices in file order, #V by 3, unreferenced ones kept;
/// faces fan-triangulated, #F by 3, 0-based), when every vertex line has
/// `r g b` one `[r, g, b]` byte triple per vertex, and the faces left out
/// (`f 1 2 2`).
pub fn parse_obj<R: BufRead>(reader: R, path: &Path) -> Result<MeshFile, MeshError> {
    let mut lines = Lines::new(reader, path);
    let mut mesh = MeshBuilder::new(path, 0, 0);
    let mut statement = String::new();
    let mut polygon: Vec<usize> = Vec::new();
    let mut forward: Vec<ForwardReference> = Vec::new();

    loop {
        statement.clear();
        let mut at_end = true;
        while let Some(text) = lines.next_line()? {
            at_end = false;
            match text.strip_suffix('\\') {
                Some(head) => {
                    statement.push_str(head);
                    statement.push(' ');
                }
                None => {
                    statement.push_str(text);
                    break;
                }
            }
        }
        if at_end && statement.is_empty() {
            break;
        }
        let place = Place::Line(lines.line());
        let mut tokens = statement.split_ascii_whitespace();
        match tokens.next() {
            Some("v") => {
                let vertex = mesh.n_vertices();
                let mut numbers = [0.0f64; 6];
                let mut n_numbers = 0;
                for token in tokens.take(6) {
                    numbers[n_numbers] = token.parse().map_err(|_| {
                        lines.error(format!(
                            "vertex {vertex}: expected 3 coordinates, found '{token}'"
                        ))
                    })?;
                    n_numbers += 1;
                }
                if n_numbers < 3 {
                    return Err(lines.error(format!(
                        "vertex {vertex}: expected 3 coordinates, found {n_numbers}"
                    )));
                }
                mesh.push_vertex([numbers[0], numbers[1], numbers[2]], place)?;
                // 4 or 5 numbers: a homogeneous weight, ignored; 6: a colour.
                if n_numbers == 6 {
                    mesh.push_color([numbers[3], numbers[4], numbers[5]]);
                }
            }
            Some("f") | Some("fo") => {
                let face = mesh.n_polygons();
                let n_defined = mesh.n_vertices();
                polygon.clear();
                for corner in tokens {
                    let id = corner.split('/').next().unwrap_or_default();
                    let one_based: i64 = id.parse().map_err(|_| {
                        lines.error(format!(
                            "face {face}: expected a vertex index, found '{corner}'"
                        ))
                    })?;
                    let vertex = match one_based {
                        0 => {
                            return Err(lines.error(format!(
                                "face {face}: vertex index 0 is invalid (OBJ indices start at 1; negative ones count back from the last vertex)"
                            )))
                        }
                        i if i < 0 => usize::try_from(n_defined as i64 + i).map_err(|_| {
                            lines.error(format!(
                                "face {face}: relative vertex index {i} points before the first vertex (only {n_defined} vertices are defined above this line)"
                            ))
                        })?,
                        i => {
                            let vertex = (i - 1) as usize;
                            if vertex >= n_defined {
                                forward.push(ForwardReference {
                                    face,
                                    line: lines.line(),
                                    one_based: i,
                                });
                            }
                            vertex
                        }
                    };
                    polygon.push(vertex);
                }
                mesh.push_polygon(&polygon, place)?;
            }
            _ => {}
        }
    }

    let n_vertices = mesh.n_vertices();
    if let Some(bad) = forward.iter().find(|r| r.one_based as usize > n_vertices) {
        return Err(MeshError::Parse {
            path: mesh.path().to_path_buf(),
            line: bad.line,
            message: format!(
                "face {}: vertex {} does not exist (the file defines {n_vertices} vertices; OBJ indices are 1-based)",
                bad.face, bad.one_based
            ),
        });
    }
    let unit_colors = mesh.colors_within_unit_interval();
    mesh.finish(unit_colors)
}

/// Write `mesh` as OBJ: `v x y z` (plus `r g b` in 0-1 when `colors` is
/// given; its length was checked by the caller) and 1-based `f a b c`.
/// Numbers use the shortest representation that parses back to the same f64.
pub(crate) fn write_obj(
    out: &mut dyn Write,
    mesh: &TriMesh,
    colors: Option<&[[u8; 3]]>,
) -> std::io::Result<()> {
    for (vertex, [x, y, z]) in mesh.vertices().iter().enumerate() {
        match colors {
            Some(colors) => {
                let [r, g, b] = colors[vertex].map(|c| f64::from(c) / 255.0);
                writeln!(out, "v {x:?} {y:?} {z:?} {r:?} {g:?} {b:?}")?
            }
            None => writeln!(out, "v {x:?} {y:?} {z:?}")?,
        }
    }
    for [a, b, c] in mesh.faces() {
        writeln!(out, "f {} {} {}", a + 1, b + 1, c + 1)?;
    }
    Ok(())
}
