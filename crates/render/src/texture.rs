//! Procedural textures for [`crate::render_textured_surface`].

use crate::image::{mix, Image, Rgb};

/// Light squares of [`checker_texture`].
pub const TEXTURE_LIGHT: Rgb = [245, 245, 245];
/// Dark squares of [`checker_texture`].
pub const TEXTURE_DARK: Rgb = [40, 80, 150];

/// A checkerboard in texture space: `checks` squares per unit of u and of v, the square at
/// `[0, 1/checks)²` dark ([`TEXTURE_DARK`]), alternating with [`TEXTURE_LIGHT`]. Non-finite
/// coordinates give the light colour.
pub fn checker_texture(checks: f64) -> impl Fn(f64, f64) -> Rgb + Copy + Send + Sync {
    move |u, v| {
        let i = (u * checks).floor();
        let j = (v * checks).floor();
        if !(i.is_finite() && j.is_finite()) {
            return TEXTURE_LIGHT;
        }
        if (i.rem_euclid(2.0) == 0.0) == (j.rem_euclid(2.0) == 0.0) {
            TEXTURE_DARK
        } else {
            TEXTURE_LIGHT
        }
    }
}

/// A raster texture sampled bilinearly with wrap-around (the texture repeats with period 1
/// in u and v). `u` runs left to right and `v` bottom to top, so `(0, 0)` is the raster's
/// bottom-left corner and the raster reads upright on a surface whose uv are its plane
/// coordinates.
#[derive(Clone, Debug)]
pub struct RasterTexture {
    image: Image,
}

impl RasterTexture {
    /// The texture showing `image` (at least 1×1; an empty image is replaced by one white
    /// pixel, so sampling is always defined).
    pub fn from_image(image: Image) -> Self {
        if image.width == 0 || image.height == 0 {
            return RasterTexture {
                image: Image::new(1, 1, [255, 255, 255]),
            };
        }
        RasterTexture { image }
    }

    /// The raster being sampled, row 0 at v = 1.
    pub fn image(&self) -> &Image {
        &self.image
    }

    /// A `size × size` (at least 16) "photograph-like" test texture with detail at several
    /// scales, so that distortion by a coarse texture map is visible: four tinted quadrants,
    /// concentric colour rings, a fine grid, and letters and digits of several sizes.
    ///
    /// ```
    /// use bhf_render::{render_textured_surface, Camera, RasterTexture};
    /// let tex = RasterTexture::demo(256);
    /// let positions = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
    /// let uv = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]];
    /// let plan = Camera { azimuth_deg: -90.0, elevation_deg: 90.0 };
    /// let img = render_textured_surface(64, 64, &positions, &[[0, 1, 2]], &uv, &|u, v| tex.sample(u, v), plan);
    /// assert_eq!(img.width, 64);
    /// ```
    pub fn demo(size: usize) -> Self {
        let size = size.max(16);
        let mut img = Image::new(size, size, [255, 255, 255]);
        paint_rings(&mut img);
        paint_grid(&mut img, (size / 32).max(2));
        paint_lettering(&mut img);
        RasterTexture::from_image(img)
    }

    /// The colour at texture point `(u, v)`, bilinearly interpolated between texel centres,
    /// wrapping around in both directions. Non-finite coordinates sample at 0.
    pub fn sample(&self, u: f64, v: f64) -> Rgb {
        let (w, h) = (self.image.width, self.image.height);
        let wrap01 = |t: f64| if t.is_finite() { t - t.floor() } else { 0.0 };
        let x = wrap01(u) * w as f64 - 0.5;
        let y = (1.0 - wrap01(v)) * h as f64 - 0.5;
        let (x0, fx) = split(x, w);
        let (y0, fy) = split(y, h);
        let texel = |i: usize, j: usize| self.image.pixels[(j % h) * w + (i % w)];
        let top = mix(texel(x0, y0), texel(x0 + 1, y0), fx);
        let bottom = mix(texel(x0, y0 + 1), texel(x0 + 1, y0 + 1), fx);
        mix(top, bottom, fy)
    }
}

/// Integer texel index in `[0, n)` (wrapped) and fractional offset toward the next one.
fn split(t: f64, n: usize) -> (usize, f64) {
    let floor = t.floor();
    ((floor as i64).rem_euclid(n as i64) as usize, t - floor)
}

fn paint_rings(img: &mut Image) {
    const QUADRANT: [Rgb; 4] = [
        [250, 230, 200],
        [210, 235, 250],
        [220, 245, 210],
        [245, 215, 235],
    ];
    const RINGS: [Rgb; 5] = [
        [200, 40, 40],
        [240, 170, 30],
        [40, 150, 70],
        [40, 90, 200],
        [130, 50, 160],
    ];
    let size = img.width as f64;
    for y in 0..img.height {
        for x in 0..img.width {
            let (dx, dy) = ((x as f64 + 0.5) / size - 0.5, (y as f64 + 0.5) / size - 0.5);
            let quadrant = usize::from(dx > 0.0) + 2 * usize::from(dy > 0.0);
            let r = (dx * dx + dy * dy).sqrt();
            // Rings of width 1/40 alternating with quadrant-coloured gaps, out to r = 0.45.
            let ring = (r * 40.0).floor() as usize;
            let color = if ring % 2 == 1 && r < 0.45 {
                RINGS[(ring / 2) % RINGS.len()]
            } else {
                QUADRANT[quadrant]
            };
            img.set(x, y, color);
        }
    }
}

fn paint_grid(img: &mut Image, spacing: usize) {
    for y in 0..img.height {
        for x in 0..img.width {
            if x % spacing == 0 || y % spacing == 0 {
                img.blend(x, y, [40, 40, 40], 0.45);
            }
        }
    }
}

fn paint_lettering(img: &mut Image) {
    let size = img.width;
    let big = (size / 60).max(1);
    let (tw, th) = crate::text_size("BHF", big);
    let x = size.saturating_sub(tw) / 2;
    let y = size.saturating_sub(th) / 2;
    img.fill_rect(
        x.saturating_sub(big * 2),
        y.saturating_sub(big * 2),
        tw + 4 * big,
        th + 4 * big,
        [255, 255, 255],
    );
    img.draw_text(x, y, "BHF", [20, 20, 20], big);
    let small = (size / 256).max(1);
    let lines = [
        "Beltrami flow 0123456789",
        "abcdefghijklm nopqrstuvwxyz",
        "ABCDEFGHIJKLM NOPQRSTUVWXYZ",
    ];
    for (k, line) in lines.iter().enumerate() {
        img.draw_text(small * 4, small * (4 + 11 * k), line, [0, 0, 0], small);
    }
    let corner = "(u,v) = (1,0)";
    let (cw, ch) = crate::text_size(corner, small);
    img.draw_text(
        size.saturating_sub(cw + 4 * small),
        size.saturating_sub(ch + 4 * small),
        corner,
        [0, 0, 0],
        small,
    );
    let mid = (size / 128).max(1);
    let (_, mh) = crate::text_size("v", mid);
    img.draw_text(
        4 * small,
        size.saturating_sub(mh + 4 * small),
        "(0,0)",
        [120, 0, 0],
        mid,
    );
}
