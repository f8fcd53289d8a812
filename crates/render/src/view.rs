//! The map from plane coordinates to pixel coordinates shared by all 2D drawing functions.

/// Maps plane coordinates to continuous pixel coordinates.
///
/// `bounds = [xmin, xmax, ymin, ymax]` is the plane region to show in a `width × height`
/// image, y up (ymax toward row 0). Both axes use the same scale, the largest at which the
/// whole region fits; the region is centred and the leftover band (letterbox) stays empty.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct View2 {
    /// `[xmin, xmax, ymin, ymax]` of the plane region shown.
    pub bounds: [f64; 4],
    /// Image width in pixels.
    pub width: usize,
    /// Image height in pixels.
    pub height: usize,
}

impl View2 {
    /// The view of the finite `points` (N×2) in a `width × height` image, their bounding box
    /// grown by `margin_fraction` of its larger side on every side.
    ///
    /// Non-finite points are ignored. A box with no extent along an axis is given the other
    /// axis' extent (or 1 if both are zero), and with no finite point the region is
    /// `[-1, 1] × [-1, 1]`, so the view is always usable.
    pub fn fit(points: &[[f64; 2]], width: usize, height: usize, margin_fraction: f64) -> Self {
        let finite = points
            .iter()
            .filter(|p| p[0].is_finite() && p[1].is_finite());
        let mut b = [
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ];
        for p in finite {
            b = [
                b[0].min(p[0]),
                b[1].max(p[0]),
                b[2].min(p[1]),
                b[3].max(p[1]),
            ];
        }
        if !(b[0] <= b[1]) {
            b = [-1.0, 1.0, -1.0, 1.0];
        }
        let (cx, cy) = (0.5 * (b[0] + b[1]), 0.5 * (b[2] + b[3]));
        let (w, h) = (b[1] - b[0], b[3] - b[2]);
        let side = w.max(h);
        let side = if side > 0.0 && side.is_finite() {
            side
        } else {
            1.0
        };
        // Collinear points would otherwise give an infinitely thin region and infinite scale.
        let (w, h) = (
            if w > 0.0 { w } else { side },
            if h > 0.0 { h } else { side },
        );
        let margin = if margin_fraction > 0.0 {
            margin_fraction * side
        } else {
            0.0
        };
        let (half_x, half_y) = (0.5 * w + margin, 0.5 * h + margin);
        View2 {
            bounds: [cx - half_x, cx + half_x, cy - half_y, cy + half_y],
            width,
            height,
        }
    }

    /// Pixels per plane unit, the same on both axes.
    pub fn scale(&self) -> f64 {
        let [x0, x1, y0, y1] = self.bounds;
        (self.width as f64 / (x1 - x0)).min(self.height as f64 / (y1 - y0))
    }

    /// Continuous pixel coordinates `[column, row]` of plane point `p`: pixel `(i, j)` covers
    /// `[i, i+1) × [j, j+1)`, so a point at a pixel's centre maps to `[i + 0.5, j + 0.5]`.
    /// Non-finite input gives non-finite output, which the drawing functions skip.
    pub fn to_pixel(&self, p: [f64; 2]) -> [f64; 2] {
        let [x0, x1, y0, y1] = self.bounds;
        let s = self.scale();
        let cx = 0.5 * (x0 + x1);
        let cy = 0.5 * (y0 + y1);
        [
            0.5 * self.width as f64 + (p[0] - cx) * s,
            0.5 * self.height as f64 - (p[1] - cy) * s,
        ]
    }

    /// The plane point at continuous pixel coordinates `q`; the inverse of [`View2::to_pixel`].
    pub fn to_plane(&self, q: [f64; 2]) -> [f64; 2] {
        let [x0, x1, y0, y1] = self.bounds;
        let s = self.scale();
        [
            0.5 * (x0 + x1) + (q[0] - 0.5 * self.width as f64) / s,
            0.5 * (y0 + y1) - (q[1] - 0.5 * self.height as f64) / s,
        ]
    }
}
