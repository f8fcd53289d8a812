//! Behaviour of the public drawing API, checked pixel by pixel.

use bhf_render::*;

const BG: Rgb = [1, 2, 3];

fn unit_square() -> (Vec<[f64; 2]>, Vec<[usize; 3]>) {
    (
        vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]],
        vec![[0, 1, 2], [0, 2, 3]],
    )
}

/// Pixel centres strictly inside (`Some(true)`), strictly outside (`Some(false)`) or within
/// `eps` of the boundary (`None`) of a convex polygon given clockwise on screen (pixel
/// coordinates, y down).
fn classify(poly: &[[f64; 2]], p: [f64; 2], eps: f64) -> Option<bool> {
    let mut inside = true;
    for k in 0..poly.len() {
        let (a, b) = (poly[k], poly[(k + 1) % poly.len()]);
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let side = (dx * (p[1] - a[1]) - dy * (p[0] - a[0])) / (dx * dx + dy * dy).sqrt();
        if side.abs() < eps {
            return None;
        }
        inside &= side > 0.0;
    }
    Some(inside)
}

#[test]
fn two_triangles_cover_a_square_exactly_once() {
    // An axis-aligned square whose edges fall on pixel centres (the hardest case for ties),
    // and a rotated square with fractional corners.
    let aligned = [[8.5, 8.5], [40.5, 8.5], [40.5, 40.5], [8.5, 40.5]];
    let rotated = [[30.3, 3.7], [56.1, 30.2], [29.6, 56.0], [3.8, 29.5]];
    for square in [aligned, rotated] {
        for split in [[[0, 1, 2], [0, 2, 3]], [[0, 1, 3], [1, 2, 3]]] {
            let mut count = vec![0u32; 64 * 64];
            for tri in split {
                let corners = tri.map(|k| square[k]);
                rasterize_triangle(64, 64, corners, |x, y, _| count[y * 64 + x] += 1);
            }
            for y in 0..64 {
                for x in 0..64 {
                    let c = count[y * 64 + x];
                    assert!(c <= 1, "pixel ({x}, {y}) drawn {c} times");
                    match classify(&square, [x as f64 + 0.5, y as f64 + 0.5], 1e-3) {
                        Some(true) => assert_eq!(c, 1, "gap at ({x}, {y})"),
                        Some(false) => assert_eq!(c, 0, "spill at ({x}, {y})"),
                        None => {}
                    }
                }
            }
            // The aligned square's edges lie on centres: exactly a 32×32 block is taken.
            if square == aligned {
                assert_eq!(count.iter().sum::<u32>(), 32 * 32);
            }
        }
    }
}

#[test]
fn face_field_of_two_triangles_paints_the_square_and_nothing_else() {
    let (points, triangles) = unit_square();
    let view = View2::fit(&points, 64, 64, 0.125); // square spans pixels 6.4 .. 57.6
    let mut img = Image::new(64, 64, BG);
    draw_face_field(
        &mut img,
        &view,
        &triangles,
        &points,
        &[0.0, 1.0],
        [0.0, 1.0],
        Colormap::Gray,
    );
    for y in 0..64 {
        for x in 0..64 {
            let inside = (6..=57).contains(&x) && (6..=57).contains(&y);
            let p = img.get(x, y).unwrap();
            if inside {
                // Lower-right triangle [0,1,2] (value 0, black) is below the diagonal y = x.
                let expected = if x > 63 - y {
                    [0, 0, 0]
                } else if x < 63 - y {
                    [255; 3]
                } else {
                    p
                };
                assert!(p == [0, 0, 0] || p == [255; 3], "({x}, {y}) = {p:?}");
                assert_eq!(p, expected, "({x}, {y})");
            } else {
                assert_eq!(p, BG, "({x}, {y})");
            }
        }
    }
}

#[test]
fn identity_checker_map_alternates_at_the_expected_squares() {
    let n = 8;
    let mut points = Vec::new();
    for j in 0..=n {
        for i in 0..=n {
            points.push([i as f64 / n as f64, j as f64 / n as f64]);
        }
    }
    let mut triangles = Vec::new();
    for j in 0..n {
        for i in 0..n {
            let a = j * (n + 1) + i;
            triangles.push([a, a + 1, a + n + 2]);
            triangles.push([a, a + n + 2, a + n + 1]);
        }
    }
    let view = View2::fit(&points, 64, 64, 0.0); // 64 px per unit: a check is 16 px
    let mut img = Image::new(64, 64, BG);
    draw_checker_map(&mut img, &view, &triangles, &points, &points, 4.0, &[]);
    for y in 0..64 {
        for x in 0..64 {
            let (i, j) = (x / 16, (63 - y) / 16);
            let expected = if (i + j) % 2 == 0 {
                CHECKER_DARK
            } else {
                CHECKER_LIGHT
            };
            assert_eq!(img.get(x, y), Some(expected), "({x}, {y})");
        }
    }
}

#[test]
fn flipped_face_shows_red_on_top_and_tint_blends() {
    let (source, triangles) = unit_square();
    // Vertex 3 moves across the diagonal: face [0, 2, 3] reverses orientation and folds over
    // face [0, 1, 2].
    let image = vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [1.5, 0.5]];
    let view = View2::fit(&image, 100, 100, 0.05);
    let tint = [Some([0, 255, 0]), None];
    let mut img = Image::new(100, 100, BG);
    draw_checker_map(&mut img, &view, &triangles, &source, &image, 1.0, &tint);
    let at = |p: [f64; 2]| {
        let q = view.to_pixel(p);
        img.get(q[0] as usize, q[1] as usize).unwrap()
    };
    // Inside the fold (also inside face 0, which is drawn first): red wins.
    assert_eq!(at([0.85, 0.5]), FLIP_RED);
    // Inside face 0 only: its checker colour moved 35 % toward green.
    assert_eq!(
        at([0.5, 0.1]),
        mix(CHECKER_DARK, [0, 255, 0], TINT_STRENGTH)
    );
    // Outside both faces.
    assert_eq!(at([0.1, 0.9]), BG);
}

#[test]
fn png_bytes_decode_to_the_same_pixels() {
    let (w, h) = (37, 5);
    let mut img = Image::new(w, h, BG);
    for (k, p) in img.pixels.iter_mut().enumerate() {
        *p = [(k * 7) as u8, (k * 13 + 5) as u8, (255 - k) as u8];
    }
    let bytes = img.to_png();
    let decoder = png::Decoder::new(std::io::Cursor::new(&bytes));
    let mut reader = decoder.read_info().expect("PNG header");
    let mut buf = vec![0; reader.output_buffer_size().expect("buffer size")];
    let info = reader.next_frame(&mut buf).expect("PNG data");
    assert_eq!((info.width, info.height), (w as u32, h as u32));
    assert_eq!(info.color_type, png::ColorType::Rgb);
    assert_eq!(info.bit_depth, png::BitDepth::Eight);
    let expected: Vec<u8> = img.pixels.iter().flatten().copied().collect();
    assert_eq!(&buf[..info.buffer_size()], &expected[..]);
    // PNG has no empty images: an empty one still yields a valid file.
    assert_eq!(&Image::new(0, 3, BG).to_png()[1..4], b"PNG");
}

#[test]
fn text_draws_inside_its_box_only() {
    let text = "Step 12: |mu| < 0.5 (x+y)=2%\nabc_#;/=, μ² T>g";
    let (x0, y0, scale) = (10, 7, 2);
    let (tw, th) = text_size(text, scale);
    let mut img = Image::new(tw + 40, th + 30, WHITE);
    img.draw_text(x0, y0, text, BLACK, scale);
    let mut inside = 0;
    for y in 0..img.height {
        for x in 0..img.width {
            let ink = img.get(x, y) != Some(WHITE);
            let in_box = (x0..x0 + tw).contains(&x) && (y0..y0 + th).contains(&y);
            assert!(!ink || in_box, "ink outside the box at ({x}, {y})");
            inside += usize::from(ink);
        }
    }
    assert!(inside > 200, "only {inside} pixels inked");
}

#[test]
fn every_required_character_has_a_glyph() {
    let draw = |text: &str| {
        let (w, h) = text_size(text, 1);
        let mut img = Image::new(w.max(1), h.max(1), WHITE);
        img.draw_text(0, 0, text, BLACK, 1);
        img
    };
    let blank_box = draw("\u{1}");
    for c in ('A'..='Z')
        .chain('a'..='z')
        .chain('0'..='9')
        .chain(".,:;-+=()/%|_#<>²μ".chars())
    {
        let img = draw(&c.to_string());
        // Antialiased glyphs of 12-pixel text: the stem of each reaches at least half ink.
        assert!(img.pixels.iter().any(|p| p[0] < 128), "{c:?} draws nothing");
        assert_ne!(
            img, blank_box,
            "{c:?} falls back to the unknown-character box"
        );
    }
}

#[test]
fn textured_flat_square_seen_from_above_shows_the_texture() {
    let positions = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [1.0, 1.0, 0.0],
        [0.0, 1.0, 0.0],
    ];
    let uv = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
    let triangles = [[0, 1, 2], [0, 2, 3]];
    let plan = Camera {
        azimuth_deg: -90.0,
        elevation_deg: 90.0,
    };
    let texture = checker_texture(4.0);
    let img = render_textured_surface(100, 100, &positions, &triangles, &uv, &texture, plan);
    // The unit square fills 90 % of the image, centred, +x right and +y up.
    let pixel = |u: f64, v: f64| {
        img.get(
            (50.0 + (u - 0.5) * 90.0) as usize,
            (50.0 - (v - 0.5) * 90.0) as usize,
        )
    };
    for j in 0..4 {
        for i in 0..4 {
            let (u, v) = ((i as f64 + 0.5) / 4.0, (j as f64 + 0.5) / 4.0);
            let expected = if (i + j) % 2 == 0 {
                TEXTURE_DARK
            } else {
                TEXTURE_LIGHT
            };
            assert_eq!(pixel(u, v), Some(expected), "check ({i}, {j})");
        }
    }
    assert_eq!(img.get(2, 2), Some(WHITE));
    assert_eq!(img.get(97, 50), Some(WHITE));
}

#[test]
fn z_buffer_lets_the_near_triangle_hide_the_far_one() {
    let red_or_blue = |u: f64, _v: f64| if u < 0.5 { [255, 0, 0] } else { [0, 0, 255] };
    let far = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.5, 1.0, 0.0]];
    let near = [[0.0, 0.1, 1.0], [1.0, 0.1, 1.0], [0.5, 1.1, 1.0]];
    let from_above = Camera {
        azimuth_deg: -90.0,
        elevation_deg: 90.0,
    };
    for near_first in [false, true] {
        let (first, second) = if near_first { (near, far) } else { (far, near) };
        let positions: Vec<[f64; 3]> = first.iter().chain(&second).copied().collect();
        let uv_first = if near_first { [0.25, 0.5] } else { [0.75, 0.5] };
        let uv_second = if near_first { [0.75, 0.5] } else { [0.25, 0.5] };
        let uv = [
            uv_first, uv_first, uv_first, uv_second, uv_second, uv_second,
        ];
        let img = render_textured_surface(
            64,
            64,
            &positions,
            &[[0, 1, 2], [3, 4, 5]],
            &uv,
            &red_or_blue,
            from_above,
        );
        // The overlap's middle is red (near); the far triangle's uncovered bottom is blue.
        let red = img.pixels.iter().filter(|&&p| p == [255, 0, 0]).count();
        assert_eq!(
            img.get(32, 32),
            Some([255, 0, 0]),
            "near_first = {near_first}"
        );
        assert!(img.pixels.contains(&[0, 0, 255]), "far strip visible");
        assert!(red > 500, "near triangle drawn ({red} px)");
    }
    // And seen from below, the other triangle is in front.
    let positions: Vec<[f64; 3]> = far.iter().chain(&near).copied().collect();
    let uv = [
        [0.75, 0.5],
        [0.75, 0.5],
        [0.75, 0.5],
        [0.25, 0.5],
        [0.25, 0.5],
        [0.25, 0.5],
    ];
    let below = Camera {
        azimuth_deg: -90.0,
        elevation_deg: -90.0,
    };
    let img = render_textured_surface(
        64,
        64,
        &positions,
        &[[0, 1, 2], [3, 4, 5]],
        &uv,
        &red_or_blue,
        below,
    );
    assert_eq!(img.get(32, 32), Some([0, 0, 255]));
}

#[test]
fn view_fit_keeps_aspect_ratio_and_puts_y_up() {
    let points = [[-2.0, 0.0], [2.0, 0.0], [2.0, 1.0], [-2.0, 1.0]];
    let view = View2::fit(&points, 300, 200, 0.0);
    let o = view.to_pixel([0.0, 0.0]);
    let ex = view.to_pixel([1.0, 0.0]);
    let ey = view.to_pixel([0.0, 1.0]);
    assert!(
        ((ex[0] - o[0]) - (o[1] - ey[1])).abs() < 1e-9,
        "equal scale"
    );
    assert!(
        (ex[0] - o[0] - 75.0).abs() < 1e-9,
        "the long side fills the width"
    );
    assert!(ey[1] < o[1], "y up");
    // Centred letterbox: the 4×1 box spans 300×75 pixels in the middle rows.
    let lo = view.to_pixel([-2.0, 0.0]);
    let hi = view.to_pixel([2.0, 1.0]);
    assert!((lo[0] - 0.0).abs() < 1e-9 && (hi[0] - 300.0).abs() < 1e-9);
    assert!((lo[1] - 137.5).abs() < 1e-9 && (hi[1] - 62.5).abs() < 1e-9);
    let back = view.to_plane(view.to_pixel([0.3, -0.7]));
    assert!((back[0] - 0.3).abs() < 1e-12 && (back[1] + 0.7).abs() < 1e-12);
    // Degenerate inputs still give a usable view.
    for pts in [
        &[][..],
        &[[1.0, 1.0]][..],
        &[[0.0, 0.0], [1.0, 0.0]][..],
        &[[f64::NAN, 0.0]][..],
    ] {
        let s = View2::fit(pts, 10, 10, 0.1).scale();
        assert!(s.is_finite() && s > 0.0, "{pts:?}");
    }
}

#[test]
fn non_finite_and_out_of_range_input_is_skipped() {
    let points = [
        [0.0, 0.0],
        [1.0, 0.0],
        [f64::NAN, 1.0],
        [0.0, 1.0],
        [f64::INFINITY, 5.0],
    ];
    let triangles = [[0, 1, 2], [0, 1, 3], [0, 3, 9], [1, 4, 3]];
    let view = View2::fit(&points, 32, 32, 0.1);
    let mut img = Image::new(32, 32, BG);
    draw_checker_map(&mut img, &view, &triangles, &points, &points, 2.0, &[None]);
    draw_scalar_field(
        &mut img,
        &view,
        &triangles,
        &points,
        &[0.0, f64::NAN],
        [0.0, 1.0],
        Colormap::Viridis,
    );
    draw_face_field(
        &mut img,
        &view,
        &triangles,
        &points,
        &[f64::NAN, 0.5],
        [0.0, 1.0],
        Colormap::CoolWarm,
    );
    draw_edges(&mut img, &view, &triangles, &points, BLACK);
    draw_polyline(&mut img, &view, &points, BLACK, 3.0);
    let huge = [[0.0, 0.0, 0.0], [1e300, 0.0, 0.0], [0.0, f64::NAN, 0.0]];
    render_textured_surface(
        16,
        16,
        &huge,
        &[[0, 1, 2], [0, 1, 7]],
        &[],
        &checker_texture(1.0),
        Camera {
            azimuth_deg: 0.0,
            elevation_deg: 0.0,
        },
    );
    // Only face [0, 1, 3] is valid everywhere: something was drawn.
    assert!(img.pixels.iter().any(|&p| p != BG));
}

#[test]
fn polyline_and_edges_ink_near_the_curve_only() {
    let view = View2 {
        bounds: [0.0, 100.0, 0.0, 100.0],
        width: 100,
        height: 100,
    };
    let mut img = Image::new(100, 100, WHITE);
    draw_polyline(
        &mut img,
        &view,
        &[[10.0, 50.0], [90.0, 50.0], [90.0, 90.0]],
        BLACK,
        4.0,
    );
    for y in 0..100 {
        for x in 0..100 {
            let (px, py) = (x as f64 + 0.5, 100.0 - (y as f64 + 0.5));
            let d_h = if (10.0..=90.0).contains(&px) {
                (py - 50.0).abs()
            } else {
                f64::INFINITY
            };
            let d_v = if (50.0..=90.0).contains(&py) {
                (px - 90.0).abs()
            } else {
                f64::INFINITY
            };
            let d = d_h.min(d_v);
            let p = img.get(x, y).unwrap();
            if d < 1.4 {
                assert_eq!(p, BLACK, "core of the stroke at ({x}, {y})");
            }
            let caps = [[10.0, 50.0], [90.0, 50.0], [90.0, 90.0]]
                .iter()
                .map(|c: &[f64; 2]| (c[0] - px).hypot(c[1] - py))
                .fold(f64::INFINITY, f64::min);
            if d.min(caps) > 3.0 {
                assert_eq!(p, WHITE, "ink far from the stroke at ({x}, {y})");
            }
        }
    }
    // A wireframe of the unit square's two triangles: the diagonal is inked once (not darker
    // than the sides), and the middle of a face stays clean.
    let (points, triangles) = unit_square();
    let view = View2::fit(&points, 64, 64, 0.1);
    let mut img = Image::new(64, 64, WHITE);
    draw_edges(&mut img, &view, &triangles, &points, BLACK);
    // The diagonal runs through pixel centres x + y + 1 = 64 (view.to_pixel([0.5, 0.5]) is
    // the corner (32, 32)): a 1-pixel band through a centre at 45° covers about 0.9 of the
    // pixel (antialiased by area), and no more where both faces draw it.
    assert_eq!(view.to_pixel([0.5, 0.5]), [32.0, 32.0]);
    for (x, y) in [(31, 32), (20, 43)] {
        let p = img.get(x, y).unwrap();
        assert!(p[0] < 40 && p[0] == p[1], "({x}, {y}): {p:?}");
    }
    let q = view.to_pixel([0.75, 0.25]);
    assert_eq!(img.get(q[0] as usize, q[1] as usize), Some(WHITE));
}

#[test]
fn scalar_field_interpolates_linearly() {
    let (points, triangles) = unit_square();
    let values = [0.0, 1.0, 2.0, 1.0]; // = x + y
    let view = View2::fit(&points, 64, 64, 0.0);
    let mut img = Image::new(64, 64, BG);
    draw_scalar_field(
        &mut img,
        &view,
        &triangles,
        &points,
        &values,
        [0.0, 2.0],
        Colormap::Gray,
    );
    for y in 0..64 {
        for x in 0..64 {
            let s = ((x as f64 + 0.5) + (64.0 - (y as f64 + 0.5))) / 64.0;
            let g = img.get(x, y).unwrap()[0] as f64;
            assert!((g - s / 2.0 * 255.0).abs() <= 1.0, "({x}, {y}): {g} vs {s}");
        }
    }
}

#[test]
fn colorbar_runs_from_lo_to_hi() {
    let bar = colorbar(200, 50, [0.0, 1.0], Colormap::Viridis, "");
    let row = 12; // inside the bar, below its top outline
                  // Columns 4 and 195 are the outline; the gradient spans the columns inside it.
    assert_eq!(bar.get(4, row), Some(BLACK));
    assert_eq!(bar.get(5, row), Some(Colormap::Viridis.at(0.0)));
    assert_eq!(bar.get(194, row), Some(Colormap::Viridis.at(1.0)));
    assert_eq!(bar.get(195, row), Some(BLACK));
    let tall = colorbar(60, 200, [-1.0, 1.0], Colormap::CoolWarm, "x");
    let column = 8;
    let top = (0..200).find(|&y| tall.get(column, y) == Some(Colormap::CoolWarm.at(1.0)));
    let bottom = (0..200)
        .rev()
        .find(|&y| tall.get(column, y) == Some(Colormap::CoolWarm.at(0.0)));
    assert!(top.unwrap() < bottom.unwrap());
    // Tiny sizes clip instead of failing.
    colorbar(3, 2, [0.0, 1.0], Colormap::Gray, "long label");
    colorbar(2, 3, [0.0, 1.0], Colormap::Gray, "long label");
}

#[test]
fn stacks_place_images_side_by_side_and_top_to_bottom() {
    let a = Image::new(3, 2, [10, 0, 0]);
    let b = Image::new(2, 4, [20, 0, 0]);
    let h = hstack(&[a.clone(), b.clone()], 1, BG);
    assert_eq!((h.width, h.height), (6, 4));
    assert_eq!(h.get(0, 0), Some([10, 0, 0]));
    assert_eq!(h.get(3, 0), Some(BG));
    assert_eq!(h.get(4, 3), Some([20, 0, 0]));
    assert_eq!(h.get(0, 3), Some(BG));
    let v = vstack(&[a, b], 2, BG);
    assert_eq!((v.width, v.height), (3, 8));
    assert_eq!(v.get(2, 1), Some([10, 0, 0]));
    assert_eq!(v.get(0, 2), Some(BG));
    assert_eq!(v.get(1, 4), Some([20, 0, 0]));
    assert_eq!(v.get(2, 4), Some(BG));
    assert_eq!(hstack(&[], 5, BG).pixels.len(), 0);
}

#[test]
fn raster_texture_wraps_and_interpolates() {
    let mut img = Image::new(2, 1, BLACK);
    img.set(1, 0, [200, 100, 0]);
    let tex = RasterTexture::from_image(img);
    assert_eq!(tex.sample(0.25, 0.5), BLACK); // texel 0's centre
    assert_eq!(tex.sample(0.75, 0.5), [200, 100, 0]); // texel 1's centre
    assert_eq!(tex.sample(0.5, 0.5), [100, 50, 0]); // halfway
    assert_eq!(tex.sample(0.0, 0.5), [100, 50, 0]); // wraps between texel 1 and texel 0
    assert_eq!(tex.sample(1.25, -3.5), tex.sample(0.25, 0.5));
    assert_eq!(tex.sample(f64::NAN, 0.5), tex.sample(0.0, 0.5));
    let demo = RasterTexture::demo(256);
    assert_eq!((demo.image().width, demo.image().height), (256, 256));
    let distinct: std::collections::HashSet<Rgb> = demo.image().pixels.iter().copied().collect();
    assert!(distinct.len() > 10);
}

#[test]
fn render_surface_tells_what_is_in_sight_and_draws_only_that() {
    // Two unit squares seen from above (+z): a near one over [0, 1]², z = 1, and a far one
    // over [0, 2] × [0, 1], z = 0, sticking out to the right.
    let positions = [
        [0.0, 0.0, 1.0],
        [1.0, 0.0, 1.0],
        [1.0, 1.0, 1.0],
        [0.0, 1.0, 1.0],
        [0.0, 0.0, 0.0],
        [2.0, 0.0, 0.0],
        [2.0, 1.0, 0.0],
        [0.0, 1.0, 0.0],
    ];
    let triangles = [[0, 1, 2], [0, 2, 3], [4, 5, 6], [4, 6, 7]];
    let near = [200, 0, 0];
    let far = [0, 0, 200];
    let shade = |face: usize, _w: [f64; 3]| Some(if face < 2 { near } else { far });
    let plan = Camera {
        azimuth_deg: -90.0,
        elevation_deg: 90.0,
    };
    let mut view = render_surface(200, 100, &positions, &triangles, &shade, plan);
    // Looking straight down the lighting factor is 1: the colours are the shade's.
    let pixel = |view: &SurfaceImage, p: [f64; 3]| {
        let [x, y] = view.to_pixel(p).map(|c| c as usize);
        view.image.get(x, y)
    };
    assert_eq!(pixel(&view, [0.5, 0.5, 1.0]), Some(near));
    assert_eq!(pixel(&view, [1.5, 0.5, 0.0]), Some(far));
    assert!(view.visible([0.5, 0.5, 1.0]) && view.visible([1.5, 0.5, 0.0]));
    assert!(!view.visible([0.5, 0.5, 0.0]), "under the near square");
    assert!(!view.visible([5.0, 0.5, 0.0]), "outside the image");
    // A line along y = 0.5 on the far square: drawn where it is in sight, not under the near
    // square.
    let line: Vec<[f64; 3]> = (0..=40).map(|k| [k as f64 * 0.05, 0.5, 0.0]).collect();
    view.draw_polyline(&line, BLACK, 3.0);
    assert_eq!(pixel(&view, [0.5, 0.5, 1.0]), Some(near));
    assert_eq!(pixel(&view, [1.5, 0.5, 0.0]), Some(BLACK));
}
