//! Line plots on logarithmic axes: how a cost grows with a problem's size.

use crate::{draw_polyline, text_size, Image, Rgb, View2, BLACK, WHITE};

/// One line of a plot.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    pub label: String,
    pub color: Rgb,
    /// `(x, y)` points in drawing order; non-positive or non-finite ones are left out.
    pub points: Vec<[f64; 2]>,
}

const GRID: Rgb = [220, 220, 220];
const MARGIN_LEFT: usize = 80;
const MARGIN_RIGHT: usize = 24;
const MARGIN_TOP: usize = 36;
const MARGIN_BOTTOM: usize = 56;

/// A `width × height` log-log plot of `series`, with a grid line and a label at every power
/// of ten, the axis titles, and a legend in the upper left corner. The axes span whole
/// decades around all the series' positive points (1 to 10 when there are none).
///
/// ```
/// use bhf_render::{loglog_plot, Series};
/// let fast = Series {
///     label: "fast".into(),
///     color: [200, 30, 30],
///     points: vec![[4e3, 0.02], [1.6e4, 0.1], [6.6e4, 0.4], [2.6e5, 1.7]],
/// };
/// let img = loglog_plot(&[fast], "vertices", "seconds", 480, 360);
/// assert_eq!((img.width, img.height), (480, 360));
/// ```
pub fn loglog_plot(
    series: &[Series],
    x_label: &str,
    y_label: &str,
    width: usize,
    height: usize,
) -> Image {
    let mut img = Image::new(width, height, WHITE);
    let plot_w = width.saturating_sub(MARGIN_LEFT + MARGIN_RIGHT).max(1) as f64;
    let plot_h = height.saturating_sub(MARGIN_TOP + MARGIN_BOTTOM).max(1) as f64;
    let logs: Vec<Vec<[f64; 2]>> = series.iter().map(|s| log_points(&s.points)).collect();
    let xs = decades(logs.iter().flatten().map(|p| p[0]));
    let ys = decades(logs.iter().flatten().map(|p| p[1]));
    // Plane coordinates of the view are pixels with y up, so one unit is one pixel.
    let view = View2 {
        bounds: [0.0, width as f64, 0.0, height as f64],
        width,
        height,
    };
    let to_plane = |[lx, ly]: [f64; 2]| {
        [
            MARGIN_LEFT as f64 + (lx - xs.0) / (xs.1 - xs.0) * plot_w,
            MARGIN_BOTTOM as f64 + (ly - ys.0) / (ys.1 - ys.0) * plot_h,
        ]
    };
    let row = |plane_y: f64| (height as f64 - plane_y).round().max(0.0) as usize;
    for d in xs.0 as i32..=xs.1 as i32 {
        let [x, _] = to_plane([d as f64, ys.0]);
        let line = [
            [x, MARGIN_BOTTOM as f64],
            [x, MARGIN_BOTTOM as f64 + plot_h],
        ];
        draw_polyline(&mut img, &view, &line, GRID, 1.0);
        let label = format!("1e{d}");
        let (w, _) = text_size(&label, 1);
        let left = (x as usize).saturating_sub(w / 2);
        img.draw_text(left, row(MARGIN_BOTTOM as f64) + 6, &label, BLACK, 1);
    }
    for d in ys.0 as i32..=ys.1 as i32 {
        let [_, y] = to_plane([xs.0, d as f64]);
        let line = [[MARGIN_LEFT as f64, y], [MARGIN_LEFT as f64 + plot_w, y]];
        draw_polyline(&mut img, &view, &line, GRID, 1.0);
        let label = format!("1e{d}");
        let (w, h) = text_size(&label, 1);
        let top = row(y).saturating_sub(h / 2);
        img.draw_text(MARGIN_LEFT.saturating_sub(w + 6), top, &label, BLACK, 1);
    }
    let (l, b) = (MARGIN_LEFT as f64, MARGIN_BOTTOM as f64);
    let frame = [
        [l, b],
        [l + plot_w, b],
        [l + plot_w, b + plot_h],
        [l, b + plot_h],
        [l, b],
    ];
    draw_polyline(&mut img, &view, &frame, BLACK, 1.0);
    for (s, points) in series.iter().zip(&logs) {
        let plane: Vec<[f64; 2]> = points.iter().map(|&p| to_plane(p)).collect();
        draw_polyline(&mut img, &view, &plane, s.color, 2.0);
        for &[x, y] in &plane {
            img.fill_rect(
                (x as usize).saturating_sub(3),
                row(y).saturating_sub(3),
                7,
                7,
                s.color,
            );
        }
    }
    draw_titles(&mut img, x_label, y_label, plot_w);
    draw_legend(&mut img, series);
    img
}

fn log_points(points: &[[f64; 2]]) -> Vec<[f64; 2]> {
    points
        .iter()
        .filter(|p| p[0] > 0.0 && p[1] > 0.0 && p[0].is_finite() && p[1].is_finite())
        .map(|p| [p[0].log10(), p[1].log10()])
        .collect()
}

/// The whole decades `[floor(min), ceil(max)]` around `logs`, at least one decade wide.
fn decades(logs: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = logs.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    });
    if !(lo <= hi) {
        return (0.0, 1.0);
    }
    let (lo, hi) = (lo.floor(), hi.ceil());
    if hi > lo {
        (lo, hi)
    } else {
        (lo, lo + 1.0)
    }
}

fn draw_titles(img: &mut Image, x_label: &str, y_label: &str, plot_w: f64) {
    let (w, h) = text_size(x_label, 2);
    let centre = MARGIN_LEFT + plot_w as usize / 2;
    let top = img.height.saturating_sub(h + 6);
    img.draw_text(centre.saturating_sub(w / 2), top, x_label, BLACK, 2);
    img.draw_text(8, 8, y_label, BLACK, 2);
}

fn draw_legend(img: &mut Image, series: &[Series]) {
    let (x, mut y) = (MARGIN_LEFT + 12, MARGIN_TOP + 10);
    for s in series {
        let (_, h) = text_size(&s.label, 1);
        img.fill_rect(x, y, 14, h.max(8), s.color);
        img.draw_text(x + 20, y, &s.label, BLACK, 1);
        y += h + 8;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn points_land_inside_the_frame_in_the_series_colour() {
        let red = [200, 0, 0];
        let s = Series {
            label: "cost".into(),
            color: red,
            points: vec![[10.0, 1.0], [1000.0, 100.0], [-1.0, 5.0]],
        };
        let img = loglog_plot(&[s], "n", "s", 400, 300);
        // (10, 1) is the lower left corner of the decades [1, 3] × [0, 2]; (1000, 100) the
        // upper right one.
        let at = |x: usize, y: usize| img.get(x, y).unwrap();
        assert_eq!(at(MARGIN_LEFT, 300 - MARGIN_BOTTOM), red);
        assert_eq!(at(400 - MARGIN_RIGHT, MARGIN_TOP), red);
        assert_eq!(decades([0.3, 2.2].into_iter()), (0.0, 3.0));
        assert_eq!(decades(std::iter::empty()), (0.0, 1.0));
    }
}
