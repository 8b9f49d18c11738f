//! Dataset loaders: the shared real datasets, a synthetic
//! DeformingThings4D-Matching tree, and described datasets; missing files
//! are named.

use fm_eval::datasets::{self, PairGroundTruth};
use fm_eval::EvalError;
use std::path::{Path, PathBuf};

fn data(rel: &str) -> PathBuf {
    fm_test_support::shared_path(&format!("data/{rel}"))
}

fn write(path: &Path, text: &str) {
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    std::fs::write(path, text).unwrap();
}

/// A tetrahedron as OFF text (4 vertices), shifted by `dx`.
fn tetra_off(dx: f64) -> String {
    format!(
        "OFF\n4 4 0\n{dx} 0 0\n{} 0 0\n{dx} 1 0\n{dx} 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n",
        dx + 1.0
    )
}

/// The same tetrahedron as OBJ text.
fn tetra_obj() -> &'static str {
    "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n"
}

fn lines(ids: &[usize]) -> String {
    ids.iter().map(|i| format!("{i}\n")).collect()
}

#[test]
fn faust_r_and_tosca_default_to_their_pairs_files() {
    let faust_r = datasets::load("faust_r", &data("faust_r"), None).unwrap();
    assert_eq!(faust_r.pairs.len(), 30);
    assert_eq!(faust_r.shapes.len(), 18);
    let first = &faust_r.pairs[0];
    assert_eq!(
        (first.src.as_str(), first.tgt.as_str()),
        ("tr_reg_041", "tr_reg_051")
    );
    match &first.gt {
        PairGroundTruth::Vts { src, tgt } => {
            assert!(src.ends_with("corres/tr_reg_041.vts"));
            assert!(tgt.ends_with("corres/tr_reg_051.vts"));
        }
        other => panic!("expected vts ground truth, got {other:?}"),
    }
    let gt = first.gt.load(5000, 5001).unwrap();
    assert_eq!(gt.len(), 5000);
    let tosca = datasets::load("tosca", &data("tosca_noniso_r"), None).unwrap();
    assert_eq!(tosca.pairs.len(), 4);
    assert!(tosca.pairs.iter().all(|p| p.src == "8_gorilla_01"));
    // Sharding splits the pairs without losing or repeating any.
    let mut seen: Vec<String> = (0..3)
        .flat_map(|i| {
            datasets::load("faust_r", &data("faust_r"), None)
                .unwrap()
                .shard(i, 3)
                .unwrap()
                .pairs
                .into_iter()
                .map(|p| p.id())
        })
        .collect();
    seen.sort();
    seen.dedup();
    assert_eq!(seen.len(), 30);
    assert!(faust_r.clone().shard(3, 3).is_err());
}

#[test]
fn faust_pairs_are_cross_person_with_identity_ground_truth() {
    let faust = datasets::load("faust", &data("faust_reg"), None).unwrap();
    // Two shapes of different people: both directions, nothing else.
    assert_eq!(faust.pairs.len(), 2);
    for p in &faust.pairs {
        assert_ne!(
            datasets::faust::person(&p.src),
            datasets::faust::person(&p.tgt)
        );
        assert_eq!(p.gt, PairGroundTruth::Identity);
    }
    assert_eq!(datasets::faust::person("tr_reg_057"), Some(5));
}

#[test]
fn missing_files_are_named() {
    let dir = tempfile::tempdir().unwrap();
    write(&dir.path().join("a.off"), &tetra_off(0.0));
    let e = datasets::load("faust_r", dir.path(), None).unwrap_err();
    assert!(e.to_string().contains("pairs.txt"), "{e}");
    write(&dir.path().join("pairs.txt"), "a b\n");
    let e = datasets::load("faust_r", dir.path(), None).unwrap_err();
    assert!(e.to_string().contains("b.off"), "{e}");
    write(&dir.path().join("b.off"), &tetra_off(1.0));
    let e = datasets::load("faust_r", dir.path(), None).unwrap_err();
    assert!(
        matches!(&e, EvalError::MissingFile { path, .. } if path.ends_with("corres/a.vts")),
        "{e}"
    );
    let e = datasets::load("nope", dir.path(), None).unwrap_err();
    assert!(e.to_string().contains("faust_r"), "{e}");
}

/// A DeformingThings4D-Matching tree: CRYPTO (2 poses, template of 3
/// points), ZLORP (2 poses, template of 2 points), an animal with no cross
/// file, and `crypto_zlorp.vts` (one line per CRYPTO template point).
fn dt4d_tree(root: &Path) {
    write(&root.join("crypto/Crypto_A.off"), &tetra_off(0.0));
    write(&root.join("crypto/Crypto_B.obj"), tetra_obj());
    write(&root.join("crypto/corres/Crypto_A.vts"), &lines(&[1, 2, 3]));
    write(&root.join("crypto/corres/Crypto_B.vts"), &lines(&[4, 3, 2]));
    write(&root.join("zlorp/Zlorp_A.off"), &tetra_off(0.5));
    write(&root.join("zlorp/Zlorp_B.off"), &tetra_off(0.7));
    write(&root.join("zlorp/corres/Zlorp_A.vts"), &lines(&[2, 4]));
    write(&root.join("zlorp/corres/Zlorp_B.vts"), &lines(&[1, 3]));
    write(&root.join("bear/Bear_A.off"), &tetra_off(0.0));
    write(&root.join("bear/corres/Bear_A.vts"), &lines(&[1]));
    // CRYPTO template point k -> ZLORP template point: 2, 1, 2.
    write(
        &root.join("cross_category_corres/crypto_zlorp.vts"),
        &lines(&[2, 1, 2]),
    );
}

#[test]
fn dt4d_tree_loads_with_cross_category_ground_truth() {
    let dir = tempfile::tempdir().unwrap();
    dt4d_tree(dir.path());
    let dt4d = datasets::load("dt4d", dir.path(), None).unwrap();
    assert_eq!(dt4d.shapes.len(), 5);
    assert!(dt4d.shapes["crypto/Crypto_B"]
        .mesh
        .ends_with("Crypto_B.obj"));
    // Default pairs: every ZLORP pose -> every CRYPTO pose; the bear has no
    // cross file, so no pair.
    assert_eq!(dt4d.pairs.len(), 4);
    for p in &dt4d.pairs {
        assert!(
            p.src.starts_with("zlorp/") && p.tgt.starts_with("crypto/"),
            "{p:?}"
        );
        assert_eq!(p.group.as_deref(), Some("zlorp"));
        assert!(p.is_cross_category());
    }
    // zlorp/Zlorp_A -> crypto/Crypto_B through crypto_zlorp.vts (read from
    // the target's side): CRYPTO point k has Crypto_B vertex B[k] and ZLORP
    // point cross[k], where Zlorp_A has vertex A[cross[k]].
    let spec = dt4d.pair("zlorp/Zlorp_A", "crypto/Crypto_B").unwrap();
    let gt = spec.gt.load(4, 4).unwrap();
    let (zlorp_a, crypto_b, cross) = ([2, 4], [4, 3, 2], [2, 1, 2]);
    let expected: Vec<(usize, usize)> = (0..3)
        .map(|k| (zlorp_a[cross[k] - 1] - 1, crypto_b[k] - 1))
        .collect();
    assert_eq!(gt.pairs(), expected);
    // And the other direction reads the same file from the source's side.
    let back = dt4d.pair("crypto/Crypto_B", "zlorp/Zlorp_A").unwrap();
    let reversed: Vec<(usize, usize)> = expected.iter().map(|&(a, b)| (b, a)).collect();
    assert_eq!(back.gt.load(4, 4).unwrap().pairs(), reversed);
    // Within a category: the plain .vts lines.
    let within = dt4d.pair("zlorp/Zlorp_A", "zlorp/Zlorp_B").unwrap();
    assert_eq!(within.gt.load(4, 4).unwrap().pairs(), vec![(1, 0), (3, 2)]);
    // Between categories with no cross file: the missing file is named.
    let e = dt4d.pair("bear/Bear_A", "crypto/Crypto_A").unwrap_err();
    assert!(e.to_string().contains("bear_crypto.vts"), "{e}");
    // A pairs file replaces the defaults and names its bad line.
    let pairs_file = dir.path().join("my_pairs.txt");
    write(
        &pairs_file,
        "zlorp/Zlorp_B crypto/Crypto_A\n# comment\nzlorp/Zlorp_B nobody\n",
    );
    let e = datasets::load("dt4d", dir.path(), Some(&pairs_file)).unwrap_err();
    assert!(e.to_string().contains("my_pairs.txt:3"), "{e}");
}

#[test]
fn dt4d_missing_vts_is_named() {
    let dir = tempfile::tempdir().unwrap();
    dt4d_tree(dir.path());
    std::fs::remove_file(dir.path().join("zlorp/corres/Zlorp_B.vts")).unwrap();
    let e = datasets::load("dt4d", dir.path(), None).unwrap_err();
    assert!(e.to_string().contains("Zlorp_B.vts"), "{e}");
}

#[test]
fn described_datasets_load_from_toml() {
    let dir = tempfile::tempdir().unwrap();
    let root = dir.path();
    write(&root.join("meshes/x.off"), &tetra_off(0.0));
    write(&root.join("meshes/y.off"), &tetra_off(2.0));
    write(&root.join("pairs.txt"), "x y\ny x\n");
    write(&root.join("gt/x_y.txt"), &lines(&[3, 2, 1, 0]));
    write(&root.join("gt/y_x.txt"), &lines(&[3, 2, 1, 0]));
    let description = root.join("mine.toml");
    write(
        &description,
        "name = \"mine\"\nmeshes = \"meshes\"\npairs = \"pairs.txt\"\n[ground_truth]\nkind = \"map\"\nfolder = \"gt\"\n",
    );
    let set = datasets::load("described", &description, None).unwrap();
    assert_eq!(set.name, "mine");
    assert_eq!(set.pairs.len(), 2);
    let gt = set.pairs[0].gt.load(4, 4).unwrap();
    assert_eq!(gt.pairs(), vec![(0, 3), (1, 2), (2, 1), (3, 0)]);
    write(
        &description,
        "name = \"mine\"\nmeshes = \"meshes\"\npairs = \"pairs.txt\"\ncolour = 1\n[ground_truth]\nkind = \"identity\"\n",
    );
    let e = datasets::load("described", &description, None).unwrap_err();
    assert!(e.to_string().contains("colour"), "{e}");
    std::fs::remove_file(root.join("gt/y_x.txt")).unwrap();
    write(
        &description,
        "name = \"mine\"\nmeshes = \"meshes\"\npairs = \"pairs.txt\"\n[ground_truth]\nkind = \"map\"\nfolder = \"gt\"\n",
    );
    let e = datasets::load("described", &description, None).unwrap_err();
    assert!(e.to_string().contains("y_x.txt"), "{e}");
}
