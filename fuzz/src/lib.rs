//! Coverage-guided fuzzing of every reader (docs/robustness.md): the
//! targets' bodies ([`targets`]) and their seed corpus ([`seeds`]). Both
//! files are also compiled into the main workspace's `tests/fuzz_corpus.rs`,
//! which replays the seeds and the kept crash inputs in CI without
//! libFuzzer.

pub mod seeds;
pub mod targets;
