//! Printing results and messages.
//!
//! Results go to stdout: JSON with `--json`, human text otherwise. Every
//! write goes through [`emit`], so a closed pipe (`fm info x.off | head`)
//! ends the output quietly instead of panicking like `println!` would.
//!
//! Messages go to stderr, filtered by the global `-q` / `-v` flags
//! ([`Verbosity`], set once by `main`): [`note`] for what a normal run tells
//! (a summary line, the files written), [`detail`] for `-v` (timings per
//! stage, preprocessing notes), [`debug`] for `-vv`. Progress bars come from
//! [`progress_bar`] and [`spinner`], hidden with `-q` (and by indicatif
//! itself when stderr is not a terminal). Error messages are not filtered.

use crate::error::CliError;
use indicatif::{ProgressBar, ProgressStyle};
use std::io::Write;
use std::sync::OnceLock;

/// How much goes to stderr.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Verbosity {
    /// `-q`: no progress bar, no message (errors still print).
    Quiet,
    /// The default: progress bars and the notes of a normal run.
    Normal,
    /// `-v`: also timings per stage and preprocessing notes.
    Verbose,
    /// `-vv` (or more): also per-iteration details.
    Debug,
}

impl Verbosity {
    /// From the flags: `-q` wins over any `-v`.
    pub fn from_flags(quiet: bool, verbose: u8) -> Verbosity {
        match (quiet, verbose) {
            (true, _) => Verbosity::Quiet,
            (false, 0) => Verbosity::Normal,
            (false, 1) => Verbosity::Verbose,
            (false, _) => Verbosity::Debug,
        }
    }
}

static VERBOSITY: OnceLock<Verbosity> = OnceLock::new();

/// Set the verbosity of this process (the first call wins).
pub fn set_verbosity(verbosity: Verbosity) {
    let _ = VERBOSITY.set(verbosity);
}

/// The verbosity set by `main` ([`Verbosity::Normal`] if none was).
pub fn verbosity() -> Verbosity {
    VERBOSITY.get().copied().unwrap_or(Verbosity::Normal)
}

/// Whether `-q` was given.
pub fn is_quiet() -> bool {
    verbosity() == Verbosity::Quiet
}

fn message_at(level: Verbosity, text: &str) {
    if verbosity() >= level {
        let mut err = std::io::stderr().lock();
        // A closed stderr loses messages, never results.
        let _ = writeln!(err, "{text}");
    }
}

/// A message of a normal run on stderr (silenced by `-q`).
pub fn note(text: &str) {
    message_at(Verbosity::Normal, text);
}

/// A `-v` message on stderr: timings, preprocessing notes.
pub fn detail(text: &str) {
    message_at(Verbosity::Verbose, text);
}

/// A `-vv` message on stderr.
pub fn debug(text: &str) {
    message_at(Verbosity::Debug, text);
}

/// A progress bar of `total` steps (hidden with `-q`).
pub fn progress_bar(total: u64) -> ProgressBar {
    if is_quiet() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(total);
    bar.set_style(
        ProgressStyle::with_template("{spinner} {msg:28} [{bar:30}] {pos}/{len} {elapsed}")
            .expect("a valid template")
            .progress_chars("=> "),
    );
    bar
}

/// A spinner showing `message` for a stage of unknown length (hidden with
/// `-q`); call `finish_and_clear` when done.
pub fn spinner(message: &str) -> ProgressBar {
    if is_quiet() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new_spinner();
    bar.set_style(
        ProgressStyle::with_template("{spinner} {msg} {elapsed}").expect("a valid template"),
    );
    bar.set_message(message.to_string());
    bar.enable_steady_tick(std::time::Duration::from_millis(200));
    bar
}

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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quiet_wins_and_each_v_adds_a_level() {
        assert_eq!(Verbosity::from_flags(true, 2), Verbosity::Quiet);
        assert_eq!(Verbosity::from_flags(false, 0), Verbosity::Normal);
        assert_eq!(Verbosity::from_flags(false, 1), Verbosity::Verbose);
        assert_eq!(Verbosity::from_flags(false, 5), Verbosity::Debug);
        assert!(Verbosity::Quiet < Verbosity::Normal && Verbosity::Verbose < Verbosity::Debug);
    }
}
