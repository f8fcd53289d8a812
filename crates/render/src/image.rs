//! The RGB raster every drawing function paints into, its PNG encoding, and layout helpers.

/// An 8-bit sRGB colour `[r, g, b]`.
pub type Rgb = [u8; 3];

/// White, the default background of figures.
pub const WHITE: Rgb = [255, 255, 255];
/// Black, the default ink of text and outlines.
pub const BLACK: Rgb = [0, 0, 0];

/// An RGB image: `width × height` pixels, row-major, row 0 at the top.
///
/// Pixel `(x, y)` is `pixels[y * width + x]` and covers the square `[x, x+1) × [y, y+1)` of
/// continuous pixel coordinates, so its centre is `(x + 0.5, y + 0.5)`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Image {
    /// Number of columns.
    pub width: usize,
    /// Number of rows.
    pub height: usize,
    /// `width * height` colours, row-major from the top-left corner.
    pub pixels: Vec<Rgb>,
}

impl Image {
    /// A `width × height` image filled with `background`. Zero sizes are allowed (an empty image).
    pub fn new(width: usize, height: usize, background: Rgb) -> Self {
        Image {
            width,
            height,
            pixels: vec![background; width * height],
        }
    }

    /// The colour at column `x`, row `y`, or `None` outside the image.
    pub fn get(&self, x: usize, y: usize) -> Option<Rgb> {
        (x < self.width && y < self.height).then(|| self.pixels[y * self.width + x])
    }

    /// Sets the colour at column `x`, row `y`; coordinates outside the image are ignored.
    pub fn set(&mut self, x: usize, y: usize, color: Rgb) {
        if x < self.width && y < self.height {
            self.pixels[y * self.width + x] = color;
        }
    }

    /// Moves pixel `(x, y)` the fraction `alpha` (clamped to `[0, 1]`) of the way toward `color`.
    pub fn blend(&mut self, x: usize, y: usize, color: Rgb, alpha: f64) {
        if x < self.width && y < self.height {
            let p = &mut self.pixels[y * self.width + x];
            *p = mix(*p, color, alpha);
        }
    }

    /// Fills the rectangle of columns `x..x+w` and rows `y..y+h`, clipped to the image.
    pub fn fill_rect(&mut self, x: usize, y: usize, w: usize, h: usize, color: Rgb) {
        let x1 = x.saturating_add(w).min(self.width);
        let y1 = y.saturating_add(h).min(self.height);
        for row in y.min(y1)..y1 {
            self.pixels[row * self.width + x.min(x1)..row * self.width + x1].fill(color);
        }
    }

    /// Copies `src` so that its top-left pixel lands at `(x, y)`, clipped to this image.
    pub fn blit(&mut self, src: &Image, x: usize, y: usize) {
        let w = src.width.min(self.width.saturating_sub(x));
        for row in 0..src.height.min(self.height.saturating_sub(y)) {
            let dst = (y + row) * self.width + x;
            self.pixels[dst..dst + w].copy_from_slice(&src.pixels[row * src.width..][..w]);
        }
    }

    /// Encodes the image as an 8-bit RGB PNG and returns the file's bytes.
    ///
    /// PNG forbids zero dimensions, so an empty image is encoded as a single white pixel.
    pub fn to_png(&self) -> Vec<u8> {
        if self.width == 0 || self.height == 0 {
            return Image::new(1, 1, WHITE).to_png();
        }
        let mut out = Vec::new();
        let raw: Vec<u8> = self.pixels.iter().flatten().copied().collect();
        // Writing into a Vec cannot fail, and the header matches `raw` by construction, so an
        // error here would be a bug in this function rather than a condition to report.
        encode_png(&mut out, self.width as u32, self.height as u32, &raw)
            .expect("PNG encoding into memory failed");
        out
    }
}

fn encode_png(
    out: &mut Vec<u8>,
    width: u32,
    height: u32,
    raw: &[u8],
) -> Result<(), png::EncodingError> {
    let mut encoder = png::Encoder::new(out, width, height);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    // Figures are mostly flat colour: the fast DEFLATE already compresses them well.
    encoder.set_compression(png::Compression::Fast);
    let mut writer = encoder.write_header()?;
    writer.write_image_data(raw)?;
    writer.finish()
}

/// `a` moved the fraction `t` (clamped to `[0, 1]`; NaN counts as 0) of the way toward `b`.
pub fn mix(a: Rgb, b: Rgb, t: f64) -> Rgb {
    let t = if t > 0.0 { t.min(1.0) } else { 0.0 };
    let channel = |i: usize| (a[i] as f64 + (b[i] as f64 - a[i] as f64) * t).round() as u8;
    [channel(0), channel(1), channel(2)]
}

/// Places `images` side by side, left to right, `gap` pixels apart, top-aligned; the space
/// around shorter images is `background`. An empty slice gives an empty (0×0) image.
pub fn hstack(images: &[Image], gap: usize, background: Rgb) -> Image {
    let width =
        images.iter().map(|i| i.width).sum::<usize>() + gap * images.len().saturating_sub(1);
    let height = images.iter().map(|i| i.height).max().unwrap_or(0);
    let mut out = Image::new(width, height, background);
    let mut x = 0;
    for image in images {
        out.blit(image, x, 0);
        x += image.width + gap;
    }
    out
}

/// Places `images` one below the other, top to bottom, `gap` pixels apart, left-aligned; the
/// space beside narrower images is `background`. An empty slice gives an empty (0×0) image.
pub fn vstack(images: &[Image], gap: usize, background: Rgb) -> Image {
    let width = images.iter().map(|i| i.width).max().unwrap_or(0);
    let height =
        images.iter().map(|i| i.height).sum::<usize>() + gap * images.len().saturating_sub(1);
    let mut out = Image::new(width, height, background);
    let mut y = 0;
    for image in images {
        out.blit(image, 0, y);
        y += image.height + gap;
    }
    out
}

/// `image` with a line of `title` text (font `scale`, see [`Image::draw_text`]) above it, on
/// `background`; both are centred horizontally and the result is at least as wide as the title.
pub fn titled(image: &Image, title: &str, color: Rgb, background: Rgb, scale: usize) -> Image {
    let (tw, th) = crate::text_size(title, scale);
    let pad = 2 * scale.max(1);
    let width = image.width.max(tw + 2 * pad);
    let mut out = Image::new(width, th + 2 * pad + image.height, background);
    out.draw_text((width - tw) / 2, pad, title, color, scale);
    out.blit(image, (width - image.width) / 2, th + 2 * pad);
    out
}
