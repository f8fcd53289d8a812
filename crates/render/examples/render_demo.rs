//! Writes a PNG of each drawing function's output to /tmp/render_demo/ so a person can look
//! at them, and times a 512×512 checker map of a 130k-triangle mesh.
//!
//! Run with `cargo run --release -p bhf-render --example render_demo`.

use bhf_render::*;
use std::time::Instant;

/// An `n × n` grid of squares on [0, 1]², each split into two counter-clockwise triangles.
fn grid(n: usize) -> (Vec<[f64; 2]>, Vec<[usize; 3]>) {
    let points = (0..=n)
        .flat_map(|j| (0..=n).map(move |i| [i as f64 / n as f64, j as f64 / n as f64]))
        .collect();
    let mut triangles = Vec::with_capacity(2 * n * n);
    for j in 0..n {
        for i in 0..n {
            let a = j * (n + 1) + i;
            triangles.push([a, a + 1, a + n + 2]);
            triangles.push([a, a + n + 2, a + n + 1]);
        }
    }
    (points, triangles)
}

/// A smooth twist about the centre: a diffeomorphism of the square.
fn twist(p: [f64; 2]) -> [f64; 2] {
    let (dx, dy) = (p[0] - 0.5, p[1] - 0.5);
    let angle = 1.5 * (-(dx * dx + dy * dy) / 0.06).exp();
    let (s, c) = angle.sin_cos();
    [0.5 + c * dx - s * dy, 0.5 + s * dx + c * dy]
}

/// A bump pushing x to the right hard enough to fold the mesh over itself.
fn fold(p: [f64; 2]) -> [f64; 2] {
    let (dx, dy) = (p[0] - 0.5, p[1] - 0.5);
    [p[0] + 0.3 * (-(dx * dx + dy * dy) / 0.0225).exp(), p[1]]
}

fn checker_panel(
    title: &str,
    points: &[[f64; 2]],
    triangles: &[[usize; 3]],
    map: fn([f64; 2]) -> [f64; 2],
    tint: bool,
) -> Image {
    let image: Vec<[f64; 2]> = points.iter().map(|&p| map(p)).collect();
    let view = View2::fit(&image, 360, 360, 0.04);
    let mut img = Image::new(360, 360, WHITE);
    let tints: Vec<Option<Rgb>> = triangles
        .iter()
        .map(|t| {
            let c = [0, 1].map(|k| t.iter().map(|&v| points[v][k]).sum::<f64>() / 3.0);
            let inside = (c[0] - 0.3).hypot(c[1] - 0.7) < 0.15;
            (tint && inside).then_some([255, 190, 0])
        })
        .collect();
    draw_checker_map(&mut img, &view, triangles, points, &image, 10.0, &tints);
    let corners = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0], [0.0, 0.0]];
    let boundary: Vec<[f64; 2]> = corners
        .windows(2)
        .flat_map(|w| (0..=40).map(move |k| lerp(w[0], w[1], k as f64 / 40.0)))
        .map(map)
        .collect();
    draw_polyline(&mut img, &view, &boundary, BLACK, 2.0);
    titled(&img, title, BLACK, WHITE, 2)
}

fn lerp(a: [f64; 2], b: [f64; 2], t: f64) -> [f64; 2] {
    [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]
}

fn main() {
    let out = std::path::Path::new("/tmp/render_demo");
    std::fs::create_dir_all(out).expect("create /tmp/render_demo");
    let save = |name: &str, img: &Image| {
        std::fs::write(out.join(name), img.to_png()).expect("write PNG");
        println!(
            "wrote {} ({}×{})",
            out.join(name).display(),
            img.width,
            img.height
        );
    };
    let (points, triangles) = grid(60);

    // A log-log plot of two costs.
    let cost = |label: &str, color, power: f64| Series {
        label: label.into(),
        color,
        points: (0..5)
            .map(|k| {
                let n = 1e3 * 4f64.powi(k);
                [n, 1e-6 * n.powf(power)]
            })
            .collect(),
    };
    let series = [
        cost("dense", [200, 30, 30], 2.0),
        cost("fast", [30, 90, 200], 1.1),
    ];
    save(
        "loglog.png",
        &loglog_plot(&series, "vertices", "seconds", 560, 400),
    );

    let panels = [
        checker_panel("identity", &points, &triangles, |p| p, false),
        checker_panel("twist", &points, &triangles, twist, true),
        checker_panel("fold (red = flipped)", &points, &triangles, fold, false),
    ];
    save("checker_map.png", &hstack(&panels, 12, WHITE));

    // A per-vertex field with a horizontal colorbar under it.
    let values: Vec<f64> = points
        .iter()
        .map(|p| (6.0 * p[0]).sin() * (4.0 * p[1]).cos())
        .collect();
    let view = View2::fit(&points, 360, 360, 0.02);
    let mut field = Image::new(360, 360, WHITE);
    draw_scalar_field(
        &mut field,
        &view,
        &triangles,
        &points,
        &values,
        [-1.0, 1.0],
        Colormap::CoolWarm,
    );
    let bar = colorbar(360, 70, [-1.0, 1.0], Colormap::CoolWarm, "sin(6x) cos(4y)");
    let mut gray = Image::new(360, 360, WHITE);
    draw_scalar_field(
        &mut gray,
        &view,
        &triangles,
        &points,
        &values,
        [-1.0, 1.0],
        Colormap::Gray,
    );
    let gray_bar = colorbar(360, 70, [-1.0, 1.0], Colormap::Gray, "Gray");
    save(
        "scalar_field.png",
        &hstack(
            &[
                vstack(&[field, bar], 4, WHITE),
                vstack(&[gray, gray_bar], 4, WHITE),
            ],
            12,
            WHITE,
        ),
    );

    // |μ| per face of the twist, on the twisted mesh, with a vertical colorbar and a wireframe.
    let (coarse, coarse_tris) = grid(16);
    let twisted: Vec<[f64; 2]> = coarse.iter().map(|&p| twist(p)).collect();
    let mu: Vec<f64> = coarse_tris
        .iter()
        .map(|t| beltrami_abs(t.map(|v| coarse[v]), t.map(|v| twisted[v])))
        .collect();
    let hi = mu.iter().cloned().fold(0.0, f64::max);
    let view = View2::fit(&twisted, 360, 360, 0.03);
    let mut faces = Image::new(360, 360, WHITE);
    draw_face_field(
        &mut faces,
        &view,
        &coarse_tris,
        &twisted,
        &mu,
        [0.0, hi],
        Colormap::Viridis,
    );
    draw_edges(&mut faces, &view, &coarse_tris, &twisted, [255, 255, 255]);
    let bar = colorbar(130, 360, [0.0, hi], Colormap::Viridis, "|μ| per face");
    save("face_field.png", &hstack(&[faces, bar], 6, WHITE));

    // Wireframe plus polylines of several widths.
    let view = View2::fit(&twisted, 360, 360, 0.03);
    let mut wire = Image::new(360, 360, WHITE);
    draw_edges(&mut wire, &view, &coarse_tris, &twisted, [90, 90, 90]);
    let spiral: Vec<[f64; 2]> = (0..400)
        .map(|k| {
            let t = k as f64 / 400.0 * 6.0 * std::f64::consts::PI;
            let r = 0.02 + 0.45 * k as f64 / 400.0;
            [0.5 + r * t.cos(), 0.5 + r * t.sin()]
        })
        .collect();
    draw_polyline(&mut wire, &view, &spiral, [200, 30, 30], 3.0);
    draw_polyline(
        &mut wire,
        &view,
        &[[0.05, 0.05], [0.95, 0.2], [0.6, 0.95]],
        [20, 20, 200],
        1.0,
    );
    draw_polyline(
        &mut wire,
        &view,
        &[[0.1, 0.9], [0.3, 0.6]],
        [0, 140, 0],
        8.0,
    );
    save("edges_polyline.png", &wire);

    // Text: every glyph at two sizes.
    let all: String = (' '..='~').collect();
    let mut text = Image::new(620, 150, WHITE);
    text.draw_text(4, 4, &all[..48], BLACK, 2);
    text.draw_text(4, 30, &all[48..], BLACK, 2);
    text.draw_text(
        4,
        60,
        "² ³ μ µ ° × ± · θ λ Δ →  |μ| < 0.5, E = 1.2e-3",
        [160, 0, 0],
        2,
    );
    text.draw_text(
        4,
        90,
        "scale 1: The quick brown fox jumps over the lazy dog. 0123456789 %",
        BLACK,
        1,
    );
    text.draw_text(4, 105, "scale 3: Beltrami μ", [0, 0, 160], 3);
    save("text.png", &text);

    // Textured surfaces: a bump over the square, from an oblique camera.
    let (flat, tris) = grid(80);
    let surface: Vec<[f64; 3]> = flat
        .iter()
        .map(|&[x, y]| {
            [
                x,
                y,
                0.35 * (-((x - 0.5).powi(2) + (y - 0.5).powi(2)) / 0.04).exp(),
            ]
        })
        .collect();
    let uv: Vec<[f64; 2]> = flat.clone();
    let camera = Camera {
        azimuth_deg: -60.0,
        elevation_deg: 35.0,
    };
    let checker = render_textured_surface(
        400,
        400,
        &surface,
        &tris,
        &uv,
        &checker_texture(10.0),
        camera,
    );
    let raster = RasterTexture::demo(512);
    let sample = |u: f64, v: f64| raster.sample(u, v);
    let textured = render_textured_surface(400, 400, &surface, &tris, &uv, &sample, camera);
    let twisted_uv: Vec<[f64; 2]> = flat.iter().map(|&p| twist(p)).collect();
    let distorted =
        render_textured_surface(400, 400, &surface, &tris, &twisted_uv, &sample, camera);
    let plan = render_textured_surface(
        400,
        400,
        &surface,
        &tris,
        &uv,
        &sample,
        Camera {
            azimuth_deg: -90.0,
            elevation_deg: 90.0,
        },
    );
    save(
        "surface.png",
        &vstack(
            &[
                hstack(
                    &[
                        titled(&checker, "checker, az -60 el 35", BLACK, WHITE, 2),
                        titled(&textured, "demo texture", BLACK, WHITE, 2),
                    ],
                    8,
                    WHITE,
                ),
                hstack(
                    &[
                        titled(&distorted, "twisted uv", BLACK, WHITE, 2),
                        titled(&plan, "plan view (az -90 el 90)", BLACK, WHITE, 2),
                    ],
                    8,
                    WHITE,
                ),
            ],
            8,
            WHITE,
        ),
    );
    save("texture_demo.png", raster.image());

    // A saddle seen from the side and below: two-sided lighting and the z-buffer at work.
    let saddle: Vec<[f64; 3]> = flat
        .iter()
        .map(|&[x, y]| [x, y, 0.8 * (x - 0.5) * (y - 0.5) * 4.0])
        .collect();
    let side = render_textured_surface(
        300,
        300,
        &saddle,
        &tris,
        &uv,
        &checker_texture(8.0),
        Camera {
            azimuth_deg: 20.0,
            elevation_deg: 10.0,
        },
    );
    let under = render_textured_surface(
        300,
        300,
        &saddle,
        &tris,
        &uv,
        &checker_texture(8.0),
        Camera {
            azimuth_deg: -120.0,
            elevation_deg: -30.0,
        },
    );
    save("saddle.png", &hstack(&[side, under], 8, WHITE));

    time_big_checker_map();
}

/// |μ| of the affine map taking triangle `s` to triangle `t`.
fn beltrami_abs(s: [[f64; 2]; 3], t: [[f64; 2]; 3]) -> f64 {
    // With z = x + iy: f(z) = a z + b conj(z) + c on the face, and μ = b / a.
    let (e1, e2) = (sub(s[1], s[0]), sub(s[2], s[0]));
    let (f1, f2) = (sub(t[1], t[0]), sub(t[2], t[0]));
    let det = e1[0] * e2[1] - e1[1] * e2[0];
    // Jacobian J = F E^{-1}.
    let inv = [[e2[1] / det, -e2[0] / det], [-e1[1] / det, e1[0] / det]];
    let j = [
        [
            f1[0] * inv[0][0] + f2[0] * inv[1][0],
            f1[0] * inv[0][1] + f2[0] * inv[1][1],
        ],
        [
            f1[1] * inv[0][0] + f2[1] * inv[1][0],
            f1[1] * inv[0][1] + f2[1] * inv[1][1],
        ],
    ];
    let fz = [0.5 * (j[0][0] + j[1][1]), 0.5 * (j[1][0] - j[0][1])];
    let fzbar = [0.5 * (j[0][0] - j[1][1]), 0.5 * (j[1][0] + j[0][1])];
    fzbar[0].hypot(fzbar[1]) / fz[0].hypot(fz[1])
}

fn sub(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] - b[0], a[1] - b[1]]
}

fn time_big_checker_map() {
    let (points, triangles) = grid(255); // 130 050 triangles
    let image: Vec<[f64; 2]> = points.iter().map(|&p| twist(p)).collect();
    let view = View2::fit(&image, 512, 512, 0.02);
    let start = Instant::now();
    let mut img = Image::new(512, 512, WHITE);
    draw_checker_map(&mut img, &view, &triangles, &points, &image, 16.0, &[]);
    let checker = start.elapsed();
    let start = Instant::now();
    let values: Vec<f64> = points.iter().map(|p| p[0] * p[1]).collect();
    draw_scalar_field(
        &mut img,
        &view,
        &triangles,
        &image,
        &values,
        [0.0, 1.0],
        Colormap::Viridis,
    );
    let field = start.elapsed();
    let start = Instant::now();
    draw_edges(&mut img, &view, &triangles, &image, BLACK);
    let edges = start.elapsed();
    let start = Instant::now();
    let surface: Vec<[f64; 3]> = points
        .iter()
        .map(|&[x, y]| [x, y, 0.2 * (6.0 * x).sin() * y])
        .collect();
    let big = render_textured_surface(
        512,
        512,
        &surface,
        &triangles,
        &points,
        &checker_texture(12.0),
        Camera {
            azimuth_deg: -60.0,
            elevation_deg: 35.0,
        },
    );
    let surf = start.elapsed();
    let start = Instant::now();
    let png = big.to_png();
    let encode = start.elapsed();
    println!(
        "512×512, {} triangles: checker map {checker:?}, scalar field {field:?}, edges {edges:?}, surface {surf:?}, PNG encode {encode:?} ({} bytes)",
        triangles.len(),
        png.len()
    );
}
