//! Drawing planar meshes, maps between them, fields on them and curves into an [`Image`].
//!
//! Every function takes a [`View2`] from plane to pixels. Faces with an out-of-range vertex
//! index, or with non-finite coordinates or values, are skipped, so a partly broken mesh
//! still draws what it can.

use crate::colormap::Colormap;
use crate::image::{mix, Image, Rgb};
use crate::raster::rasterize_triangle;
use crate::stroke::stroke_polylines;
use crate::view::View2;

/// Light squares of [`draw_checker_map`].
pub const CHECKER_LIGHT: Rgb = [238, 238, 238];
/// Dark squares of [`draw_checker_map`].
pub const CHECKER_DARK: Rgb = [64, 96, 160];
/// Fill of flipped (orientation-reversed) faces in [`draw_checker_map`].
pub const FLIP_RED: Rgb = [230, 20, 20];
/// How far [`draw_checker_map`] moves a tinted face toward its tint.
pub const TINT_STRENGTH: f64 = 0.35;

/// Draws the image of a triangle mesh under a map, textured by a checkerboard of the source
/// domain, so the picture shows how the map distorts a regular grid.
///
/// Inputs: `triangles` F×3 vertex indices; `source` V×2 source positions; `image` V×2 image
/// positions under the map; `checks_per_unit` squares per unit length of the source;
/// `face_tint` F entries (shorter slices leave the remaining faces untinted, so `&[]`
/// means no tint).
///
/// Each face is rasterized at its image position; a pixel takes the checker colour
/// ([`CHECKER_LIGHT`] / [`CHECKER_DARK`], the square at the source origin's upper right
/// being dark) of the source point obtained by barycentric interpolation of `source`.
/// `face_tint[f] = Some(rgb)` moves face `f`'s colours [`TINT_STRENGTH`] toward `rgb`.
/// Faces with negative signed image area are flipped: they are filled with solid
/// [`FLIP_RED`] after all the others, so folds show on top.
///
/// ```
/// use bhf_render::{draw_checker_map, Image, View2, WHITE};
/// let source = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
/// let image = source.map(|[x, y]| [x + 0.3 * y * y, y]); // a shear
/// let triangles = [[0, 1, 2], [0, 2, 3]];
/// let view = View2::fit(&image, 200, 200, 0.05);
/// let mut img = Image::new(200, 200, WHITE);
/// draw_checker_map(&mut img, &view, &triangles, &source, &image, 8.0, &[]);
/// assert!(img.pixels.iter().any(|&p| p != WHITE));
/// let png = img.to_png();
/// assert_eq!(&png[1..4], b"PNG");
/// ```
pub fn draw_checker_map(
    img: &mut Image,
    view: &View2,
    triangles: &[[usize; 3]],
    source: &[[f64; 2]],
    image: &[[f64; 2]],
    checks_per_unit: f64,
    face_tint: &[Option<Rgb>],
) {
    let mut flipped = Vec::new();
    for (f, tri) in triangles.iter().enumerate() {
        let (Some(src), Some(dst)) = (corners(source, tri), corners(image, tri)) else {
            continue;
        };
        if signed_area(dst) < 0.0 {
            flipped.push(dst);
            continue;
        }
        let tint = face_tint.get(f).copied().flatten();
        fill(img, view, dst, |w| {
            let s = interpolate(&src, w);
            let color = checker_color(s, checks_per_unit)?;
            Some(tint.map_or(color, |t| mix(color, t, TINT_STRENGTH)))
        });
    }
    for dst in flipped {
        fill(img, view, dst, |_| Some(FLIP_RED));
    }
}

/// The checker colour of source point `s`, `None` if it is not finite.
fn checker_color(s: [f64; 2], checks_per_unit: f64) -> Option<Rgb> {
    let i = (s[0] * checks_per_unit).floor();
    let j = (s[1] * checks_per_unit).floor();
    if !(i.is_finite() && j.is_finite()) {
        return None;
    }
    let even = (i.rem_euclid(2.0) == 0.0) == (j.rem_euclid(2.0) == 0.0);
    Some(if even { CHECKER_DARK } else { CHECKER_LIGHT })
}

/// Draws a per-vertex scalar field on a planar mesh, linearly interpolated over each face,
/// through `colormap` on `range = [lo, hi]` (values outside are clamped).
///
/// Inputs: `triangles` F×3; `points` V×2; `values` V. Faces with a non-finite vertex value
/// are skipped.
///
/// ```
/// use bhf_render::{draw_scalar_field, Colormap, Image, View2, WHITE};
/// let points = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
/// let values = [0.0, 1.0, 2.0, 1.0]; // x + y
/// let view = View2::fit(&points, 64, 64, 0.0);
/// let mut img = Image::new(64, 64, WHITE);
/// draw_scalar_field(&mut img, &view, &[[0, 1, 2], [0, 2, 3]], &points, &values, [0.0, 2.0], Colormap::Viridis);
/// // Pixel (32, 32)'s centre is the plane point (32.5/64, 31.5/64), where x + y = 1.
/// assert_eq!(img.get(32, 32), Some(Colormap::Viridis.at(0.5)));
/// ```
pub fn draw_scalar_field(
    img: &mut Image,
    view: &View2,
    triangles: &[[usize; 3]],
    points: &[[f64; 2]],
    values: &[f64],
    range: [f64; 2],
    colormap: Colormap,
) {
    for tri in triangles {
        let (Some(p), Some(v)) = (corners(points, tri), corners(values, tri)) else {
            continue;
        };
        if !v.iter().all(|x| x.is_finite()) {
            continue;
        }
        fill(img, view, p, |w| {
            Some(colormap.map(w[0] * v[0] + w[1] * v[1] + w[2] * v[2], range))
        });
    }
}

/// Draws a per-face constant field (e.g. |μ| per face) on a planar mesh through `colormap`
/// on `range = [lo, hi]` (clamped).
///
/// Inputs: `triangles` F×3; `points` V×2; `values` F. Faces without a finite value are
/// skipped.
pub fn draw_face_field(
    img: &mut Image,
    view: &View2,
    triangles: &[[usize; 3]],
    points: &[[f64; 2]],
    values: &[f64],
    range: [f64; 2],
    colormap: Colormap,
) {
    for (tri, &value) in triangles.iter().zip(values) {
        let Some(p) = corners(points, tri) else {
            continue;
        };
        if value.is_finite() {
            let color = colormap.map(value, range);
            fill(img, view, p, |_| Some(color));
        }
    }
}

/// Draws the open polyline through `points` (N×2, plane coordinates) as an anti-aliased
/// stroke `width_px` pixels wide with round joins and caps. A non-finite point breaks the
/// line there.
pub fn draw_polyline(
    img: &mut Image,
    view: &View2,
    points: &[[f64; 2]],
    color: Rgb,
    width_px: f64,
) {
    let pixels: Vec<[f64; 2]> = points.iter().map(|&p| view.to_pixel(p)).collect();
    stroke_polylines(img, &[pixels], width_px, color);
}

/// Draws each segment `[p, q]` (plane coordinates) as one antialiased stroke `width_px`
/// wide with round caps: an outline made of mesh edges, say, in one pass.
pub fn draw_segments(
    img: &mut Image,
    view: &View2,
    segments: &[[[f64; 2]; 2]],
    color: Rgb,
    width_px: f64,
) {
    let paths: Vec<Vec<[f64; 2]>> = segments
        .iter()
        .map(|s| s.iter().map(|&p| view.to_pixel(p)).collect())
        .collect();
    stroke_polylines(img, &paths, width_px, color);
}

/// Draws every edge of the mesh once as a thin (1 pixel) anti-aliased line: a wireframe.
///
/// Inputs: `triangles` F×3; `points` V×2. Edges with an out-of-range index are skipped.
pub fn draw_edges(
    img: &mut Image,
    view: &View2,
    triangles: &[[usize; 3]],
    points: &[[f64; 2]],
    color: Rgb,
) {
    let mut edges: Vec<[usize; 2]> = triangles
        .iter()
        .flat_map(|t| [[t[0], t[1]], [t[1], t[2]], [t[2], t[0]]])
        .filter(|e| e[0] < points.len() && e[1] < points.len())
        .map(|[a, b]| [a.min(b), a.max(b)])
        .collect();
    edges.sort_unstable();
    edges.dedup();
    let segments: Vec<Vec<[f64; 2]>> = edges
        .into_iter()
        .map(|[a, b]| vec![view.to_pixel(points[a]), view.to_pixel(points[b])])
        .collect();
    stroke_polylines(img, &segments, 1.0, color);
}

/// The three entries of `items` a face refers to, `None` if an index is out of range.
fn corners<T: Copy>(items: &[T], tri: &[usize; 3]) -> Option<[T; 3]> {
    Some([
        *items.get(tri[0])?,
        *items.get(tri[1])?,
        *items.get(tri[2])?,
    ])
}

/// Twice the signed area of a triangle, positive when counter-clockwise (y up).
fn signed_area(p: [[f64; 2]; 3]) -> f64 {
    (p[1][0] - p[0][0]) * (p[2][1] - p[0][1]) - (p[1][1] - p[0][1]) * (p[2][0] - p[0][0])
}

fn interpolate(p: &[[f64; 2]; 3], w: [f64; 3]) -> [f64; 2] {
    [
        w[0] * p[0][0] + w[1] * p[1][0] + w[2] * p[2][0],
        w[0] * p[0][1] + w[1] * p[1][1] + w[2] * p[2][1],
    ]
}

/// Rasterizes the plane triangle `p` and paints each covered pixel with `shade(weights)`,
/// leaving it unchanged where `shade` returns `None`.
fn fill(
    img: &mut Image,
    view: &View2,
    p: [[f64; 2]; 3],
    mut shade: impl FnMut([f64; 3]) -> Option<Rgb>,
) {
    let width = img.width;
    let corners = p.map(|q| view.to_pixel(q));
    rasterize_triangle(width, img.height, corners, |x, y, w| {
        if let Some(color) = shade(w) {
            img.pixels[y * width + x] = color;
        }
    });
}
