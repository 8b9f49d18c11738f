//! The fuzz smoke of CI, without libFuzzer or a nightly compiler: every
//! fuzz target's body (`fuzz/src/targets.rs`) runs on its seed corpus
//! (`fuzz/src/seeds.rs`), on every crash input the fuzzer found and we
//! kept (`fixtures/fuzz/TARGET/NAME`), and on a few hundred deterministic
//! mutations of each seed set. The coverage-guided runs (millions of
//! executions per target) are the documented command of
//! docs/robustness.md; they start from the corpus this file writes:
//!
//! ```sh
//! cargo test --test fuzz_corpus -- --ignored write_seed_corpus
//! ```

#[path = "../fuzz/src/seeds.rs"]
mod seeds;
#[path = "../fuzz/src/targets.rs"]
mod targets;

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};

fn repo() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// Run `target` on every input; panics with the inputs that made it panic
/// (each also written to the temporary folder, to replay by hand).
fn run_all(target: &str, inputs: &[(String, Vec<u8>)]) {
    let mut failures = Vec::new();
    for (name, bytes) in inputs {
        if catch_unwind(AssertUnwindSafe(|| targets::run(target, bytes))).is_err() {
            let keep = std::env::temp_dir().join(format!("fmkit-fuzz-failure-{target}-{name}"));
            let _ = std::fs::write(&keep, bytes);
            failures.push(format!("{name} (input saved as {})", keep.display()));
        }
    }
    assert!(
        failures.is_empty(),
        "target {target} panicked on {} of {} inputs: {failures:#?}",
        failures.len(),
        inputs.len()
    );
}

fn seeds_of(target: &str) -> Vec<(String, Vec<u8>)> {
    seeds::seeds(repo())
        .into_iter()
        .filter(|s| s.target == target)
        .map(|s| (s.name, s.bytes))
        .collect()
}

#[test]
fn every_target_runs_on_its_seeds() {
    for target in targets::TARGETS {
        let inputs = seeds_of(target);
        assert!(!inputs.is_empty(), "no seed for target {target}");
        run_all(target, &inputs);
    }
}

#[test]
fn every_kept_crash_input_still_runs() {
    let root = repo().join("fixtures/fuzz");
    for target in targets::TARGETS {
        let Ok(entries) = std::fs::read_dir(root.join(target)) else {
            continue;
        };
        let inputs: Vec<(String, Vec<u8>)> = entries
            .map(|e| e.unwrap().path())
            .map(|p: PathBuf| {
                let name = p.file_name().unwrap().to_string_lossy().into_owned();
                (name, std::fs::read(&p).unwrap())
            })
            .collect();
        run_all(target, &inputs);
    }
}

/// xorshift64*: deterministic, so a failure here replays.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

/// Tokens that reach the readers' edge cases: signs, zero, overflow, huge
/// counts, non-finite numbers, comments, continuations, separators.
const TOKENS: [&[u8]; 16] = [
    b"-1",
    b"0",
    b"4294967296",
    b"18446744073709551616",
    b"-9223372036854775808",
    b"1e308",
    b"nan",
    b"inf",
    b"3.5",
    b" ",
    b"\n",
    b"#",
    b"\\\n",
    b"/",
    b"\xff",
    b"\0",
];

/// One to four random edits of `seed`: a flipped bit, a byte or token
/// inserted, a range deleted or duplicated, the end cut.
fn mutate(rng: &mut Rng, seed: &[u8]) -> Vec<u8> {
    let mut data = seed.to_vec();
    for _ in 0..1 + rng.below(4) {
        let at = rng.below(data.len() + 1);
        match rng.below(5) {
            0 if !data.is_empty() => {
                let i = at.min(data.len() - 1);
                data[i] ^= 1 << rng.below(8);
            }
            1 => {
                let token = TOKENS[rng.below(TOKENS.len())];
                data.splice(at..at, token.iter().copied());
            }
            2 => {
                let end = (at + 1 + rng.below(16)).min(data.len());
                data.drain(at..end);
            }
            3 => {
                let end = (at + 1 + rng.below(64)).min(data.len());
                let copy = data[at..end].to_vec();
                data.splice(at..at, copy);
            }
            _ => data.truncate(at),
        }
    }
    data
}

#[test]
fn mutated_seeds_run() {
    for target in targets::TARGETS {
        let seeds = seeds_of(target);
        let mut rng = Rng(0x9e37_79b9_7f4a_7c15 ^ target.len() as u64);
        let inputs: Vec<(String, Vec<u8>)> = (0..400)
            .map(|i| {
                let (name, seed) = &seeds[i % seeds.len()];
                (format!("{name}.mutant{i}"), mutate(&mut rng, seed))
            })
            .collect();
        run_all(target, &inputs);
    }
}

#[test]
#[ignore = "writes fuzz/corpus/TARGET/ for libFuzzer (docs/robustness.md)"]
fn write_seed_corpus() {
    let corpus = repo().join("fuzz/corpus");
    let all = seeds::seeds(repo());
    for seed in &all {
        let dir = corpus.join(seed.target);
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join(&seed.name), &seed.bytes).unwrap();
    }
    eprintln!("{} seeds written to {}", all.len(), corpus.display());
}
