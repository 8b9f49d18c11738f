//! Every crate's `lib.rs` says what it owns: each `pub mod` of a library
//! crate is named (in backticks) in the `//!` documentation at the top of
//! its `lib.rs`, so the list cannot fall behind the code.

use std::path::Path;

/// The names of the `pub mod NAME;` declarations of a `lib.rs`.
fn public_modules(source: &str) -> Vec<String> {
    source
        .lines()
        .filter_map(|l| l.trim().strip_prefix("pub mod "))
        .filter_map(|rest| rest.strip_suffix(';'))
        .map(str::to_string)
        .collect()
}

/// The `//!` lines of a `lib.rs`, joined.
fn crate_doc(source: &str) -> String {
    source
        .lines()
        .filter_map(|l| l.trim_start().strip_prefix("//!"))
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn every_public_module_is_in_its_crates_owns_list() {
    let crates = Path::new(env!("CARGO_MANIFEST_DIR")).join("crates");
    let mut checked = 0;
    let mut missing = Vec::new();
    for entry in std::fs::read_dir(&crates).unwrap() {
        let lib = entry.unwrap().path().join("src/lib.rs");
        let Ok(source) = std::fs::read_to_string(&lib) else {
            continue; // a binary crate
        };
        let doc = crate_doc(&source);
        for module in public_modules(&source) {
            checked += 1;
            if !doc.contains(&format!("`{module}`")) {
                missing.push(format!("{}: pub mod {module}", lib.display()));
            }
        }
    }
    assert!(checked >= 30, "only {checked} modules found: wrong folder?");
    assert!(
        missing.is_empty(),
        "modules missing from their lib.rs owns list:\n{}",
        missing.join("\n")
    );
}

#[test]
fn the_scan_sees_declarations_and_documentation() {
    let source =
        "//! - [`a`]: things\n//! and `b`\npub mod a;\nmod hidden;\npub mod b;\npub mod c;\n";
    assert_eq!(public_modules(source), ["a", "b", "c"]);
    let doc = crate_doc(source);
    assert!(doc.contains("`a`") && doc.contains("`b`") && !doc.contains("`c`"));
}
