//! Printing results: JSON on stdout with `--json`, human text otherwise.

use crate::error::CliError;

/// Print a JSON value on stdout, pretty, newline-terminated.
pub fn print_json(value: &serde_json::Value) -> Result<(), CliError> {
    let text = serde_json::to_string_pretty(value).expect("JSON values always serialize");
    println!("{text}");
    Ok(())
}
