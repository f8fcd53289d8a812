//! A legend image for a colormap over a value range.

use crate::colormap::Colormap;
use crate::font::text_size;
use crate::image::{Image, BLACK, WHITE};
use plotters::coord::ranged1d::Ranged;
use plotters::coord::types::RangedCoordf64;

/// A `width × height` legend on white: `label` at the top, a bar of `colormap` over
/// `range = [lo, hi]` outlined in black, and tick labels at lo, hi and the round values
/// between them that plotters picks (up to five, those too close to an end left out).
///
/// A landscape size (`width >= height`) gives a horizontal bar, lo at the left, ticks below;
/// a portrait size gives a vertical bar, hi at the top, ticks to its right. Text uses font
/// scale 2 when there is room (a horizontal bar at least 80 pixels high, a vertical one at
/// least 120 wide), else 1. Pieces that do not fit are clipped, never an error.
///
/// ```
/// use bhf_render::{colorbar, Colormap};
/// let bar = colorbar(300, 60, [0.0, 1.0], Colormap::Viridis, "|mu|");
/// assert_eq!((bar.width, bar.height), (300, 60));
/// ```
pub fn colorbar(
    width: usize,
    height: usize,
    range: [f64; 2],
    colormap: Colormap,
    label: &str,
) -> Image {
    let mut img = Image::new(width, height, WHITE);
    if width >= height {
        horizontal(&mut img, range, colormap, label);
    } else {
        vertical(&mut img, range, colormap, label);
    }
    img
}

const PAD: usize = 4;

fn horizontal(img: &mut Image, range: [f64; 2], colormap: Colormap, label: &str) {
    let scale = if img.height >= 80 { 2 } else { 1 };
    let text_h = text_size("0", scale).1;
    let label_scale = fitting_scale(&[label], scale, img.width.saturating_sub(2 * PAD));
    img.draw_text(
        PAD,
        PAD + (scale - label_scale) * text_h / 4,
        label,
        BLACK,
        label_scale,
    );
    let top = if label.is_empty() {
        PAD
    } else {
        2 * PAD + text_h
    };
    let bottom = img.height.saturating_sub(2 * PAD + text_h + 3).max(top + 1);
    let (left, right) = (PAD, img.width.saturating_sub(PAD).max(PAD + 2));
    // The gradient fills the outline's inside, so both end colours stay visible.
    for x in left + 1..right - 1 {
        let t = (x - left - 1) as f64 / (right - left).saturating_sub(3).max(1) as f64;
        img.fill_rect(x, top, 1, bottom - top, colormap.at(t));
    }
    outline(img, left, top, right - left, bottom - top);
    let span = (right - left - 1) as f64;
    // Room for a label as wide as the widest end's between any two ticks.
    let label_w = range
        .map(|v| text_size(&format_tick(v), scale).0)
        .into_iter()
        .max();
    let room = label_w.unwrap_or(0) as f64 + 12.0;
    let count = (span / room) as usize;
    for (t, value) in ticks(range, room / span.max(1.0), count) {
        let x = left + (t * span).round() as usize;
        img.fill_rect(x, bottom, 1, 3, BLACK);
        let text = format_tick(value);
        let tw = text_size(&text, scale).0;
        let tx = x.saturating_sub(tw / 2).min(img.width.saturating_sub(tw));
        img.draw_text(tx, bottom + 3 + PAD / 2, &text, BLACK, scale);
    }
}

fn vertical(img: &mut Image, range: [f64; 2], colormap: Colormap, label: &str) {
    let scale = if img.width >= 120 { 2 } else { 1 };
    let text_h = text_size("0", scale).1;
    let label_scale = fitting_scale(&[label], scale, img.width.saturating_sub(2 * PAD));
    img.draw_text(
        PAD,
        PAD + (scale - label_scale) * text_h / 4,
        label,
        BLACK,
        label_scale,
    );
    let label_h = if label.is_empty() { 0 } else { PAD + text_h };
    // Room for half a tick label above the top tick and below the bottom one.
    let top = PAD + label_h + text_h / 2;
    let bottom = img.height.saturating_sub(PAD + text_h / 2).max(top + 2);
    let left = PAD;
    let bar_w = (img.width / 4).clamp(6, 30);
    for y in top + 1..bottom - 1 {
        let t = (bottom - 2 - y) as f64 / (bottom - top).saturating_sub(3).max(1) as f64;
        img.fill_rect(left, y, bar_w, 1, colormap.at(t));
    }
    outline(img, left, top, bar_w, bottom - top);
    let room = 2.0 * text_h as f64;
    let span = (bottom - top).max(1) as f64;
    let ticks = ticks(range, room / span, (span / room) as usize);
    let labels: Vec<String> = ticks.iter().map(|&(_, v)| format_tick(v)).collect();
    let text_x = left + bar_w + 3 + PAD / 2;
    let label_refs: Vec<&str> = labels.iter().map(String::as_str).collect();
    let tick_scale = fitting_scale(&label_refs, scale, img.width.saturating_sub(text_x));
    let span = span - 1.0;
    for ((t, _), text) in ticks.iter().zip(&labels) {
        let y = bottom - 1 - (t * span).round() as usize;
        img.fill_rect(left + bar_w, y, 3, 1, BLACK);
        let ty = y.saturating_sub(text_size(text, tick_scale).1 / 2);
        img.draw_text(text_x, ty, text, BLACK, tick_scale);
    }
}

/// `preferred` if every text fits in `available` pixels at that scale, else 1 (then clipped).
fn fitting_scale(texts: &[&str], preferred: usize, available: usize) -> usize {
    let fits = texts.iter().all(|t| text_size(t, preferred).0 <= available);
    if fits {
        preferred
    } else {
        1
    }
}

fn outline(img: &mut Image, x: usize, y: usize, w: usize, h: usize) {
    img.fill_rect(x, y, w, 1, BLACK);
    img.fill_rect(x, (y + h).saturating_sub(1), w, 1, BLACK);
    img.fill_rect(x, y, 1, h, BLACK);
    img.fill_rect((x + w).saturating_sub(1), y, 1, h, BLACK);
}

/// `(position in [0, 1], value)` of each tick: lo, hi, and up to `count` (at most 5) of
/// plotters' round key points between them, at least `min_gap` (a fraction of the bar) from
/// either end. A range that is empty or not finite gets its two ends only.
fn ticks([lo, hi]: [f64; 2], min_gap: f64, count: usize) -> Vec<(f64, f64)> {
    let width = hi - lo;
    if !(width > 0.0 && width.is_finite()) || count == 0 {
        return vec![(0.0, lo), (1.0, hi)];
    }
    let inner = RangedCoordf64::from(lo..hi)
        .key_points(count.min(5))
        .into_iter()
        .map(|v| ((v - lo) / width, v))
        .filter(|&(t, _)| t >= min_gap && t <= 1.0 - min_gap);
    std::iter::once((0.0, lo))
        .chain(inner)
        .chain(std::iter::once((1.0, hi)))
        .collect()
}

/// A short label for a tick value: up to 3 decimals with trailing zeros removed, or
/// scientific notation for very large or very small magnitudes.
pub fn format_tick(value: f64) -> String {
    let magnitude = value.abs();
    if !value.is_finite() {
        return format!("{value}");
    }
    if magnitude != 0.0 && !(1e-2..1e5).contains(&magnitude) {
        return format!("{value:.2e}");
    }
    let fixed = format!("{value:.3}");
    let trimmed = fixed.trim_end_matches('0').trim_end_matches('.');
    if trimmed == "-0" {
        "0".to_string()
    } else {
        trimmed.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::{format_tick, ticks};

    #[test]
    fn ticks_are_the_ends_and_round_values_between() {
        let values = |r, gap| {
            ticks(r, gap, 5)
                .into_iter()
                .map(|(_, v)| v)
                .collect::<Vec<_>>()
        };
        assert_eq!(values([0.0, 0.25], 0.1), [0.0, 0.1, 0.2, 0.25]);
        assert_eq!(values([-3.25, 3.25], 0.1), [-3.25, -2.0, 0.0, 2.0, 3.25]);
        // Positions along the bar.
        assert_eq!(ticks([0.0, 0.25], 0.1, 5)[1].0, 0.4);
        assert_eq!(ticks([0.0, 0.25], 0.1, 0).len(), 2);
        assert_eq!(values([1.0, 1.0], 0.1), [1.0, 1.0]);
    }

    #[test]
    fn tick_labels_are_short() {
        assert_eq!(format_tick(0.0), "0");
        assert_eq!(format_tick(0.5), "0.5");
        assert_eq!(format_tick(-1.25), "-1.25");
        assert_eq!(format_tick(2.0), "2");
        assert_eq!(format_tick(1e-4), "1.00e-4");
        assert_eq!(format_tick(-0.0001), "-1.00e-4");
    }
}
