//! What inpainting is compared against: filling the unknown vertices of a grid map by
//! interpolating its coordinates directly, as `interp1` along rows and columns would.

use bhf_mesh::C64;
use serde::{Deserialize, Serialize};

/// Interpolation of the coordinate functions across the unknown vertices.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CoordinateInterpolation {
    /// Piecewise linear between the nearest known vertices of the row (and of the column).
    Linear,
    /// Cubic Lagrange through two known vertices on each side.
    Cubic,
}

/// The map of a regular grid with `(n+1)²` vertices (index `j (n+1) + i`) whose unknown
/// vertices are filled by interpolating `f0` along their row and along their column from the
/// nearest known vertices, the two estimates averaged (one alone where the other side is
/// open). Known vertices keep `f0`. Shapes: `f0`, `unknown`: `(n+1)²`.
pub fn interpolate_coordinates(
    n: usize,
    f0: &[C64],
    unknown: &[bool],
    method: CoordinateInterpolation,
) -> Vec<C64> {
    interpolate_grid_coordinates(n + 1, n + 1, f0, unknown, method)
}

/// [`interpolate_coordinates`] on a rectangular grid of `columns × rows` vertices (index
/// `j columns + i`), evenly spaced along each axis: an image's pixel grid, say.
pub fn interpolate_grid_coordinates(
    columns: usize,
    rows: usize,
    f0: &[C64],
    unknown: &[bool],
    method: CoordinateInterpolation,
) -> Vec<C64> {
    assert_eq!(
        f0.len(),
        columns * rows,
        "a grid map has columns × rows values"
    );
    assert_eq!(unknown.len(), columns * rows, "one flag per grid vertex");
    let at = |i: usize, j: usize| j * columns + i;
    (0..columns * rows)
        .map(|v| {
            if !unknown[v] {
                return f0[v];
            }
            let (i, j) = (v % columns, v / columns);
            let row: Vec<(f64, C64, bool)> = (0..columns)
                .map(|k| (k as f64, f0[at(k, j)], unknown[at(k, j)]))
                .collect();
            let column: Vec<(f64, C64, bool)> = (0..rows)
                .map(|k| (k as f64, f0[at(i, k)], unknown[at(i, k)]))
                .collect();
            let estimates: Vec<C64> = [along(&row, i, method), along(&column, j, method)]
                .into_iter()
                .flatten()
                .collect();
            if estimates.is_empty() {
                f0[v]
            } else {
                estimates.iter().sum::<C64>() / estimates.len() as f64
            }
        })
        .collect()
}

/// 1D interpolation at index `k` of a line of `(position, value, unknown)` samples from its
/// known samples; `None` if the line has no known sample.
fn along(line: &[(f64, C64, bool)], k: usize, method: CoordinateInterpolation) -> Option<C64> {
    let left: Vec<usize> = (0..k).rev().filter(|&m| !line[m].2).take(2).collect();
    let right: Vec<usize> = (k + 1..line.len())
        .filter(|&m| !line[m].2)
        .take(2)
        .collect();
    let x = line[k].0;
    match (left.first(), right.first()) {
        (None, None) => None,
        (Some(&l), None) => Some(line[l].1),
        (None, Some(&r)) => Some(line[r].1),
        (Some(&l), Some(&r)) => {
            if method == CoordinateInterpolation::Cubic && left.len() == 2 && right.len() == 2 {
                Some(lagrange(
                    &[left[1], l, r, right[1]].map(|m| (line[m].0, line[m].1)),
                    x,
                ))
            } else {
                let s = (x - line[l].0) / (line[r].0 - line[l].0);
                Some(line[l].1 * (1.0 - s) + line[r].1 * s)
            }
        }
    }
}

fn lagrange(nodes: &[(f64, C64); 4], x: f64) -> C64 {
    let mut sum = C64::new(0.0, 0.0);
    for (a, &(xa, ya)) in nodes.iter().enumerate() {
        let basis: f64 = nodes
            .iter()
            .enumerate()
            .filter(|&(b, _)| b != a)
            .map(|(_, &(xb, _))| (x - xb) / (xa - xb))
            .product();
        sum += basis * ya;
    }
    sum
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hole(n: usize) -> Vec<bool> {
        let side = n + 1;
        (0..side * side)
            .map(|v| (3..6).contains(&(v % side)) && (3..6).contains(&(v / side)))
            .collect()
    }

    #[test]
    fn linear_reproduces_affine_maps_and_cubic_reproduces_cubics() {
        let n = 8;
        let side = n + 1;
        let xy = |v: usize| ((v % side) as f64, (v / side) as f64);
        let affine: Vec<C64> = (0..side * side)
            .map(|v| {
                let (x, y) = xy(v);
                C64::new(2.0 * x + y, x - 3.0 * y)
            })
            .collect();
        let cubic: Vec<C64> = (0..side * side)
            .map(|v| {
                let (x, y) = xy(v);
                C64::new(x * x * x, y * y * y)
            })
            .collect();
        let unknown = hole(n);
        let lin = interpolate_coordinates(n, &affine, &unknown, CoordinateInterpolation::Linear);
        let cub = interpolate_coordinates(n, &cubic, &unknown, CoordinateInterpolation::Cubic);
        for v in 0..side * side {
            assert!((lin[v] - affine[v]).norm() < 1e-12);
            // Along a row x³ is cubic (exact) and y³ constant; averaged with the column: exact.
            assert!(
                (cub[v] - cubic[v]).norm() < 1e-9,
                "{v}: {} vs {}",
                cub[v],
                cubic[v]
            );
        }
    }

    #[test]
    fn a_rectangular_grid_interpolates_along_its_own_rows_and_columns() {
        let (columns, rows) = (11, 6);
        let xy = |v: usize| ((v % columns) as f64, (v / columns) as f64);
        let affine: Vec<C64> = (0..columns * rows)
            .map(|v| {
                let (x, y) = xy(v);
                C64::new(0.5 * x - y, 3.0 * y + 1.0)
            })
            .collect();
        let unknown: Vec<bool> = (0..columns * rows)
            .map(|v| (2..5).contains(&(v / columns)) && (3..9).contains(&(v % columns)))
            .collect();
        for method in [
            CoordinateInterpolation::Linear,
            CoordinateInterpolation::Cubic,
        ] {
            let out = interpolate_grid_coordinates(columns, rows, &affine, &unknown, method);
            for v in 0..columns * rows {
                assert!((out[v] - affine[v]).norm() < 1e-12, "{method:?} {v}");
            }
        }
    }
}
