//! The software rasterizer on scenes whose picture is known: a triangle
//! facing the camera, a lit sphere, overlapping triangles, the grid layout,
//! view directions, and PNG files.

use fm_mesh::primitives::uv_sphere;
use fm_mesh::vec3::{cross, dot};
use fm_mesh::TriMesh;
use fm_viz::raster::{render_grid, render_pair, render_view, Camera, RenderOptions, View};
use fm_viz::{read_png, write_png, RgbImage, VizError};

const WHITE: [u8; 3] = [255, 255, 255];

fn exact_options() -> RenderOptions {
    // One sample per pixel: the pixel is exactly the shaded value at its centre.
    RenderOptions {
        supersample: 1,
        ..RenderOptions::default()
    }
}

fn triangle(z: f64, scale: f64, offset: [f64; 2]) -> TriMesh {
    TriMesh::new(
        vec![
            [offset[0] - scale, offset[1] - scale, z],
            [offset[0] + scale, offset[1] - scale, z],
            [offset[0], offset[1] + scale, z],
        ],
        vec![[0, 1, 2]],
    )
    .unwrap()
}

/// A unit UV sphere with its poles on the y axis (outward-oriented faces).
fn sphere(n_lat: usize, n_lon: usize) -> TriMesh {
    let (vertices, faces) = uv_sphere(n_lon, n_lat).unwrap().into_parts();
    // A rotation about x (z-poles to y-poles) keeps the faces outward.
    let vertices = vertices.into_iter().map(|[x, y, z]| [x, z, -y]).collect();
    TriMesh::new(vertices, faces).unwrap()
}

fn pixel_at(image: &RgbImage, q: [f64; 3]) -> [u8; 3] {
    image.get(q[0].floor() as u32, q[1].floor() as u32).unwrap()
}

#[test]
fn a_triangle_facing_the_camera_covers_its_centroid_and_leaves_the_corners_white() {
    let mesh = triangle(0.0, 1.0, [0.0, 0.0]);
    let color = [200, 100, 50];
    let options = exact_options();
    let (w, h) = (64, 48);
    let image = render_view(&mesh, &[color; 3], View::Front, w, h, &options).unwrap();
    assert_eq!((image.width(), image.height()), (w, h));
    for (x, y) in [(0, 0), (w - 1, 0), (0, h / 3), (w - 1, h / 3)] {
        assert_eq!(
            image.get(x, y),
            Some(WHITE),
            "pixel ({x}, {y}) is outside the triangle"
        );
    }
    let camera = Camera::fit(&mesh, View::Front, w, h, options.margin);
    let centroid = camera.project([0.0, -1.0 / 3.0, 0.0]);
    // Flat face: every vertex normal is +z, so the shade is uniform.
    let light = options.light_world(View::Front);
    let intensity = options.ambient + options.diffuse * light[2].abs();
    let expected = color.map(|c| f64::from(c) * intensity);
    let got = pixel_at(&image, centroid);
    for k in 0..3 {
        assert!(
            (f64::from(got[k]) - expected[k]).abs() <= 1.0,
            "{got:?} vs {expected:?}"
        );
    }
    // The camera fit: the triangle's projected box touches the margins of
    // the limiting side (height: the triangle is 2 x 2, the cell 64 x 48).
    let top = camera.project([0.0, 1.0, 0.0]);
    let bottom = camera.project([0.0, -1.0, 0.0]);
    assert!((top[1] - 0.05 * 48.0).abs() < 1e-9 && (bottom[1] - 0.95 * 48.0).abs() < 1e-9);
}

#[test]
fn a_sphere_is_brighter_where_its_normal_faces_the_light() {
    let mesh = sphere(48, 96);
    let albedo = 200.0;
    let colors = vec![[200, 200, 200]; mesh.n_vertices()];
    let options = exact_options();
    let (w, h) = (300, 300);
    let image = render_view(&mesh, &colors, View::Front, w, h, &options).unwrap();
    let camera = Camera::fit(&mesh, View::Front, w, h, options.margin);
    let light = options.light_world(View::Front);
    assert_ne!(pixel_at(&image, camera.project([0.0, 0.0, 0.0])), WHITE);
    let mut brightest = (f64::NEG_INFINITY, 0.0);
    let mut darkest = (f64::INFINITY, 0.0);
    let mut checked = 0;
    for a in 0..24 {
        for b in 0..24 {
            let (u, v) = (-0.9 + 1.8 * a as f64 / 23.0, -0.9 + 1.8 * b as f64 / 23.0);
            if u * u + v * v > 0.8 {
                continue;
            }
            let n = [u, v, (1.0 - u * u - v * v).sqrt()];
            let expected = albedo * (options.ambient + options.diffuse * dot(n, light).abs());
            let got = f64::from(pixel_at(&image, camera.project(n))[0]);
            assert!(
                (got - expected).abs() < 6.0,
                "normal {n:?}: {got} vs {expected}"
            );
            if dot(n, light) > brightest.1 {
                brightest = (got, dot(n, light));
            }
            if dot(n, light) < darkest.1 {
                darkest = (got, dot(n, light));
            }
            checked += 1;
        }
    }
    assert!(checked > 300);
    assert!(
        brightest.0 > darkest.0 + 50.0,
        "lit {brightest:?} vs unlit {darkest:?}"
    );
    // Outside the disc the background shows.
    assert_eq!(image.get(2, 2), Some(WHITE));
    assert_eq!(image.get(w - 3, h - 3), Some(WHITE));
}

#[test]
fn the_nearer_surface_hides_the_farther_one() {
    let near = triangle(0.5, 1.0, [0.0, 0.0]);
    let far = triangle(-0.5, 1.0, [0.0, 0.0]);
    let (nv, nf) = near.clone().into_parts();
    let (fv, ff) = far.into_parts();
    let mut vertices = nv;
    vertices.extend(fv);
    let mut faces = nf;
    faces.extend(ff.iter().map(|f| f.map(|i| i + 3)));
    // The far triangle is listed last: only the depth test can keep it hidden.
    let mesh = TriMesh::new(vertices, faces).unwrap();
    let red = [220, 0, 0];
    let blue = [0, 0, 220];
    let colors = [red, red, red, blue, blue, blue];
    let options = exact_options();
    for (view, visible) in [(View::Front, red), (View::Back, blue)] {
        let image = render_view(&mesh, &colors, view, 40, 40, &options).unwrap();
        let camera = Camera::fit(&mesh, view, 40, 40, options.margin);
        let got = pixel_at(&image, camera.project([0.0, -0.3, 0.0]));
        let dominant = if visible == red { 0 } else { 2 };
        let other = 2 - dominant;
        assert!(
            got[dominant] > 150 && got[other] == 0 && got[1] == 0,
            "{view:?}: {got:?}"
        );
    }
}

#[test]
fn a_pair_is_drawn_source_left_target_right_one_row_per_view() {
    let src = triangle(0.0, 1.0, [0.0, 0.0]);
    let tgt = triangle(0.0, 3.0, [10.0, 4.0]);
    let red = [[230, 20, 20]; 3];
    let blue = [[20, 20, 230]; 3];
    let (w, h) = (200, 160);
    let image = render_pair(&src, &red, &tgt, &blue, &[View::Front, View::Back], w, h).unwrap();
    assert_eq!((image.width(), image.height()), (w, h));
    for (x0, x1, rgb_max) in [(0, w / 2, 0usize), (w / 2, w, 2)] {
        for (y0, y1) in [(0, h / 2), (h / 2, h)] {
            let mut painted = 0;
            for y in y0..y1 {
                for x in x0..x1 {
                    let c = image.get(x, y).unwrap();
                    if c != WHITE {
                        painted += 1;
                        let max = (0..3).max_by_key(|&k| c[k]).unwrap();
                        assert_eq!(max, rgb_max, "pixel ({x}, {y}) = {c:?} in the wrong column");
                    }
                }
            }
            // Each cell is fitted: the triangle fills a good part of it.
            assert!(
                painted > (x1 - x0) * (y1 - y0) / 5,
                "cell at ({x0}, {y0}): {painted} pixels"
            );
        }
    }
}

#[test]
fn view_frames_are_right_handed_and_point_where_named() {
    let cases = [
        (View::Front, [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]),
        (View::Back, [0.0, 0.0, -1.0], [-1.0, 0.0, 0.0]),
        (View::Right, [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]),
        (View::Left, [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]),
        (View::Top, [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]),
        (View::Bottom, [0.0, -1.0, 0.0], [1.0, 0.0, 0.0]),
    ];
    for (view, toward, right) in cases {
        let (r, u, t) = view.frame();
        assert_eq!(t, toward, "{view:?} toward");
        assert_eq!(r, right, "{view:?} right");
        let cross = cross(r, u);
        for d in 0..3 {
            assert!(
                (cross[d] - t[d]).abs() < 1e-12,
                "{view:?}: right x up must be toward"
            );
        }
        assert_eq!(View::parse(&view.name()).unwrap(), view);
    }
    // The top view shows the front (+z) at the bottom of the image.
    assert_eq!(View::Top.frame().1, [0.0, 0.0, -1.0]);
    let orbit = View::parse("45:30").unwrap();
    let (_, _, t) = orbit.frame();
    let (s45, c30) = (45f64.to_radians().sin(), 30f64.to_radians().cos());
    assert!((t[0] - s45 * c30).abs() < 1e-12 && (t[1] - 0.5).abs() < 1e-12);
    assert_eq!(View::parse_list("front, BACK,0:90").unwrap().len(), 3);
    assert!(View::parse("sideways").is_err());
    assert!(View::parse_list(" , ").is_err());
}

#[test]
fn a_marked_side_shows_up_where_the_view_puts_it() {
    // Two triangles: red on the +x side, blue on the -x side, both facing +z.
    let mut vertices = Vec::new();
    for cx in [2.0, -2.0] {
        vertices.extend([[cx - 1.0, -1.0, 0.0], [cx + 1.0, -1.0, 0.0], [cx, 1.0, 0.0]]);
    }
    let mesh = TriMesh::new(vertices, vec![[0, 1, 2], [3, 4, 5]]).unwrap();
    let colors = [
        [230, 0, 0],
        [230, 0, 0],
        [230, 0, 0],
        [0, 0, 230],
        [0, 0, 230],
        [0, 0, 230],
    ];
    let options = exact_options();
    for (view, red_on_right) in [(View::Front, true), (View::Back, false)] {
        let image = render_view(&mesh, &colors, view, 120, 40, &options).unwrap();
        let mut red_x = Vec::new();
        for y in 0..40 {
            for x in 0..120 {
                let c = image.get(x, y).unwrap();
                if c[0] > 100 && c[2] == 0 {
                    red_x.push(x);
                }
            }
        }
        assert!(!red_x.is_empty());
        let on_right = red_x.iter().all(|&x| x >= 60);
        let on_left = red_x.iter().all(|&x| x < 60);
        assert!(if red_on_right { on_right } else { on_left }, "{view:?}");
    }
}

#[test]
fn png_files_round_trip_and_failures_leave_nothing() {
    let mesh = sphere(12, 24);
    let colors = fm_viz::source_colors(&mesh);
    let image = render_view(
        &mesh,
        &colors,
        View::parse("30:20").unwrap(),
        90,
        70,
        &RenderOptions::default(),
    )
    .unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("sphere.png");
    write_png(&path, &image).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    assert_eq!(read_png(&path).unwrap(), image);
    // Only the final file is left (the temporary one was renamed).
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    let missing_dir = dir.path().join("no/such/dir/x.png");
    assert!(write_png(&missing_dir, &image).is_err());
    assert!(!missing_dir.exists());
    let not_png = dir.path().join("not.png");
    std::fs::write(&not_png, b"hello").unwrap();
    assert!(matches!(read_png(&not_png), Err(VizError::Png { .. })));
}

#[test]
fn bad_render_arguments_are_errors() {
    let mesh = triangle(0.0, 1.0, [0.0, 0.0]);
    let colors = [[1, 2, 3]; 3];
    let options = RenderOptions::default();
    assert!(matches!(
        render_view(&mesh, &colors[..2], View::Front, 10, 10, &options),
        Err(VizError::WrongLength {
            found: 2,
            expected: 3,
            ..
        })
    ));
    assert!(render_view(&mesh, &colors, View::Front, 0, 10, &options).is_err());
    assert!(render_grid(
        &[(&mesh, &colors), (&mesh, &colors)],
        &[View::Front],
        1,
        10,
        &options
    )
    .is_err());
    assert!(render_grid(&[], &[View::Front], 10, 10, &options).is_err());
    assert!(render_grid(&[(&mesh, &colors)], &[], 10, 10, &options).is_err());
    let bad = RenderOptions {
        supersample: 5,
        ..RenderOptions::default()
    };
    assert!(render_view(&mesh, &colors, View::Front, 10, 10, &bad).is_err());
    assert!(render_view(&mesh, &colors, View::Front, 100_000, 10, &options).is_err());
}
