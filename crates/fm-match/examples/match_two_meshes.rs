//! Match two meshes with the smooth Dirichlet method from landmarks and
//! print the start of the source-to-target map (original vertex ids).
//!
//! `cargo run --release -p fm-match --example match_two_meshes -- A.off B.off LANDMARKS.txt`
//! (without arguments: the bundled pair in `fixtures/pair`).

use fm_match::{InitMethod, MatchOptions, MatchRequest, Matcher, MeshSource, NoProgress};
use fm_mesh::io::{ids, read_mesh, IdBase};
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
    let (mesh_a, mesh_b) = (read_mesh(Path::new(&a))?, read_mesh(Path::new(&b))?);
    // Lines "i j": source vertex i <-> target vertex j (0-based, the files' ids).
    let landmarks = ids::read_pairs(
        Path::new(&lm),
        IdBase::Zero,
        mesh_a.n_vertices(),
        mesh_b.n_vertices(),
    )?;
    let request = MatchRequest {
        source: MeshSource::Mesh {
            mesh: mesh_a,
            name: a,
        },
        target: MeshSource::Mesh {
            mesh: mesh_b,
            name: b,
        },
        init: InitMethod::landmarks(landmarks),
        options: MatchOptions {
            n_eigen: 100,
            ..MatchOptions::default()
        },
    };
    let outcome = Matcher::run(&request, &mut NoProgress)?;
    let src_to_tgt = outcome.src_to_tgt.as_slice();
    println!(
        "matched {} source vertices in {:.2} s; first: {:?}",
        src_to_tgt.len(),
        outcome.timings.solve,
        &src_to_tgt[..5]
    );
    Ok(())
}
