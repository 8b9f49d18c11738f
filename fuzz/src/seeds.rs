//! The seed corpus of every fuzz target, generated (never copied): small
//! meshes cut from `fixtures/` and `../shared/data` (the first vertices of a
//! mesh and the faces among them) written in each format with the variants
//! the readers understand (colours, normals, polygons, OBJ reference forms,
//! comments), id files and the documented TOML configurations.
//!
//! `tests/fuzz_corpus.rs` (main workspace, which includes this file) runs
//! every target on these seeds in CI and writes them to `fuzz/corpus/` for
//! libFuzzer (`cargo test --test fuzz_corpus -- --ignored write_seed_corpus`).

use fm_mesh::TriMesh;
use std::fmt::Write as _;
use std::path::Path;

/// One corpus file: its target, a file name, the bytes.
pub struct Seed {
    pub target: &'static str,
    pub name: String,
    pub bytes: Vec<u8>,
}

/// Every seed, for every target. `repo` is the repository root; meshes of
/// `../shared/data` that are not there are skipped.
pub fn seeds(repo: &Path) -> Vec<Seed> {
    let mut out = Vec::new();
    let mut sources: Vec<(String, TriMesh)> = Vec::new();
    for rel in [
        "fixtures/pair/creature_a.off",
        "fixtures/pair/creature_b.off",
        "fixtures/creatures/creature_turn.off",
        "../shared/data/faust_r/tr_reg_000.off",
        "../shared/data/lion_cat/lion-00.off",
    ] {
        if let Ok(mesh) = fm_mesh::io::read_mesh(&repo.join(rel)) {
            let stem = Path::new(rel).file_stem().unwrap().to_string_lossy();
            sources.push((stem.into_owned(), mesh));
        }
    }
    for (stem, mesh) in &sources {
        for n in [12, 40, 120] {
            let Some((vertices, faces)) = cut(mesh, n) else {
                continue;
            };
            let (v, f) = (&vertices, &faces);
            // (target, name suffix, file bytes): every format, and on the
            // smallest cut the format variants too.
            let mut files = vec![
                ("off", ".off", off_text(v, f, "OFF").into_bytes()),
                ("obj", ".obj", obj_text(v, f, "").into_bytes()),
                ("ply_ascii", "", ply_ascii_body(v, f, false)),
                ("ply_binary", "", ply_binary_body(v, f, false)),
            ];
            if n == 12 {
                files.extend([
                    ("off", "_color.off", off_text(v, f, "COFF").into_bytes()),
                    ("off", "_normal.off", off_text(v, f, "NOFF").into_bytes()),
                    ("obj", "_refs.obj", obj_text(v, f, "refs").into_bytes()),
                    (
                        "obj",
                        "_negative.obj",
                        obj_text(v, f, "negative").into_bytes(),
                    ),
                    ("ply_ascii", "_color", ply_ascii_body(v, f, true)),
                    ("ply_binary", "_color", ply_binary_body(v, f, true)),
                ]);
            }
            for (target, suffix, bytes) in files {
                out.push(Seed {
                    target,
                    name: format!("{stem}_{n}{suffix}"),
                    bytes,
                });
            }
        }
    }
    // Polygons, comments, a collapsed face (dropped by the readers).
    let square = "OFF # a square\n5 3 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n2 2 0\n4 0 1 2 3\n3 1 4 4\n# end\n3 2 4 1 255 0 0\n";
    out.push(Seed {
        target: "off",
        name: "polygons.off".into(),
        bytes: square.into(),
    });
    let obj = "# groups, continuations, w\no a\nv 0 0 0 1\nv 1 0 0\nv 1 1 0\nv 0 1 0\ng g1\nf 1 2 \\\n 3 4\nf 1 3 3\nvt 0 0\nvn 0 0 1\ns off\nl 1 2\n";
    out.push(Seed {
        target: "obj",
        name: "polygons.obj".into(),
        bytes: obj.into(),
    });
    let ply = "comment other elements and types\nelement vertex 4\nproperty double x\nproperty double y\nproperty double z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\nelement face 2\nproperty list uchar uint vertex_index\nproperty uchar flags\nelement edge 1\nproperty int vertex1\nproperty int vertex2\nend_header\n0 0 0 255 0 0\n1 0 0 0 255 0\n1 1 0 0 0 255\n0 1 0 9 9 9\n4 0 1 2 3 1\n3 1 3 3 0\n0 1\n";
    out.push(Seed {
        target: "ply_ascii",
        name: "elements".into(),
        bytes: ply.into(),
    });

    // Id files.
    let id_seeds: [(&str, &str, String); 5] = [
        (
            "landmarks",
            "pairs",
            "# A vertex, B vertex\n2626 1006\n4 1677\n\n10 20 # comment\n3.0 4\n".into(),
        ),
        (
            "landmarks",
            "fixture",
            head(&repo.join("fixtures/pair/landmarks.txt"), 20),
        ),
        (
            "landmarks",
            "vts",
            head(
                &repo.join("../shared/data/faust_r/corres/tr_reg_000.vts"),
                50,
            ),
        ),
        (
            "map",
            "fixture",
            head(&repo.join("fixtures/pair/gt_a_to_b.txt"), 64),
        ),
        ("map", "small", "0\n1\n2\n# c\n3.0\n\n4\n".into()),
    ];
    for (target, name, text) in id_seeds {
        if !text.is_empty() {
            out.push(Seed {
                target,
                name: name.into(),
                bytes: text.into_bytes(),
            });
        }
    }

    // Configurations: the documented example, short schedules, every preset.
    let mut configs = vec![
        (
            "docs".to_string(),
            "preset = \"dirichlet\"\nnit = 8\n[smooth]\nsmooth_weight = 1e-2\n".to_string(),
        ),
        (
            "zoomout".into(),
            "preset = 'zoomout'\nk_init = 10\nstep = 5\nnit = 6\n".into(),
        ),
        (
            "fast".into(),
            "preset = 'dirichlet'\nk_init = 10\nstep = 5\nnit = 2\nn_inner = 2\n".into(),
        ),
        (
            "log_space".into(),
            "preset = 'zoomout'\nk_init = 6\nk_max = 60\nlog_space = true\nnit = 9\n".into(),
        ),
    ];
    for preset in fm_match::config::preset_names() {
        configs.push((
            format!("preset_{preset}"),
            format!("preset = \"{preset}\"\n"),
        ));
    }
    for (name, text) in configs {
        out.push(Seed {
            target: "config",
            name,
            bytes: text.into_bytes(),
        });
    }
    out
}

/// Vertices (#V by 3) and triangles (#F by 3) of a small mesh.
type Piece = (Vec<[f64; 3]>, Vec<[usize; 3]>);

/// The first `n` vertices of `mesh` and the faces among them, or `None`
/// when no face is left.
fn cut(mesh: &TriMesh, n: usize) -> Option<Piece> {
    let n = n.min(mesh.n_vertices());
    let faces: Vec<[usize; 3]> = mesh
        .faces()
        .iter()
        .filter(|f| f.iter().all(|&v| v < n))
        .copied()
        .collect();
    (!faces.is_empty()).then(|| (mesh.vertices()[..n].to_vec(), faces))
}

/// A fake colour per vertex (bytes).
fn color(v: usize) -> [u8; 3] {
    [
        (v * 37 % 256) as u8,
        (v * 91 % 256) as u8,
        (v * 13 % 256) as u8,
    ]
}

/// OFF with header `keyword` (`OFF`, `COFF`: colours, `NOFF`: normals).
fn off_text(vertices: &[[f64; 3]], faces: &[[usize; 3]], keyword: &str) -> String {
    let mut s = format!("{keyword}\n{} {} 0\n", vertices.len(), faces.len());
    for (v, [x, y, z]) in vertices.iter().enumerate() {
        let _ = write!(s, "{x} {y} {z}");
        match keyword {
            "COFF" => {
                let [r, g, b] = color(v);
                let _ = write!(s, " {r} {g} {b} 255");
            }
            "NOFF" => s.push_str(" 0 0 1"),
            _ => {}
        }
        s.push('\n');
    }
    for [a, b, c] in faces {
        let _ = writeln!(s, "3 {a} {b} {c}");
    }
    s
}

/// OBJ; `style` "refs": `v/vt/vn` corners, "negative": relative ids.
fn obj_text(vertices: &[[f64; 3]], faces: &[[usize; 3]], style: &str) -> String {
    let mut s = String::from("# cut mesh\n");
    for [x, y, z] in vertices {
        let _ = writeln!(s, "v {x} {y} {z}");
    }
    let n = vertices.len() as i64;
    for f in faces {
        s.push('f');
        for &v in f {
            let one_based = v as i64 + 1;
            let _ = match style {
                "refs" => write!(s, " {one_based}/1/{one_based}"),
                "negative" => write!(s, " {}", one_based - n - 1),
                _ => write!(s, " {one_based}"),
            };
        }
        s.push('\n');
    }
    s
}

/// A PLY header after its first two lines (the `ply_*` targets add them).
fn ply_header(n_vertices: usize, n_faces: usize, colors: bool) -> String {
    let mut s = format!(
        "element vertex {n_vertices}\nproperty float x\nproperty float y\nproperty float z\n"
    );
    if colors {
        s.push_str("property uchar red\nproperty uchar green\nproperty uchar blue\n");
    }
    let _ = write!(
        s,
        "element face {n_faces}\nproperty list uchar int vertex_indices\nend_header\n"
    );
    s
}

fn ply_ascii_body(vertices: &[[f64; 3]], faces: &[[usize; 3]], colors: bool) -> Vec<u8> {
    let mut s = ply_header(vertices.len(), faces.len(), colors);
    for (v, [x, y, z]) in vertices.iter().enumerate() {
        let _ = write!(s, "{} {} {}", *x as f32, *y as f32, *z as f32);
        if colors {
            let [r, g, b] = color(v);
            let _ = write!(s, " {r} {g} {b}");
        }
        s.push('\n');
    }
    for [a, b, c] in faces {
        let _ = writeln!(s, "3 {a} {b} {c}");
    }
    s.into_bytes()
}

fn ply_binary_body(vertices: &[[f64; 3]], faces: &[[usize; 3]], colors: bool) -> Vec<u8> {
    let mut bytes = ply_header(vertices.len(), faces.len(), colors).into_bytes();
    for (v, p) in vertices.iter().enumerate() {
        for &c in p {
            bytes.extend((c as f32).to_le_bytes());
        }
        if colors {
            bytes.extend(color(v));
        }
    }
    for f in faces {
        bytes.push(3);
        for &v in f {
            bytes.extend((v as i32).to_le_bytes());
        }
    }
    bytes
}

/// The first `n` lines of a text file, or "" when it cannot be read.
fn head(path: &Path, n: usize) -> String {
    std::fs::read_to_string(path)
        .map(|text| text.lines().take(n).map(|l| format!("{l}\n")).collect())
        .unwrap_or_default()
}
