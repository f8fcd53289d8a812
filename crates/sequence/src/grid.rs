//! The triangulated image domain: a regular grid over the pixels of frame 2, the conversion
//! between pixel coordinates and the plane the solvers work in, and evaluating a PL map at
//! any pixel.
//!
//! Pixel coordinates: `x` the column, `y` the row (down), integers at pixel centres, so the
//! image covers `[-0.5, W-0.5] × [-0.5, H-0.5]`. The plane: `y` up, the image centred on 0
//! and its longer side spanning `[-1, 1]`, the scale of the paper's experiments.

use bhf_mesh::{TriMesh, C64};

/// A `columns × rows`-cell grid over a `width × height` image.
#[derive(Debug, Clone)]
pub struct ImageGrid {
    pub width: usize,
    pub height: usize,
    /// Cells along x and along y.
    pub columns: usize,
    pub rows: usize,
    pub mesh: TriMesh,
}

impl ImageGrid {
    /// The grid whose cells are as close to `cell_pixels` wide and high as the image allows
    /// (at least one cell each way). Vertex `(i, j)` (column, row from the top) is
    /// `j (columns+1) + i`; each cell is cut along its bottom-left to top-right diagonal.
    pub fn new(width: usize, height: usize, cell_pixels: f64) -> Self {
        let cells = |pixels: usize| ((pixels as f64 / cell_pixels).round() as usize).max(1);
        let (columns, rows) = (cells(width), cells(height));
        let side = columns + 1;
        let positions = (0..side * (rows + 1))
            .map(|v| {
                let pixel = grid_vertex_pixel([width, height], [columns, rows], v);
                let z = pixel_to_plane([width, height], pixel);
                [z.re, z.im, 0.0]
            })
            .collect();
        let mut faces = Vec::with_capacity(2 * columns * rows);
        for j in 0..rows {
            for i in 0..columns {
                let (tl, tr) = (j * side + i, j * side + i + 1);
                let (bl, br) = (tl + side, tr + side);
                faces.push([bl, br, tr]);
                faces.push([bl, tr, tl]);
            }
        }
        Self {
            width,
            height,
            columns,
            rows,
            mesh: TriMesh::new(positions, faces).expect("a regular grid is a valid mesh"),
        }
    }

    /// Vertices along x and along y.
    pub fn vertex_columns(&self) -> usize {
        self.columns + 1
    }

    pub fn vertex_rows(&self) -> usize {
        self.rows + 1
    }

    /// Pixel coordinates of vertex `v`.
    pub fn vertex_pixel(&self, v: usize) -> [f64; 2] {
        grid_vertex_pixel([self.width, self.height], [self.columns, self.rows], v)
    }

    pub fn to_plane(&self, p: [f64; 2]) -> C64 {
        pixel_to_plane([self.width, self.height], p)
    }

    pub fn to_pixel(&self, z: C64) -> [f64; 2] {
        let u = 0.5 * self.width.max(self.height) as f64;
        [
            z.re * u + 0.5 * self.width as f64 - 0.5,
            0.5 * self.height as f64 - z.im * u - 0.5,
        ]
    }

    /// The vertex nearest the pixel point `p` (inside the image).
    pub fn nearest_vertex(&self, [x, y]: [f64; 2]) -> usize {
        let i = ((x + 0.5) / self.width as f64 * self.columns as f64).round() as usize;
        let j = ((y + 0.5) / self.height as f64 * self.rows as f64).round() as usize;
        j.min(self.rows) * (self.columns + 1) + i.min(self.columns)
    }

    /// Whether vertex `v` lies on the image's border.
    pub fn on_border(&self, v: usize) -> bool {
        let side = self.columns + 1;
        let (i, j) = (v % side, v / side);
        i == 0 || j == 0 || i == self.columns || j == self.rows
    }

    /// The cell holding the pixel point `p` (clamped into the image) and `p`'s position in it,
    /// `(s, t)` in `[0, 1]²`, `s` rightward and `t` downward.
    fn cell_of(&self, [x, y]: [f64; 2]) -> (usize, usize, f64, f64) {
        let u =
            ((x + 0.5) / self.width as f64 * self.columns as f64).clamp(0.0, self.columns as f64);
        let v = ((y + 0.5) / self.height as f64 * self.rows as f64).clamp(0.0, self.rows as f64);
        let (i, j) = (
            (u.floor() as usize).min(self.columns - 1),
            (v.floor() as usize).min(self.rows - 1),
        );
        (i, j, u - i as f64, v - j as f64)
    }

    /// The four corner vertices of the cell holding pixel point `p`.
    pub fn cell_corners(&self, p: [f64; 2]) -> [usize; 4] {
        let (i, j, _, _) = self.cell_of(p);
        let side = self.columns + 1;
        let tl = j * side + i;
        [tl, tl + 1, tl + side, tl + side + 1]
    }

    /// The PL map `f` (`V`) at the pixel point `p`: the barycentric combination of the values
    /// at the corners of the triangle holding `p`.
    pub fn evaluate(&self, f: &[C64], p: [f64; 2]) -> C64 {
        let (i, j, s, t) = self.cell_of(p);
        let side = self.columns + 1;
        let (tl, tr) = (j * side + i, j * side + i + 1);
        let (bl, br) = (tl + side, tr + side);
        // In the cell's own y-up frame, `bl` at the origin: (a, b) = (s, 1 - t).
        let (a, b) = (s, 1.0 - t);
        if a >= b {
            f[bl] * (1.0 - a) + f[br] * (a - b) + f[tr] * b
        } else {
            f[bl] * (1.0 - b) + f[tr] * a + f[tl] * (b - a)
        }
    }
}

fn grid_vertex_pixel(
    [width, height]: [usize; 2],
    [columns, rows]: [usize; 2],
    v: usize,
) -> [f64; 2] {
    let (i, j) = (v % (columns + 1), v / (columns + 1));
    [
        -0.5 + width as f64 * i as f64 / columns as f64,
        -0.5 + height as f64 * j as f64 / rows as f64,
    ]
}

/// Half the longer side is one unit of the plane.
fn pixel_to_plane([width, height]: [usize; 2], [x, y]: [f64; 2]) -> C64 {
    let u = 0.5 * width.max(height) as f64;
    C64::new(
        (x + 0.5 - 0.5 * width as f64) / u,
        (0.5 * height as f64 - y - 0.5) / u,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use bhf_mesh::count_flipped;

    #[test]
    fn pixels_and_plane_convert_both_ways_and_the_longer_side_spans_two() {
        let g = ImageGrid::new(40, 20, 4.0);
        assert_eq!((g.columns, g.rows), (10, 5));
        let corner = g.to_plane([-0.5, -0.5]);
        assert!((corner - C64::new(-1.0, 0.5)).norm() < 1e-15);
        for p in [[3.0, 7.5], [-0.5, 19.5], [39.5, 0.0]] {
            let q = g.to_pixel(g.to_plane(p));
            assert!((q[0] - p[0]).abs() < 1e-12 && (q[1] - p[1]).abs() < 1e-12);
        }
        // Vertex positions are the plane images of their pixels; the identity does not fold.
        let z = g.mesh.source_points();
        assert_eq!(count_flipped(&g.mesh, &z), 0);
        assert!((z[g.nearest_vertex([20.0, 11.0])] - g.to_plane([19.5, 11.5])).norm() < 1e-12);
    }

    #[test]
    fn evaluating_the_identity_and_an_affine_map_is_exact_anywhere() {
        let g = ImageGrid::new(30, 18, 5.0);
        let affine = |z: C64| C64::new(0.3, -0.1) * z + 0.2 * z.conj() + C64::new(0.05, 0.0);
        let f: Vec<C64> = g.mesh.source_points().into_iter().map(affine).collect();
        for p in [
            [0.0, 0.0],
            [12.3, 4.7],
            [29.5, 17.5],
            [-0.5, 9.0],
            [7.0, 6.0],
        ] {
            let z = g.to_plane(p);
            assert!((g.evaluate(&f, p) - affine(z)).norm() < 1e-12, "{p:?}");
        }
    }
}
