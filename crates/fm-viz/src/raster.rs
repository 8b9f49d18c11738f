//! A headless software rasterizer for per-vertex-coloured triangle meshes.
//!
//! Each picture is a grid: one row per [`View`], one column per mesh (for a
//! pair: source | target), on a white background. Every cell has its own
//! orthographic [`Camera`] fitted to the mesh as seen from that view, a
//! z-buffer, and Gouraud-shaded Lambert lighting: at each vertex the colour
//! is multiplied by `ambient + diffuse * |n . l|` (two-sided, so open or
//! inconsistently oriented meshes are lit on both faces), then interpolated
//! across the triangle. Cells are rendered supersampled (default 2 x 2)
//! and box-filtered for smooth edges, in parallel.
//!
//! World axes: `+y` is up, `+z` points from the object towards the `front`
//! camera, `+x` to its right.

use crate::image::RgbImage;
use crate::{check_len, VizError};
use fm_mesh::vec3::{cross, dot, norm, sub};
use fm_mesh::TriMesh;
use rayon::prelude::*;

/// A viewing direction. Named views are orbits: `front` = (0, 0), `right`
/// = (90, 0), `back` = (180, 0), `left` = (-90, 0), `top` = (0, 90),
/// `bottom` = (0, -90) in (azimuth, elevation) degrees.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum View {
    /// Camera on `+z`, looking at `-z`, `+y` up.
    Front,
    /// Camera on `-z`.
    Back,
    /// Camera on `-x` (the object's left side when it faces `+z`).
    Left,
    /// Camera on `+x`.
    Right,
    /// Camera on `+y` looking down, `-z` up in the image (the front at the
    /// bottom).
    Top,
    /// Camera on `-y` looking up, `+z` up in the image.
    Bottom,
    /// Camera at azimuth (degrees about `+y`, from `+z` towards `+x`) and
    /// elevation (degrees above the horizontal plane).
    Orbit { azimuth: f64, elevation: f64 },
}

impl View {
    /// Parse a view: `front`, `back`, `left`, `right`, `top`, `bottom` (any
    /// case) or `AZ:EL` in degrees (e.g. `45:30`).
    pub fn parse(text: &str) -> Result<View, VizError> {
        let name = text.trim().to_ascii_lowercase();
        let view = match name.as_str() {
            "front" => View::Front,
            "back" => View::Back,
            "left" => View::Left,
            "right" => View::Right,
            "top" => View::Top,
            "bottom" => View::Bottom,
            _ => {
                let parsed = name.split_once(':').and_then(|(az, el)| {
                    Some((
                        az.trim().parse::<f64>().ok()?,
                        el.trim().parse::<f64>().ok()?,
                    ))
                });
                match parsed {
                    Some((azimuth, elevation)) if azimuth.is_finite() && elevation.is_finite() => {
                        View::Orbit { azimuth, elevation }
                    }
                    _ => {
                        return Err(VizError::InvalidArgument(format!(
                            "unknown view '{text}': use front, back, left, right, top, bottom \
                             or AZIMUTH:ELEVATION in degrees (e.g. 45:30)"
                        )))
                    }
                }
            }
        };
        Ok(view)
    }

    /// Parse a comma-separated list of views (e.g. `front,back,45:30`).
    pub fn parse_list(text: &str) -> Result<Vec<View>, VizError> {
        let views = text
            .split(',')
            .filter(|s| !s.trim().is_empty())
            .map(View::parse)
            .collect::<Result<Vec<_>, _>>()?;
        if views.is_empty() {
            return Err(VizError::InvalidArgument(format!(
                "no view in '{text}': give at least one, e.g. front"
            )));
        }
        Ok(views)
    }

    /// The name as [`View::parse`] reads it.
    pub fn name(&self) -> String {
        match self {
            View::Front => "front".into(),
            View::Back => "back".into(),
            View::Left => "left".into(),
            View::Right => "right".into(),
            View::Top => "top".into(),
            View::Bottom => "bottom".into(),
            View::Orbit { azimuth, elevation } => format!("{azimuth}:{elevation}"),
        }
    }

    /// `(azimuth, elevation)` in degrees.
    pub fn angles(&self) -> (f64, f64) {
        match *self {
            View::Front => (0.0, 0.0),
            View::Back => (180.0, 0.0),
            View::Left => (-90.0, 0.0),
            View::Right => (90.0, 0.0),
            View::Top => (0.0, 90.0),
            View::Bottom => (0.0, -90.0),
            View::Orbit { azimuth, elevation } => (azimuth, elevation),
        }
    }

    /// The camera's orthonormal frame `(right, up, toward)` in world
    /// coordinates: image x grows along `right`, image y (upwards) along
    /// `up`, and `toward` points from the object to the camera.
    pub fn frame(&self) -> ([f64; 3], [f64; 3], [f64; 3]) {
        let (azimuth, elevation) = self.angles();
        let (sa, ca) = azimuth.to_radians().sin_cos();
        let (se, ce) = elevation.to_radians().sin_cos();
        // Exact zeros for the named views (sin(pi) is 1.2e-16, not 0).
        let clean = |v: f64| if v.abs() < 1e-15 { 0.0 } else { v };
        let toward = [clean(sa * ce), clean(se), clean(ca * ce)];
        // Horizontal whatever the elevation, so top and bottom keep +x right.
        let right = [clean(ca), 0.0, clean(-sa)];
        let up = cross(toward, right);
        (right, up, toward)
    }
}

impl std::str::FromStr for View {
    type Err = VizError;
    fn from_str(text: &str) -> Result<View, VizError> {
        View::parse(text)
    }
}

/// How pictures are drawn.
#[derive(Debug, Clone, PartialEq)]
pub struct RenderOptions {
    /// Background colour (default white).
    pub background: [u8; 3],
    /// Direction towards the light in camera coordinates (x right, y up, z
    /// towards the viewer); normalized before use. Default `(-0.35, 0.45,
    /// 1)`: from the viewer's upper left, so shapes keep relief.
    pub light: [f64; 3],
    /// Light everywhere (default 0.25).
    pub ambient: f64,
    /// Lambert light (default 0.75; ambient + diffuse = 1 keeps the vertex
    /// colour exact where the normal faces the light).
    pub diffuse: f64,
    /// Samples per pixel along each axis, 1 to 4 (default 2).
    pub supersample: u32,
    /// Empty border around the mesh in each cell, as a fraction of the
    /// cell (default 0.05).
    pub margin: f64,
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions {
            background: [255, 255, 255],
            light: [-0.35, 0.45, 1.0],
            ambient: 0.25,
            diffuse: 0.75,
            supersample: 2,
            margin: 0.05,
        }
    }
}

impl RenderOptions {
    fn validate(&self) -> Result<(), VizError> {
        if !(1..=4).contains(&self.supersample) {
            return Err(VizError::InvalidArgument(format!(
                "supersample must be 1 to 4, not {}",
                self.supersample
            )));
        }
        if !(0.0..0.5).contains(&self.margin) {
            return Err(VizError::InvalidArgument(format!(
                "margin must be in [0, 0.5), not {}",
                self.margin
            )));
        }
        if norm(self.light) == 0.0 || !norm(self.light).is_finite() {
            return Err(VizError::InvalidArgument(format!(
                "the light direction must be a nonzero finite vector, not {:?}",
                self.light
            )));
        }
        for (name, value) in [("ambient", self.ambient), ("diffuse", self.diffuse)] {
            if !value.is_finite() || value < 0.0 {
                return Err(VizError::InvalidArgument(format!(
                    "{name} must be a nonnegative number, not {value}"
                )));
            }
        }
        Ok(())
    }

    /// The light direction in world coordinates for `view`, unit length.
    pub fn light_world(&self, view: View) -> [f64; 3] {
        let (right, up, toward) = view.frame();
        let l = self.light;
        let world: [f64; 3] =
            std::array::from_fn(|d| l[0] * right[d] + l[1] * up[d] + l[2] * toward[d]);
        let n = norm(world);
        world.map(|v| v / n)
    }
}

/// Largest image side accepted, in pixels (before supersampling).
pub const MAX_IMAGE_SIDE: u32 = 8192;

/// Most samples (pixels times supersamples) of one picture: larger images
/// get fewer samples per pixel, so memory stays bounded (7 bytes a sample).
const MAX_SAMPLES: u64 = 1 << 25;

/// An orthographic camera fitted to a mesh for one view and one cell.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// Image x direction (world).
    pub right: [f64; 3],
    /// Image up direction (world).
    pub up: [f64; 3],
    /// From the object towards the camera (world).
    pub toward: [f64; 3],
    /// The world point drawn at the middle of the cell.
    pub center: [f64; 3],
    /// Pixels per world unit.
    pub scale: f64,
    /// Cell width in pixels.
    pub width: u32,
    /// Cell height in pixels.
    pub height: u32,
}

impl Camera {
    /// Fit the camera of `view` so the vertices of `mesh` used by its faces
    /// (all vertices if it has no faces) fill a `width` x `height` cell, at
    /// the same scale along both axes, leaving `margin` (a fraction of the
    /// cell) free on the limiting sides; the projected bounding box is
    /// centered.
    pub fn fit(mesh: &TriMesh, view: View, width: u32, height: u32, margin: f64) -> Camera {
        let (right, up, toward) = view.frame();
        let points = mesh.vertices();
        let mut used = vec![mesh.n_faces() == 0; points.len()];
        for f in mesh.faces() {
            for &v in f {
                used[v] = true;
            }
        }
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for (p, _) in points.iter().zip(&used).filter(|(_, &u)| u) {
            let q = [dot(*p, right), dot(*p, up), dot(*p, toward)];
            for d in 0..3 {
                lo[d] = lo[d].min(q[d]);
                hi[d] = hi[d].max(q[d]);
            }
        }
        if lo[0] > hi[0] {
            lo = [0.0; 3];
            hi = [0.0; 3];
        }
        let mid: [f64; 3] = std::array::from_fn(|d| 0.5 * (lo[d] + hi[d]));
        let center: [f64; 3] =
            std::array::from_fn(|d| mid[0] * right[d] + mid[1] * up[d] + mid[2] * toward[d]);
        let usable = 1.0 - 2.0 * margin;
        let fit = |extent: f64, pixels: u32| {
            if extent > 0.0 {
                usable * f64::from(pixels) / extent
            } else {
                f64::INFINITY
            }
        };
        let scale = fit(hi[0] - lo[0], width).min(fit(hi[1] - lo[1], height));
        let scale = if scale.is_finite() { scale } else { 1.0 };
        Camera {
            right,
            up,
            toward,
            center,
            scale,
            width,
            height,
        }
    }

    /// The cell position of world point `p`: `[x, y, depth]` with x in
    /// pixels from the left edge, y in pixels from the top edge (pixel
    /// `(i, j)` covers `[i, i+1) x [j, j+1)`), and depth growing towards
    /// the camera.
    pub fn project(&self, p: [f64; 3]) -> [f64; 3] {
        let q = sub(p, self.center);
        [
            0.5 * f64::from(self.width) + self.scale * dot(q, self.right),
            0.5 * f64::from(self.height) - self.scale * dot(q, self.up),
            dot(q, self.toward),
        ]
    }
}

/// Render `mesh` with per-vertex `colors` (#V) from one view into a
/// `width` x `height` image.
pub fn render_view(
    mesh: &TriMesh,
    colors: &[[u8; 3]],
    view: View,
    width: u32,
    height: u32,
    options: &RenderOptions,
) -> Result<RgbImage, VizError> {
    render_grid(&[(mesh, colors)], &[view], width, height, options)
}

/// Render a grid of pictures into one `width` x `height` image: row r shows
/// `views[r]`, column c shows `meshes[c]` (a mesh and its #V per-vertex
/// colours). Cell (r, c) covers pixels `x` in `[c W / C, (c+1) W / C)` and
/// `y` in `[r H / R, (r+1) H / R)`. Every cell has its own camera
/// ([`Camera::fit`]).
///
/// Errors: no mesh or no view, a colour count that is not #V, a size with a
/// cell under 1 pixel or a side above [`MAX_IMAGE_SIDE`], bad options.
pub fn render_grid(
    meshes: &[(&TriMesh, &[[u8; 3]])],
    views: &[View],
    width: u32,
    height: u32,
    options: &RenderOptions,
) -> Result<RgbImage, VizError> {
    options.validate()?;
    if meshes.is_empty() || views.is_empty() {
        return Err(VizError::InvalidArgument(format!(
            "nothing to draw: {} meshes and {} views (need at least one of each)",
            meshes.len(),
            views.len()
        )));
    }
    for (k, (mesh, colors)) in meshes.iter().enumerate() {
        check_len(
            colors.len(),
            mesh.n_vertices(),
            &format!("render: colours of mesh {k}"),
            "one colour per vertex",
        )?;
    }
    let (n_cols, n_rows) = (meshes.len() as u32, views.len() as u32);
    if width < n_cols || height < n_rows || width > MAX_IMAGE_SIDE || height > MAX_IMAGE_SIDE {
        return Err(VizError::InvalidArgument(format!(
            "image size {width} x {height}: each side must be at most {MAX_IMAGE_SIDE} and leave at \
             least one pixel per cell ({n_cols} columns x {n_rows} rows)"
        )));
    }
    let bounds = |k: u32, n: u32, side: u32| {
        let at = |i: u32| (u64::from(i) * u64::from(side) / u64::from(n)) as u32;
        (at(k), at(k + 1))
    };
    let cells: Vec<(u32, u32)> = (0..n_rows)
        .flat_map(|r| (0..n_cols).map(move |c| (r, c)))
        .collect();
    let mut cell_options = options.clone();
    while cell_options.supersample > 1
        && u64::from(width) * u64::from(height) * u64::from(cell_options.supersample).pow(2)
            > MAX_SAMPLES
    {
        cell_options.supersample -= 1;
    }
    let options = &cell_options;
    let pictures: Vec<(u32, u32, RgbImage)> = cells
        .par_iter()
        .map(|&(r, c)| {
            let (x0, x1) = bounds(c, n_cols, width);
            let (y0, y1) = bounds(r, n_rows, height);
            let (mesh, colors) = meshes[c as usize];
            let picture = render_cell(mesh, colors, views[r as usize], x1 - x0, y1 - y0, options);
            (x0, y0, picture)
        })
        .collect();
    let mut image = RgbImage::filled(width, height, options.background);
    for (x0, y0, picture) in pictures {
        for y in 0..picture.height() {
            for x in 0..picture.width() {
                if let Some(color) = picture.get(x, y) {
                    image.put(x0 + x, y0 + y, color);
                }
            }
        }
    }
    Ok(image)
}

/// A source | target picture of a pair, one row per view, with the default
/// [`RenderOptions`]: `src` with `src_colors` (n1) in the left column,
/// `tgt` with `tgt_colors` (n2) in the right one.
pub fn render_pair(
    src: &TriMesh,
    src_colors: &[[u8; 3]],
    tgt: &TriMesh,
    tgt_colors: &[[u8; 3]],
    views: &[View],
    width: u32,
    height: u32,
) -> Result<RgbImage, VizError> {
    render_grid(
        &[(src, src_colors), (tgt, tgt_colors)],
        views,
        width,
        height,
        &RenderOptions::default(),
    )
}

/// Unit vertex normals, #V: the area-weighted mean of the adjacent face
/// normals (zero where they cancel or the vertex has no face).
fn vertex_normals(mesh: &TriMesh) -> Vec<[f64; 3]> {
    let v = mesh.vertices();
    let mut normals = vec![[0.0; 3]; v.len()];
    for &[a, b, c] in mesh.faces() {
        // |cross| is twice the area: the sum is area-weighted.
        let n = cross(sub(v[b], v[a]), sub(v[c], v[a]));
        for &i in &[a, b, c] {
            for d in 0..3 {
                normals[i][d] += n[d];
            }
        }
    }
    for n in &mut normals {
        let l = norm(*n);
        if l > 0.0 && l.is_finite() {
            *n = n.map(|x| x / l);
        } else {
            *n = [0.0; 3];
        }
    }
    normals
}

/// One cell: supersampled rasterization, then a box filter down to
/// `width` x `height`.
fn render_cell(
    mesh: &TriMesh,
    colors: &[[u8; 3]],
    view: View,
    width: u32,
    height: u32,
    options: &RenderOptions,
) -> RgbImage {
    let s = options.supersample;
    let (sw, sh) = (width * s, height * s);
    let camera = Camera::fit(mesh, view, sw, sh, options.margin);
    let light = options.light_world(view);
    let normals = vertex_normals(mesh);
    let lit: Vec<[f32; 3]> = colors
        .iter()
        .zip(&normals)
        .map(|(color, n)| {
            let intensity = options.ambient + options.diffuse * dot(*n, light).abs();
            color.map(|c| (f64::from(c) * intensity).min(255.0) as f32)
        })
        .collect();
    let projected: Vec<[f64; 3]> = mesh.vertices().iter().map(|&p| camera.project(p)).collect();
    let n_samples = sw as usize * sh as usize;
    let mut depth = vec![f32::NEG_INFINITY; n_samples];
    let mut color = vec![options.background; n_samples];
    for &[a, b, c] in mesh.faces() {
        rasterize_triangle(
            [projected[a], projected[b], projected[c]],
            [lit[a], lit[b], lit[c]],
            sw,
            sh,
            &mut depth,
            &mut color,
        );
    }
    let mut out = RgbImage::filled(width, height, options.background);
    let per_pixel = s * s;
    for y in 0..height {
        for x in 0..width {
            let mut sum = [0u32; 3];
            for dy in 0..s {
                for dx in 0..s {
                    let k = (y * s + dy) as usize * sw as usize + (x * s + dx) as usize;
                    for ch in 0..3 {
                        sum[ch] += u32::from(color[k][ch]);
                    }
                }
            }
            // Rounded mean.
            out.put(
                x,
                y,
                sum.map(|v| ((2 * v + per_pixel) / (2 * per_pixel)) as u8),
            );
        }
    }
    out
}

/// Z-buffered scan of one triangle: every sample whose centre lies inside
/// (edge functions, inclusive) and nearer than the stored depth takes the
/// barycentric blend of the three vertex colours.
fn rasterize_triangle(
    p: [[f64; 3]; 3],
    colors: [[f32; 3]; 3],
    width: u32,
    height: u32,
    depth: &mut [f32],
    color: &mut [[u8; 3]],
) {
    if p.iter().flatten().any(|v| !v.is_finite()) {
        return;
    }
    let area = edge(p[0], p[1], p[2]);
    if area.abs() < 1e-12 {
        return;
    }
    let x_min = p.iter().map(|q| q[0]).fold(f64::INFINITY, f64::min);
    let x_max = p.iter().map(|q| q[0]).fold(f64::NEG_INFINITY, f64::max);
    let y_min = p.iter().map(|q| q[1]).fold(f64::INFINITY, f64::min);
    let y_max = p.iter().map(|q| q[1]).fold(f64::NEG_INFINITY, f64::max);
    // Samples at pixel centres i + 0.5.
    let first = |lo: f64| (lo - 0.5).ceil().max(0.0);
    let last = |hi: f64, n: u32| (hi - 0.5).floor().min(f64::from(n) - 1.0);
    let (i0, i1) = (first(x_min), last(x_max, width));
    let (j0, j1) = (first(y_min), last(y_max, height));
    if i0 > i1 || j0 > j1 {
        return;
    }
    let inv_area = 1.0 / area;
    // Edge function e_k(q) is linear in q: step it along x instead of
    // recomputing it per sample.
    let coefficients = |a: [f64; 3], b: [f64; 3]| {
        // edge(a, b, q) = (b.x - a.x)(q.y - a.y) - (b.y - a.y)(q.x - a.x)
        let dx = -(b[1] - a[1]);
        let dy = b[0] - a[0];
        let c = -(dx * a[0] + dy * a[1]);
        (dx * inv_area, dy * inv_area, c * inv_area)
    };
    let e = [
        coefficients(p[1], p[2]),
        coefficients(p[2], p[0]),
        coefficients(p[0], p[1]),
    ];
    let z = [p[0][2], p[1][2], p[2][2]];
    // Shared edges must not leave cracks: accept samples a hair outside.
    let tolerance = -1e-9;
    for j in j0 as u32..=j1 as u32 {
        let qy = f64::from(j) + 0.5;
        let qx0 = i0 + 0.5;
        let mut w: [f64; 3] = std::array::from_fn(|k| e[k].0 * qx0 + e[k].1 * qy + e[k].2);
        let row = j as usize * width as usize;
        for i in i0 as u32..=i1 as u32 {
            if w[0] >= tolerance && w[1] >= tolerance && w[2] >= tolerance {
                let zq = (w[0] * z[0] + w[1] * z[1] + w[2] * z[2]) as f32;
                let k = row + i as usize;
                if zq > depth[k] {
                    depth[k] = zq;
                    let (w0, w1, w2) = (w[0] as f32, w[1] as f32, w[2] as f32);
                    color[k] = std::array::from_fn(|ch| {
                        (w0 * colors[0][ch] + w1 * colors[1][ch] + w2 * colors[2][ch])
                            .round()
                            .clamp(0.0, 255.0) as u8
                    });
                }
            }
            for k in 0..3 {
                w[k] += e[k].0;
            }
        }
    }
}

fn edge(a: [f64; 3], b: [f64; 3], q: [f64; 3]) -> f64 {
    (b[0] - a[0]) * (q[1] - a[1]) - (b[1] - a[1]) * (q[0] - a[0])
}
