use crate::error::CliError;
use crate::output::{emit, print_json};
use fm_mesh::preprocess::{preprocess, PreprocessOptions};
use fm_mesh::report::MeshReport;
use std::fmt::Write as _;
use std::path::PathBuf;

/// Arguments of `fm info`.
#[derive(Debug, clap::Args)]
#[command(after_help = "Example:\n  fm info fixtures/pair/creature_a.off --json")]
pub struct InfoArgs {
    /// The mesh (.off, .obj or .ply).
    pub mesh: PathBuf,
    /// Print JSON on stdout instead of text.
    #[arg(long)]
    pub json: bool,
}

/// What `fm match`'s default preprocessing would do to `mesh`, one sentence
/// per step (the same code runs in `fm match`, so this is what it does).
fn match_preprocessing(mesh: &fm_mesh::TriMesh) -> Vec<String> {
    match preprocess(mesh, &PreprocessOptions::default()) {
        Ok(p) => p.warnings(),
        Err(e) => vec![format!("fm match refuses this mesh: {e}")],
    }
}

/// Print the mesh report. Every valid mesh, however unusual, exits 0; its
/// oddities are listed as warnings (first what reading left out: faces that
/// use a vertex twice), followed by what `fm match` does about them.
pub fn run(args: &InfoArgs) -> Result<(), CliError> {
    let start = std::time::Instant::now();
    let file = fm_mesh::io::read_mesh_file(&args.mesh)?;
    let read = file.warnings();
    let mesh = file.mesh;
    let r = MeshReport::of(&mesh);
    let will = match_preprocessing(&mesh);
    crate::output::detail(&format!(
        "fm info: read and analysed {} in {:.3} s",
        args.mesh.display(),
        start.elapsed().as_secs_f64()
    ));
    if args.json {
        print_json(&serde_json::json!({
            "path": args.mesh.display().to_string(),
            "vertices": r.n_vertices,
            "faces": r.n_faces,
            "edges": r.n_edges,
            "components": r.n_components,
            "boundary_loops": r.n_boundary_loops,
            "boundary_edges": r.n_boundary_edges,
            "non_manifold_edges": r.n_non_manifold_edges,
            "non_manifold_vertices": r.n_non_manifold_vertices,
            "degenerate_faces": r.n_degenerate_faces,
            "duplicate_faces": r.n_duplicate_faces,
            "unreferenced_vertices": r.n_unreferenced_vertices,
            "coincident_vertices": r.n_coincident_vertices,
            "seam_vertices": r.n_seam_vertices,
            "collapsed_faces": r.n_collapsed_faces,
            "debris_components": r.n_debris_components,
            "debris_vertices": r.n_debris_vertices,
            "needles": r.n_needles,
            "caps": r.n_caps,
            "area": r.area,
            "mean_edge_length": r.mean_edge_length,
            "bbox_min": r.bbox_min,
            "bbox_max": r.bbox_max,
            "euler_characteristic": r.euler_characteristic,
            "manifold": r.is_manifold,
            "closed": r.is_closed,
            "dropped_face_triangles": file.dropped.n_triangles,
            "read_warnings": read,
            "warnings": r.warnings(),
            "fm_match_preprocessing": will,
        }))
    } else {
        let mut text = String::new();
        let _ = writeln!(text, "{}", args.mesh.display());
        let _ = writeln!(text, "  vertices               {}", r.n_vertices);
        let _ = writeln!(text, "  faces                  {}", r.n_faces);
        let _ = writeln!(text, "  edges                  {}", r.n_edges);
        let _ = writeln!(text, "  components             {}", r.n_components);
        let _ = writeln!(text, "  boundary loops         {}", r.n_boundary_loops);
        let _ = writeln!(text, "  non-manifold edges     {}", r.n_non_manifold_edges);
        let _ = writeln!(
            text,
            "  non-manifold vertices  {}",
            r.n_non_manifold_vertices
        );
        let _ = writeln!(text, "  degenerate faces       {}", r.n_degenerate_faces);
        let _ = writeln!(text, "  duplicate faces        {}", r.n_duplicate_faces);
        let _ = writeln!(
            text,
            "  unreferenced vertices  {}",
            r.n_unreferenced_vertices
        );
        let _ = writeln!(
            text,
            "  coincident vertices    {} ({} on seams)",
            r.n_coincident_vertices, r.n_seam_vertices
        );
        let _ = writeln!(text, "  collapsed faces        {}", r.n_collapsed_faces);
        let _ = writeln!(
            text,
            "  debris components      {} ({} vertices)",
            r.n_debris_components, r.n_debris_vertices
        );
        let _ = writeln!(
            text,
            "  slivers                {} needles, {} caps",
            r.n_needles, r.n_caps
        );
        let _ = writeln!(text, "  area                   {:.6}", r.area);
        let _ = writeln!(text, "  mean edge length       {:.6}", r.mean_edge_length);
        let _ = writeln!(text, "  euler characteristic   {}", r.euler_characteristic);
        for w in read.iter().chain(&r.warnings()) {
            let _ = writeln!(text, "  warning: {w}");
        }
        for w in &will {
            let _ = writeln!(text, "  fm match will: {w}");
        }
        emit(&text)
    }
}
