//! Colormaps for scalar fields.

use crate::image::{mix, Rgb};

/// A map from `[0, 1]` to colours.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Colormap {
    /// Matplotlib's perceptually uniform dark-blue → green → yellow.
    Viridis,
    /// Black → white.
    Gray,
    /// Moreland's diverging blue → light gray → red, for signed quantities centred on 0.
    CoolWarm,
    /// White → black (matplotlib's Greys): larger is darker, as sulcal depth is drawn.
    Greys,
}

/// Matplotlib's tab10: ten colours told apart at a glance, for categories (curves, regions).
const TAB10: [Rgb; 10] = [
    [31, 119, 180],
    [255, 127, 14],
    [44, 160, 44],
    [214, 39, 40],
    [148, 103, 189],
    [140, 86, 75],
    [227, 119, 194],
    [127, 127, 127],
    [188, 189, 34],
    [23, 190, 207],
];

/// The colour of category `i` (tab10, repeating after ten).
pub fn category_color(i: usize) -> Rgb {
    TAB10[i % TAB10.len()]
}

/// Samples of matplotlib's viridis at t = 0, 0.1, …, 1.
const VIRIDIS: [Rgb; 11] = [
    [68, 1, 84],
    [72, 36, 117],
    [65, 68, 135],
    [53, 95, 141],
    [42, 120, 142],
    [33, 145, 140],
    [34, 168, 132],
    [68, 191, 112],
    [122, 209, 81],
    [189, 223, 38],
    [253, 231, 37],
];

/// Samples of Moreland's cool-warm at t = 0, 0.25, 0.5, 0.75, 1.
const COOL_WARM: [Rgb; 5] = [
    [59, 76, 192],
    [124, 159, 249],
    [221, 221, 221],
    [244, 154, 123],
    [180, 4, 38],
];

impl Colormap {
    /// The colour at `t`, clamped to `[0, 1]`; NaN gives the colour at 0.
    pub fn at(self, t: f64) -> Rgb {
        let t = if t > 0.0 { t.min(1.0) } else { 0.0 };
        match self {
            Colormap::Viridis => piecewise(&VIRIDIS, t),
            Colormap::Gray => {
                let g = (t * 255.0).round() as u8;
                [g, g, g]
            }
            Colormap::CoolWarm => piecewise(&COOL_WARM, t),
            Colormap::Greys => {
                let g = ((1.0 - t) * 255.0).round() as u8;
                [g, g, g]
            }
        }
    }

    /// The colour of `value` on the range `[lo, hi]` (clamped). A range of zero or
    /// non-finite width maps everything to the middle colour.
    pub fn map(self, value: f64, range: [f64; 2]) -> Rgb {
        let [lo, hi] = range;
        let width = hi - lo;
        if width > 0.0 && width.is_finite() {
            self.at((value - lo) / width)
        } else {
            self.at(0.5)
        }
    }
}

/// Linear interpolation between equally spaced samples, `t` in `[0, 1]`.
fn piecewise(samples: &[Rgb], t: f64) -> Rgb {
    let x = t * (samples.len() - 1) as f64;
    let i = (x.floor() as usize).min(samples.len() - 2);
    mix(samples[i], samples[i + 1], x - i as f64)
}
