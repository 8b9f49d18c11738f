//! The OFF format (Geomview "Object File Format"), read and written by hand.
//!
//! Read: headers `OFF`, `COFF`, `NOFF`, `CNOFF`, `STOFF`... (prefix letters
//! `ST`, `C`, `N` in any combination), counts on the header line or the next
//! one, `#` comments anywhere, blank lines, per-vertex colours (`COFF`: bytes
//! 0-255 or floats 0-1, an optional alpha ignored), polygons split into
//! triangle fans, per-face colours after the indices ignored. One vertex and
//! one face per line. Not supported (clear error): 4D / n-D and binary OFF.

use super::assemble::{MeshBuilder, Place};
use super::lines::Lines;
use super::MeshFile;
use crate::{MeshError, TriMesh};
use std::io::{BufRead, Write};
use std::path::Path;

/// What the header keyword says each vertex line holds after `x y z`.
#[derive(Debug, Clone, Copy, Default)]
struct VertexLayout {
    normals: bool,
    colors: bool,
}

/// Parse an OFF file from `reader`; `path` is only used in error messages.
///
/// Returns the mesh (vertices in file order, #V by 3; faces fan-triangulated,
/// #F by 3, 0-based), for a `COFF` file whose every vertex has a colour one
/// `[r, g, b]` byte triple per vertex, and the faces left out (`3 0 1 1`).
pub fn parse_off<R: BufRead>(reader: R, path: &Path) -> Result<MeshFile, MeshError> {
    let mut lines = Lines::new(reader, path);
    let (layout, n_vertices, n_faces, counts_line) = read_header(&mut lines)?;
    let mut mesh = MeshBuilder::new(path, n_vertices, n_faces);
    let mut float_color_syntax = false;
    let truncated = |lines: &Lines<R>, what: &str, declared: u64, found: usize| {
        MeshError::Truncated {
        path: path.to_path_buf(),
        line: Some(lines.line()),
        message: format!(
            "the header (line {counts_line}) declares {declared} {what}, but the file ends after {found}"
        ),
    }
    };

    for vertex in 0..n_vertices {
        let Some((text, at)) = lines.next_content_line()? else {
            return Err(truncated(&lines, "vertices", n_vertices, vertex as usize));
        };
        let mut tokens = text.split_ascii_whitespace();
        let mut position = [0.0; 3];
        for (axis, slot) in position.iter_mut().enumerate() {
            *slot = match tokens.next() {
                Some(token) => token.parse::<f64>().map_err(|_| {
                    at.error(format!(
                        "vertex {vertex}: expected 3 coordinates, found '{token}'"
                    ))
                })?,
                None => {
                    return Err(at.error(format!(
                        "vertex {vertex}: expected 3 coordinates, found {axis}"
                    )))
                }
            };
        }
        let place = Place::Line(at.line);
        mesh.push_vertex(position, place)?;
        if layout.normals {
            // Normals are recomputed from the faces; skipping them keeps the
            // colour tokens, which follow them, in place.
            tokens.by_ref().take(3).for_each(drop);
        }
        if layout.colors {
            let rgb: Vec<&str> = tokens.by_ref().take(3).collect();
            if rgb.len() == 3 {
                let mut color = [0.0; 3];
                for (slot, token) in color.iter_mut().zip(&rgb) {
                    *slot = token.parse::<f64>().map_err(|_| {
                        at.error(format!(
                            "vertex {vertex}: expected a colour component, found '{token}'"
                        ))
                    })?;
                    float_color_syntax |= token.contains(['.', 'e', 'E']);
                }
                mesh.push_color(color);
            }
        }
    }

    let mut polygon: Vec<usize> = Vec::new();
    for face in 0..n_faces {
        let Some((text, at)) = lines.next_content_line()? else {
            return Err(truncated(&lines, "faces", n_faces, face as usize));
        };
        let place = Place::Line(at.line);
        let mut tokens = text.split_ascii_whitespace();
        let count_token = tokens.next().unwrap_or_default();
        let count: u64 = count_token.parse().map_err(|_| {
            at.error(format!(
                "face {face}: expected the number of vertices of the face, found '{count_token}'"
            ))
        })?;
        // Read the ids before trusting `count`, so a huge count fails on the
        // short line instead of reserving memory.
        polygon.clear();
        for _ in 0..count {
            let Some(token) = tokens.next() else {
                return Err(at.error(format!(
                    "face {face}: declares {count} vertices but lists only {}",
                    polygon.len()
                )));
            };
            let index: i64 = token.parse().map_err(|_| {
                at.error(format!(
                    "face {face}: expected a vertex index, found '{token}'"
                ))
            })?;
            polygon.push(mesh.check_index(index, place)?);
        }
        // Anything after the ids is a per-face colour: ignored.
        mesh.push_polygon(&polygon, place)?;
    }

    let unit_colors = float_color_syntax && mesh.colors_within_unit_interval();
    mesh.finish(unit_colors)
}

/// Read the header keyword and the counts line. Returns the vertex layout,
/// the declared vertex and face counts, and the line holding the counts.
fn read_header<R: BufRead>(
    lines: &mut Lines<R>,
) -> Result<(VertexLayout, u64, u64, usize), MeshError> {
    let Some((first, at)) = lines.next_content_line()? else {
        return Err(MeshError::Format {
            path: lines.path().to_path_buf(),
            message: "the file is empty (an OFF file starts with 'OFF' and the counts \
                      '#vertices #faces #edges')"
                .to_string(),
        });
    };
    let mut tokens = first.split_ascii_whitespace();
    let keyword = tokens.next().unwrap_or_default();
    let (layout, rest): (VertexLayout, Vec<String>) = if keyword.parse::<u64>().is_ok() {
        // No keyword: some writers start directly with the counts.
        (
            VertexLayout::default(),
            first.split_ascii_whitespace().map(String::from).collect(),
        )
    } else {
        let layout = parse_keyword(keyword).map_err(|message| at.error(message))?;
        let rest: Vec<String> = tokens.map(String::from).collect();
        if rest
            .first()
            .is_some_and(|t| t.eq_ignore_ascii_case("BINARY"))
        {
            return Err(
                at.error("binary OFF is not supported; convert the file to ASCII OFF, OBJ or PLY")
            );
        }
        (layout, rest)
    };
    let counts: Vec<String> = if rest.is_empty() {
        match lines.next_content_line()? {
            Some((text, _)) => text.split_ascii_whitespace().map(String::from).collect(),
            None => {
                return Err(MeshError::Truncated {
                    path: lines.path().to_path_buf(),
                    line: Some(lines.line()),
                    message: "the file ends after the header keyword, before the counts \
                              '#vertices #faces #edges'"
                        .to_string(),
                })
            }
        }
    } else {
        rest
    };
    let count = |i: usize, what: &str| -> Result<u64, MeshError> {
        let token = counts.get(i).map(String::as_str).unwrap_or("nothing");
        token.parse::<u64>().map_err(|_| {
            lines.error(format!(
                "expected the number of {what} (a non-negative integer), found '{token}'"
            ))
        })
    };
    let n_vertices = count(0, "vertices")?;
    let n_faces = count(1, "faces")?;
    Ok((layout, n_vertices, n_faces, lines.line()))
}

/// Decode `[ST][C][N]OFF` (prefix letters in any order; `OFF` in any case).
fn parse_keyword(keyword: &str) -> Result<VertexLayout, String> {
    let split = keyword
        .len()
        .checked_sub(3)
        .filter(|&i| keyword.is_char_boundary(i));
    let prefix = match split {
        Some(i) if keyword[i..].eq_ignore_ascii_case("OFF") => &keyword[..i],
        _ => {
            return Err(format!(
                "expected an OFF header ('OFF', 'COFF', 'NOFF', ...), found '{keyword}'"
            ))
        }
    };
    // Geomview's lower-case `n` (n-D) and `4` (4-D) prefixes change the line layout.
    if prefix.contains(['4', 'n']) {
        return Err(format!(
            "'{keyword}': 4-D / n-D OFF is not supported (only 3-D surfaces)"
        ));
    }
    let mut layout = VertexLayout::default();
    let mut rest = prefix;
    while !rest.is_empty() {
        if let Some(r) = rest.strip_prefix("ST") {
            rest = r; // texture coordinates come last on the line: ignored
        } else if let Some(r) = rest.strip_prefix('C') {
            layout.colors = true;
            rest = r;
        } else if let Some(r) = rest.strip_prefix('N') {
            layout.normals = true;
            rest = r;
        } else {
            return Err(format!(
                "'{keyword}': unknown OFF header prefix '{rest}' (expected OFF, COFF, NOFF, CNOFF, STOFF)"
            ));
        }
    }
    Ok(layout)
}

/// Write `mesh` as ASCII OFF (`COFF` with `r g b 255` per vertex when
/// `colors` is given; its length was checked by the caller). Coordinates use
/// the shortest representation that parses back to the same f64.
pub(crate) fn write_off(
    out: &mut dyn Write,
    mesh: &TriMesh,
    colors: Option<&[[u8; 3]]>,
) -> std::io::Result<()> {
    writeln!(out, "{}", if colors.is_some() { "COFF" } else { "OFF" })?;
    writeln!(out, "{} {} 0", mesh.n_vertices(), mesh.n_faces())?;
    for (vertex, [x, y, z]) in mesh.vertices().iter().enumerate() {
        match colors {
            Some(colors) => {
                let [r, g, b] = colors[vertex];
                writeln!(out, "{x:?} {y:?} {z:?} {r} {g} {b} 255")?
            }
            None => writeln!(out, "{x:?} {y:?} {z:?}")?,
        }
    }
    for [a, b, c] in mesh.faces() {
        writeln!(out, "3 {a} {b} {c}")?;
    }
    Ok(())
}
