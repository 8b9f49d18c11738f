//! Numbered, comment-stripped lines of a text mesh file (OFF, OBJ).

use crate::MeshError;
use std::io::BufRead;
use std::path::{Path, PathBuf};

/// Reads a text file line by line, keeping the 1-based line number for error
/// messages. Bytes after `#` are a comment and are dropped *before* UTF-8
/// decoding, so a Latin-1 comment does not make an otherwise valid file fail.
pub(crate) struct Lines<R> {
    reader: R,
    path: PathBuf,
    raw: Vec<u8>,
    text: String,
    line: usize,
}

impl<R: BufRead> Lines<R> {
    pub(crate) fn new(reader: R, path: &Path) -> Self {
        Lines {
            reader,
            path: path.to_path_buf(),
            raw: Vec::new(),
            text: String::new(),
            line: 0,
        }
    }

    /// The next line without its comment and surrounding white space (possibly
    /// empty), or `None` at the end of the file.
    pub(crate) fn next_line(&mut self) -> Result<Option<&str>, MeshError> {
        self.raw.clear();
        let n_read = self
            .reader
            .read_until(b'\n', &mut self.raw)
            .map_err(|source| MeshError::Io {
                path: self.path.clone(),
                source,
            })?;
        if n_read == 0 {
            return Ok(None);
        }
        self.line += 1;
        let content = match self.raw.iter().position(|&b| b == b'#') {
            Some(hash) => &self.raw[..hash],
            None => &self.raw[..],
        };
        let decoded = std::str::from_utf8(content).map_err(|_| MeshError::Parse {
            path: self.path.clone(),
            line: self.line,
            message: "the line is not UTF-8 text (is this a binary file with a text extension?)"
                .to_string(),
        })?;
        self.text.clear();
        self.text.push_str(decoded.trim());
        Ok(Some(&self.text))
    }

    /// The next line that is not blank or only a comment, with where it is,
    /// or `None` at the end.
    pub(crate) fn next_content_line(&mut self) -> Result<Option<(&str, At<'_>)>, MeshError> {
        loop {
            match self.next_line()? {
                None => return Ok(None),
                Some("") => continue,
                Some(_) => {
                    let at = At {
                        path: &self.path,
                        line: self.line,
                    };
                    return Ok(Some((&self.text, at)));
                }
            }
        }
    }

    /// The 1-based number of the line returned last (0 before the first).
    pub(crate) fn line(&self) -> usize {
        self.line
    }

    pub(crate) fn path(&self) -> &Path {
        &self.path
    }

    /// A syntax error at the current line.
    pub(crate) fn error(&self, message: impl Into<String>) -> MeshError {
        MeshError::Parse {
            path: self.path.clone(),
            line: self.line,
            message: message.into(),
        }
    }
}

/// A line of a file, for errors raised while its text is still borrowed.
#[derive(Debug, Clone, Copy)]
pub(crate) struct At<'a> {
    pub(crate) path: &'a Path,
    pub(crate) line: usize,
}

impl At<'_> {
    /// A syntax error at this line.
    pub(crate) fn error(&self, message: impl Into<String>) -> MeshError {
        MeshError::Parse {
            path: self.path.to_path_buf(),
            line: self.line,
            message: message.into(),
        }
    }
}
