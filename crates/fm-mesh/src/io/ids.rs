//! Id files: the one reader and writer of every text file of vertex ids.
//!
//! - pair files: lines `i j` (landmarks: source vertex i <-> target vertex
//!   j; sparse ground truth), [`read_pairs`] / [`parse_pairs`];
//! - map files: one id per line, a line per vertex of the map's domain
//!   (`src_to_tgt.txt`), [`read_map`] / [`parse_map`] / [`write_map`];
//! - `.vts` files: 1-based ids, one per line ([`read_vts`] /
//!   [`parse_vts`]), and raw id columns ([`read_column`]);
//! - per-vertex values one per line ([`write_lines`]) and dense matrices
//!   with a `#` header ([`write_matrix`], `fmap_12.txt`).
//!
//! One comment rule everywhere: `#` starts a comment that runs to the end
//! of the line, and lines left blank are skipped. Ids are 0- or 1-based as
//! the caller says ([`IdBase`]); integral floats (`12.0`, written by some
//! tools) are accepted. Errors name the file and the 1-based line, the id
//! as written and the vertex count of the mesh it must fit. Every writer is
//! atomic ([`crate::io::write_atomic`]).

use crate::io::write_atomic;
use crate::{MeshError, VertexMap};
use ndarray::ArrayView2;
use std::fmt::Write as _;
use std::path::Path;

/// How the ids of a file are counted.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum IdBase {
    /// The first vertex is 0 (maps written by `fm match`).
    Zero,
    /// The first vertex is 1 (`.vts` files, MATLAB exports).
    One,
}

impl IdBase {
    /// `One` when `one_based`, else `Zero`.
    pub fn from_one_based(one_based: bool) -> IdBase {
        if one_based {
            IdBase::One
        } else {
            IdBase::Zero
        }
    }

    /// The id of the first vertex (0 or 1).
    pub fn offset(self) -> i64 {
        match self {
            IdBase::Zero => 0,
            IdBase::One => 1,
        }
    }

    /// `0-based` or `1-based`.
    pub fn name(self) -> &'static str {
        match self {
            IdBase::Zero => "0-based",
            IdBase::One => "1-based",
        }
    }
}

/// The data lines of an id file: `(1-based line number, content)` of every
/// line that is not blank once its `#` comment is removed; content trimmed.
pub fn data_lines(text: &str) -> impl Iterator<Item = (usize, &str)> {
    text.lines().enumerate().filter_map(|(i, raw)| {
        let content = raw.split('#').next().unwrap_or("").trim();
        (!content.is_empty()).then_some((i + 1, content))
    })
}

fn read_text(path: &Path) -> Result<String, MeshError> {
    std::fs::read_to_string(path).map_err(|source| MeshError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// One id as written (integral floats accepted); a parse error names the
/// file and line.
fn parse_id(path: &Path, line: usize, field: &str) -> Result<i64, MeshError> {
    if let Ok(id) = field.parse::<i64>() {
        return Ok(id);
    }
    match field.parse::<f64>() {
        Ok(x) if x.fract() == 0.0 && x.abs() < 9.0e15 => Ok(x as i64),
        _ => Err(MeshError::Parse {
            path: path.to_path_buf(),
            line,
            message: format!("'{field}' is not a vertex id (an integer)"),
        }),
    }
}

/// The rows of a file of `columns` ids per data line: `(line, ids as
/// written)`. `expected` says what a line holds, for the error.
fn parse_rows(
    text: &str,
    path: &Path,
    columns: usize,
    expected: &str,
) -> Result<Vec<(usize, Vec<i64>)>, MeshError> {
    data_lines(text)
        .map(|(line, content)| {
            let fields: Vec<&str> = content.split_whitespace().collect();
            if fields.len() != columns {
                return Err(MeshError::Parse {
                    path: path.to_path_buf(),
                    line,
                    message: format!(
                        "expected {expected}, found {} field(s): '{content}'",
                        fields.len()
                    ),
                });
            }
            let ids = fields
                .iter()
                .map(|f| parse_id(path, line, f))
                .collect::<Result<_, _>>()?;
            Ok((line, ids))
        })
        .collect()
}

/// `id` (as written, counted from `base`) as a 0-based vertex of a mesh of
/// `n_vertices` vertices playing `role` ("source", "target").
fn check_id(
    path: &Path,
    line: usize,
    id: i64,
    base: IdBase,
    n_vertices: usize,
    role: &str,
) -> Result<usize, MeshError> {
    let zero_based = id - base.offset();
    if zero_based >= 0 && (zero_based as u64) < n_vertices as u64 {
        return Ok(zero_based as usize);
    }
    // An id equal to the vertex count in a 0-based file, or 0 in a 1-based
    // one, is the classic off-by-one: say which base the file seems to use.
    let suggest = match base {
        IdBase::Zero if id >= 0 && id as u64 == n_vertices as u64 => Some(IdBase::One),
        IdBase::One if id == 0 => Some(IdBase::Zero),
        _ => None,
    };
    Err(MeshError::IdOutOfRange {
        path: path.to_path_buf(),
        line,
        id,
        role: role.to_string(),
        n_vertices,
        base: base.name(),
        suggest,
    })
}

/// Vertex pairs from the text of a pair file (lines `i j`): `(i, j)` with i
/// a vertex of the source (`n_src` vertices) and j of the target (`n_tgt`),
/// 0-based, in file order, repeats kept. `path` names the file in errors.
pub fn parse_pairs(
    text: &str,
    path: &Path,
    base: IdBase,
    n_src: usize,
    n_tgt: usize,
) -> Result<Vec<(usize, usize)>, MeshError> {
    parse_rows(text, path, 2, "two vertex ids 'i j' (source, target)")?
        .into_iter()
        .map(|(line, ids)| {
            Ok((
                check_id(path, line, ids[0], base, n_src, "source")?,
                check_id(path, line, ids[1], base, n_tgt, "target")?,
            ))
        })
        .collect()
}

/// [`parse_pairs`] of the file at `path` (landmarks, sparse ground truth).
pub fn read_pairs(
    path: &Path,
    base: IdBase,
    n_src: usize,
    n_tgt: usize,
) -> Result<Vec<(usize, usize)>, MeshError> {
    parse_pairs(&read_text(path)?, path, base, n_src, n_tgt)
}

/// A map file: one id per data line, a line per vertex of the map's domain
/// (`n_from` lines, `roles.0` names the domain mesh), each a vertex of the
/// mesh of `n_to` vertices it points into (`roles.1`), e.g. `("source",
/// "target")` for `src_to_tgt.txt`.
pub fn read_map(
    path: &Path,
    base: IdBase,
    n_from: usize,
    n_to: usize,
    roles: (&str, &str),
) -> Result<VertexMap, MeshError> {
    parse_map(&read_text(path)?, path, base, n_from, n_to, roles)
}

/// [`read_map`] of the text of a map file; `path` names the file in errors.
pub fn parse_map(
    text: &str,
    path: &Path,
    base: IdBase,
    n_from: usize,
    n_to: usize,
    roles: (&str, &str),
) -> Result<VertexMap, MeshError> {
    let (domain, image) = roles;
    let rows = parse_rows(text, path, 1, "one vertex id per line")?;
    if rows.len() != n_from {
        return Err(MeshError::IdCount {
            path: path.to_path_buf(),
            found: rows.len(),
            expected: n_from,
            role: domain.to_string(),
        });
    }
    let to = rows
        .into_iter()
        .map(|(line, ids)| check_id(path, line, ids[0], base, n_to, image))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(VertexMap::new(to, n_to)?)
}

/// The ids of a one-column file as written: `(line, id)` per data line.
pub fn read_column(path: &Path) -> Result<Vec<(usize, i64)>, MeshError> {
    parse_column(&read_text(path)?, path)
}

/// [`read_column`] of the text of a file; `path` names the file in errors.
pub fn parse_column(text: &str, path: &Path) -> Result<Vec<(usize, i64)>, MeshError> {
    Ok(parse_rows(text, path, 1, "one vertex id per line")?
        .into_iter()
        .map(|(line, ids)| (line, ids[0]))
        .collect())
}

/// A `.vts` file: 1-based ids, one per line, each a vertex of a mesh of
/// `n_vertices` vertices (`role` names it in errors); any number of lines.
/// Returns 0-based ids in file order.
pub fn read_vts(path: &Path, n_vertices: usize, role: &str) -> Result<Vec<usize>, MeshError> {
    parse_vts(&read_text(path)?, path, n_vertices, role)
}

/// [`read_vts`] of the text of a `.vts` file; `path` names the file in
/// errors.
pub fn parse_vts(
    text: &str,
    path: &Path,
    n_vertices: usize,
    role: &str,
) -> Result<Vec<usize>, MeshError> {
    parse_column(text, path)?
        .into_iter()
        .map(|(line, id)| check_id(path, line, id, IdBase::One, n_vertices, role))
        .collect()
}

/// One value per line (`n` lines for `n` values: map entries, labels).
pub fn lines_text<T: std::fmt::Display>(values: &[T]) -> String {
    let mut text = String::with_capacity(values.len() * 6);
    for v in values {
        let _ = writeln!(text, "{v}");
    }
    text
}

/// Write `values` one per line to `path`, atomically.
pub fn write_lines<T: std::fmt::Display>(path: &Path, values: &[T]) -> Result<(), MeshError> {
    write_text(path, &lines_text(values))
}

/// Write a map file (`map.n_from()` lines, 0-based ids), atomically.
pub fn write_map(path: &Path, map: &VertexMap) -> Result<(), MeshError> {
    write_lines(path, map.as_slice())
}

/// A dense matrix as text: each line of `header` as a `# ` comment line,
/// then one row per line, entries separated by a space, each with 17
/// significant digits (`{:.17e}`: parses back to the same f64).
pub fn matrix_text(header: &str, matrix: ArrayView2<'_, f64>) -> String {
    let mut text = String::new();
    for line in header.lines() {
        let _ = writeln!(text, "# {line}");
    }
    for row in matrix.rows() {
        let cells: Vec<String> = row.iter().map(|v| format!("{v:.17e}")).collect();
        text.push_str(&cells.join(" "));
        text.push('\n');
    }
    text
}

/// Write [`matrix_text`] to `path`, atomically.
pub fn write_matrix(
    path: &Path,
    header: &str,
    matrix: ArrayView2<'_, f64>,
) -> Result<(), MeshError> {
    write_text(path, &matrix_text(header, matrix))
}

/// Write `text` to `path`, atomically.
pub fn write_text(path: &Path, text: &str) -> Result<(), MeshError> {
    write_atomic(path, |out| out.write_all(text.as_bytes()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn file(dir: &Path, name: &str, text: &str) -> std::path::PathBuf {
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        path
    }

    #[test]
    fn one_comment_rule_for_every_format() {
        let text = "# header\n0 1  # inline comment\n\n  \t\n2 3#tight\n";
        let lines: Vec<_> = data_lines(text).collect();
        assert_eq!(lines, vec![(2, "0 1"), (5, "2 3")]);
        let pairs = parse_pairs(text, Path::new("p.txt"), IdBase::Zero, 4, 4).unwrap();
        assert_eq!(pairs, vec![(0, 1), (2, 3)]);
        let one = parse_pairs(text, Path::new("p.txt"), IdBase::One, 4, 4).unwrap_err();
        assert!(
            matches!(
                &one,
                MeshError::IdOutOfRange {
                    line: 2,
                    id: 0,
                    suggest: Some(IdBase::Zero),
                    ..
                }
            ),
            "{one}"
        );
    }

    #[test]
    fn errors_name_the_file_line_role_and_count() {
        let p = Path::new("lm.txt");
        let e = parse_pairs("0 0\n1 1\n2 2636\n", p, IdBase::Zero, 3000, 2636).unwrap_err();
        let msg = e.to_string();
        assert!(msg.contains("lm.txt:3: target vertex 2636"), "{msg}");
        assert!(
            msg.contains("2636 vertices") && msg.contains("1-based"),
            "{msg}"
        );
        let e = parse_pairs("0 0\n1 x\n", p, IdBase::Zero, 3, 3).unwrap_err();
        assert!(e.to_string().contains("lm.txt:2") && e.to_string().contains("'x'"));
        let e = parse_pairs("0 0 0\n", p, IdBase::Zero, 3, 3).unwrap_err();
        assert!(
            e.to_string().contains("lm.txt:1: expected two vertex ids"),
            "{e}"
        );
        let e = parse_pairs("-1 0\n", p, IdBase::Zero, 3, 3).unwrap_err();
        assert!(e.to_string().contains("source vertex -1"), "{e}");
        assert_eq!(
            parse_pairs("1.0 2\n", p, IdBase::Zero, 3, 3).unwrap(),
            [(1, 2)]
        );
    }

    #[test]
    fn maps_round_trip_and_check_their_length() {
        let dir = tempfile::tempdir().unwrap();
        let map = VertexMap::new(vec![2, 0, 1, 1], 3).unwrap();
        let path = dir.path().join("m.txt");
        write_map(&path, &map).unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "2\n0\n1\n1\n");
        let back = read_map(&path, IdBase::Zero, 4, 3, ("source", "target")).unwrap();
        assert_eq!(back, map);
        let e = read_map(&path, IdBase::Zero, 5, 3, ("source", "target")).unwrap_err();
        assert!(
            e.to_string()
                .contains("4 ids but the source mesh has 5 vertices"),
            "{e}"
        );
        let e = read_map(&path, IdBase::Zero, 4, 2, ("source", "target")).unwrap_err();
        assert!(e.to_string().contains("m.txt:1: target vertex 2"), "{e}");
        let one = file(dir.path(), "one.txt", "3\n1\n2\n2\n");
        let shifted = read_map(&one, IdBase::One, 4, 3, ("source", "target")).unwrap();
        assert_eq!(shifted, map);
        let vts = file(dir.path(), "a.vts", "3\n1 # first vertex\n");
        assert_eq!(read_vts(&vts, 3, "source").unwrap(), vec![2, 0]);
        assert!(read_vts(&vts, 2, "source").is_err());
    }

    #[test]
    fn matrices_round_trip_exactly() {
        let m = ndarray::array![[1.0 / 3.0, -2.5e-300], [f64::MAX, 0.0]];
        let text = matrix_text("C_12, 2 x 2\nsecond line", m.view());
        assert!(text.starts_with("# C_12, 2 x 2\n# second line\n"), "{text}");
        let rows: Vec<Vec<f64>> = data_lines(&text)
            .map(|(_, l)| l.split(' ').map(|x| x.parse().unwrap()).collect())
            .collect();
        assert_eq!(rows, vec![vec![1.0 / 3.0, -2.5e-300], vec![f64::MAX, 0.0]]);
    }
}
