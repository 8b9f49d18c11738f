//! `abandon_pending_writes` (what the `fm` tool's signal handler calls):
//! the temporary file of a write in progress disappears, the write fails
//! instead of renaming, and no later write starts. Its own test binary:
//! abandoning is for the whole process.

use fm_mesh::io::{abandon_pending_writes, write_atomic};
use std::sync::mpsc;

use fm_test_support::dir_entries as entries;

#[test]
fn abandoning_removes_the_temporary_file_and_stops_every_rename() {
    let dir = tempfile::tempdir().unwrap();
    let done = dir.path().join("done.txt");
    write_atomic(&done, |out| out.write_all(b"complete\n")).unwrap();
    let target = dir.path().join("map.txt");
    let (started, wait_started) = mpsc::channel();
    let (resume, wait_resume) = mpsc::channel::<()>();
    let writer = {
        let target = target.clone();
        std::thread::spawn(move || {
            write_atomic(&target, |out| {
                out.write_all(b"0\n1\n")?;
                out.flush()?;
                started.send(()).unwrap();
                // The signal arrives here, in the middle of the file.
                wait_resume.recv().unwrap();
                out.write_all(b"2\n")
            })
        })
    };
    wait_started.recv().unwrap();
    let names = entries(dir.path());
    assert_eq!(names.len(), 2, "{names:?}");
    assert!(names
        .iter()
        .any(|n| n.starts_with(".map.txt.") && n.ends_with(".tmp")));
    assert_eq!(abandon_pending_writes(), 1);
    // The temporary file is gone at once, before the writer goes on.
    assert_eq!(entries(dir.path()), vec!["done.txt"]);
    resume.send(()).unwrap();
    let err = writer.join().unwrap().unwrap_err();
    assert!(err.to_string().contains("abandoned"), "{err}");
    // Nothing was renamed into place, the earlier complete file is intact,
    // and later writes refuse to start.
    assert_eq!(entries(dir.path()), vec!["done.txt"]);
    assert_eq!(std::fs::read_to_string(&done).unwrap(), "complete\n");
    assert!(write_atomic(&target, |out| out.write_all(b"x")).is_err());
    assert_eq!(entries(dir.path()), vec!["done.txt"]);
    assert_eq!(abandon_pending_writes(), 0);
}
