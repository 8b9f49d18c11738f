//! Printing results: JSON on stdout with `--json`, human text otherwise.
//!
//! Everything goes through [`emit`], so a closed pipe (`fm info x.off | head`)
//! ends the output quietly instead of panicking like `println!` would.

use crate::error::CliError;
use std::io::Write;

/// Write `text` to stdout. A closed pipe is not an error.
pub fn emit(text: &str) -> Result<(), CliError> {
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|_| out.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        Err(e) => Err(CliError::Io {
            path: "<stdout>".into(),
            source: e,
        }),
    }
}

/// Print a JSON value on stdout, pretty, newline-terminated.
pub fn print_json(value: &serde_json::Value) -> Result<(), CliError> {
    let mut text = serde_json::to_string_pretty(value).expect("JSON values always serialize");
    text.push('\n');
    emit(&text)
}
