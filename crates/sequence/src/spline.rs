//! The thin-plate spline through the landmarks: the smooth start the landmark matching
//! departs from. Harmonic landmark maps from the identity pull each landmark's vertex alone
//! (a point constraint of a second-order problem), so between sparse landmarks they stay
//! near the identity; the spline spreads each displacement smoothly.
//!
//! Hand-written: it is one dense `(N+3)²` solve with `nalgebra`, which the workspace has.

use bhf_mesh::C64;
use nalgebra::{DMatrix, DVector};

/// `f(z) = a + b x + c y + Σ w_i U(|z − z_i|)`, `U(r) = r² log r`, through `(z_i, f_i)`.
#[derive(Debug, Clone)]
pub struct ThinPlateSpline {
    centres: Vec<C64>,
    weights: Vec<C64>,
    affine: [C64; 3],
}

fn kernel(r2: f64) -> f64 {
    if r2 > 0.0 {
        0.5 * r2 * r2.ln()
    } else {
        0.0
    }
}

impl ThinPlateSpline {
    /// The interpolating spline of `points` (`(z_i, f_i)`); `None` when the system is
    /// singular (fewer than three points, or all on one line).
    pub fn fit(points: &[(C64, C64)]) -> Option<Self> {
        let n = points.len();
        if n < 3 {
            return None;
        }
        let mut a = DMatrix::<f64>::zeros(n + 3, n + 3);
        for (i, &(zi, _)) in points.iter().enumerate() {
            for (j, &(zj, _)) in points.iter().enumerate() {
                a[(i, j)] = kernel((zi - zj).norm_sqr());
            }
            for (k, basis) in [1.0, zi.re, zi.im].into_iter().enumerate() {
                a[(i, n + k)] = basis;
                a[(n + k, i)] = basis;
            }
        }
        let lu = a.lu();
        let solve = |part: fn(C64) -> f64| {
            let mut rhs = DVector::<f64>::zeros(n + 3);
            for (i, &(_, f)) in points.iter().enumerate() {
                rhs[i] = part(f);
            }
            lu.solve(&rhs)
        };
        let (re, im) = (solve(|f| f.re)?, solve(|f| f.im)?);
        if !re.iter().chain(im.iter()).all(|x| x.is_finite()) {
            return None;
        }
        let c = |k: usize| C64::new(re[k], im[k]);
        let spline = Self {
            centres: points.iter().map(|p| p.0).collect(),
            weights: (0..n).map(c).collect(),
            affine: [c(n), c(n + 1), c(n + 2)],
        };
        // A nearly singular system solves without complaint but misses the points.
        let scale = points.iter().map(|p| p.1.norm()).fold(1.0, f64::max);
        let interpolates = points
            .iter()
            .all(|&(z, f)| (spline.eval(z) - f).norm() <= 1e-9 * scale);
        interpolates.then_some(spline)
    }

    pub fn eval(&self, z: C64) -> C64 {
        let [a, b, c] = self.affine;
        self.centres
            .iter()
            .zip(&self.weights)
            .fold(a + b * z.re + c * z.im, |sum, (&zi, &w)| {
                sum + w * kernel((z - zi).norm_sqr())
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn it_interpolates_and_reproduces_affine_maps() {
        let points: Vec<C64> = [
            (0.1, 0.2),
            (0.7, -0.3),
            (-0.5, 0.4),
            (0.0, -0.8),
            (0.6, 0.6),
        ]
        .iter()
        .map(|&(x, y)| C64::new(x, y))
        .collect();
        let affine = |z: C64| C64::new(0.2, -0.1) + 1.3 * z + 0.2 * z.conj();
        let tps = ThinPlateSpline::fit(&points.iter().map(|&z| (z, affine(z))).collect::<Vec<_>>())
            .unwrap();
        for z in [C64::new(0.3, 0.3), C64::new(-0.9, 0.9)] {
            assert!((tps.eval(z) - affine(z)).norm() < 1e-10);
        }
        let bumpy: Vec<(C64, C64)> = points.iter().map(|&z| (z, z * z * z)).collect();
        let tps = ThinPlateSpline::fit(&bumpy).unwrap();
        for &(z, f) in &bumpy {
            assert!((tps.eval(z) - f).norm() < 1e-10);
        }
        let collinear: Vec<(C64, C64)> = (0..4)
            .map(|k| (C64::new(k as f64, 0.0), C64::new(0.0, 0.0)))
            .collect();
        assert!(ThinPlateSpline::fit(&collinear).is_none());
    }
}
