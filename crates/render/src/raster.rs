//! Exact-coverage triangle rasterization: the project's own, since fields need every pixel's
//! barycentric weights and a mesh needs each pixel centre owned by exactly one face, which
//! general 2D renderers (tiny-skia, plotters) do not give.
//!
//! Triangles are snapped to a 1/256-pixel grid and tested at pixel centres with integer
//! edge functions, so the two triangles sharing an edge compute exactly opposite values
//! along it and a fixed tie rule gives every pixel centre on the edge to exactly one of them.

/// Sub-pixel steps per pixel of the snapping grid.
const SUB: i64 = 256;
/// Vertices farther than this many pixels from the origin are not drawn: it keeps every edge
/// function product below 2^61, so the integer arithmetic cannot overflow.
const MAX_PIXEL_COORD: f64 = (1u64 << 21) as f64;

/// Calls `visit(x, y, weights)` once for every pixel of a `width × height` image whose centre
/// `(x + 0.5, y + 0.5)` lies in the triangle with continuous pixel coordinates `corners`
/// (3×2, either orientation). `weights` are the centre's barycentric coordinates with respect
/// to `corners`, in that order (each in `[0, 1]`, summing to 1).
///
/// Pixel centres on an edge or vertex go to exactly one of the triangles meeting there (as if
/// each centre were nudged right and very slightly down), so a mesh drawn face by face leaves
/// no gaps and no double draws along shared edges. Pixels are visited row by row, top to
/// bottom and left to right. Zero-area triangles and corners that are non-finite or farther
/// than 2^21 pixels from the origin draw nothing.
pub fn rasterize_triangle(
    width: usize,
    height: usize,
    corners: [[f64; 2]; 3],
    mut visit: impl FnMut(usize, usize, [f64; 3]),
) {
    let Some(mut v) = snap_all(corners) else {
        return;
    };
    let mut order = [0, 1, 2];
    let mut area = cross(sub(v[1], v[0]), sub(v[2], v[0]));
    if area == 0 {
        return;
    }
    if area < 0 {
        v.swap(1, 2);
        order.swap(1, 2);
        area = -area;
    }
    let Some(([x0, x1], [y0, y1])) = pixel_range(&v, width, height) else {
        return;
    };
    // Edge i is opposite vertex i, so its function is that vertex's unnormalized weight.
    let edges = [
        Edge::new(v[1], v[2]),
        Edge::new(v[2], v[0]),
        Edge::new(v[0], v[1]),
    ];
    let inv_area = 1.0 / area as f64;
    for y in y0..=y1 {
        let py = y as i64 * SUB + SUB / 2;
        let px0 = x0 as i64 * SUB + SUB / 2;
        let mut e = edges.map(|edge| edge.at(px0, py));
        for x in x0..=x1 {
            if (0..3).all(|i| e[i] >= edges[i].min_value) {
                let mut weights = [0.0; 3];
                for i in 0..3 {
                    weights[order[i]] = e[i] as f64 * inv_area;
                }
                visit(x, y, weights);
            }
            for i in 0..3 {
                e[i] += edges[i].step_x;
            }
        }
    }
}

/// An edge function `E(p) = (b - a) × (p - a)` on the sub-pixel grid.
#[derive(Clone, Copy)]
struct Edge {
    a: [i64; 2],
    d: [i64; 2],
    /// Change of `E` from one pixel centre to the next one to the right.
    step_x: i64,
    /// 0 where centres exactly on the edge belong to this triangle, 1 where they belong to
    /// the neighbour across it: the nudge right and slightly down decides, which makes the
    /// rule antisymmetric in the edge direction.
    min_value: i64,
}

impl Edge {
    fn new(a: [i64; 2], b: [i64; 2]) -> Self {
        let d = sub(b, a);
        let owned = d[1] < 0 || (d[1] == 0 && d[0] > 0);
        Edge {
            a,
            d,
            step_x: -d[1] * SUB,
            min_value: if owned { 0 } else { 1 },
        }
    }

    fn at(&self, px: i64, py: i64) -> i64 {
        cross(self.d, [px - self.a[0], py - self.a[1]])
    }
}

fn snap_all(corners: [[f64; 2]; 3]) -> Option<[[i64; 2]; 3]> {
    let snap = |p: [f64; 2]| -> Option<[i64; 2]> {
        let ok = |c: f64| c.abs() <= MAX_PIXEL_COORD; // false for NaN too
        (ok(p[0]) && ok(p[1])).then(|| p.map(|c| (c * SUB as f64).round() as i64))
    };
    Some([snap(corners[0])?, snap(corners[1])?, snap(corners[2])?])
}

/// Inclusive column and row ranges of the pixels whose centres lie in the triangle's bounding
/// box, clipped to the image; `None` when empty.
fn pixel_range(v: &[[i64; 2]; 3], width: usize, height: usize) -> Option<([usize; 2], [usize; 2])> {
    let axis = |k: usize, size: usize| -> Option<[usize; 2]> {
        let lo = v.iter().map(|p| p[k]).min()?;
        let hi = v.iter().map(|p| p[k]).max()?;
        // Pixel i's centre is i*SUB + SUB/2: take the centres within [lo, hi].
        let first = (lo - SUB / 2 + SUB - 1).div_euclid(SUB).max(0);
        let last = (hi - SUB / 2).div_euclid(SUB).min(size as i64 - 1);
        (first <= last).then_some([first as usize, last as usize])
    };
    Some((axis(0, width)?, axis(1, height)?))
}

fn sub(a: [i64; 2], b: [i64; 2]) -> [i64; 2] {
    [a[0] - b[0], a[1] - b[1]]
}

fn cross(a: [i64; 2], b: [i64; 2]) -> i64 {
    a[0] * b[1] - a[1] * b[0]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A grid of jittered, fan-and-diagonal triangles: every pixel centre in the covered
    /// square must be visited exactly once, including those exactly on edges and vertices.
    #[test]
    fn jittered_mesh_covers_each_pixel_once() {
        let n = 9;
        let size = 64;
        let mut pts = Vec::new();
        for j in 0..=n {
            for i in 0..=n {
                let border = i == 0 || j == 0 || i == n || j == n;
                // Interior vertices jitter deterministically, some landing on pixel centres.
                let jitter = if border {
                    0.0
                } else {
                    ((i * 7 + j * 3) % 5) as f64 * 0.75 - 1.5
                };
                let s = size as f64 / n as f64;
                pts.push([i as f64 * s + jitter, j as f64 * s - jitter * 0.5]);
            }
        }
        let mut count = vec![0u32; size * size];
        let id = |i: usize, j: usize| j * (n + 1) + i;
        for j in 0..n {
            for i in 0..n {
                let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
                for tri in [[a, b, c], [a, c, d]] {
                    let corners = tri.map(|k| pts[k]);
                    rasterize_triangle(size, size, corners, |x, y, w| {
                        assert!(w.iter().all(|&w| (-1e-12..=1.0 + 1e-12).contains(&w)));
                        assert!((w.iter().sum::<f64>() - 1.0).abs() < 1e-9);
                        count[y * size + x] += 1;
                    });
                }
            }
        }
        assert!(
            count.iter().all(|&c| c == 1),
            "{:?}",
            count.iter().filter(|&&c| c != 1).count()
        );
    }

    #[test]
    fn far_and_non_finite_corners_draw_nothing() {
        let mut hits = 0;
        for bad in [f64::NAN, f64::INFINITY, 1e12] {
            rasterize_triangle(8, 8, [[0.0, 0.0], [bad, 0.0], [0.0, 8.0]], |_, _, _| {
                hits += 1
            });
        }
        assert_eq!(hits, 0);
    }

    #[test]
    fn barycentric_weights_follow_corner_order() {
        let corners = [[0.0, 0.0], [0.0, 16.0], [16.0, 0.0]];
        rasterize_triangle(16, 16, corners, |x, y, w| {
            let p = [x as f64 + 0.5, y as f64 + 0.5];
            let recon = [
                w[0] * corners[0][0] + w[1] * corners[1][0] + w[2] * corners[2][0],
                w[0] * corners[0][1] + w[1] * corners[1][1] + w[2] * corners[2][1],
            ];
            assert!((recon[0] - p[0]).abs() < 1e-9 && (recon[1] - p[1]).abs() < 1e-9);
        });
    }
}
