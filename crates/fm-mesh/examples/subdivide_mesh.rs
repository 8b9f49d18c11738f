//! Write a mesh subdivided `LEVELS` times (midpoint, 1 -> 4 triangles;
//! original vertex ids first, so `.vts` ground truth and landmark files of
//! the input stay valid for the output).
//!
//! ```text
//! cargo run --release -p fm-mesh --example subdivide_mesh -- IN.off LEVELS OUT.off
//! ```

use fm_mesh::io::{read_mesh, write_mesh};
use fm_mesh::subdivide::midpoint_subdivide;
use std::path::PathBuf;
use std::process::ExitCode;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [input, levels, output] = args.as_slice() else {
        eprintln!("usage: subdivide_mesh IN.off LEVELS OUT.off");
        return ExitCode::from(2);
    };
    let Ok(levels) = levels.parse::<usize>() else {
        eprintln!("subdivide_mesh: LEVELS must be a whole number, got '{levels}'");
        return ExitCode::from(2);
    };
    let run = || -> Result<(usize, usize), fm_mesh::MeshError> {
        let fine = midpoint_subdivide(&read_mesh(&PathBuf::from(input))?, levels)?;
        write_mesh(&PathBuf::from(output), &fine, None)?;
        Ok((fine.n_vertices(), fine.n_faces()))
    };
    match run() {
        Ok((v, f)) => {
            println!("{output}: {v} vertices, {f} faces");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("subdivide_mesh: {e}");
            ExitCode::FAILURE
        }
    }
}
