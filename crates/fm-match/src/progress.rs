//! [`Progress`]: how a match reports what it is doing and learns that it
//! should stop. The library prints nothing; the `fm` tool draws progress
//! bars from these calls, the Python package checks for Ctrl-C in
//! [`Progress::cancelled`].
//!
//! A closure `FnMut(&IterationRecord)` is a [`Progress`] that only sees the
//! iterations and never cancels (`solve(.., &mut |r: &IterationRecord|
//! println!("{}", r.k))`: the argument's type must be written);
//! [`NoProgress`] ignores everything.

use crate::solver::IterationRecord;

/// A stage of one match, in the order [`crate::pipeline::Matcher::run`] goes
/// through them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Stage {
    /// Reading the two mesh files.
    Read,
    /// Preprocessing, Laplacians and bases of both shapes (in parallel).
    Shapes,
    /// The initial maps.
    Init,
    /// The solver's iterations (one [`Progress::iteration`] call each).
    Solve,
    /// The large-mesh path only: the dense maps from the reduced ones.
    Lift,
}

impl Stage {
    /// A short lower-case name for messages ("read", "shapes", "init",
    /// "solve", "lift").
    pub fn name(self) -> &'static str {
        match self {
            Stage::Read => "read",
            Stage::Shapes => "shapes",
            Stage::Init => "init",
            Stage::Solve => "solve",
            Stage::Lift => "lift",
        }
    }
}

/// Receives progress reports; every method has a do-nothing default.
///
/// Calls come from the thread that runs the match, in order:
/// `stage_started(s)`, then for [`Stage::Solve`] one `iteration` per inner
/// iteration, then `stage_finished(s)`. [`Progress::cancelled`] is asked
/// between stages and between iterations; once it returns true the match
/// stops with [`crate::MatchError::Cancelled`] (nothing is written).
///
/// `Send`, so that a match can run inside a rayon pool of its own
/// ([`crate::pipeline::MatchOptions::threads`]).
pub trait Progress: Send {
    /// Stage `stage` begins; `steps` is its number of reports when known
    /// (the solver's iteration count), for a bar's length.
    fn stage_started(&mut self, stage: Stage, steps: Option<usize>) {
        let _ = (stage, steps);
    }

    /// Stage `stage` ended after `seconds` (wall).
    fn stage_finished(&mut self, stage: Stage, seconds: f64) {
        let _ = (stage, seconds);
    }

    /// One inner iteration of the solver finished.
    fn iteration(&mut self, record: &IterationRecord) {
        let _ = record;
    }

    /// Whether the caller wants the match to stop (Ctrl-C, SIGTERM).
    fn cancelled(&self) -> bool {
        false
    }
}

/// A [`Progress`] that ignores every report and never cancels.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoProgress;

impl Progress for NoProgress {}

impl<F: FnMut(&IterationRecord) + Send> Progress for F {
    fn iteration(&mut self, record: &IterationRecord) {
        self(record)
    }
}
