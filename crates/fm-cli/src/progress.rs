//! [`BarProgress`]: the library's [`Progress`] reports drawn as an
//! indicatif bar on stderr (hidden with `-q`), with the solver's energies
//! per iteration at `-vv`.

use crate::output;
use fm_match::{IterationRecord, Progress, Stage};
use indicatif::ProgressBar;

/// A progress bar over a match's iterations, its message naming the stage.
pub struct BarProgress {
    bar: ProgressBar,
    /// The preset, named in the bar's message while solving.
    preset: String,
    /// The command, prefixed to `-vv` lines ("fm match").
    command: &'static str,
}

impl BarProgress {
    /// A bar for a match with `preset` of `steps` iterations (the solver's
    /// own count replaces it when the solve starts).
    pub fn new(command: &'static str, preset: &str, steps: usize) -> BarProgress {
        let bar = output::progress_bar(steps as u64);
        bar.enable_steady_tick(std::time::Duration::from_millis(200));
        BarProgress {
            bar,
            preset: preset.to_string(),
            command,
        }
    }

    /// Remove the bar from the terminal.
    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

impl Progress for BarProgress {
    fn stage_started(&mut self, stage: Stage, steps: Option<usize>) {
        match stage {
            Stage::Read => self.bar.set_message("reading the meshes"),
            Stage::Shapes => self.bar.set_message("Laplacian and eigenbasis"),
            Stage::Init => self.bar.set_message("initial maps"),
            Stage::Solve => {
                if let Some(steps) = steps {
                    self.bar.set_length(steps as u64);
                }
                self.bar.set_message(self.preset.clone());
            }
            Stage::Lift => self.bar.set_message("dense maps from the reduced ones"),
        }
    }

    fn iteration(&mut self, r: &IterationRecord) {
        self.bar.set_message(format!("{} k={}", self.preset, r.k));
        self.bar.inc(1);
        if output::verbosity() >= output::Verbosity::Debug {
            let energies: Vec<String> = r
                .energies
                .iter()
                .map(|(n, e)| format!("{n}={e:.6e}"))
                .collect();
            let line = format!(
                "{}: k={} outer {} inner {}: {} ({:.3} s)",
                self.command,
                r.k,
                r.outer,
                r.inner,
                energies.join(" "),
                r.seconds
            );
            self.bar.suspend(|| output::debug(&line));
        }
    }
}
