//! A header declaring billions of elements, followed by a few lines of data,
//! fails as truncated without reserving memory for the declared count; an
//! id of billions (OBJ faces, landmark and map files, which declare no
//! count) is an error, never an allocation sized by it.
//!
//! This test binary counts the largest single allocation request: a reader
//! trusting the declared 4_000_000_000 would ask for tens of gigabytes.

use fm_mesh::io::{ids, parse_obj, parse_off, parse_ply, IdBase};
use fm_mesh::MeshError;
use std::alloc::{GlobalAlloc, Layout, System};
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};

struct LargestRequest;

static LARGEST: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for LargestRequest {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        LARGEST.fetch_max(layout.size(), Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        LARGEST.fetch_max(new_size, Ordering::Relaxed);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOCATOR: LargestRequest = LargestRequest;

/// Far below what 4e9 elements of any kind would need, far above what a
/// capped reservation (65536 elements) needs.
const LIMIT: usize = 16 << 20;

fn assert_small_allocations() {
    let largest = LARGEST.load(Ordering::Relaxed);
    assert!(
        largest < LIMIT,
        "largest allocation request: {largest} bytes"
    );
}

/// The error of reading `text` as the OFF file `mesh.off`.
fn off_error(text: &str) -> MeshError {
    parse_off(text.as_bytes(), Path::new("mesh.off")).unwrap_err()
}

/// [`off_error`], which must be a truncated file at `line`.
fn truncated_off_error(text: &str, line: usize) -> MeshError {
    let err = off_error(text);
    assert!(
        matches!(err, MeshError::Truncated { line: Some(l), .. } if l == line),
        "{err:?}"
    );
    err
}

#[test]
fn off_declaring_four_billion_vertices() {
    let text = "OFF\n4000000000 12 0\n0 0 0\n1 0 0\n0 1 0\n";
    let err = truncated_off_error(text, 5);
    let message = err.to_string();
    assert!(
        message.starts_with("mesh.off:5: truncated file"),
        "{message}"
    );
    assert!(message.contains("4000000000 vertices"), "{message}");
    assert_small_allocations();
}

#[test]
fn off_declaring_four_billion_faces_or_face_corners() {
    let text = "OFF\n3 4000000000 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
    truncated_off_error(text, 6);
    let text = "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n4000000000 0 1 2\n";
    let err = off_error(text);
    assert!(matches!(err, MeshError::Parse { line: 6, .. }), "{err:?}");
    assert_small_allocations();
}

#[test]
fn ply_declaring_four_billion_vertices() {
    for format in ["ascii", "binary_little_endian", "binary_big_endian"] {
        let mut bytes = format!(
            "ply\nformat {format} 1.0\nelement vertex 4000000000\nproperty float x\nproperty float y\nproperty float z\nend_header\n"
        )
        .into_bytes();
        bytes.extend(b"0 0 0\n1 0 0\n0 1 0\n");
        let err = parse_ply(&bytes, Path::new("mesh.ply")).unwrap_err();
        assert!(
            matches!(err, MeshError::Truncated { .. }),
            "{format}: {err:?}"
        );
        assert!(err.to_string().contains("4000000000"), "{err}");
    }
    assert_small_allocations();
}

#[test]
fn binary_ply_face_list_declaring_four_billion_corners() {
    let mut bytes = b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uint int vertex_indices\nend_header\n".to_vec();
    bytes.extend([0u8; 36]);
    bytes.extend(4_000_000_000u32.to_le_bytes());
    for i in [0i32, 1, 2] {
        bytes.extend(i.to_le_bytes());
    }
    let err = parse_ply(&bytes, Path::new("mesh.ply")).unwrap_err();
    assert!(
        matches!(err, MeshError::Truncated { line: None, .. }),
        "{err:?}"
    );
    assert_small_allocations();
}

#[test]
fn obj_and_id_files_naming_vertex_four_billion() {
    let text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4000000000\n";
    let err = parse_obj(text.as_bytes(), Path::new("mesh.obj")).unwrap_err();
    assert!(err.to_string().contains("4000000000"), "{err}");
    let path = Path::new("ids.txt");
    let err = ids::parse_pairs("0 4000000000\n", path, IdBase::Zero, 10, 10).unwrap_err();
    assert!(matches!(err, MeshError::IdOutOfRange { .. }), "{err:?}");
    let roles = ("source", "target");
    let err = ids::parse_map("4000000000\n", path, IdBase::Zero, 1, 10, roles).unwrap_err();
    assert!(matches!(err, MeshError::IdOutOfRange { .. }), "{err:?}");
    let err = ids::parse_vts("4000000000\n", path, 10, "source").unwrap_err();
    assert!(matches!(err, MeshError::IdOutOfRange { .. }), "{err:?}");
    assert_small_allocations();
}

/// 10^12 and u64::MAX elements (more than any address space holds), and a
/// count beyond u64: truncated or a parse error naming the line, never an
/// allocation sized by the count, in every format.
#[test]
fn headers_declaring_a_trillion_elements_or_more() {
    for count in ["1000000000000", "18446744073709551615"] {
        let text = format!("OFF\n{count} 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
        let err = parse_off(text.as_bytes(), Path::new("mesh.off")).unwrap_err();
        assert!(
            matches!(err, MeshError::Truncated { .. } | MeshError::Parse { .. }),
            "OFF {count}: {err:?}"
        );
        let text = format!("OFF\n3 {count} 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
        let err = parse_off(text.as_bytes(), Path::new("mesh.off")).unwrap_err();
        assert!(
            matches!(err, MeshError::Truncated { .. } | MeshError::Parse { .. }),
            "OFF faces {count}: {err:?}"
        );
        for format in ["ascii", "binary_little_endian", "binary_big_endian"] {
            for element in ["vertex", "face"] {
                let (n_vertex, n_face) = match element {
                    "vertex" => (count, "1"),
                    _ => ("3", count),
                };
                let mut bytes = format!(
                    "ply\nformat {format} 1.0\nelement vertex {n_vertex}\nproperty float x\n\
                     property float y\nproperty float z\nelement face {n_face}\n\
                     property list uchar int vertex_indices\nend_header\n"
                )
                .into_bytes();
                bytes.extend(b"0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
                let err = parse_ply(&bytes, Path::new("mesh.ply")).unwrap_err();
                assert!(
                    matches!(
                        err,
                        MeshError::Truncated { .. }
                            | MeshError::Parse { .. }
                            | MeshError::Format { .. }
                    ),
                    "PLY {format} {element} {count}: {err:?}"
                );
            }
        }
    }
    let text = "OFF\n100000000000000000000000000000 1 0\n0 0 0\n";
    let err = parse_off(text.as_bytes(), Path::new("mesh.off")).unwrap_err();
    assert!(matches!(err, MeshError::Parse { line: 2, .. }), "{err:?}");
    assert_small_allocations();
}
