//! Antialiased strokes by tiny-skia: the polylines, wireframes and outlines of figures.

use crate::image::{mix, Image, Rgb};
use tiny_skia::{FillRule, LineCap, LineJoin, Mask, PathBuilder, Stroke, Transform};

/// Strokes every polyline of `paths` (continuous pixel coordinates) `width_px` wide with
/// round joins and caps, and blends `color` into `img` by the union's coverage, so strokes
/// that overlap (joins, an edge drawn twice) do not darken where they meet. A non-finite
/// point breaks its polyline; a lone point draws a round dot.
pub(crate) fn stroke_polylines(
    img: &mut Image,
    paths: &[Vec<[f64; 2]>],
    width_px: f64,
    color: Rgb,
) {
    if !(width_px > 0.0) || img.width == 0 || img.height == 0 {
        return;
    }
    let Some(mut mask) = Mask::new(img.width as u32, img.height as u32) else {
        return;
    };
    let mut lines = PathBuilder::new();
    let mut dots = PathBuilder::new();
    let radius = 0.5 * width_px as f32;
    for path in paths {
        for run in path.split(|p| !usable(*p)) {
            let p = run.iter().map(|&[x, y]| (x as f32, y as f32));
            match run {
                [] => {}
                [_] => p.for_each(|(x, y)| dots.push_circle(x, y, radius)),
                _ => {
                    for (k, (x, y)) in p.enumerate() {
                        if k == 0 {
                            lines.move_to(x, y);
                        } else {
                            lines.line_to(x, y);
                        }
                    }
                }
            }
        }
    }
    let stroke = Stroke {
        width: width_px as f32,
        line_cap: LineCap::Round,
        line_join: LineJoin::Round,
        ..Stroke::default()
    };
    let outline = lines.finish().and_then(|p| p.stroke(&stroke, 1.0));
    for shape in [outline, dots.finish()].into_iter().flatten() {
        mask.fill_path(&shape, FillRule::Winding, true, Transform::identity());
    }
    for (pixel, &a) in img.pixels.iter_mut().zip(mask.data()) {
        if a > 0 {
            *pixel = mix(*pixel, color, a as f64 / 255.0);
        }
    }
}

/// Finite and near enough for f32 pixel arithmetic (farther points are far off the image).
fn usable(p: [f64; 2]) -> bool {
    p.iter().all(|c| c.abs() < 1e7)
}
