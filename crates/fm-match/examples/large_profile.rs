//! Per-stage CPU seconds and peak memory of a landmark match, for the
//! large-mesh measurements of docs/performance.md.
//!
//! ```text
//! RAYON_NUM_THREADS=1 cargo run --release -p fm-match --example large_profile -- \
//!     SRC.off TGT.off LANDMARKS.txt [PRESET] [OUT_DIR]
//! ```
//! Prints one line per stage: CPU seconds (user + system of the whole
//! process, so it is meaningful on a loaded machine), wall seconds, and the
//! peak resident memory so far (VmHWM). Writes `src_to_tgt.txt` into OUT_DIR.

use fm_match::{init, solve, Shape, ShapeOptions, SolverConfig};
use fm_mesh::io::read_mesh;
use std::path::Path;
use std::time::Instant;

/// User + system CPU seconds of this process (`/proc/self/stat`, 100 Hz ticks).
fn cpu_seconds() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    let after_name = stat.rsplit(')').next().unwrap_or("");
    let fields: Vec<&str> = after_name.split_whitespace().collect();
    let tick = |i: usize| {
        fields
            .get(i)
            .and_then(|f| f.parse::<f64>().ok())
            .unwrap_or(0.0)
    };
    (tick(11) + tick(12)) / 100.0
}

/// Peak resident set size in MB (`VmHWM` of `/proc/self/status`).
fn peak_mb() -> f64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<f64>().ok())
        .map_or(0.0, |kb| kb / 1024.0)
}

struct Stages {
    cpu: f64,
    wall: Instant,
}

impl Stages {
    fn lap(&mut self, name: &str) {
        let cpu = cpu_seconds();
        eprintln!(
            "{name:<24} cpu {:8.2} s  wall {:8.2} s  peak {:8.0} MB",
            cpu - self.cpu,
            self.wall.elapsed().as_secs_f64(),
            peak_mb()
        );
        self.cpu = cpu;
        self.wall = Instant::now();
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.len() < 3 {
        eprintln!("usage: large_profile SRC TGT LANDMARKS [PRESET] [OUT_DIR]");
        std::process::exit(2);
    }
    let preset = args.get(3).map_or("dirichlet", String::as_str);
    let mut stages = Stages {
        cpu: cpu_seconds(),
        wall: Instant::now(),
    };
    let (m1, m2) = (
        read_mesh(Path::new(&args[0]))?,
        read_mesh(Path::new(&args[1]))?,
    );
    stages.lap("read");
    let opts = ShapeOptions::default();
    let s1 = Shape::new(m1, &opts)?;
    stages.lap("shape 1 (lap + basis)");
    let s2 = Shape::new(m2, &opts)?;
    stages.lap("shape 2 (lap + basis)");
    let landmarks: Vec<(usize, usize)> = std::fs::read_to_string(&args[2])?
        .lines()
        .filter_map(|l| {
            let mut it = l.split_whitespace().map(|x| x.parse().ok());
            Some((
                s1.processed_vertex(it.next()??)?,
                s2.processed_vertex(it.next()??)?,
            ))
        })
        .collect();
    let start = init::from_landmarks(&s1, &s2, &landmarks, &Default::default())?;
    stages.lap("init (landmarks)");
    let result = solve(
        &s1,
        &s2,
        &start,
        &SolverConfig::preset(preset)?,
        &mut |_| {},
    )?;
    stages.lap(&format!("solve ({preset})"));
    if let Some(dir) = args.get(4) {
        std::fs::create_dir_all(dir)?;
        let map = s1.map_to_original(&result.p2p_12, &s2)?;
        let text: String = map.iter().map(|j| format!("{j}\n")).collect();
        std::fs::write(Path::new(dir).join("src_to_tgt.txt"), text)?;
        stages.lap("write");
    }
    Ok(())
}
