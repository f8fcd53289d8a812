//! The side-by-side figure: frame 1, frame 2 occluded, the BHF fill, the true frame 2 and
//! the fill's error; below, every method's error on one colour scale (or, without a true
//! frame 2, every method's fill).

use crate::grid::ImageGrid;
use crate::inputs::Inputs;
use bhf_mesh::C64;
use bhf_render::{
    colorbar, draw_checker_map, hstack, mix, titled, vstack, Colormap, Image, View2, BLACK, WHITE,
};

/// One fill of the occluded pixels and how far it is from the true frame 2.
pub struct Fill {
    pub label: &'static str,
    pub image: Image,
    /// Per pixel (row-major) the RMS over R, G, B of the error, on the occluded pixels.
    pub errors: Option<Vec<Option<f64>>>,
    pub flipped_faces: usize,
}

/// Panels are drawn at least this wide, so that the labels fit.
const MIN_PANEL: usize = 320;
const GAP: usize = 12;
const ERROR_MAP: Colormap = Colormap::Viridis;

/// The completed map: a checkerboard on frame 2's domain carried into frame 1, the
/// inpainted faces tinted.
pub struct MapPanel<'a> {
    pub grid: &'a ImageGrid,
    pub map: &'a [C64],
    pub unknown: &'a [bool],
}

/// The figure; `fills[0]` is the BHF fill, `map` its map.
pub fn figure(inputs: &Inputs, fills: &[Fill], map: &MapPanel) -> Image {
    let k = MIN_PANEL.div_ceil(inputs.frame1.width).max(1);
    let panel = |img: &Image, title: &str| titled(&upscaled(img, k), title, BLACK, WHITE, 2);
    let bhf = &fills[0];
    let mut top = vec![
        panel(&inputs.frame1, "frame 1\n"),
        panel(&inputs.frame2, "frame 2\noccluded"),
        titled(
            &map_image(map, k),
            "completed map: frame 2's\ngrid in frame 1, occlusion blue",
            BLACK,
            WHITE,
            2,
        ),
        panel(&bhf.image, &format!("filled by\n{}", bhf.label)),
    ];
    let Some(truth) = &inputs.truth else {
        let bottom: Vec<Image> = fills
            .iter()
            .skip(1)
            .map(|f| {
                panel(
                    &f.image,
                    &format!("{}\n{} flipped faces", f.label, f.flipped_faces),
                )
            })
            .collect();
        return stacked(top, bottom);
    };
    let top_error = fills
        .iter()
        .filter_map(|f| f.errors.as_ref())
        .flatten()
        .flatten()
        .copied()
        .fold(0.0, f64::max)
        .max(1.0);
    let range = [0.0, top_error];
    let error_panel = |f: &Fill, title: String| {
        let errors = f.errors.as_ref().expect("a true frame 2 gives errors");
        panel(&error_image(truth, errors, range), &title)
    };
    let rms = |f: &Fill| crate::fill::rms(f.errors.as_deref().unwrap_or(&[]));
    let legend = || {
        let h = inputs.frame1.height * k;
        titled(
            &colorbar(170, h, range, ERROR_MAP, "grey levels"),
            "error\n(RMS of R,G,B)",
            BLACK,
            WHITE,
            2,
        )
    };
    top.push(panel(truth, "true\nframe 2"));
    top.push(error_panel(
        bhf,
        format!("error of BHF fill\nRMS {:.2}", rms(bhf)),
    ));
    top.push(legend());
    let mut bottom: Vec<Image> = fills
        .iter()
        .map(|f| {
            error_panel(
                f,
                format!(
                    "{}: RMS {:.2}\n{} flipped faces",
                    f.label,
                    rms(f),
                    f.flipped_faces
                ),
            )
        })
        .collect();
    bottom.push(legend());
    stacked(top, bottom)
}

fn stacked(top: Vec<Image>, bottom: Vec<Image>) -> Image {
    let rows = [hstack(&top, GAP, WHITE), hstack(&bottom, GAP, WHITE)];
    let framed = vstack(&rows, 2 * GAP, WHITE);
    let mut out = Image::new(framed.width + 2 * GAP, framed.height + 2 * GAP, WHITE);
    out.blit(&framed, GAP, GAP);
    out
}

/// The error on the occluded pixels in colour; the rest the true frame 2, faded, for context.
fn error_image(truth: &Image, errors: &[Option<f64>], range: [f64; 2]) -> Image {
    let mut out = truth.clone();
    for (p, e) in out.pixels.iter_mut().zip(errors) {
        *p = match e {
            Some(e) => ERROR_MAP.map(*e, range),
            None => mix(*p, WHITE, 0.7),
        };
    }
    out
}

fn map_image(m: &MapPanel, k: usize) -> Image {
    let (w, h) = (m.grid.width * k, m.grid.height * k);
    let xy = |z: &C64| [z.re, z.im];
    let source: Vec<[f64; 2]> = m.grid.mesh.source_points().iter().map(xy).collect();
    let image: Vec<[f64; 2]> = m.map.iter().map(xy).collect();
    let corners = [
        [-0.5, -0.5],
        [m.grid.width as f64 - 0.5, m.grid.height as f64 - 0.5],
    ]
    .map(|p| xy(&m.grid.to_plane(p)));
    let tint: Vec<Option<[u8; 3]>> = m
        .grid
        .mesh
        .faces()
        .iter()
        .map(|face| face.iter().any(|&v| m.unknown[v]).then_some([40, 120, 255]))
        .collect();
    let mut img = Image::new(w, h, WHITE);
    let view = View2::fit(&corners, w, h, 0.0);
    draw_checker_map(
        &mut img,
        &view,
        m.grid.mesh.faces(),
        &source,
        &image,
        8.0,
        &tint,
    );
    img
}

/// Each pixel as a `k × k` block.
fn upscaled(img: &Image, k: usize) -> Image {
    let mut out = Image::new(img.width * k, img.height * k, WHITE);
    for y in 0..img.height {
        for x in 0..img.width {
            out.fill_rect(x * k, y * k, k, k, img.pixels[y * img.width + x]);
        }
    }
    out
}
