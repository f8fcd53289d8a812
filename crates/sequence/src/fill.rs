//! Filling frame 2's occluded pixels from frame 1 through a map, and measuring the fill
//! against the true frame 2.

use crate::grid::ImageGrid;
use bhf_mesh::C64;
use bhf_render::Image;

/// `frame` at the pixel point `p`, bilinear between the four nearest pixel centres (clamped
/// at the border).
pub fn bilinear(frame: &Image, [x, y]: [f64; 2]) -> [f64; 3] {
    let clamp = |v: f64, n: usize| v.clamp(0.0, (n - 1) as f64);
    let (x, y) = (clamp(x, frame.width), clamp(y, frame.height));
    let (x0, y0) = (x.floor() as usize, y.floor() as usize);
    let (x1, y1) = (
        (x0 + 1).min(frame.width - 1),
        (y0 + 1).min(frame.height - 1),
    );
    let (s, t) = (x - x0 as f64, y - y0 as f64);
    let at = |x: usize, y: usize| frame.pixels[y * frame.width + x].map(f64::from);
    let (a, b, c, d) = (at(x0, y0), at(x1, y0), at(x0, y1), at(x1, y1));
    [0, 1, 2].map(|k| (1.0 - t) * ((1.0 - s) * a[k] + s * b[k]) + t * ((1.0 - s) * c[k] + s * d[k]))
}

/// Frame 2 with each occluded pixel replaced by frame 1 at `map(pixel)`: `map` (`V`, plane
/// values on `grid`) sends frame 2's domain into frame 1.
pub fn fill_through(
    grid: &ImageGrid,
    map: &[C64],
    frame1: &Image,
    frame2: &Image,
    occluded: &[bool],
) -> Image {
    fill_with(frame2, occluded, |p| {
        bilinear(frame1, grid.to_pixel(grid.evaluate(map, p)))
    })
}

/// Frame 2 with each occluded pixel replaced by the same pixel of frame 1: no map at all.
pub fn fill_naive(frame1: &Image, frame2: &Image, occluded: &[bool]) -> Image {
    fill_with(frame2, occluded, |p| bilinear(frame1, p))
}

fn fill_with(frame2: &Image, occluded: &[bool], colour: impl Fn([f64; 2]) -> [f64; 3]) -> Image {
    let mut out = frame2.clone();
    for (k, &hidden) in occluded.iter().enumerate() {
        if hidden {
            let p = [(k % frame2.width) as f64, (k / frame2.width) as f64];
            out.pixels[k] = colour(p).map(|c| c.round().clamp(0.0, 255.0) as u8);
        }
    }
    out
}

/// Per pixel, the RMS over R, G, B of `a − b` (grey levels), for the `occluded` pixels
/// (`None` elsewhere).
pub fn pixel_errors(a: &Image, b: &Image, occluded: &[bool]) -> Vec<Option<f64>> {
    a.pixels
        .iter()
        .zip(&b.pixels)
        .zip(occluded)
        .map(|((p, q), &hidden)| {
            hidden.then(|| {
                let sum: f64 = (0..3)
                    .map(|k| (f64::from(p[k]) - f64::from(q[k])).powi(2))
                    .sum();
                (sum / 3.0).sqrt()
            })
        })
        .collect()
}

/// The RMS of the per-pixel errors over the pixels that have one.
pub fn rms(errors: &[Option<f64>]) -> f64 {
    let (sum, n) = errors
        .iter()
        .flatten()
        .fold((0.0, 0usize), |(s, n), e| (s + e * e, n + 1));
    (sum / n.max(1) as f64).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bilinear_is_exact_on_centres_and_linear_between() {
        let mut img = Image::new(2, 2, [0, 0, 0]);
        img.set(1, 0, [100, 0, 0]);
        img.set(1, 1, [100, 200, 0]);
        assert_eq!(bilinear(&img, [1.0, 1.0]), [100.0, 200.0, 0.0]);
        assert_eq!(bilinear(&img, [0.5, 0.5]), [50.0, 50.0, 0.0]);
        // Beyond the border, the border's value.
        assert_eq!(bilinear(&img, [3.0, -2.0]), [100.0, 0.0, 0.0]);
    }

    #[test]
    fn a_map_of_the_true_motion_fills_exactly_and_the_naive_fill_does_not() {
        // Frame 2 is frame 1 shifted right by 2 pixels; the map p -> p - (2, 0) undoes it.
        let (w, h) = (24, 12);
        let mut frame1 = Image::new(w, h, [0, 0, 0]);
        for x in 0..w {
            for y in 0..h {
                frame1.set(x, y, [(10 * x) as u8, (20 * y) as u8, 7]);
            }
        }
        let mut truth = Image::new(w, h, [0, 0, 0]);
        for x in 2..w {
            for y in 0..h {
                truth.set(x, y, frame1.get(x - 2, y).unwrap());
            }
        }
        let occluded: Vec<bool> = (0..w * h)
            .map(|k| (8..16).contains(&(k % w)) && (4..8).contains(&(k / w)))
            .collect();
        let grid = ImageGrid::new(w, h, 4.0);
        let shift: Vec<C64> = (0..grid.mesh.num_vertices())
            .map(|v| {
                let [x, y] = grid.vertex_pixel(v);
                grid.to_plane([x - 2.0, y])
            })
            .collect();
        let filled = fill_through(&grid, &shift, &frame1, &truth, &occluded);
        assert_eq!(rms(&pixel_errors(&filled, &truth, &occluded)), 0.0);
        let naive = fill_naive(&frame1, &truth, &occluded);
        let e = rms(&pixel_errors(&naive, &truth, &occluded));
        assert!((e - (400.0f64 / 3.0).sqrt()).abs() < 1e-9, "{e}");
    }
}
