//! Cubic interpolation on regular grids: of μ from coarse cell centres to any point, and of a
//! coarse map's coordinates to a fine grid (the baselines).

use bhf_mesh::{beltrami_coefficients, TriMesh, C64};
use serde::{Deserialize, Serialize};

/// μ of each coarse cell `(I, J)` (index `J L + I`): the mean of its two triangles' μ.
/// `coarse`: a grid-layout mesh of `L × L` cells; `f0`: `(L+1)²` values. Output: `L²`.
pub fn cell_mu(coarse: &TriMesh, f0: &[C64]) -> Vec<C64> {
    beltrami_coefficients(coarse, f0)
        .chunks(2)
        .map(|pair| (pair[0] + pair[1]) / 2.0)
        .collect()
}

/// Keys' cubic convolution kernel (a = −1/2): interpolating, C¹, exact for quadratics.
fn keys(x: f64) -> f64 {
    let x = x.abs();
    if x < 1.0 {
        1.5 * x * x * x - 2.5 * x * x + 1.0
    } else if x < 2.0 {
        -0.5 * x * x * x + 2.5 * x * x - 4.0 * x + 2.0
    } else {
        0.0
    }
}

/// Bicubic interpolation of `values` (`m × m` samples, index `j m + i`, `m ≥ 3`) at the
/// continuous index `(x, y)`. Outside the samples, Keys' boundary rule
/// `v(−1) = 3 v(0) − 3 v(1) + v(2)` keeps the scheme exact for quadratics up to the edge;
/// farther out the nearest rows are used.
fn bicubic(values: &[C64], m: usize, x: f64, y: f64) -> C64 {
    let (i0, j0) = (x.floor() as i64, y.floor() as i64);
    let last = m as i64 - 1;
    let clamp = |k: i64| k.clamp(0, last) as usize;
    // One row (or column) sample with the boundary rule applied.
    let along = |k: i64, get: &dyn Fn(usize) -> C64| -> C64 {
        match k {
            k if k < 0 => 3.0 * get(0) - 3.0 * get(1) + get(2),
            k if k > last => 3.0 * get(m - 1) - 3.0 * get(m - 2) + get(m - 3),
            k => get(clamp(k)),
        }
    };
    let mut sum = C64::new(0.0, 0.0);
    for dj in -1..=2 {
        let wy = keys(y - (j0 + dj) as f64);
        let row = |i: usize| along(j0 + dj, &|j| values[j * m + i]);
        for di in -1..=2 {
            let wx = keys(x - (i0 + di) as f64);
            sum += wx * wy * along(i0 + di, &row);
        }
    }
    sum
}

/// The bicubic interpolation of the coarse cell values `mu` (`L²`, centres of the cells of
/// `[-1,1]²`) at the points `at`, with `|μ|` clamped to the largest coarse `|μ|` so that the
/// overshoot of the cubic never makes a new extreme (or reaches 1).
pub fn bicubic_at(mu: &[C64], l: usize, at: &[C64]) -> Vec<C64> {
    let limit = mu.iter().map(|m| m.norm()).fold(0.0, f64::max);
    at.iter()
        .map(|z| {
            let index = |c: f64| (c + 1.0) * 0.5 * l as f64 - 0.5;
            let m = bicubic(mu, l, index(z.re), index(z.im));
            if m.norm() > limit {
                m * (limit / m.norm())
            } else {
                m
            }
        })
        .collect()
}

/// Interpolation of a coarse grid map's coordinates onto a fine grid.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum GridInterpolation {
    Bilinear,
    Bicubic,
}

/// The coarse map `f0` (`(L+1)²` nodes) interpolated to the `(H+1)²` nodes of the grid with
/// `H = factor · L`.
pub fn interpolate_grid_map(
    f0: &[C64],
    l: usize,
    factor: usize,
    method: GridInterpolation,
) -> Vec<C64> {
    let h = l * factor;
    let side = h + 1;
    (0..side * side)
        .map(|v| {
            let (x, y) = (
                (v % side) as f64 / factor as f64,
                (v / side) as f64 / factor as f64,
            );
            match method {
                GridInterpolation::Bicubic => bicubic(f0, l + 1, x, y),
                GridInterpolation::Bilinear => {
                    let (i, j) = (
                        (x.floor() as usize).min(l - 1),
                        (y.floor() as usize).min(l - 1),
                    );
                    let (s, t) = (x - i as f64, y - j as f64);
                    let at = |a: usize, b: usize| f0[b * (l + 1) + a];
                    at(i, j) * (1.0 - s) * (1.0 - t)
                        + at(i + 1, j) * s * (1.0 - t)
                        + at(i + 1, j + 1) * s * t
                        + at(i, j + 1) * (1.0 - s) * t
                }
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use bhf_mesh::grid;

    #[test]
    fn bicubic_reproduces_quadratics_and_samples() {
        let l = 8;
        let centre = |i: usize| -1.0 + (i as f64 + 0.5) * 2.0 / l as f64;
        let q = |z: C64| C64::new(0.1 * z.re * z.re - 0.05 * z.im, 0.02 * z.re * z.im);
        let samples: Vec<C64> = (0..l * l)
            .map(|k| q(C64::new(centre(k % l), centre(k / l))))
            .collect();
        let inner = [C64::new(0.1, -0.2), C64::new(-0.3, 0.25)];
        for (z, m) in inner.iter().zip(bicubic_at(&samples, l, &inner)) {
            assert!((m - q(*z)).norm() < 1e-12, "{m} vs {}", q(*z));
        }
        let at_centre = bicubic_at(&samples, l, &[C64::new(centre(3), centre(5))]);
        assert!((at_centre[0] - samples[5 * l + 3]).norm() < 1e-15);
    }

    #[test]
    fn grid_interpolations_hit_the_coarse_nodes() {
        let (l, k) = (4, 3);
        let coarse = grid(l);
        let f0: Vec<C64> = coarse
            .source_points()
            .iter()
            .map(|z| z * z + z.conj())
            .collect();
        for method in [GridInterpolation::Bilinear, GridInterpolation::Bicubic] {
            let fine = interpolate_grid_map(&f0, l, k, method);
            for j in 0..=l {
                for i in 0..=l {
                    assert!(
                        (fine[(j * k) * (l * k + 1) + i * k] - f0[j * (l + 1) + i]).norm() < 1e-14
                    );
                }
            }
        }
    }
}
