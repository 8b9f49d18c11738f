//! `write_atomic`: the target holds the old or the complete new content,
//! never a partial file, and no temporary file is left behind.

use fm_mesh::io::write_atomic;
use fm_mesh::MeshError;
use std::path::Path;

use fm_test_support::dir_entries as entries;

/// A fresh temporary folder and the path `name` in it (not yet written).
fn target(name: &str) -> (tempfile::TempDir, std::path::PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join(name);
    (dir, path)
}

#[test]
fn writes_and_replaces_content() {
    let (dir, path) = target("map.txt");
    write_atomic(&path, |out| out.write_all(b"first\n")).unwrap();
    assert_eq!(std::fs::read(&path).unwrap(), b"first\n");
    write_atomic(&path, |out| writeln!(out, "second")).unwrap();
    assert_eq!(std::fs::read(&path).unwrap(), b"second\n");
    assert_eq!(entries(dir.path()), vec!["map.txt"]);
}

#[test]
fn failing_writer_leaves_the_target_untouched_and_no_temp_file() {
    let (dir, path) = target("map.txt");
    std::fs::write(&path, b"old content").unwrap();
    let err = write_atomic(&path, |out| {
        out.write_all(&[b'x'; 100_000])?;
        Err(std::io::Error::other("disk full (simulated)"))
    })
    .unwrap_err();
    assert!(matches!(err, MeshError::Io { .. }), "{err:?}");
    assert!(err.to_string().contains("map.txt"), "{err}");
    assert!(err.to_string().contains("disk full"), "{err}");
    assert_eq!(std::fs::read(&path).unwrap(), b"old content");
    assert_eq!(entries(dir.path()), vec!["map.txt"]);
}

#[test]
fn panicking_writer_removes_the_temp_file() {
    let (dir, path) = target("out.json");
    let result = std::panic::catch_unwind(|| {
        let _ = write_atomic(&path, |out| {
            out.write_all(b"{\"partial\":")?;
            panic!("writer bug");
        });
    });
    assert!(result.is_err());
    assert!(entries(dir.path()).is_empty(), "{:?}", entries(dir.path()));
}

#[test]
fn missing_directory_is_an_io_error_naming_the_target() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("no/such/dir/out.off");
    let err = write_atomic(&path, |out| out.write_all(b"x")).unwrap_err();
    assert!(matches!(err, MeshError::Io { .. }), "{err:?}");
    assert!(
        err.to_string().starts_with(&path.display().to_string()),
        "{err}"
    );
}

#[test]
fn relative_path_in_the_current_directory() {
    // A bare file name has an empty parent: the temp file goes to ".".
    let name = format!("fm_mesh_atomic_test_{}.txt", std::process::id());
    let cwd_path = std::env::current_dir().unwrap().join(&name);
    let result = write_atomic(Path::new(&name), |out| out.write_all(b"here"));
    let content = std::fs::read(&cwd_path);
    let _ = std::fs::remove_file(&cwd_path);
    result.unwrap();
    assert_eq!(content.unwrap(), b"here");
}
