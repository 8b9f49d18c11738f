//! Match two meshes with the smooth Dirichlet method from 5 landmarks and
//! print the source-to-target map (original vertex ids).
//!
//! `cargo run --release -p fm-match --example match_two_meshes -- A.off B.off LANDMARKS.txt`
//! (without arguments: the bundled pair in `fixtures/pair`).

use fm_match::{init, solve, Shape, ShapeOptions, SolverConfig};
use fm_mesh::io::read_mesh;
use std::path::Path;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let fixture = |f: &str| format!("{}/../../fixtures/pair/{f}", env!("CARGO_MANIFEST_DIR"));
    let mut args = std::env::args().skip(1);
    let (a, b, lm) = match (args.next(), args.next(), args.next()) {
        (Some(a), Some(b), Some(l)) => (a, b, l),
        _ => (
            fixture("creature_a.off"),
            fixture("creature_b.off"),
            fixture("landmarks.txt"),
        ),
    };
    let opts = ShapeOptions {
        n_eigen: 100,
        ..Default::default()
    };
    let s1 = Shape::new(read_mesh(Path::new(&a))?, &opts)?;
    let s2 = Shape::new(read_mesh(Path::new(&b))?, &opts)?;
    // Lines "i j": source vertex i <-> target vertex j (0-based, original ids).
    let landmarks: Vec<(usize, usize)> = std::fs::read_to_string(&lm)?
        .lines()
        .filter_map(|l| {
            let mut it = l
                .split('#')
                .next()?
                .split_whitespace()
                .map(|x| x.parse().ok());
            Some((
                s1.processed_vertex(it.next()??)?,
                s2.processed_vertex(it.next()??)?,
            ))
        })
        .collect();
    let start = init::from_landmarks(&s1, &s2, &landmarks, &Default::default())?;
    let result = solve(
        &s1,
        &s2,
        &start,
        &SolverConfig::preset("dirichlet")?,
        &mut |_| {},
    )?;
    let src_to_tgt = s1.map_to_original(&result.p2p_12, &s2)?;
    println!(
        "matched {} source vertices in {:.2} s; first: {:?}",
        src_to_tgt.len(),
        result.seconds,
        &src_to_tgt[..5]
    );
    Ok(())
}
