//! What every mesh target does with a mesh a reader accepted: the report,
//! the default preprocessing and (on small meshes) both Laplacians must not
//! panic either, and never produce a non-finite number.

use fm_mesh::preprocess::{preprocess, PreprocessOptions};
use fm_mesh::report::MeshReport;
use fm_mesh::{laplacian, LaplacianKind, TriMesh};

/// Exercise everything downstream of a successful read.
pub fn check_mesh(mesh: &TriMesh) {
    let report = MeshReport::of(mesh);
    let _ = report.warnings();
    let Ok(p) = preprocess(mesh, &PreprocessOptions::default()) else {
        return;
    };
    let _ = p.warnings();
    assert!(p.mesh.vertices().iter().flatten().all(|x| x.is_finite()));
    let _ = p.original_to_processed_nearest(mesh).expect("the mesh given");
    if p.mesh.n_faces() <= 256 {
        for kind in [LaplacianKind::Cotan, LaplacianKind::Intrinsic] {
            if let Ok(lap) = laplacian(&p.mesh, kind) {
                // The intrinsic Laplacian is finite by construction; the
                // cotangent one may carry inf on zero-area faces, which the
                // eigensolver refuses with a typed error.
                if kind == LaplacianKind::Intrinsic {
                    assert!(lap.mass.iter().all(|m| m.is_finite()));
                    assert!(lap.stiffness.data().iter().all(|w| w.is_finite()));
                }
            }
        }
    }
}

/// A fuzz input as a file (the id readers take paths), in a per-process
/// file under the temporary directory.
pub fn as_file(data: &[u8], extension: &str) -> std::path::PathBuf {
    let dir = std::env::var_os("FUZZ_TMPDIR")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(std::env::temp_dir);
    let path = dir.join(format!("fmkit-fuzz-{}.{extension}", std::process::id()));
    std::fs::write(&path, data).expect("write the fuzz input");
    path
}
