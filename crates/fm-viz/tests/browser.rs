//! The viewer page in a real browser: headless Chromium loads it, takes a
//! screenshot and logs the page's status (`console.log("fm-status ...")`
//! from the same run). Checked: the page is ready with no error and no
//! uncaught exception, both meshes are drawn (non-background pixels in both
//! halves), and a pick from the URL (`#pick=src:123`) puts its two magenta
//! markers where the map says: at the projection of source vertex 123 and
//! of target vertex `p2p_12[123]`, computed here from the camera model that
//! `assets/viewer.js` documents, and nowhere else.
//!
//! Skipped, with a printed reason, when no Chromium is installed (`.ci/run`
//! installs Debian's `chromium`; `FM_CHROMIUM=/path/to/chrome` picks
//! another). The same page in Firefox (on a virtual display, `xvfb-run`;
//! `FM_FIREFOX` picks the binary) is checked through the page's own
//! read-back of its pixels and the markers it reports (an ignored test,
//! skipped without Firefox or xvfb-run). The 2 x 80K-vertex timing is an
//! ignored test too:
//! `cargo test -p fm-viz --test browser large_pair -- --ignored --nocapture`.

use fm_mesh::io::{ids, IdBase};
use fm_mesh::TriMesh;
use fm_test_support::{fixture_mesh, fixture_path, shared_mesh};
use fm_viz::{read_png, write_viewer, RgbImage, View, ViewerPair};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const WINDOW: (u32, u32) = (1200, 600);
const PICK_COLOR: [u8; 3] = [255, 0, 255];
/// The initial zoom of the page (`resetCamera` in viewer.js).
const ZOOM: f64 = 0.95;

/// The bundled pair and its ground truth `p2p_12` (n1 entries).
fn bundled_pair() -> (TriMesh, TriMesh, Vec<usize>) {
    let src = fixture_mesh("pair/creature_a.off");
    let tgt = fixture_mesh("pair/creature_b.off");
    let (n1, n2) = (src.n_vertices(), tgt.n_vertices());
    let p2p_12 = ids::read_map(
        &fixture_path("pair/gt_a_to_b.txt"),
        IdBase::Zero,
        n1,
        n2,
        ("source", "target"),
    )
    .unwrap()
    .into_vec();
    (src, tgt, p2p_12)
}

fn chromium() -> Option<PathBuf> {
    if let Some(path) = std::env::var_os("FM_CHROMIUM") {
        return Some(PathBuf::from(path));
    }
    let path = std::env::var_os("PATH")?;
    ["chromium", "chromium-browser", "google-chrome"]
        .iter()
        .flat_map(|name| std::env::split_paths(&path).map(move |dir| dir.join(name)))
        .find(|candidate| candidate.is_file())
}

/// What one headless run gave: the screenshot, the last status the page
/// logged, the browser's log, and the wall time of the run.
struct Run {
    shot: RgbImage,
    status: serde_json::Value,
    log: String,
    seconds: f64,
}

/// Load `page` with `hash` in headless Chromium (software WebGL), with a
/// window of `WINDOW`; `None` (and a printed reason) without a browser.
fn run_browser(page: &Path, hash: &str) -> Option<Run> {
    let Some(browser) = chromium() else {
        eprintln!("skipped: no Chromium found (apt-get install chromium, or set FM_CHROMIUM)");
        return None;
    };
    let dir = page.parent().unwrap();
    let profile = dir.join("profile");
    let shot = dir.join("shot.png");
    let url = format!("file://{}#{hash}", page.display());
    let start = Instant::now();
    let child = Command::new(&browser)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--use-angle=swiftshader",
            "--enable-unsafe-swiftshader",
            "--hide-scrollbars",
            "--enable-logging=stderr",
            "--v=0",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .arg(format!("--window-size={},{}", WINDOW.0, WINDOW.1))
        .arg(format!("--screenshot={}", shot.display()))
        .arg(&url)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap_or_else(|e| panic!("{}: {e}", browser.display()));
    let log = wait_for(child, &browser);
    let seconds = start.elapsed().as_secs_f64();
    let status = last_status(&log);
    let shot = read_png(&shot).unwrap_or_else(|e| panic!("no screenshot ({e}); log:\n{log}"));
    Some(Run {
        shot,
        status,
        log,
        seconds,
    })
}

/// Firefox and a virtual X display (`xvfb-run`; headless Firefox has no
/// software WebGL without one), or `None` with the reason.
fn firefox() -> Result<(PathBuf, PathBuf), &'static str> {
    let path = std::env::var_os("PATH").unwrap_or_default();
    let find = |names: &[&str]| {
        names
            .iter()
            .flat_map(|name| std::env::split_paths(&path).map(move |dir| dir.join(name)))
            .find(|candidate| candidate.is_file())
    };
    let browser = std::env::var_os("FM_FIREFOX")
        .map(PathBuf::from)
        .or_else(|| find(&["firefox", "firefox-esr"]))
        .ok_or("no Firefox found (apt-get install firefox-esr, or set FM_FIREFOX)")?;
    let xvfb = find(&["xvfb-run"]).ok_or("no xvfb-run found (apt-get install xvfb)")?;
    Ok((browser, xvfb))
}

/// Load `page` with `hash` in Firefox on a virtual display (Mesa's software
/// GL) with a fresh profile that prints the console on stdout; the status
/// the page logged and the whole log. Firefox's `--screenshot` leaves
/// WebGL canvases out, so drawing is checked by the page's own read-back
/// (`status.drawn`), and the run only serves to load the page and exit.
fn run_firefox(page: &Path, hash: &str) -> Option<(serde_json::Value, String, f64)> {
    let (browser, xvfb) = match firefox() {
        Ok(found) => found,
        Err(reason) => {
            eprintln!("skipped: {reason}");
            return None;
        }
    };
    let dir = page.parent().unwrap();
    let profile = dir.join("firefox-profile");
    std::fs::create_dir_all(&profile).unwrap();
    std::fs::write(
        profile.join("user.js"),
        [
            "devtools.console.stdout.content\", true",
            "webgl.force-enabled\", true",
            "browser.shell.checkDefaultBrowser\", false",
            "app.update.enabled\", false",
            "datareporting.policy.dataSubmissionEnabled\", false",
        ]
        .map(|pref| format!("user_pref(\"{pref});\n"))
        .concat(),
    )
    .unwrap();
    let start = Instant::now();
    let child = Command::new(&xvfb)
        .args(["-a", "-s", "-screen 0 1280x800x24"])
        .arg(&browser)
        .arg("-no-remote")
        .arg("-profile")
        .arg(&profile)
        .arg(format!("--window-size={},{}", WINDOW.0, WINDOW.1))
        .arg("--screenshot")
        .arg(dir.join("firefox.png"))
        .arg(format!("file://{}#{hash}", page.display()))
        .env("LIBGL_ALWAYS_SOFTWARE", "1")
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap_or_else(|e| panic!("{}: {e}", xvfb.display()));
    let log = wait_for(child, &browser);
    let seconds = start.elapsed().as_secs_f64();
    Some((last_status(&log), log, seconds))
}

/// Wait (at most 90 s) for `child` to exit; its stdout and stderr, which
/// it must have been given as pipes (either may be absent).
fn wait_for(mut child: std::process::Child, browser: &Path) -> String {
    let start = Instant::now();
    let pipes: Vec<Box<dyn std::io::Read + Send>> = [
        child
            .stdout
            .take()
            .map(|p| Box::new(p) as Box<dyn std::io::Read + Send>),
        child
            .stderr
            .take()
            .map(|p| Box::new(p) as Box<dyn std::io::Read + Send>),
    ]
    .into_iter()
    .flatten()
    .collect();
    let readers: Vec<_> = pipes
        .into_iter()
        .map(|p| std::thread::spawn(move || std::io::read_to_string(p).unwrap_or_default()))
        .collect();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > Duration::from_secs(90) {
            let _ = child.kill();
            panic!("{} did not finish within 90 s", browser.display());
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    readers.into_iter().map(|r| r.join().unwrap()).collect()
}

/// The last status the page logged (`console.log("fm-status {...}")`):
/// Chromium writes the message as is (`"fm-status {..}", source: ...`),
/// Firefox as a JavaScript string (`console.log: "fm-status {\"ready\"..}"`).
fn last_status(log: &str) -> serde_json::Value {
    log.lines()
        .rev()
        .find_map(|line| {
            let json = line.split_once("\"fm-status ")?.1;
            let json = json.rsplit_once("\", source:").map_or(json, |(j, _)| j);
            if json.starts_with("{\\\"") {
                let json = json.strip_suffix('"').unwrap_or(json);
                let json = json.replace("\\\"", "\"").replace("\\\\", "\\");
                return serde_json::from_str::<serde_json::Value>(&json).ok();
            }
            serde_json::from_str::<serde_json::Value>(json).ok()
        })
        .unwrap_or_else(|| panic!("the page logged no status; browser log:\n{log}"))
}

/// Ready, no error caught by the page, no uncaught exception in the log.
fn assert_clean(run: &Run) {
    assert_eq!(run.status["ready"], true, "{}", run.status);
    assert_eq!(
        run.status["errors"].as_array().map(Vec::len),
        Some(0),
        "{}",
        run.status
    );
    for line in run.log.lines() {
        assert!(!line.contains("Uncaught"), "{line}");
    }
}

/// Where the page draws vertex `v` of `mesh` on side `side` (0 source, 1
/// target) seen from `view` with the initial zoom and no pan: the camera
/// model of viewer.js (centre on the bounding box, scale 2 / diagonal, the
/// frame of [`View::frame`], orthographic, zoom 0.95 of the smaller side
/// of each half of the canvas).
fn expected_pixel(
    mesh: &TriMesh,
    v: usize,
    side: usize,
    view: View,
    canvas: &serde_json::Value,
) -> (f64, f64) {
    let bbox = fm_mesh::geometry::bounding_box(mesh);
    let diag = (0..3)
        .map(|d| (bbox.max[d] - bbox.min[d]).powi(2))
        .sum::<f64>()
        .sqrt();
    let q: Vec<f64> = (0..3)
        .map(|d| (mesh.vertices()[v][d] - (bbox.min[d] + bbox.max[d]) / 2.0) * 2.0 / diag)
        .collect();
    let (right, up, _) = view.frame();
    let dot = |a: [f64; 3]| a[0] * q[0] + a[1] * q[1] + a[2] * q[2];
    let get = |k: &str| canvas[k].as_f64().unwrap();
    let (w, h) = (get("width") / 2.0, get("height"));
    let m = w.min(h);
    let (cx, cy) = (ZOOM * m / w * dot(right), ZOOM * m / h * dot(up));
    (
        get("left") + side as f64 * w + (cx + 1.0) * w / 2.0,
        get("top") + (1.0 - cy) * h / 2.0,
    )
}

/// The reported `(side, vertex, (x, y))` of the first marker of `kind`.
fn marker(status: &serde_json::Value, kind: &str) -> (String, usize, (f64, f64)) {
    let m = status["markers"]
        .as_array()
        .unwrap()
        .iter()
        .find(|m| m["kind"] == kind)
        .unwrap_or_else(|| panic!("no {kind} marker: {status}"));
    (
        m["side"].as_str().unwrap().to_string(),
        m["vertex"].as_u64().unwrap() as usize,
        (m["x"].as_f64().unwrap(), m["y"].as_f64().unwrap()),
    )
}

/// The markers at `centres` (expected pixels) are reported there (within
/// half a pixel), drawn in the pick colour, and no other pixel has it.
fn assert_pick_markers(run: &Run, reported: [(f64, f64); 2], centres: [(f64, f64); 2]) {
    assert_at_camera_model(reported, centres);
    let shot = &run.shot;
    for &(cx, cy) in &centres {
        for (dx, dy) in [(0, 0), (-2, 0), (2, 0), (0, -2), (0, 2)] {
            let c = shot
                .get((cx as i64 + dx) as u32, (cy as i64 + dy) as u32)
                .unwrap();
            assert!(
                near(c, PICK_COLOR),
                "({cx:.0}, {cy:.0}) + ({dx}, {dy}) is {c:?}"
            );
        }
    }
    for y in 0..shot.height() {
        for x in 0..shot.width() {
            if near(shot.get(x, y).unwrap(), PICK_COLOR) {
                let close = centres
                    .iter()
                    .any(|&(cx, cy)| (x as f64 + 0.5 - cx).hypot(y as f64 + 0.5 - cy) < 9.0);
                assert!(close, "stray pick-coloured pixel at ({x}, {y})");
            }
        }
    }
}

/// The marker positions the page reports are those of the camera model
/// (within half a pixel).
fn assert_at_camera_model(reported: [(f64, f64); 2], centres: [(f64, f64); 2]) {
    for (r, e) in reported.iter().zip(&centres) {
        assert!(
            (r.0 - e.0).abs() < 0.5 && (r.1 - e.1).abs() < 0.5,
            "reported {r:?}, camera model {e:?}"
        );
    }
}

/// The page read back non-background pixels on both halves of its canvas.
fn assert_drawn(status: &serde_json::Value) {
    let drawn: Vec<f64> = status["drawn"]
        .as_array()
        .unwrap_or_else(|| panic!("no drawn fractions: {status}"))
        .iter()
        .map(|f| f.as_f64().unwrap())
        .collect();
    assert!(
        drawn.len() == 2 && drawn.iter().all(|&f| f > 0.05 && f < 0.95),
        "{drawn:?}"
    );
}

/// Write the viewer page of `pair` to `dir/pair.html`; its path.
fn write_page(dir: &Path, pair: &ViewerPair<'_>) -> PathBuf {
    let page = dir.join("pair.html");
    write_viewer(&page, pair).unwrap();
    page
}

/// The page of the bundled pair with its ground truth as the map, in
/// `dir`: the meshes, the map (n1 entries) and the page's path.
fn bundled_page(dir: &Path) -> (TriMesh, TriMesh, Vec<usize>, PathBuf) {
    let (src, tgt, p2p_12) = bundled_pair();
    let pair = ViewerPair {
        p2p_12: Some(&p2p_12),
        ..ViewerPair::new(&src, &tgt)
    };
    let page = write_page(dir, &pair);
    (src, tgt, p2p_12, page)
}

/// Where the camera model puts the two markers of a pick of source vertex
/// `picked` (`#pick=src:...`) in the front view: the pick, and its image
/// `p2p_12[picked]` on the target.
fn front_pick_centres(
    src: &TriMesh,
    tgt: &TriMesh,
    p2p_12: &[usize],
    picked: usize,
    canvas: &serde_json::Value,
) -> [(f64, f64); 2] {
    [
        expected_pixel(src, picked, 0, View::Front, canvas),
        expected_pixel(tgt, p2p_12[picked], 1, View::Front, canvas),
    ]
}

fn near(a: [u8; 3], b: [u8; 3]) -> bool {
    a.iter().zip(&b).all(|(x, y)| x.abs_diff(*y) <= 12)
}

#[test]
fn the_page_draws_both_meshes_and_the_markers_of_a_pick_where_the_map_says() {
    let dir = tempfile::tempdir().unwrap();
    let (src, tgt, p2p_12, page) = bundled_page(dir.path());
    let picked = 123;
    let Some(run) = run_browser(&page, &format!("pick=src:{picked}")) else {
        return;
    };
    eprintln!("headless run: {:.2} s wall", run.seconds);
    assert_clean(&run);
    let canvas = &run.status["canvas"];
    let (left, top) = (
        canvas["left"].as_f64().unwrap(),
        canvas["top"].as_f64().unwrap(),
    );
    let (width, height) = (
        canvas["width"].as_f64().unwrap(),
        canvas["height"].as_f64().unwrap(),
    );
    assert!(width >= 600.0 && height >= 300.0, "{canvas}");

    // Both halves of the canvas hold a drawn mesh on the white background.
    let shot = &run.shot;
    for side in 0..2 {
        let x0 = (left + side as f64 * width / 2.0) as u32;
        let (mut drawn, mut total) = (0usize, 0usize);
        for y in top as u32 + 30..(top + height) as u32 {
            for x in x0..x0 + (width / 2.0) as u32 {
                total += 1;
                if shot.get(x, y).is_some_and(|c| c != [255, 255, 255]) {
                    drawn += 1;
                }
            }
        }
        let fraction = drawn as f64 / total as f64;
        assert!(
            fraction > 0.05,
            "side {side}: {fraction:.3} of the half drawn"
        );
    }

    // The page's own read-back agrees.
    assert_drawn(&run.status);

    // The two markers: the pick and its image under p2p_12.
    let (pick_side, pick_vertex, pick_xy) = marker(&run.status, "pick");
    let (image_side, image_vertex, image_xy) = marker(&run.status, "image");
    assert_eq!((pick_side.as_str(), pick_vertex), ("src", picked));
    assert_eq!((image_side.as_str(), image_vertex), ("tgt", p2p_12[picked]));
    let centres = front_pick_centres(&src, &tgt, &p2p_12, picked, canvas);
    assert_pick_markers(&run, [pick_xy, image_xy], centres);
}

/// From the target, with only the map back, another view, the pattern
/// colouring and landmarks: the pick's image is the source vertex
/// `p2p_21[j]`, drawn where that view puts it; landmarks get markers.
#[test]
fn a_target_pick_follows_the_map_back_in_a_turned_view() {
    let (src, tgt, p2p_12) = bundled_pair();
    // Any total map back works here: the nearest-id inverse of the truth.
    let mut p2p_21 = vec![0; tgt.n_vertices()];
    for (i, &j) in p2p_12.iter().enumerate().rev() {
        p2p_21[j] = i;
    }
    let landmarks = [(10, p2p_12[10]), (2000, p2p_12[2000])];
    let dir = tempfile::tempdir().unwrap();
    let pair = ViewerPair {
        p2p_21: Some(&p2p_21),
        landmarks: &landmarks,
        ..ViewerPair::new(&src, &tgt)
    };
    let page = write_page(dir.path(), &pair);
    let picked = 777;
    let Some(run) = run_browser(
        &page,
        &format!("pick=tgt:{picked}&view=150:20&mode=pattern"),
    ) else {
        return;
    };
    assert_clean(&run);
    assert_eq!(run.status["mode"], "pattern");
    let canvas = &run.status["canvas"];
    let (_, _, pick_xy) = marker(&run.status, "pick");
    let (image_side, image_vertex, image_xy) = marker(&run.status, "image");
    assert_eq!((image_side.as_str(), image_vertex), ("src", p2p_21[picked]));
    let view = View::Orbit {
        azimuth: 150.0,
        elevation: 20.0,
    };
    let centres = [
        expected_pixel(&tgt, picked, 1, view, canvas),
        expected_pixel(&src, p2p_21[picked], 0, view, canvas),
    ];
    assert_pick_markers(&run, [pick_xy, image_xy], centres);
    let n_landmarks = run.status["markers"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|m| m["kind"] == "landmark")
        .count();
    assert_eq!(n_landmarks, 2 * landmarks.len());
}

/// The same page in Firefox: ready, no error, both meshes drawn (the page's
/// read-back), a pick's markers where the camera model puts the picked
/// vertex and its image. Skipped without Firefox and xvfb-run.
/// Ignored in `cargo test` (a fresh Firefox profile starts in about 11 s);
/// `.ci/run` runs it when Firefox is installed:
/// `cargo test -p fm-viz --test browser firefox -- --ignored`.
#[test]
#[ignore = "starts Firefox (about 11 s): run with --ignored"]
fn firefox_draws_the_page_and_places_a_pick_where_the_map_says() {
    let dir = tempfile::tempdir().unwrap();
    let (src, tgt, p2p_12, page) = bundled_page(dir.path());
    let picked = 123;
    let Some((status, log, seconds)) = run_firefox(&page, &format!("pick=src:{picked}")) else {
        return;
    };
    eprintln!("Firefox run: {seconds:.2} s wall");
    assert_eq!(status["ready"], true, "{status}\n{log}");
    assert_eq!(
        status["errors"].as_array().map(Vec::len),
        Some(0),
        "{status}"
    );
    for line in log.lines() {
        assert!(!line.contains("JavaScript error: file:"), "{line}");
    }
    assert_drawn(&status);
    let canvas = &status["canvas"];
    let (_, _, pick_xy) = marker(&status, "pick");
    let (image_side, image_vertex, image_xy) = marker(&status, "image");
    assert_eq!((image_side.as_str(), image_vertex), ("tgt", p2p_12[picked]));
    let expected = front_pick_centres(&src, &tgt, &p2p_12, picked, canvas);
    assert_at_camera_model([pick_xy, image_xy], expected);
}

/// The size goal and the opening time of a large pair: two FAUST_r shapes
/// subdivided twice (about 80K vertices each) with both maps. The page must
/// be at most 3x the two meshes' OFF files (as our writer writes them);
/// the time from navigation to the first frame (`load_ms`) and the wall
/// time of the whole headless run (browser start included) are printed.
/// `cargo test -p fm-viz --test browser large_pair -- --ignored --nocapture`
#[test]
#[ignore = "measures a 2 x 80K-vertex page: run with --ignored --nocapture"]
fn a_large_pair_is_small_enough_and_opens_quickly() {
    let dir = tempfile::tempdir().unwrap();
    let mut meshes = Vec::new();
    let mut off_bytes = 0;
    for name in ["tr_reg_000.off", "tr_reg_001.off"] {
        let mesh = shared_mesh(&format!("data/faust_r/{name}"));
        let big = fm_mesh::subdivide::midpoint_subdivide(&mesh, 2).unwrap();
        let off = dir.path().join(name);
        fm_mesh::io::write_mesh(&off, &big, None).unwrap();
        off_bytes += std::fs::metadata(&off).unwrap().len();
        meshes.push(big);
    }
    let (n1, n2) = (meshes[0].n_vertices(), meshes[1].n_vertices());
    let p2p_12: Vec<usize> = (0..n1).map(|i| i * n2 / n1).collect();
    let p2p_21: Vec<usize> = (0..n2).map(|j| j * n1 / n2).collect();
    let pair = ViewerPair {
        p2p_12: Some(&p2p_12),
        p2p_21: Some(&p2p_21),
        ..ViewerPair::new(&meshes[0], &meshes[1])
    };
    let t = Instant::now();
    let page = write_page(dir.path(), &pair);
    let write_seconds = t.elapsed().as_secs_f64();
    let page_bytes = std::fs::metadata(&page).unwrap().len();
    let ratio = page_bytes as f64 / off_bytes as f64;
    println!(
        "{n1} + {n2} vertices: page {page_bytes} bytes = {ratio:.2} x the OFF files \
         ({off_bytes} bytes), written in {write_seconds:.2} s"
    );
    assert!(ratio <= 3.0, "the page is {ratio:.2} x the OFF files");
    let Some(run) = run_browser(&page, "pick=src:100&frames=20") else {
        return;
    };
    assert_clean(&run);
    println!(
        "headless Chromium: first frame {:.0} ms after navigation, then {:.1} ms per orbiting \
         frame (software WebGL), whole run {:.2} s",
        run.status["load_ms"].as_f64().unwrap(),
        run.status["frame_ms"].as_f64().unwrap(),
        run.seconds
    );
    // The 2 x 5K pair of the 60 fps goal, on the same software renderer.
    let small: Vec<TriMesh> = ["tr_reg_000.off", "tr_reg_001.off"]
        .iter()
        .map(|name| shared_mesh(&format!("data/faust_r/{name}")))
        .collect();
    let (n1, n2) = (small[0].n_vertices(), small[1].n_vertices());
    let p2p_12: Vec<usize> = (0..n1).map(|i| i * n2 / n1).collect();
    let pair = ViewerPair {
        p2p_12: Some(&p2p_12),
        ..ViewerPair::new(&small[0], &small[1])
    };
    let page = write_page(dir.path(), &pair);
    let Some(run) = run_browser(&page, "frames=60") else {
        return;
    };
    assert_clean(&run);
    println!(
        "{n1} + {n2} vertices: {:.1} ms per orbiting frame (software WebGL)",
        run.status["frame_ms"].as_f64().unwrap()
    );
}
