//! Text in figures: DejaVu Sans (embedded, `fonts/DejaVuSans.ttf`, Bitstream Vera licence in
//! `fonts/LICENSE-DejaVu.txt`), laid out and rasterized with antialiasing by `ab_glyph`.
//!
//! A `scale` picks the size: at scale `s` a line of text is `12 s` pixels high (ascender to
//! descender), so scale 1 suits tick labels and scale 2 titles. Lines are left-aligned, `\n` starts a new one, and pairs are kerned.

use crate::image::{Image, Rgb};
use ab_glyph::{point, Font, FontRef, GlyphId, PxScale, ScaleFont};
use std::sync::OnceLock;

const FONT_BYTES: &[u8] = include_bytes!("../fonts/DejaVuSans.ttf");
/// Line height in pixels at scale 1 (ab_glyph's `PxScale` is the ascender-to-descender height).
const LINE_PX: f32 = 12.0;

/// Width of the box of one digit at scale 1, in pixels (all digits have the same advance).
pub const GLYPH_WIDTH: usize = 7;
/// Height of one line of text at scale 1, in pixels: ascender to descender.
pub const GLYPH_HEIGHT: usize = 12;

fn font() -> &'static FontRef<'static> {
    static FONT: OnceLock<FontRef<'static>> = OnceLock::new();
    // The bytes are compiled in and checked by the tests: failing here is a build defect.
    FONT.get_or_init(|| FontRef::try_from_slice(FONT_BYTES).expect("the embedded font parses"))
}

/// Makes the embedded font plotters' "sans-serif", once.
pub(crate) fn register_with_plotters() {
    static DONE: OnceLock<()> = OnceLock::new();
    DONE.get_or_init(|| {
        // The same bytes parsed above; a failure would be a build defect.
        plotters::style::register_font(
            "sans-serif",
            plotters::style::FontStyle::Normal,
            FONT_BYTES,
        )
        .map_err(|_| "plotters refused the embedded font")
        .expect("the embedded font registers");
    });
}

/// Scale 0 would draw nothing and enormous scales would overflow the layout arithmetic.
fn px_scale(scale: usize) -> PxScale {
    PxScale::from(LINE_PX * scale.clamp(1, 1 << 10) as f32)
}

/// The glyphs of one line with their pen positions (pixels from the line's left end), and
/// the line's advance width.
fn layout_line(line: &str, scale: PxScale) -> (Vec<(GlyphId, f32)>, f32) {
    let f = font().as_scaled(scale);
    let mut caret = 0.0;
    let mut previous: Option<GlyphId> = None;
    let mut glyphs = Vec::with_capacity(line.len());
    for c in line.chars() {
        let id = f.glyph_id(c);
        if let Some(p) = previous {
            caret += f.kern(p, id);
        }
        glyphs.push((id, caret));
        caret += f.h_advance(id);
        previous = Some(id);
    }
    (glyphs, caret)
}

fn line_height(scale: PxScale) -> usize {
    font().as_scaled(scale).height().ceil() as usize
}

/// Size `(width, height)` in image pixels of the box that [`Image::draw_text`] paints `text`
/// into at `scale` (0 counts as 1): the widest line's advance by the lines' heights.
/// Empty text has size `(0, 0)`.
pub fn text_size(text: &str, scale: usize) -> (usize, usize) {
    if text.is_empty() {
        return (0, 0);
    }
    let px = px_scale(scale);
    let width = text
        .split('\n')
        .map(|l| layout_line(l, px).1.ceil() as usize)
        .max()
        .unwrap_or(0);
    (width, text.split('\n').count() * line_height(px))
}

impl Image {
    /// Draws `text` with the top-left corner of its box (see [`text_size`]) at pixel
    /// `(x, y)`, antialiased, clipped to that box and to the image.
    ///
    /// Any character the font has draws (Latin, Greek, `² ³ μ ° × ± · → ≤`, ...); one it
    /// lacks draws as the font's hollow box.
    pub fn draw_text(&mut self, x: usize, y: usize, text: &str, color: Rgb, scale: usize) {
        let (w, h) = text_size(text, scale);
        let (x1, y1) = (x.saturating_add(w), y.saturating_add(h));
        let px = px_scale(scale);
        let f = font().as_scaled(px);
        let line_h = line_height(px);
        for (k, line) in text.split('\n').enumerate() {
            let baseline = y as f32 + (k * line_h) as f32 + f.ascent();
            for (id, caret) in layout_line(line, px).0 {
                let glyph = id.with_scale_and_position(px, point(x as f32 + caret, baseline));
                let Some(outline) = font().outline_glyph(glyph) else {
                    continue; // a space
                };
                let min = outline.px_bounds().min;
                outline.draw(|gx, gy, coverage| {
                    let (px, py) = (min.x as i64 + gx as i64, min.y as i64 + gy as i64);
                    let inside =
                        (x as i64..x1 as i64).contains(&px) && (y as i64..y1 as i64).contains(&py);
                    if inside {
                        self.blend(px as usize, py as usize, color, coverage as f64);
                    }
                });
            }
        }
    }
}

impl Image {
    /// [`Image::draw_text`] on a box of `background` blended in at 80 %, one pixel wider all
    /// round: a label that stays legible over a coloured map.
    pub fn draw_label(
        &mut self,
        x: usize,
        y: usize,
        text: &str,
        color: Rgb,
        background: Rgb,
        scale: usize,
    ) {
        let (w, h) = text_size(text, scale);
        let (x0, y0) = (x.saturating_sub(2), y.saturating_sub(1));
        for row in y0..(y + h + 1).min(self.height) {
            for col in x0..(x + w + 2).min(self.width) {
                self.blend(col, row, background, 0.8);
            }
        }
        self.draw_text(x, y, text, color, scale);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_constants_are_the_fonts_metrics() {
        assert_eq!(text_size("0", 1), (GLYPH_WIDTH, GLYPH_HEIGHT));
        assert_eq!(text_size("0123456789", 1).0, 66);
        assert_eq!(text_size("", 1), (0, 0));
        // Two lines are twice as high; a larger scale is proportionally larger.
        assert_eq!(text_size("ab\nc", 1).1, 2 * GLYPH_HEIGHT);
        let (w1, _) = text_size("sulcus", 1);
        let (w3, _) = text_size("sulcus", 3);
        assert!((3 * w1).abs_diff(w3) <= 3, "{w1} {w3}");
    }

    #[test]
    fn text_inks_inside_its_box_and_only_there() {
        let mut img = Image::new(80, 40, [255, 255, 255]);
        let (w, h) = text_size("jQ|μ²", 2);
        img.draw_text(5, 3, "jQ|μ²", [0, 0, 0], 2);
        let mut inked = 0;
        for y in 0..img.height {
            for x in 0..img.width {
                if img.get(x, y) != Some([255, 255, 255]) {
                    inked += 1;
                    assert!(
                        (5..5 + w).contains(&x) && (3..3 + h).contains(&y),
                        "{x} {y}"
                    );
                }
            }
        }
        assert!(inked > 50, "{inked}");
        // Antialiased: some pixels are neither ink nor paper.
        assert!(img.pixels.iter().any(|p| p[0] > 30 && p[0] < 220));
    }

    #[test]
    fn the_font_has_the_symbols_figures_use() {
        for c in "μ²³°×±·→≤≥Δθλ|".chars() {
            assert_ne!(font().glyph_id(c), GlyphId(0), "{c:?}");
        }
    }
}
