//! Orthographic, z-buffered, textured renders of 3D triangle meshes.

use crate::image::{Image, Rgb, WHITE};
use crate::raster::rasterize_triangle;

/// Viewing direction of [`render_textured_surface`]: the camera sits in direction
/// `(cos e cos a, cos e sin a, sin e)` from the mesh (a = azimuth, e = elevation, degrees,
/// +z up) and looks back at it. Screen right is `(-sin a, cos a, 0)`, so
/// `Camera { azimuth_deg: -90.0, elevation_deg: 90.0 }` is the plan view with +x to the
/// right and +y up, and elevation 0 looks horizontally.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// Angle around +z, from +x toward +y, in degrees.
    pub azimuth_deg: f64,
    /// Angle above the xy plane, in degrees (90 looks straight down).
    pub elevation_deg: f64,
}

impl Camera {
    /// Orthonormal `(right, up, forward)` screen axes in world coordinates; `forward` points
    /// from the camera into the scene.
    pub fn axes(&self) -> [[f64; 3]; 3] {
        let (sa, ca) = self.azimuth_deg.to_radians().sin_cos();
        let (se, ce) = self.elevation_deg.to_radians().sin_cos();
        let forward = [-ce * ca, -ce * sa, -se];
        // Defined from the azimuth alone so that looking straight down stays well defined.
        let right = [-sa, ca, 0.0];
        let up = cross(right, forward);
        [right, up, forward]
    }
}

/// Fraction of the texture colour a surface facing away at 90° still gets, so silhouettes
/// stay readable.
const AMBIENT: f64 = 0.25;
/// Share of the image side left blank around the mesh.
const MARGIN: f64 = 0.05;

/// Renders a textured triangle mesh into a new `width × height` image on white.
///
/// Inputs: `positions` V×3; `triangles` F×3; `uv` V×2 texture coordinates; `texture(u, v)`
/// gives the colour at a texture point and is called with the per-pixel interpolated `uv`
/// (it must accept any value, as interpolation may leave `[0, 1]`); `camera` the viewing
/// direction.
///
/// The projection is orthographic, centred on the projection of the mesh's bounding-box
/// centre and scaled so every finite vertex fits with a 5 % margin. Visibility is resolved
/// per pixel by a z-buffer (the nearest face wins; exact ties keep the earlier face).
/// Shading is Lambert with a headlight along the view direction, using interpolated
/// area-weighted vertex normals and `|n·l|`, so both sides of the surface are lit:
/// colour = texture × (0.25 + 0.75 |n·l|). Faces with out-of-range indices or non-finite
/// positions are skipped.
///
/// ```
/// use bhf_render::{checker_texture, render_textured_surface, Camera};
/// let positions = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.2], [0.0, 1.0, 0.0]];
/// let uv = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
/// let camera = Camera { azimuth_deg: -60.0, elevation_deg: 30.0 };
/// let img = render_textured_surface(128, 128, &positions, &[[0, 1, 2], [0, 2, 3]], &uv, &checker_texture(4.0), camera);
/// assert_eq!(img.get(0, 0), Some([255, 255, 255]));
/// assert_ne!(img.get(64, 64), Some([255, 255, 255]));
/// ```
pub fn render_textured_surface(
    width: usize,
    height: usize,
    positions: &[[f64; 3]],
    triangles: &[[usize; 3]],
    uv: &[[f64; 2]],
    texture: &dyn Fn(f64, f64) -> Rgb,
    camera: Camera,
) -> Image {
    let shade = |face: usize, w: [f64; 3]| {
        let t = corners(uv, &triangles[face])?;
        let u = w[0] * t[0][0] + w[1] * t[1][0] + w[2] * t[2][0];
        let v = w[0] * t[0][1] + w[1] * t[1][1] + w[2] * t[2][1];
        Some(texture(u, v))
    };
    render_surface(width, height, positions, triangles, &shade, camera).image
}

/// A render of a 3D surface by [`render_surface`], with what is needed to draw on it: where a
/// 3D point lands and whether it is in sight.
#[derive(Clone, Debug)]
pub struct SurfaceImage {
    pub image: Image,
    axes: [[f64; 3]; 3],
    centre: [f64; 2],
    scale: f64,
    depth: Vec<f64>,
    /// Depth tolerance of [`SurfaceImage::visible`]: 0.5 % of the mesh's extent.
    tolerance: f64,
}

impl SurfaceImage {
    /// Continuous pixel coordinates of the 3D point `p`.
    pub fn to_pixel(&self, p: [f64; 3]) -> [f64; 2] {
        let (cx, cy) = (
            0.5 * self.image.width as f64,
            0.5 * self.image.height as f64,
        );
        [
            cx + (dot(self.axes[0], p) - self.centre[0]) * self.scale,
            cy - (dot(self.axes[1], p) - self.centre[1]) * self.scale,
        ]
    }

    /// Whether the 3D point `p` (on or near the surface) is in sight: inside the image and
    /// not behind the surface drawn at its pixel.
    pub fn visible(&self, p: [f64; 3]) -> bool {
        let [x, y] = self.to_pixel(p);
        if !(x >= 0.0 && y >= 0.0) || x >= self.image.width as f64 || y >= self.image.height as f64
        {
            return false;
        }
        let k = y as usize * self.image.width + x as usize;
        dot(self.axes[2], p) <= self.depth[k] + self.tolerance
    }

    /// Draws the polyline through the 3D points `points` where it is in sight, `width_px`
    /// wide: hidden stretches are left out.
    pub fn draw_polyline(&mut self, points: &[[f64; 3]], color: Rgb, width_px: f64) {
        let pixels: Vec<[f64; 2]> = points
            .iter()
            .map(|&p| {
                if self.visible(p) {
                    self.to_pixel(p)
                } else {
                    [f64::NAN; 2]
                }
            })
            .collect();
        crate::stroke::stroke_polylines(&mut self.image, &[pixels], width_px, color);
    }
}

/// Renders a triangle mesh into a new `width × height` image on white, each pixel coloured
/// by `shade(face, weights)` (`weights` barycentric in the face's corner order; `None` leaves
/// the pixel white), with the projection, z-buffer and lighting of
/// [`render_textured_surface`].
///
/// ```
/// use bhf_render::{render_surface, Camera};
/// let positions = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
/// let plan = Camera { azimuth_deg: -90.0, elevation_deg: 90.0 };
/// let red = |_face: usize, _w: [f64; 3]| Some([200, 0, 0]);
/// let mut view = render_surface(64, 64, &positions, &[[0, 1, 2]], &red, plan);
/// assert!(view.visible([0.2, 0.2, 0.0]));
/// view.draw_polyline(&[[0.1, 0.1, 0.0], [0.5, 0.1, 0.0]], [0, 0, 0], 2.0);
/// ```
pub fn render_surface(
    width: usize,
    height: usize,
    positions: &[[f64; 3]],
    triangles: &[[usize; 3]],
    shade: &dyn Fn(usize, [f64; 3]) -> Option<Rgb>,
    camera: Camera,
) -> SurfaceImage {
    let mut img = Image::new(width, height, WHITE);
    let axes = camera.axes();
    let screen: Vec<[f64; 3]> = positions.iter().map(|&p| axes.map(|a| dot(a, p))).collect();
    let (centre, scale, extent) = fit_projection(&screen, positions, &axes, width, height);
    let to_pixel = |p: [f64; 2]| {
        [
            0.5 * width as f64 + (p[0] - centre[0]) * scale,
            0.5 * height as f64 - (p[1] - centre[1]) * scale,
        ]
    };
    let normals = vertex_normals(positions, triangles);
    let mut depth = vec![f64::INFINITY; width * height];
    for (face, tri) in triangles.iter().enumerate() {
        let (Some(s), Some(n)) = (corners(&screen, tri), corners(&normals, tri)) else {
            continue;
        };
        let face_normal = corners(positions, tri).map_or([0.0; 3], triangle_normal);
        let px = s.map(|q| to_pixel([q[0], q[1]]));
        rasterize_triangle(width, height, px, |x, y, w| {
            let z = w[0] * s[0][2] + w[1] * s[1][2] + w[2] * s[2][2];
            let k = y * width + x;
            if !(z < depth[k]) {
                return;
            }
            depth[k] = z;
            let normal = blend3(n, w, face_normal);
            let light = AMBIENT + (1.0 - AMBIENT) * dot(normal, axes[2]).abs();
            if let Some(color) = shade(face, w) {
                img.pixels[k] = color.map(|c| (c as f64 * light).round() as u8);
            }
        });
    }
    SurfaceImage {
        image: img,
        axes,
        centre,
        scale,
        depth,
        tolerance: 0.005 * extent,
    }
}

/// The screen-plane point shown at the image centre (the projected bounding-box centre), the
/// pixels per unit that fit every finite projected vertex, and the bounding box's diagonal.
fn fit_projection(
    screen: &[[f64; 3]],
    positions: &[[f64; 3]],
    axes: &[[f64; 3]; 3],
    width: usize,
    height: usize,
) -> ([f64; 2], f64, f64) {
    let finite = |p: &&[f64; 3]| p.iter().all(|c| c.is_finite());
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in positions.iter().filter(finite) {
        for i in 0..3 {
            lo[i] = lo[i].min(p[i]);
            hi[i] = hi[i].max(p[i]);
        }
    }
    let centre3 = [0, 1, 2].map(|i| 0.5 * (lo[i] + hi[i]));
    let centre = [dot(axes[0], centre3), dot(axes[1], centre3)];
    let (mut half_x, mut half_y) = (0.0f64, 0.0f64);
    for s in screen.iter().filter(finite) {
        half_x = half_x.max((s[0] - centre[0]).abs());
        half_y = half_y.max((s[1] - centre[1]).abs());
    }
    let usable = 1.0 - 2.0 * MARGIN;
    let scale =
        (usable * width as f64 / (2.0 * half_x)).min(usable * height as f64 / (2.0 * half_y));
    // A single point or an empty mesh has no extent: any finite scale will do.
    let scale = if scale.is_finite() { scale } else { 1.0 };
    let diagonal = dot(sub(hi, lo), sub(hi, lo)).sqrt();
    (
        centre,
        scale,
        if diagonal.is_finite() { diagonal } else { 0.0 },
    )
}

/// Area-weighted vertex normals (unit, or zero for vertices with no non-degenerate face).
fn vertex_normals(positions: &[[f64; 3]], triangles: &[[usize; 3]]) -> Vec<[f64; 3]> {
    let mut normals = vec![[0.0; 3]; positions.len()];
    for tri in triangles {
        let Some(p) = corners(positions, tri) else {
            continue;
        };
        let n = cross(sub(p[1], p[0]), sub(p[2], p[0]));
        if !n.iter().all(|c| c.is_finite()) {
            continue;
        }
        for &v in tri {
            for i in 0..3 {
                normals[v][i] += n[i];
            }
        }
    }
    normals
        .iter()
        .map(|&n| normalize(n).unwrap_or([0.0; 3]))
        .collect()
}

fn triangle_normal(p: [[f64; 3]; 3]) -> [f64; 3] {
    normalize(cross(sub(p[1], p[0]), sub(p[2], p[0]))).unwrap_or([0.0; 3])
}

/// The interpolated vertex normal, or the face normal where the vertex normals cancel
/// (a fold, or inconsistently oriented neighbours).
fn blend3(n: [[f64; 3]; 3], w: [f64; 3], fallback: [f64; 3]) -> [f64; 3] {
    let m = [0, 1, 2].map(|i| w[0] * n[0][i] + w[1] * n[1][i] + w[2] * n[2][i]);
    match normalize(m) {
        Some(unit) if dot(m, m) > 1e-6 => unit,
        _ => fallback,
    }
}

fn corners<T: Copy>(items: &[T], tri: &[usize; 3]) -> Option<[T; 3]> {
    Some([
        *items.get(tri[0])?,
        *items.get(tri[1])?,
        *items.get(tri[2])?,
    ])
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn normalize(a: [f64; 3]) -> Option<[f64; 3]> {
    let len = dot(a, a).sqrt();
    (len > 0.0 && len.is_finite()).then(|| a.map(|c| c / len))
}
