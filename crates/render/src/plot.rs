//! Line plots on logarithmic axes: how a cost grows with a problem's size.

use crate::{Image, Rgb};
use plotters::coord::combinators::IntoLogRange;
use plotters::prelude::{
    BitMapBackend, ChartBuilder, Circle, Color, IntoDrawingArea, LineSeries, PathElement, RGBColor,
    SeriesLabelPosition, BLACK, WHITE,
};

/// One line of a plot.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    pub label: String,
    pub color: Rgb,
    /// `(x, y)` points in drawing order; non-positive or non-finite ones are left out.
    pub points: Vec<[f64; 2]>,
}

const MARGIN_LEFT: usize = 80;
const MARGIN_RIGHT: usize = 24;
const MARGIN_TOP: usize = 36;
const MARGIN_BOTTOM: usize = 56;

/// A `width × height` log-log plot of `series` (plotters), with a grid line and a label at
/// every power of ten, the axis titles, and a legend in the upper left corner. The axes span
/// whole decades around all the series' positive points (1 to 10 when there are none); the
/// plot area is the image less 80 pixels on the left, 24 right, 36 above and 56 below.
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
    let mut raw = vec![255u8; width * height * 3];
    let kept: Vec<Vec<(f64, f64)>> = series.iter().map(|s| positive(&s.points)).collect();
    let xs = decades(kept.iter().flatten().map(|p| p.0.log10()));
    let ys = decades(kept.iter().flatten().map(|p| p.1.log10()));
    crate::font::register_with_plotters();
    // Drawing into memory fails only without a usable font, and the font is compiled in.
    draw(
        &mut raw,
        (width, height),
        series,
        &kept,
        [xs, ys],
        [x_label, y_label],
    )
    .expect("plotting into memory failed");
    Image {
        width,
        height,
        pixels: raw.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect(),
    }
}

type PlotResult = Result<(), Box<dyn std::error::Error>>;

fn draw(
    raw: &mut [u8],
    (width, height): (usize, usize),
    series: &[Series],
    kept: &[Vec<(f64, f64)>],
    [xs, ys]: [(f64, f64); 2],
    [x_label, y_label]: [&str; 2],
) -> PlotResult {
    if width == 0 || height == 0 {
        return Ok(());
    }
    let root = BitMapBackend::with_buffer(raw, (width as u32, height as u32)).into_drawing_area();
    root.fill(&WHITE)?;
    let span = |(lo, hi): (f64, f64)| (10f64.powf(lo)..10f64.powf(hi)).log_scale();
    let mut chart = ChartBuilder::on(&root)
        .margin_top(MARGIN_TOP as u32)
        .margin_right(MARGIN_RIGHT as u32)
        .x_label_area_size(MARGIN_BOTTOM as u32)
        .y_label_area_size(MARGIN_LEFT as u32)
        .build_cartesian_2d(span(xs), span(ys))?;
    let decade = |v: &f64| format!("1e{}", v.log10().round());
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .x_label_formatter(&decade)
        .y_label_formatter(&decade)
        .label_style(("sans-serif", 13))
        .axis_desc_style(("sans-serif", 18))
        .light_line_style(WHITE)
        .draw()?;
    for (s, points) in series.iter().zip(kept) {
        let color = RGBColor(s.color[0], s.color[1], s.color[2]);
        chart
            .draw_series(LineSeries::new(
                points.iter().copied(),
                color.stroke_width(2),
            ))?
            .label(s.label.as_str())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 16, y)], color.stroke_width(4))
            });
        let marker = |&p: &(f64, f64)| Circle::new(p, 4, color.filled());
        chart.draw_series(points.iter().map(marker))?;
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .label_font(("sans-serif", 13))
        .background_style(WHITE)
        .border_style(BLACK)
        .draw()?;
    root.present()?;
    Ok(())
}

fn positive(points: &[[f64; 2]]) -> Vec<(f64, f64)> {
    points
        .iter()
        .filter(|p| p[0] > 0.0 && p[1] > 0.0 && p[0].is_finite() && p[1].is_finite())
        .map(|p| (p[0], p[1]))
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
