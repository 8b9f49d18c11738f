//! An interactive viewer of a correspondence in one self-contained HTML
//! file: both meshes side by side in WebGL, cameras in sync, colourings
//! carried along the map, picking and landmarks. Nothing but a browser is
//! needed to open it (no network, no CDN).
//!
//! The page is `assets/viewer.html` with `assets/viewer.js` (plain
//! JavaScript, WebGL 1), both embedded at build time, and the pair as JSON
//! whose arrays are base64 of little-endian numbers: positions float32
//! (#V x 3), faces uint32 (#F x 3), maps uint32, errors float32, the
//! source's position colours uint8 (those of [`crate::source_colors`]).
//! `viewer.js` documents the data, the camera model (the same views as
//! [`crate::View`]) and the URL hash (`#pick=src:123`, `#view=30:10`,
//! `#mode=pattern`).
//!
//! Colourings in the page: *position* (the source by position, carried to
//! the target: pulled along `p2p_21` when given, else pushed along `p2p_12`
//! with unreached target vertices grey, as `fm render`); *pattern* (a
//! checkerboard over the same colours, so tears, stretches and reflections
//! of the map show); *error* (per source vertex, viridis up to
//! `error_max`, when ground truth gave errors).

use crate::colors::{source_colors, viridis, UNMATCHED_GREY};
use crate::plot::resolve_color_max;
use crate::{check_len, check_map, VizError};
use fm_mesh::TriMesh;
use std::path::Path;

/// The page template: the data goes at [`DATA_SLOT`], the script at
/// [`SCRIPT_SLOT`].
const TEMPLATE: &str = include_str!("../assets/viewer.html");
/// The viewer's code.
const SCRIPT: &str = include_str!("../assets/viewer.js");
const DATA_SLOT: &str = "/*FM_DATA*/";
const SCRIPT_SLOT: &str = "/*FM_SCRIPT*/";

/// The colouring a page opens with (the reader switches in the page).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Coloring {
    /// The source by position, carried to the target along the map.
    #[default]
    Position,
    /// A checkerboard over the position colours.
    Pattern,
    /// The per-vertex errors (needs [`ViewerPair::vertex_errors`]).
    Error,
}

impl Coloring {
    /// The name the page (and its `#mode=` hash) uses.
    pub fn name(self) -> &'static str {
        match self {
            Coloring::Position => "position",
            Coloring::Pattern => "pattern",
            Coloring::Error => "error",
        }
    }
}

/// What the viewer shows. Maps are in the vertex ids of `src` and `tgt` as
/// given (for `fm match` outputs: the meshes as read from their files).
#[derive(Debug, Clone, Copy)]
pub struct ViewerPair<'a> {
    /// The source S1 (n1 vertices), drawn on the left.
    pub src: &'a TriMesh,
    /// The target S2 (n2 vertices), drawn on the right.
    pub tgt: &'a TriMesh,
    /// Caption of the source (e.g. its file name).
    pub src_name: &'a str,
    /// Caption of the target.
    pub tgt_name: &'a str,
    /// n1 entries: the target vertex of each source vertex.
    pub p2p_12: Option<&'a [usize]>,
    /// n2 entries: the source vertex of each target vertex.
    pub p2p_21: Option<&'a [usize]>,
    /// n1 entries: the error of each source vertex's image (x100 units,
    /// NaN where there is no ground truth), e.g. from
    /// [`crate::plot::vertex_errors`]; enables the error colouring.
    pub vertex_errors: Option<&'a [f64]>,
    /// The error drawn yellow, and above; not positive and finite: the
    /// largest finite error (as [`crate::plot::ErrorMapOptions::color_max`]).
    pub error_max: f64,
    /// `(source vertex, target vertex)` pairs drawn as markers labelled 1, 2, ...
    pub landmarks: &'a [(usize, usize)],
    /// The page title.
    pub title: &'a str,
    /// The colouring the page opens with (the URL's `#mode=` overrides it).
    pub coloring: Coloring,
}

impl<'a> ViewerPair<'a> {
    /// `src` and `tgt` with no map yet, captions "source" and "target", no
    /// errors (error_max 10 as `fm eval`), no landmarks.
    pub fn new(src: &'a TriMesh, tgt: &'a TriMesh) -> ViewerPair<'a> {
        ViewerPair {
            src,
            tgt,
            src_name: "source",
            tgt_name: "target",
            p2p_12: None,
            p2p_21: None,
            vertex_errors: None,
            error_max: 10.0,
            landmarks: &[],
            title: "fm view",
            coloring: Coloring::Position,
        }
    }

    /// Check sizes and indices against the meshes.
    fn check(&self) -> Result<(), VizError> {
        let (n1, n2) = (self.src.n_vertices(), self.tgt.n_vertices());
        if self.p2p_12.is_none() && self.p2p_21.is_none() {
            return Err(VizError::InvalidArgument(
                "viewer: no map to show: give p2p_12 (src_to_tgt.txt) and/or p2p_21".into(),
            ));
        }
        if n1.max(n2) > u32::MAX as usize {
            return Err(VizError::InvalidArgument(format!(
                "viewer: {} vertices do not fit the page's 32-bit indices",
                n1.max(n2)
            )));
        }
        if let Some(map) = self.p2p_12 {
            check_len(
                map.len(),
                n1,
                "viewer: p2p_12",
                "one entry per source vertex",
            )?;
            check_map(map, n2, "viewer: p2p_12", "target")?;
        }
        if let Some(map) = self.p2p_21 {
            check_len(
                map.len(),
                n2,
                "viewer: p2p_21",
                "one entry per target vertex",
            )?;
            check_map(map, n1, "viewer: p2p_21", "source")?;
        }
        if self.coloring == Coloring::Error && self.vertex_errors.is_none() {
            return Err(VizError::InvalidArgument(
                "viewer: the error colouring needs per-vertex errors".into(),
            ));
        }
        if let Some(errors) = self.vertex_errors {
            check_len(
                errors.len(),
                n1,
                "viewer: vertex errors",
                "one per source vertex (NaN for none)",
            )?;
        }
        let (src_ids, tgt_ids): (Vec<usize>, Vec<usize>) = self.landmarks.iter().copied().unzip();
        check_map(&src_ids, n1, "viewer: landmarks (source column)", "source")?;
        check_map(&tgt_ids, n2, "viewer: landmarks (target column)", "target")?;
        Ok(())
    }
}

/// The viewer page of `pair` as one HTML document.
///
/// Errors: no map, a map or error array whose length is not its mesh's
/// vertex count, an entry or landmark that is not a vertex of its mesh.
pub fn viewer_html(pair: &ViewerPair<'_>) -> Result<String, VizError> {
    pair.check()?;
    let mesh_json = |mesh: &TriMesh, name: &str| {
        let positions: Vec<u8> = mesh
            .vertices()
            .iter()
            .flat_map(|p| p.iter().flat_map(|&x| (x as f32).to_le_bytes()))
            .collect();
        let faces: Vec<u8> = mesh
            .faces()
            .iter()
            .flat_map(|f| f.iter().flat_map(|&i| (i as u32).to_le_bytes()))
            .collect();
        serde_json::json!({
            "name": name,
            "positions": base64(&positions),
            "faces": base64(&faces),
        })
    };
    let map_json = |map: Option<&[usize]>| {
        map.map(|m| {
            let bytes: Vec<u8> = m.iter().flat_map(|&i| (i as u32).to_le_bytes()).collect();
            base64(&bytes)
        })
    };
    let colors: Vec<u8> = source_colors(pair.src).into_iter().flatten().collect();
    let lut: Vec<u8> = (0..256)
        .flat_map(|i| viridis(f64::from(i) / 255.0))
        .collect();
    let errors = pair.vertex_errors.map(|e| {
        let bytes: Vec<u8> = e.iter().flat_map(|&x| (x as f32).to_le_bytes()).collect();
        base64(&bytes)
    });
    let error_max = resolve_color_max(pair.vertex_errors.unwrap_or(&[]), pair.error_max);
    let data = serde_json::json!({
        "version": 1,
        "title": pair.title,
        "mode": pair.coloring.name(),
        "meshes": [mesh_json(pair.src, pair.src_name), mesh_json(pair.tgt, pair.tgt_name)],
        "colors_src": base64(&colors),
        "p2p_12": map_json(pair.p2p_12),
        "p2p_21": map_json(pair.p2p_21),
        "errors": errors,
        "error_max": error_max,
        "viridis": base64(&lut),
        "unmatched": UNMATCHED_GREY,
        "landmarks": pair.landmarks.iter().map(|&(a, b)| [a, b]).collect::<Vec<_>>(),
    });
    // JSON has '<' only inside strings, where \u003c reads the same: the
    // data can never close its <script> element.
    let data = data.to_string().replace('<', "\\u003c");
    let (head, rest) = TEMPLATE
        .split_once(DATA_SLOT)
        .expect("viewer.html has the data slot");
    let (middle, tail) = rest
        .split_once(SCRIPT_SLOT)
        .expect("viewer.html has the script slot");
    let mut page = String::with_capacity(TEMPLATE.len() + SCRIPT.len() + data.len());
    for part in [head, &data, middle, SCRIPT, tail] {
        page.push_str(part);
    }
    Ok(page)
}

/// Write the viewer page of `pair` to `path` atomically (see
/// [`viewer_html`] for the errors; nothing is written on one).
pub fn write_viewer(path: &Path, pair: &ViewerPair<'_>) -> Result<(), VizError> {
    let page = viewer_html(pair)?;
    fm_mesh::io::write_atomic(path, |out| out.write_all(page.as_bytes()))?;
    Ok(())
}

/// Standard base64 (RFC 4648, `+/`, padded), as the browser's `atob` reads.
fn base64(bytes: &[u8]) -> String {
    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            *chunk.get(1).unwrap_or(&0),
            *chunk.get(2).unwrap_or(&0),
        ];
        let n = u32::from(b[0]) << 16 | u32::from(b[1]) << 8 | u32::from(b[2]);
        for k in 0..4 {
            if k <= chunk.len() {
                out.push(ALPHABET[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_matches_rfc_4648_vectors() {
        for (plain, coded) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(base64(plain.as_bytes()), coded, "{plain:?}");
        }
        assert_eq!(base64(&[0xfb, 0xff, 0xbf]), "+/+/");
    }

    #[test]
    fn the_assets_have_their_slots_once_and_cannot_close_the_script() {
        assert_eq!(TEMPLATE.matches(DATA_SLOT).count(), 1);
        assert_eq!(TEMPLATE.matches(SCRIPT_SLOT).count(), 1);
        assert!(TEMPLATE.find(DATA_SLOT) < TEMPLATE.find(SCRIPT_SLOT));
        assert!(!SCRIPT.to_ascii_lowercase().contains("</script"));
        // Offline: no address to fetch anything from.
        for asset in [TEMPLATE, SCRIPT] {
            assert!(!asset.contains("http://") && !asset.contains("https://"));
        }
    }
}
