//! The worked example, made by code: a gingerbread man (head, arms, legs, buttons, icing),
//! frame 2 twisted by a known smooth diffeomorphism and crossed by a black bar over the middle
//! third of its height, with correspondences taken from the known map at feature points that
//! stay visible.

use crate::inputs::{Source, Sources};
use bhf_render::Image;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::Path;

/// The config's `[example]` table.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ExampleOptions {
    /// Side of the square frames, in pixels.
    pub size: usize,
    /// The twist's angle at the centre, in degrees; it falls smoothly to 0 at the inscribed
    /// circle, so the border is not moved.
    pub twist_degrees: f64,
}

impl Default for ExampleOptions {
    fn default() -> Self {
        Self {
            size: 192,
            twist_degrees: 30.0,
        }
    }
}

/// Files the example writes, in the order of [`Sources`].
pub const EXAMPLE_FILES: [&str; 5] = [
    "frame1.png",
    "frame2.png",
    "mask.png",
    "correspondences.csv",
    "frame2_true.png",
];

/// The known diffeomorphism: a rotation about the image centre by an angle that falls from
/// `angle` at the centre to 0 at `radius` as `(1 − r²/R²)²`. It preserves every circle about
/// the centre, so it is a bijection, and it is smooth because the angle is smooth in `r²`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Twist {
    pub centre: [f64; 2],
    pub radius: f64,
    /// Radians.
    pub angle: f64,
}

impl Twist {
    pub fn of(options: &ExampleOptions) -> Self {
        let s = options.size as f64;
        Self {
            centre: [0.5 * s - 0.5, 0.5 * s - 0.5],
            radius: 0.5 * s,
            angle: options.twist_degrees.to_radians(),
        }
    }

    fn rotated(&self, [x, y]: [f64; 2], sign: f64) -> [f64; 2] {
        let (dx, dy) = (x - self.centre[0], y - self.centre[1]);
        let r2 = (dx * dx + dy * dy) / (self.radius * self.radius);
        let theta = sign * self.angle * (1.0 - r2).max(0.0).powi(2);
        let (s, c) = theta.sin_cos();
        [
            self.centre[0] + c * dx - s * dy,
            self.centre[1] + s * dx + c * dy,
        ]
    }

    /// Where a pixel point of frame 2 comes from in frame 1: the map the job recovers.
    pub fn frame2_to_frame1(&self, p: [f64; 2]) -> [f64; 2] {
        self.rotated(p, 1.0)
    }

    /// Where a point of frame 1 goes in frame 2.
    pub fn frame1_to_frame2(&self, p: [f64; 2]) -> [f64; 2] {
        self.rotated(p, -1.0)
    }
}

/// The rows the bar hides: the middle third.
pub fn bar_rows(size: usize) -> std::ops::Range<usize> {
    size / 3..(2 * size).div_ceil(3)
}

/// The example's inputs, named as files in `dir`, encoded as they would be written there.
pub fn gingerbread(options: &ExampleOptions, dir: &Path) -> Sources {
    let s = options.size;
    let twist = Twist::of(options);
    let frame1 = render(s, |p| p);
    let truth = render(s, |p| twist.frame2_to_frame1(p));
    let bar = bar_rows(s);
    let mut occluded = truth.clone();
    occluded.fill_rect(0, bar.start, s, bar.len(), [0, 0, 0]);
    let mut mask = Image::new(s, s, [0, 0, 0]);
    mask.fill_rect(0, bar.start, s, bar.len(), [255, 255, 255]);
    let named = |k: usize, bytes: Vec<u8>| Source {
        name: dir.join(EXAMPLE_FILES[k]).display().to_string(),
        bytes,
    };
    Sources {
        frame1: named(0, frame1.to_png()),
        frame2: named(1, occluded.to_png()),
        mask: named(2, mask.to_png()),
        correspondences: named(3, correspondences_csv(s, &twist).into_bytes()),
        truth: Some(named(4, truth.to_png())),
    }
}

/// `x1,y1,x2,y2` at the feature points whose frame-2 position is visible, with a margin of
/// 4% of the side from the bar and from the border.
fn correspondences_csv(size: usize, twist: &Twist) -> String {
    let s = size as f64;
    let bar = bar_rows(size);
    let margin = 0.04 * s;
    let mut csv = String::from("x1,y1,x2,y2\n");
    for [u, v] in FEATURES {
        let p1 = [u * s - 0.5, v * s - 0.5];
        let p2 = twist.frame1_to_frame2(p1);
        let near_bar = p2[1] > bar.start as f64 - margin && p2[1] < bar.end as f64 + margin;
        let near_border = p2.iter().any(|&c| c < margin || c > s - margin);
        if !near_bar && !near_border {
            let _ = writeln!(csv, "{:.3},{:.3},{:.3},{:.3}", p1[0], p1[1], p2[0], p2[1]);
        }
    }
    csv
}

/// Feature points of frame 1 as fractions of the side: the head's outline, eyes and mouth,
/// hands, icing cuffs and feet, and marks in the background corners.
const FEATURES: [[f64; 2]; 34] = [
    [0.5, 0.075],
    [0.385, 0.2],
    [0.615, 0.2],
    [0.455, 0.175],
    [0.545, 0.175],
    [0.5, 0.255],
    [0.452, 0.232],
    [0.548, 0.232],
    [0.85, 0.27],
    [0.15, 0.27],
    [0.903, 0.242],
    [0.097, 0.242],
    [0.805, 0.293],
    [0.195, 0.293],
    [0.722, 0.269],
    [0.278, 0.269],
    [0.575, 0.87],
    [0.425, 0.87],
    [0.7, 0.87],
    [0.3, 0.87],
    [0.735, 0.93],
    [0.265, 0.93],
    [0.675, 0.82],
    [0.325, 0.82],
    [0.71, 0.76],
    [0.29, 0.76],
    [0.1, 0.1],
    [0.9, 0.1],
    [0.1, 0.9],
    [0.9, 0.9],
    [0.28, 0.07],
    [0.72, 0.07],
    [0.5, 0.94],
    [0.5, 0.8],
];

/// An `s × s` frame: each pixel the mean of 4×4 samples of the figure, each sample taken at
/// `source(sample)` (pixel coordinates) so that a warped frame is drawn exactly, not resampled.
fn render(s: usize, source: impl Fn([f64; 2]) -> [f64; 2]) -> Image {
    const SUB: usize = 4;
    let mut img = Image::new(s, s, [0, 0, 0]);
    for y in 0..s {
        for x in 0..s {
            let mut sum = [0.0; 3];
            for k in 0..SUB * SUB {
                let p = [
                    x as f64 - 0.5 + (k % SUB) as f64 / SUB as f64 + 0.5 / SUB as f64,
                    y as f64 - 0.5 + (k / SUB) as f64 / SUB as f64 + 0.5 / SUB as f64,
                ];
                let [qx, qy] = source(p);
                let c = figure_colour([(qx + 0.5) / s as f64, (qy + 0.5) / s as f64]);
                for (a, b) in sum.iter_mut().zip(c) {
                    *a += f64::from(b);
                }
            }
            img.set(x, y, sum.map(|c| (c / (SUB * SUB) as f64).round() as u8));
        }
    }
    img
}

const BACKGROUND: [u8; 3] = [205, 228, 246];
const DOUGH: [u8; 3] = [181, 116, 58];
const CRUST: [u8; 3] = [112, 62, 24];
const ICING: [u8; 3] = [250, 250, 250];
const PUPIL: [u8; 3] = [20, 20, 20];
const MOUTH: [u8; 3] = [200, 30, 40];
const BUTTONS: [[u8; 3]; 3] = [[220, 40, 50], [40, 160, 70], [250, 250, 250]];

/// A limb: a capsule from `a` to `b` of radius `r`.
struct Limb {
    a: [f64; 2],
    b: [f64; 2],
    r: f64,
}

impl Limb {
    /// Signed distance to the capsule and the position along its axis in `[0, 1]`.
    fn distance(&self, p: [f64; 2]) -> (f64, f64) {
        let (ab, ap) = (sub(self.b, self.a), sub(p, self.a));
        let t = ((ap[0] * ab[0] + ap[1] * ab[1]) / (ab[0] * ab[0] + ab[1] * ab[1])).clamp(0.0, 1.0);
        let q = [self.a[0] + t * ab[0], self.a[1] + t * ab[1]];
        (norm(sub(p, q)) - self.r, t)
    }
}

fn sub(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] - b[0], a[1] - b[1]]
}

fn norm(a: [f64; 2]) -> f64 {
    a[0].hypot(a[1])
}

fn limbs() -> [Limb; 4] {
    let arm = |side: f64| Limb {
        a: [0.5 + side * 0.1, 0.40],
        b: [0.5 + side * 0.35, 0.27],
        r: 0.06,
    };
    let leg = |side: f64| Limb {
        a: [0.5 + side * 0.075, 0.64],
        b: [0.5 + side * 0.2, 0.87],
        r: 0.07,
    };
    [arm(-1.0), arm(1.0), leg(-1.0), leg(1.0)]
}

/// The colour of frame 1 at `p` (fractions of the side, y down).
fn figure_colour(p: [f64; 2]) -> [u8; 3] {
    let head = norm(sub(p, [0.5, 0.2])) - 0.115;
    let torso = {
        let d = [(p[0] - 0.5) / 0.14, (p[1] - 0.5) / 0.2];
        (norm(d) - 1.0) * 0.14
    };
    let limb_hits = limbs().map(|l| l.distance(p));
    let body = limb_hits
        .iter()
        .map(|h| h.0)
        .fold(head.min(torso), f64::min);
    if body > 0.0 {
        return BACKGROUND;
    }
    if body > -0.012 {
        return CRUST;
    }
    // Icing cuffs near the hands and feet.
    if limb_hits
        .iter()
        .any(|&(d, t)| d < 0.0 && (0.76..0.84).contains(&t) && torso > 0.0)
    {
        return ICING;
    }
    for (k, colour) in BUTTONS.iter().enumerate() {
        let d = norm(sub(p, [0.5, 0.42 + 0.08 * k as f64]));
        if d < 0.03 {
            return if d > 0.022 { CRUST } else { *colour };
        }
    }
    for side in [-1.0, 1.0] {
        let d = norm(sub(p, [0.5 + side * 0.045, 0.175]));
        if d < 0.011 {
            return PUPIL;
        }
        if d < 0.022 {
            return ICING;
        }
    }
    let smile = norm(sub(p, [0.5, 0.2])) - 0.055;
    if smile.abs() < 0.008 && p[1] > 0.225 {
        return MOUTH;
    }
    DOUGH
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_twist_is_inverted_exactly_and_fixes_the_border() {
        let t = Twist::of(&ExampleOptions::default());
        for p in [[10.0, 50.0], [95.5, 95.5], [120.0, 30.0], [0.0, 95.5]] {
            let back = t.frame2_to_frame1(t.frame1_to_frame2(p));
            assert!((back[0] - p[0]).abs() < 1e-12 && (back[1] - p[1]).abs() < 1e-12);
        }
        assert_eq!(t.frame2_to_frame1([-0.5, 95.5]), [-0.5, 95.5]);
        let moved = t.frame2_to_frame1([80.0, 95.5]);
        assert!((moved[1] - 95.5).abs() > 3.0, "{moved:?}");
    }

    #[test]
    fn the_example_has_about_thirty_visible_correspondences_on_the_known_map() {
        let options = ExampleOptions::default();
        let sources = gingerbread(&options, Path::new("out"));
        let text = String::from_utf8(sources.correspondences.bytes).unwrap();
        let rows = crate::inputs::parse_correspondences(&text).unwrap();
        assert!((26..=34).contains(&rows.len()), "{}", rows.len());
        let twist = Twist::of(&options);
        let bar = bar_rows(options.size);
        for c in rows {
            let p2 = twist.frame1_to_frame2(c.frame1);
            assert!((p2[0] - c.frame2[0]).abs() < 1e-3 && (p2[1] - c.frame2[1]).abs() < 1e-3);
            assert!(!bar.contains(&(c.frame2[1].round() as usize)));
        }
        assert_eq!(sources.mask.name, "out/mask.png");
    }
}
