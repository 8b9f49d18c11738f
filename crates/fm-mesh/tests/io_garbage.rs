//! Reading never panics, whatever the bytes: random bytes, random PLY
//! headers over random payloads, and random corruptions of valid files.

mod io_common;

use fm_mesh::io::{parse_obj, parse_off, parse_ply, write_mesh, write_ply, PlyEncoding};
use fm_mesh::MeshError;
use io_common::Rng;
use std::path::Path;

/// The message of the last-resort guard around the PLY decoder: seeing it
/// would mean ply-rs-bw panicked on input our header checks let through.
const DECODER_PANIC: &str = "the PLY decoder failed";

fn read_all(bytes: &[u8]) {
    let _ = parse_off(bytes, Path::new("g.off"));
    let _ = parse_obj(bytes, Path::new("g.obj"));
    if let Err(e) = parse_ply(bytes, Path::new("g.ply")) {
        assert!(!e.to_string().contains(DECODER_PANIC), "{e}");
    }
}

/// Whether `message` has the "vertex 3" / "face 0" / "edge 1" of a decoding error.
fn names_an_element(message: &str) -> bool {
    ["vertex ", "face ", "edge "].iter().any(|name| {
        message
            .match_indices(name)
            .any(|(at, _)| message[at + name.len()..].starts_with(|c: char| c.is_ascii_digit()))
    })
}

fn random_bytes(rng: &mut Rng, len: usize, alphabet: &[u8]) -> Vec<u8> {
    (0..len)
        .map(|_| {
            let r = rng.next_u64() >> 32;
            if alphabet.is_empty() {
                r as u8
            } else {
                alphabet[r as usize % alphabet.len()]
            }
        })
        .collect()
}

#[test]
fn random_bytes_and_random_text() {
    let mut rng = Rng::new(2024);
    let text_alphabet = b"0123456789 -.eE\n\n#OFFCNvf/plyx";
    for i in 0..400 {
        let len = (rng.next_u64() % 600) as usize;
        let alphabet: &[u8] = if i % 2 == 0 { &[] } else { text_alphabet };
        let mut bytes = random_bytes(&mut rng, len, alphabet);
        if i % 3 == 0 {
            let prefix: &[u8] = match i % 4 {
                0 => b"OFF\n",
                1 => b"ply\n",
                2 => b"v 0 0 0\nf ",
                _ => b"COFF 3 1 0\n",
            };
            bytes.splice(0..0, prefix.iter().copied());
        }
        read_all(&bytes);
    }
}

#[test]
fn random_ply_headers_over_random_payloads() {
    let mut rng = Rng::new(99);
    let types = [
        "char", "uchar", "short", "ushort", "int", "uint", "float", "double", "int8", "float64",
    ];
    let formats = ["ascii", "binary_little_endian", "binary_big_endian"];
    let names = ["vertex", "face", "edge", "vertex"];
    let props = [
        "x",
        "y",
        "z",
        "red",
        "green",
        "blue",
        "nx",
        "vertex_indices",
        "vertex_index",
    ];
    let mut n_decoded = 0;
    for _ in 0..1500 {
        let mut header = format!(
            "ply\nformat {} 1.0\n",
            formats[(rng.next_u64() % 3) as usize]
        );
        // Half the headers describe a readable mesh, so that the payload
        // decoder (not only the header checks) sees the random bytes.
        if rng.next_u64().is_multiple_of(2) {
            let t = |rng: &mut Rng| types[(rng.next_u64() % types.len() as u64) as usize];
            header += &format!("element vertex {}\n", rng.next_u64() % 8);
            for axis in ["x", "y", "z", "red"] {
                header += &format!("property {} {axis}\n", t(&mut rng));
            }
            header += &format!(
                "element face {}\nproperty list {} {} vertex_indices\n",
                rng.next_u64() % 5,
                types[(rng.next_u64() % 6) as usize],
                types[(rng.next_u64() % 6) as usize]
            );
        }
        for _ in 0..(rng.next_u64() % 4) {
            let count = match rng.next_u64() % 4 {
                0 => 0,
                1 => rng.next_u64() % 6,
                2 => rng.next_u64() % 100,
                _ => u32::MAX as u64 + rng.next_u64() % 3,
            };
            header += &format!("element {} {count}\n", names[(rng.next_u64() % 4) as usize]);
            for _ in 0..(rng.next_u64() % 6) {
                let name = props[(rng.next_u64() % props.len() as u64) as usize];
                let t = types[(rng.next_u64() % types.len() as u64) as usize];
                if rng.next_u64().is_multiple_of(3) {
                    let c = types[(rng.next_u64() % 6) as usize];
                    header += &format!("property list {c} {t} {name}\n");
                } else {
                    header += &format!("property {t} {name}\n");
                }
            }
        }
        header += "end_header\n";
        let mut bytes = header.into_bytes();
        let len = (rng.next_u64() % 300) as usize;
        let alphabet: &[u8] = if rng.next_u64().is_multiple_of(2) {
            &[]
        } else {
            b"0123 -1\n"
        };
        bytes.extend(random_bytes(&mut rng, len, alphabet));
        match parse_ply(&bytes, Path::new("g.ply")) {
            Ok(_) => n_decoded += 1,
            Err(e) => {
                assert!(!e.to_string().contains(DECODER_PANIC), "{e}");
                // Errors raised while or after decoding elements.
                if matches!(
                    e,
                    MeshError::AtLine { .. }
                        | MeshError::InFile { .. }
                        | MeshError::Truncated { .. }
                ) || names_an_element(&e.to_string())
                {
                    n_decoded += 1;
                }
            }
        }
    }
    eprintln!("{n_decoded} of 1500 random files reached the payload decoder");
    // The generator is not so hostile that the decoder never runs.
    assert!(n_decoded > 150, "{n_decoded}");
}

#[test]
fn corrupted_valid_files() {
    let mesh = io_common::torus(4, 3);
    let colors = io_common::colors(mesh.n_vertices());
    let dir = tempfile::tempdir().unwrap();
    let mut files = Vec::new();
    for (name, encoding) in [
        ("a.ply", Some(PlyEncoding::Ascii)),
        ("le.ply", Some(PlyEncoding::BinaryLittleEndian)),
        ("be.ply", Some(PlyEncoding::BinaryBigEndian)),
        ("m.off", None),
        ("m.obj", None),
    ] {
        let path = dir.path().join(name);
        match encoding {
            Some(encoding) => write_ply(&path, &mesh, Some(&colors), encoding).unwrap(),
            None => write_mesh(&path, &mesh, Some(&colors)).unwrap(),
        }
        files.push(std::fs::read(&path).unwrap());
    }
    let mut rng = Rng::new(5);
    for original in &files {
        for _ in 0..300 {
            let mut bytes = original.clone();
            for _ in 0..1 + rng.next_u64() % 4 {
                let at = (rng.next_u64() % bytes.len() as u64) as usize;
                match rng.next_u64() % 3 {
                    0 => bytes[at] = (rng.next_u64() >> 40) as u8,
                    1 => bytes.truncate(at),
                    _ => bytes.insert(at, b"0-9\n \xff"[(rng.next_u64() % 6) as usize]),
                }
                if bytes.is_empty() {
                    break;
                }
            }
            read_all(&bytes);
        }
    }
}

#[test]
fn corrupted_file_errors_still_name_the_file() {
    let mut rng = Rng::new(11);
    let text = b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
    for _ in 0..200 {
        let mut bytes = text.to_vec();
        let at = (rng.next_u64() % bytes.len() as u64) as usize;
        bytes[at] = b"x-9.#\n "[(rng.next_u64() % 7) as usize];
        if let Err(e) = parse_off(&bytes[..], Path::new("named.off")) {
            assert!(e.to_string().starts_with("named.off"), "{e}");
            if let MeshError::Parse { line, .. } | MeshError::AtLine { line, .. } = e {
                assert!((1..=7).contains(&line), "line {line}");
            }
        }
    }
}
