//! The field files of `fm transfer`: one row of numbers per vertex, read
//! with the comment rule of every id file (`fm_mesh::io::ids`), written one
//! row per target vertex.

use crate::error::CliError;
use ndarray::Array2;
use std::fmt::Write as _;
use std::path::Path;

/// A field read from a file: continuous rows, or labels.
pub(super) enum Field {
    Continuous(Array2<f64>),
    Labels(Vec<i64>),
}

/// A transferred field: continuous rows (NaN = missing), or labels.
pub(super) enum Transferred {
    Continuous(Array2<f64>),
    Labels(Vec<Option<i64>>),
}

/// Read the field file: `n_rows` data rows of equally many numbers. `kind`:
/// auto, labels or continuous.
pub(super) fn read_field(path: &Path, n_rows: usize, kind: &str) -> Result<Field, CliError> {
    let text = std::fs::read_to_string(path).map_err(|source| CliError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let at = |line: usize, message: String| {
        CliError::Input(format!("{}:{line}: {message}", path.display()))
    };
    let mut values = Vec::new();
    let mut all_integers = true;
    let mut n_cols = None;
    let mut n_read = 0;
    // The comment rule of every id file (`#` to the end of the line).
    for (line, content) in fm_mesh::io::ids::data_lines(&text) {
        let tokens: Vec<&str> = content.split_whitespace().collect();
        match n_cols {
            None => n_cols = Some(tokens.len()),
            Some(n) if n != tokens.len() => {
                return Err(at(
                    line,
                    format!(
                        "{} values, but the first row has {n}: every row needs the same number of columns",
                        tokens.len()
                    ),
                ))
            }
            Some(_) => {}
        }
        for token in tokens {
            let value: f64 = token
                .parse()
                .map_err(|_| at(line, format!("'{token}' is not a number")))?;
            all_integers &= token.parse::<i64>().is_ok();
            values.push((line, token, value));
        }
        n_read += 1;
    }
    let n_cols = n_cols.unwrap_or(0);
    if n_read != n_rows {
        return Err(CliError::Input(format!(
            "{}: {n_read} rows, but the source mesh has {n_rows} vertices (the field needs one row per source vertex)",
            path.display()
        )));
    }
    let as_labels = match kind {
        "labels" => true,
        "continuous" => false,
        _ => n_cols == 1 && all_integers,
    };
    if as_labels {
        if n_cols != 1 {
            return Err(CliError::Input(format!(
                "{}: labels need one column, but the rows have {n_cols}",
                path.display()
            )));
        }
        let labels = values
            .iter()
            .map(|&(line, token, _)| {
                token.parse::<i64>().map_err(|_| {
                    at(
                        line,
                        format!("'{token}' is not an integer label (--kind labels)"),
                    )
                })
            })
            .collect::<Result<Vec<_>, _>>()?;
        return Ok(Field::Labels(labels));
    }
    let flat: Vec<f64> = values.iter().map(|&(_, _, v)| v).collect();
    let field = Array2::from_shape_vec((n_rows, n_cols), flat)
        .expect("every row has n_cols values, checked while reading");
    Ok(Field::Continuous(field))
}

/// One row per target vertex; shortest round-trip decimals; `nan` for a
/// missing value.
pub(super) fn format_field(out: &Transferred) -> String {
    let mut text = String::new();
    match out {
        Transferred::Continuous(f) => {
            for row in f.rows() {
                for (k, v) in row.iter().enumerate() {
                    if k > 0 {
                        text.push(' ');
                    }
                    if v.is_nan() {
                        text.push_str("nan");
                    } else {
                        // Debug: shortest round-trip digits, exponent form for
                        // very large or small values.
                        let _ = write!(text, "{v:?}");
                    }
                }
                text.push('\n');
            }
        }
        Transferred::Labels(labels) => {
            for label in labels {
                match label {
                    Some(l) => {
                        let _ = writeln!(text, "{l}");
                    }
                    None => text.push_str("nan\n"),
                }
            }
        }
    }
    text
}
