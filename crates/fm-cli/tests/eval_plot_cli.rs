//! `fm eval --plot / --plot-mesh` and the global `-q` / `-v` flags through
//! the real binary: picture sizes, a perfect map drawn as a curve at 1 from
//! x = 0 and a mesh in the zero-error colour only (a wrong map is not),
//! unwritable destinations exit 1 writing nothing, quiet runs print nothing
//! on stderr, verbose ones more than default ones, and the `eval` examples
//! of docs/cli.md run.
//!
//! The meshes are generated here (a torus), so the tests do not depend on
//! the bundled pair.

mod common;

use common::{assert_help_mentions, documented_commands, fm_in, stderr};
use fm_viz::plot::{error_map_layout, ErrorMapOptions, PALETTE};
use fm_viz::{read_png, RgbImage};
use std::path::{Path, PathBuf};
use std::process::Output;

/// A torus of `nu x nv` vertices (R = 1, r = 0.4), as OFF text.
fn torus_off(nu: usize, nv: usize) -> String {
    let mut text = format!("OFF\n{} {} 0\n", nu * nv, 2 * nu * nv);
    for i in 0..nu {
        for j in 0..nv {
            let (u, v) = (
                std::f64::consts::TAU * i as f64 / nu as f64,
                std::f64::consts::TAU * j as f64 / nv as f64,
            );
            let rho = 1.0 + 0.4 * v.cos();
            text += &format!("{} {} {}\n", rho * u.cos(), 0.4 * v.sin(), rho * u.sin());
        }
    }
    let id = |i: usize, j: usize| (i % nu) * nv + j % nv;
    for i in 0..nu {
        for j in 0..nv {
            text += &format!("3 {} {} {}\n", id(i, j), id(i + 1, j), id(i + 1, j + 1));
            text += &format!("3 {} {} {}\n", id(i, j), id(i + 1, j + 1), id(i, j + 1));
        }
    }
    text
}

const NU: usize = 32;
const NV: usize = 12;

fn lines(ids: impl Iterator<Item = usize>) -> String {
    ids.map(|i| format!("{i}\n")).collect()
}

/// A folder with `torus.off`, the identity map `id.txt` and `shifted.txt`,
/// which moves vertex (i, j) of the grid 0 to 4 steps around the ring
/// (varying with i + j): errors spread from 0 to about 25.
fn setup() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    let n = NU * NV;
    std::fs::write(dir.path().join("torus.off"), torus_off(NU, NV)).unwrap();
    std::fs::write(dir.path().join("id.txt"), lines(0..n)).unwrap();
    let shifted = (0..n).map(|v| {
        let (i, j) = (v / NV, v % NV);
        ((i + (i + j) % 5) % NU) * NV + j
    });
    std::fs::write(dir.path().join("shifted.txt"), lines(shifted)).unwrap();
    dir
}

fn eval_with_plots(dir: &Path, map: &str, curve: &str, mesh: &str) -> Output {
    fm_in(
        dir,
        &[
            "eval",
            "torus.off",
            "torus.off",
            "--map",
            map,
            "--gt-identity",
            "--plot",
            curve,
            "--plot-mesh",
            mesh,
            "--plot-size",
            "800x560",
            "--json",
        ],
    )
}

/// `fm eval` of the identity `id.txt` of `torus.off` in `dir`, drawing the
/// curve to `c.png`, with `extra` options.
fn eval_curve(dir: &Path, extra: &[&str]) -> Output {
    let args = [
        "eval",
        "torus.off",
        "torus.off",
        "--map",
        "id.txt",
        "--gt-identity",
        "--plot",
        "c.png",
    ];
    fm_in(dir, &[&args[..], extra].concat())
}

fn pixels(image: &RgbImage) -> impl Iterator<Item = (u32, u32, [u8; 3])> + '_ {
    (0..image.height())
        .flat_map(move |y| (0..image.width()).map(move |x| (x, y, image.get(x, y).unwrap())))
}

/// Rows holding the first curve's colour outside the legend (the legend is
/// in the lower right quarter).
fn curve_rows(image: &RgbImage) -> Vec<u32> {
    let (w, h) = (image.width(), image.height());
    let mut rows: Vec<u32> = pixels(image)
        .filter(|&(x, y, p)| p == PALETTE[0] && !(x > w / 2 && y > h / 2))
        .map(|(_, y, _)| y)
        .collect();
    rows.dedup();
    rows
}

/// Shaded viridis(0) = (68, 1, 84) times the light: purple, no green.
fn is_zero_colour(p: [u8; 3]) -> bool {
    p[1] <= 4 && p[2] >= p[0] && p[2] > 10
}

/// The mesh pixels of the error map away from the silhouette (whose pixels
/// blend with the background): all 8 neighbours are painted too.
fn interior_mesh_pixels(image: &RgbImage) -> Vec<[u8; 3]> {
    let layout = error_map_layout(&ErrorMapOptions {
        width: image.width(),
        height: image.height(),
        title: "t".into(),
        ..ErrorMapOptions::default()
    });
    let white = [255, 255, 255];
    let mut out = Vec::new();
    for y in layout.mesh_top + 1..image.height() - 1 {
        for x in 1..layout.mesh_width - 1 {
            let all_painted = (-1i64..=1)
                .flat_map(|dy| (-1i64..=1).map(move |dx| (dx, dy)))
                .all(|(dx, dy)| {
                    image.get((x as i64 + dx) as u32, (y as i64 + dy) as u32) != Some(white)
                });
            if all_painted {
                out.push(image.get(x, y).unwrap());
            }
        }
    }
    out
}

#[test]
fn a_perfect_map_draws_a_curve_at_one_and_a_mesh_in_the_zero_colour_and_a_wrong_one_does_not() {
    let dir = setup();
    let out = eval_with_plots(dir.path(), "id.txt", "curve.png", "mesh.png");
    assert!(out.status.success(), "{}", stderr(&out));
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(json["accuracy"].as_f64(), Some(0.0));
    assert_eq!(json["plot"], "curve.png");
    assert_eq!(json["plot_mesh"], "mesh.png");

    let curve = read_png(&dir.path().join("curve.png")).unwrap();
    assert_eq!((curve.width(), curve.height()), (800, 560));
    // Every point has error 0 <= x: one horizontal line (a few pixels thick)
    // across the plot, at the top.
    let rows = curve_rows(&curve);
    assert!(!rows.is_empty() && rows.len() <= 4, "curve rows {rows:?}");
    assert!(rows[0] < 560 / 4, "the line is at the top: row {}", rows[0]);
    let run = pixels(&curve)
        .filter(|&(_, y, p)| y == rows[0] && p == PALETTE[0])
        .count();
    assert!(run > 800 / 2, "the line spans the axis: {run} pixels");
    let inked = pixels(&curve)
        .filter(|&(_, _, p)| p == [20, 20, 20])
        .count();
    assert!(inked > 2000, "axes, ticks and labels: {inked} pixels");

    let mesh = read_png(&dir.path().join("mesh.png")).unwrap();
    assert_eq!((mesh.width(), mesh.height()), (800, 560));
    let interior = interior_mesh_pixels(&mesh);
    assert!(
        interior.len() > 5000,
        "the torus is drawn: {}",
        interior.len()
    );
    let off: Vec<&[u8; 3]> = interior.iter().filter(|p| !is_zero_colour(**p)).collect();
    assert!(
        off.is_empty(),
        "{} pixels not of the zero colour, e.g. {:?}",
        off.len(),
        off.first()
    );

    // Errors spread up to ~25: a rising curve and lighter vertices.
    let out = eval_with_plots(dir.path(), "shifted.txt", "curve_t.png", "mesh_t.png");
    assert!(out.status.success(), "{}", stderr(&out));
    let curve = read_png(&dir.path().join("curve_t.png")).unwrap();
    assert!(curve_rows(&curve).len() > 20, "the curve climbs");
    let mesh = read_png(&dir.path().join("mesh_t.png")).unwrap();
    let interior = interior_mesh_pixels(&mesh);
    assert!(interior.iter().filter(|p| !is_zero_colour(**p)).count() > interior.len() / 2);
}

#[test]
fn bad_plot_destinations_exit_1_and_write_nothing() {
    let dir = setup();
    let absent = |names: &[&str]| names.iter().all(|n| !dir.path().join(n).exists());
    let out = eval_with_plots(dir.path(), "id.txt", "no_such_dir/c.png", "m.png");
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    assert!(stderr(&out).contains("no_such_dir"), "{}", stderr(&out));
    assert!(out.stdout.is_empty());
    assert!(absent(&["m.png"]));

    let out = eval_with_plots(dir.path(), "id.txt", "same.png", "same.png");
    assert_eq!(out.status.code(), Some(1));
    assert!(absent(&["same.png"]));

    std::fs::create_dir(dir.path().join("a_dir")).unwrap();
    let out = eval_with_plots(dir.path(), "id.txt", "c.png", "a_dir");
    assert_eq!(out.status.code(), Some(1));
    assert!(stderr(&out).contains("a_dir"), "{}", stderr(&out));
    assert!(absent(&["c.png"]));

    // Too small for the labels: refused after the metrics, still nothing written.
    let out = eval_curve(dir.path(), &["--plot-size", "100x80"]);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    assert!(absent(&["c.png"]));
    // Values clap rejects are usage errors.
    for bad in [
        ["--plot-max", "-1"],
        ["--plot-size", "0x10"],
        ["--plot-views", "sideways"],
    ] {
        let out = eval_curve(dir.path(), &bad);
        assert_eq!(out.status.code(), Some(2), "{bad:?}: {}", stderr(&out));
    }
    assert!(absent(&["c.png"]));
}

fn match_run(dir: &Path, flags: &[&str], out_dir: &str) -> Output {
    let mut args = vec![
        "match",
        "torus.off",
        "torus.off",
        "--init",
        "map",
        "--init-map",
        "id.txt",
        "--preset",
        "zoomout",
        "-k",
        "60",
        "--config",
        "small.toml",
        "-o",
        out_dir,
    ];
    args.extend_from_slice(flags);
    fm_in(dir, &args)
}

#[test]
fn quiet_runs_print_nothing_on_stderr_and_verbose_runs_print_more() {
    let dir = setup();
    std::fs::write(
        dir.path().join("small.toml"),
        "k_init = 10\nstep = 10\nnit = 4\n",
    )
    .unwrap();
    let default = match_run(dir.path(), &[], "out_default");
    assert!(default.status.success(), "{}", stderr(&default));
    assert!(
        stderr(&default).contains("fm match:"),
        "{}",
        stderr(&default)
    );

    for (flags, out_dir) in [
        (&["--quiet"][..], "out_q1"),
        (&["-q"], "out_q2"),
        (&["-q", "-v"], "out_q3"),
    ] {
        let quiet = match_run(dir.path(), flags, out_dir);
        assert!(quiet.status.success(), "{flags:?}: {}", stderr(&quiet));
        assert!(quiet.stderr.is_empty(), "{flags:?}: {}", stderr(&quiet));
        assert!(dir.path().join(out_dir).join("src_to_tgt.txt").is_file());
    }
    // The flag also goes before the command name.
    let mut args = vec!["-q"];
    args.extend(["info", "torus.off"]);
    let info = fm_in(dir.path(), &args);
    assert!(info.status.success() && info.stderr.is_empty());
    assert!(!info.stdout.is_empty(), "results stay on stdout");

    let verbose = match_run(dir.path(), &["-v"], "out_v");
    assert!(verbose.status.success(), "{}", stderr(&verbose));
    let (v, d) = (stderr(&verbose), stderr(&default));
    assert!(
        v.lines().count() > d.lines().count(),
        "-v:\n{v}\ndefault:\n{d}"
    );
    assert!(
        v.contains("basis") && v.contains(" s"),
        "timings per stage: {v}"
    );
    let debug = match_run(dir.path(), &["-vv"], "out_vv");
    assert!(stderr(&debug).lines().count() > v.lines().count());
    // The results do not depend on the verbosity.
    let read =
        |d: &str| std::fs::read_to_string(dir.path().join(d).join("src_to_tgt.txt")).unwrap();
    assert_eq!(read("out_default"), read("out_q1"));
    assert_eq!(read("out_default"), read("out_v"));
}

#[test]
fn eval_help_documents_the_pictures() {
    assert_help_mentions(
        &["eval"],
        &[
            "--plot ",
            "--plot-mesh",
            "SOURCE",
            "d_TGT(T(x), gt(x))",
            "--color-max",
            "Example",
        ],
    );
    assert_help_mentions(&[], &["--quiet", "--verbose", "Exit codes"]);
}

#[test]
fn the_documented_eval_examples_run() {
    let commands: Vec<Vec<String>> = documented_commands()
        .into_iter()
        .filter(|c| c.first().map(String::as_str) == Some("eval"))
        .collect();
    assert!(
        commands.iter().any(|c| c.iter().any(|a| a == "--plot")),
        "docs/cli.md shows --plot"
    );
    let dir = tempfile::tempdir().unwrap();
    // The inputs the examples name (files of `fm demo` there): the torus for
    // every mesh, the identity for every map, so each example is valid.
    let n = NU * NV;
    for command in &commands {
        for word in &command[1..] {
            let path = dir.path().join(word);
            if !word.starts_with("fm-demo/") || path.exists() {
                continue;
            }
            std::fs::create_dir_all(path.parent().unwrap()).unwrap();
            let text = match word.rsplit('.').next() {
                Some("off") => torus_off(NU, NV),
                Some("txt") => lines(0..n),
                other => panic!("no stand-in for an input of type {other:?}: {word}"),
            };
            std::fs::write(&path, text).unwrap();
        }
    }
    for command in &commands {
        let args: Vec<&str> = command.iter().map(String::as_str).collect();
        let out = fm_in(dir.path(), &args);
        assert!(
            out.status.success(),
            "documented example `fm {}` failed: {}",
            command.join(" "),
            stderr(&out)
        );
        if command.iter().any(|a| a == "--json") {
            let _: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        }
        for flag in ["--plot", "--plot-mesh"] {
            if let Some(k) = command.iter().position(|a| a == flag) {
                let png: PathBuf = dir.path().join(&command[k + 1]);
                let image = read_png(&png).unwrap();
                assert!(image.width() >= 240 && image.height() >= 180);
            }
        }
    }
}
