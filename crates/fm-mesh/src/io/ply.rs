//! The PLY format: ASCII, binary little endian and binary big endian.
//!
//! Reading uses `ply-rs-bw` for the header and for decoding one element at a
//! time (so we keep our own line / element numbers and never hold per-vertex
//! property maps). Read: `vertex` with scalar `x y z` (any numeric type) and
//! optional `red green blue` (uchar, other ints, or floats in 0-1); `face` with
//! a list `vertex_indices` or `vertex_index` of any integer type, polygons
//! split into triangle fans; other elements and properties skipped.
//! Writing is done by hand (the format is a few lines of header).

use super::assemble::{MeshBuilder, Place};
use super::MeshFile;
use crate::{MeshError, TriMesh};
use ply_rs_bw::parser::{ParseError, Parser, Reader};
use ply_rs_bw::ply::{
    ElementDef, Encoding, Property, PropertyAccess, PropertyAccessResult, PropertyType, ScalarType,
};
use std::io::{Cursor, ErrorKind, Write};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::Path;

/// How the payload of a PLY file is encoded.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PlyEncoding {
    /// Human-readable numbers, one element per line.
    Ascii,
    /// Binary, least significant byte first (what most tools write).
    #[default]
    BinaryLittleEndian,
    /// Binary, most significant byte first.
    BinaryBigEndian,
}

/// Parse a PLY file held in memory; `path` is only used in error messages.
///
/// Returns the mesh (vertices in file order, #V by 3; faces fan-triangulated,
/// #F by 3, 0-based), when the vertices have `red green blue` one
/// `[r, g, b]` byte triple per vertex, and the faces left out (a list
/// `3 0 1 1`). Never panics, whatever the bytes.
pub fn parse_ply(bytes: &[u8], path: &Path) -> Result<MeshFile, MeshError> {
    // The header is validated before any payload is decoded, and ply-rs-bw
    // caps its own reservations; this guard is the last resort should the
    // third-party decoder still panic on some byte pattern.
    catch_unwind(AssertUnwindSafe(|| parse_ply_checked(bytes, path))).unwrap_or_else(|_| {
        Err(MeshError::Format {
            path: path.to_path_buf(),
            message: "the PLY decoder failed on this file: it is malformed".to_string(),
        })
    })
}

/// What of the header we use, checked before reading the payload.
struct Layout {
    has_colors: bool,
}

fn parse_ply_checked(bytes: &[u8], path: &Path) -> Result<MeshFile, MeshError> {
    let format_error = |message: String| MeshError::Format {
        path: path.to_path_buf(),
        message,
    };
    if !bytes.starts_with(b"ply") {
        return Err(format_error(if bytes.is_empty() {
            "the file is empty (a PLY file starts with the line 'ply')".to_string()
        } else {
            "not a PLY file: it does not start with the line 'ply'".to_string()
        }));
    }
    let mut cursor = Cursor::new(bytes);
    let (header, first_payload_line) = {
        let mut reader = Reader::new(&mut cursor);
        let header = Parser::<Skip>::new()
            .read_header(&mut reader)
            .map_err(|e| ply_error(path, e, None))?;
        (header, reader.line())
    };
    let payload_start = cursor.position() as usize;
    let layout = check_header(
        &header.elements,
        header.encoding,
        bytes.len() - payload_start,
    )
    .map_err(|(truncated, message)| {
        if truncated {
            MeshError::Truncated {
                path: path.to_path_buf(),
                line: None,
                message,
            }
        } else {
            format_error(message)
        }
    })?;

    let count_of = |name: &str| header.elements.get(name).map_or(0, |e| e.count as u64);
    let mut mesh = MeshBuilder::new(path, count_of("vertex"), count_of("face"));
    let mut payload = PayloadReader {
        path,
        cursor,
        encoding: header.encoding,
        line: first_payload_line.saturating_sub(1),
    };
    let vertex_parser = Parser::<PlyVertex>::new();
    let face_parser = Parser::<PlyFace>::new();
    let skip_parser = Parser::<Skip>::new();
    let mut polygon: Vec<usize> = Vec::new();
    for (name, element) in &header.elements {
        for index in 0..element.count {
            match name.as_str() {
                "vertex" => {
                    let (vertex, place) = payload.read(&vertex_parser, element, index)?;
                    mesh.push_vertex(vertex.position, place)?;
                    if layout.has_colors {
                        mesh.push_color(vertex.rgb);
                    }
                }
                "face" => {
                    let (face, place) = payload.read(&face_parser, element, index)?;
                    polygon.clear();
                    for &id in &face.indices {
                        polygon.push(mesh.check_index(id, place)?);
                    }
                    mesh.push_polygon(&polygon, place)?;
                }
                _ => {
                    payload.read(&skip_parser, element, index)?;
                }
            }
        }
    }
    // Colours were converted to 0-255 per property type while decoding.
    mesh.finish(false)
}

/// Check the header describes a mesh we can read, and that the declared
/// counts fit in the bytes present, so that a header claiming billions of
/// elements fails here, before any decoding loop. The error flag is `true`
/// when the file is too short (truncated) rather than malformed.
fn check_header(
    elements: &ply_rs_bw::ply::KeyMap<ElementDef>,
    encoding: Encoding,
    payload_bytes: usize,
) -> Result<Layout, (bool, String)> {
    let malformed = |message: String| (false, message);
    let Some(vertex) = elements.get("vertex") else {
        return Err(malformed(
            "the header declares no 'element vertex'".to_string(),
        ));
    };
    let scalar = |element: &ElementDef, name: &str| {
        matches!(
            element.properties.get(name).map(|p| &p.data_type),
            Some(PropertyType::Scalar(_))
        )
    };
    for axis in ["x", "y", "z"] {
        if !scalar(vertex, axis) {
            return Err(malformed(format!(
                "the vertex element has no scalar property '{axis}' (need 'property float {axis}' or 'property double {axis}')"
            )));
        }
    }
    let has_colors = ["red", "green", "blue"].iter().all(|c| scalar(vertex, c));

    let names: Vec<&String> = elements.keys().collect();
    if let Some(face) = elements.get("face") {
        let list = ["vertex_indices", "vertex_index"]
            .iter()
            .find_map(|name| face.properties.get(*name));
        match list.map(|p| &p.data_type) {
            Some(PropertyType::List(_, item)) if is_integer(item) => {}
            Some(PropertyType::List(_, item)) => {
                return Err(malformed(format!(
                    "the face vertex list holds {item:?} values; vertex indices must be integers"
                )))
            }
            _ => {
                return Err(malformed(
                    "the face element has no list property 'vertex_indices' (or 'vertex_index')"
                        .to_string(),
                ))
            }
        }
        let position = |n: &str| names.iter().position(|k| k.as_str() == n);
        if position("face") < position("vertex") {
            return Err(malformed(
                "the face element comes before the vertex element; vertices must come first"
                    .to_string(),
            ));
        }
    }

    // Lower bound of the payload size: every element is at least one byte in
    // ASCII (a line), and in binary at least its scalars and list counts.
    let mut needed: u128 = 0;
    for (name, element) in elements {
        if element.count > 0 && element.properties.is_empty() {
            return Err(malformed(format!(
                "element '{name}' declares {} items but no properties",
                element.count
            )));
        }
        let min_bytes: u128 = match encoding {
            Encoding::Ascii => 1,
            _ => element
                .properties
                .values()
                .map(|p| match &p.data_type {
                    PropertyType::Scalar(t) | PropertyType::List(t, _) => scalar_size(t) as u128,
                })
                .sum(),
        };
        needed += min_bytes * element.count as u128;
    }
    // The last ASCII line may lack its newline.
    let slack = u128::from(encoding == Encoding::Ascii);
    if needed > payload_bytes as u128 + slack {
        let counts: Vec<String> = elements
            .iter()
            .map(|(name, e)| format!("{} '{name}' elements", e.count))
            .collect();
        return Err((
            true,
            format!(
                "the header declares {} (at least {needed} bytes of data), but only {payload_bytes} bytes follow it",
                counts.join(", ")
            ),
        ));
    }
    Ok(Layout { has_colors })
}

fn is_integer(t: &ScalarType) -> bool {
    !matches!(t, ScalarType::Float | ScalarType::Double)
}

fn scalar_size(t: &ScalarType) -> usize {
    match t {
        ScalarType::Char | ScalarType::UChar => 1,
        ScalarType::Short | ScalarType::UShort => 2,
        ScalarType::Int | ScalarType::UInt | ScalarType::Float => 4,
        ScalarType::Double => 8,
    }
}

/// A ply-rs-bw error message on one line, without its own "Line n:" prefix
/// (we report the line ourselves).
fn flatten(error: &ParseError) -> String {
    let text = error.to_string();
    let text = match error.line() {
        Some(line) => text
            .strip_prefix(&format!("Line {line}: "))
            .unwrap_or(&text)
            .to_string(),
        None => text,
    };
    text.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// A ply-rs-bw error as ours, located at its line when it has one.
fn ply_error(path: &Path, error: ParseError, context: Option<String>) -> MeshError {
    let message = match context {
        Some(context) => format!("{context}: {}", flatten(&error)),
        None => flatten(&error),
    };
    match error.line() {
        Some(line) => MeshError::Parse {
            path: path.to_path_buf(),
            line,
            message,
        },
        None => MeshError::Format {
            path: path.to_path_buf(),
            message,
        },
    }
}

/// Decodes payload elements one at a time, tracking the line (ASCII).
struct PayloadReader<'a> {
    path: &'a Path,
    cursor: Cursor<&'a [u8]>,
    encoding: Encoding,
    /// Last line consumed (1-based), ASCII only.
    line: usize,
}

impl<'a> PayloadReader<'a> {
    /// Decode item `index` of `element`.
    fn read<E: PropertyAccess>(
        &mut self,
        parser: &Parser<E>,
        element: &ElementDef,
        index: usize,
    ) -> Result<(E, Place), MeshError> {
        let what = format!("{} {index}", element.name);
        let truncated = |line: Option<usize>| MeshError::Truncated {
            path: self.path.to_path_buf(),
            line,
            message: format!(
                "the header declares {} {} elements, but the file ends after {index}",
                element.count, element.name
            ),
        };
        match self.encoding {
            Encoding::Ascii => {
                let text = loop {
                    let all: &'a [u8] = self.cursor.get_ref();
                    let rest = &all[self.cursor.position() as usize..];
                    if rest.is_empty() {
                        return Err(truncated(Some(self.line)));
                    }
                    let end = rest
                        .iter()
                        .position(|&b| b == b'\n')
                        .map_or(rest.len(), |i| i + 1);
                    self.cursor
                        .set_position(self.cursor.position() + end as u64);
                    self.line += 1;
                    let text = std::str::from_utf8(&rest[..end]).map_err(|_| MeshError::Parse {
                        path: self.path.to_path_buf(),
                        line: self.line,
                        message: format!("{what}: the line is not ASCII text"),
                    })?;
                    if !text.trim().is_empty() {
                        break text.trim();
                    }
                };
                let item =
                    parser
                        .read_ascii_element(text, element)
                        .map_err(|e| MeshError::Parse {
                            path: self.path.to_path_buf(),
                            line: self.line,
                            message: format!("{what}: {}", flatten(&e)),
                        })?;
                Ok((item, Place::Line(self.line)))
            }
            encoding => {
                let item = if encoding == Encoding::BinaryBigEndian {
                    parser.read_big_endian_element(&mut self.cursor, element)
                } else {
                    parser.read_little_endian_element(&mut self.cursor, element)
                };
                match item {
                    Ok(item) => Ok((item, Place::Binary)),
                    Err(e) if e.kind() == ErrorKind::UnexpectedEof => Err(truncated(None)),
                    Err(e) => Err(ply_error(self.path, e, Some(what))),
                }
            }
        }
    }
}

/// A PLY element we skip: no storage at all.
struct Skip;

impl PropertyAccess for Skip {
    fn new() -> Self {
        Skip
    }
}

/// The value of a scalar property, and whether it has a floating-point type.
fn scalar_value(property: &Property) -> Option<(f64, bool)> {
    Some(match *property {
        Property::Char(v) => (f64::from(v), false),
        Property::UChar(v) => (f64::from(v), false),
        Property::Short(v) => (f64::from(v), false),
        Property::UShort(v) => (f64::from(v), false),
        Property::Int(v) => (f64::from(v), false),
        Property::UInt(v) => (f64::from(v), false),
        Property::Float(v) => (f64::from(v), true),
        Property::Double(v) => (v, true),
        _ => return None,
    })
}

/// Position and colour (0-255 units) of one PLY vertex.
#[derive(Default)]
struct PlyVertex {
    position: [f64; 3],
    rgb: [f64; 3],
}

impl PropertyAccess for PlyVertex {
    fn new() -> Self {
        PlyVertex::default()
    }

    fn set_property(&mut self, name: &str, property: Property) -> PropertyAccessResult {
        let (slot, is_color) = match name {
            "x" => (&mut self.position[0], false),
            "y" => (&mut self.position[1], false),
            "z" => (&mut self.position[2], false),
            "red" => (&mut self.rgb[0], true),
            "green" => (&mut self.rgb[1], true),
            "blue" => (&mut self.rgb[2], true),
            _ => return PropertyAccessResult::Ignored,
        };
        let Some((value, is_float)) = scalar_value(&property) else {
            return PropertyAccessResult::UnsupportedType;
        };
        // Float colour channels are in 0-1 by convention, integer ones in 0-255.
        *slot = if is_color && is_float {
            value * 255.0
        } else {
            value
        };
        PropertyAccessResult::Set
    }
}

/// The vertex ids of one PLY face.
#[derive(Default)]
struct PlyFace {
    indices: Vec<i64>,
}

impl PropertyAccess for PlyFace {
    fn new() -> Self {
        PlyFace::default()
    }

    fn set_property(&mut self, name: &str, property: Property) -> PropertyAccessResult {
        if name != "vertex_indices" && name != "vertex_index" {
            return PropertyAccessResult::Ignored;
        }
        fn widen<T: Copy + Into<i64>>(values: &[T]) -> Vec<i64> {
            values.iter().map(|&v| v.into()).collect()
        }
        self.indices = match &property {
            Property::ListChar(v) => widen(v),
            Property::ListUChar(v) => widen(v),
            Property::ListShort(v) => widen(v),
            Property::ListUShort(v) => widen(v),
            Property::ListInt(v) => widen(v),
            Property::ListUInt(v) => widen(v),
            _ => return PropertyAccessResult::UnsupportedType,
        };
        PropertyAccessResult::Set
    }
}

/// Write `mesh` as PLY in `encoding`: double `x y z`, uchar `red green blue`
/// when `colors` is given (length checked by the caller), and faces as a
/// `list uchar int vertex_indices`.
pub(crate) fn write_ply_to(
    out: &mut dyn Write,
    mesh: &TriMesh,
    colors: Option<&[[u8; 3]]>,
    encoding: PlyEncoding,
) -> std::io::Result<()> {
    if i32::try_from(mesh.n_vertices()).is_err() {
        return Err(std::io::Error::new(
            ErrorKind::InvalidInput,
            "too many vertices for PLY 'int' vertex indices",
        ));
    }
    let format = match encoding {
        PlyEncoding::Ascii => "ascii",
        PlyEncoding::BinaryLittleEndian => "binary_little_endian",
        PlyEncoding::BinaryBigEndian => "binary_big_endian",
    };
    writeln!(out, "ply\nformat {format} 1.0\ncomment written by fm-mesh")?;
    writeln!(out, "element vertex {}", mesh.n_vertices())?;
    writeln!(
        out,
        "property double x\nproperty double y\nproperty double z"
    )?;
    if colors.is_some() {
        writeln!(
            out,
            "property uchar red\nproperty uchar green\nproperty uchar blue"
        )?;
    }
    writeln!(out, "element face {}", mesh.n_faces())?;
    writeln!(out, "property list uchar int vertex_indices\nend_header")?;

    let big_endian = encoding == PlyEncoding::BinaryBigEndian;
    let f64_bytes = |v: f64| {
        if big_endian {
            v.to_be_bytes()
        } else {
            v.to_le_bytes()
        }
    };
    // In range: n_vertices fits in i32 (checked above).
    let id_bytes = |v: usize| {
        let v = v as i32;
        if big_endian {
            v.to_be_bytes()
        } else {
            v.to_le_bytes()
        }
    };
    for (vertex, [x, y, z]) in mesh.vertices().iter().enumerate() {
        let rgb = colors.map(|c| c[vertex]);
        if encoding == PlyEncoding::Ascii {
            match rgb {
                Some([r, g, b]) => writeln!(out, "{x:?} {y:?} {z:?} {r} {g} {b}")?,
                None => writeln!(out, "{x:?} {y:?} {z:?}")?,
            }
        } else {
            for c in [x, y, z] {
                out.write_all(&f64_bytes(*c))?;
            }
            if let Some(rgb) = rgb {
                out.write_all(&rgb)?;
            }
        }
    }
    for &[a, b, c] in mesh.faces() {
        if encoding == PlyEncoding::Ascii {
            writeln!(out, "3 {a} {b} {c}")?;
        } else {
            out.write_all(&[3])?;
            for v in [a, b, c] {
                out.write_all(&id_bytes(v))?;
            }
        }
    }
    Ok(())
}
