//! Known smooth diffeomorphisms of the plane, for demos, benchmarks and tests that need a
//! truth to compare against.

use crate::C64;
use std::str::FromStr;

/// A closed-form diffeomorphism of the plane.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AnalyticMap {
    /// Identity outside the disk `|z| < 0.9`, max `|μ| ≈ 0.47` near the centre. It fixes 0, 1
    /// and ∞ and is conformal outside `[-1,1]²`, so it is the normalized BHF solution of its
    /// own μ: a reconstruction must return it.
    Bump,
    /// `z + 0.1 z² + 0.2 z̄ + 0.08i z̄²`: smooth on `[-1,1]²` (max `|μ| ≈ 0.35`) but not
    /// conformal outside it.
    Quadratic,
    /// Two overlapping swirls (each circle about a centre turned by an angle that varies with
    /// its radius), identity near the boundary: a diffeomorphism of `[-1,1]²` onto itself with
    /// max `|μ| ≈ 0.7`, the "highly distorted diffeomorphism" of the paper's §5.1.
    Distorted,
}

impl AnalyticMap {
    /// The map's value at `z`.
    pub fn eval(self, z: C64) -> C64 {
        match self {
            Self::Bump => bump(z),
            Self::Quadratic => {
                z + 0.1 * z * z + 0.2 * z.conj() + C64::new(0.0, 0.08) * z.conj() * z.conj()
            }
            Self::Distorted => {
                let first = swirl(z, C64::new(-0.2, 0.1), 0.75, 1.0);
                swirl(first, C64::new(0.35, -0.25), 0.55, -0.8)
            }
        }
    }

    /// The map at every point of `points`.
    pub fn apply(self, points: &[C64]) -> Vec<C64> {
        points.iter().map(|&z| self.eval(z)).collect()
    }
}

impl FromStr for AnalyticMap {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "bump" => Ok(Self::Bump),
            "quadratic" => Ok(Self::Quadratic),
            "distorted" => Ok(Self::Distorted),
            _ => Err(format!(
                "unknown analytic map '{s}' (known: bump, quadratic, distorted)"
            )),
        }
    }
}

fn bump(z: C64) -> C64 {
    let r2 = z.norm_sqr() / 0.81;
    if r2 >= 1.0 {
        return z;
    }
    let b = (1.0 - r2).powi(3);
    z + b * (0.45 * z.conj() + C64::new(0.0, 0.25) * z.conj() * z.conj() + 0.15 * z * z)
}

/// Turns the circle of radius `r < radius` about `centre` by `angle (1 − r²/radius²)²`: a
/// diffeomorphism for any angle (each circle maps to itself), the identity outside the disk.
fn swirl(z: C64, centre: C64, radius: f64, angle: f64) -> C64 {
    let d = z - centre;
    let rho2 = d.norm_sqr() / (radius * radius);
    if rho2 >= 1.0 {
        return z;
    }
    centre + d * C64::from_polar(1.0, angle * (1.0 - rho2).powi(2))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{count_flipped, grid, map_quality};

    #[test]
    fn both_maps_are_distorted_diffeomorphisms_of_the_grid() {
        let mesh = grid(32);
        for (map, least_max_mu) in [
            (AnalyticMap::Bump, 0.4),
            (AnalyticMap::Quadratic, 0.3),
            (AnalyticMap::Distorted, 0.7),
        ] {
            let f = map.apply(&mesh.source_points());
            assert_eq!(count_flipped(&mesh, &f), 0);
            let q = map_quality(&mesh, &f);
            eprintln!("{map:?}: max |mu| {:.3}", q.max_abs_mu);
            assert!(q.max_abs_mu > least_max_mu);
        }
    }

    #[test]
    fn names_parse() {
        for map in [
            AnalyticMap::Bump,
            AnalyticMap::Quadratic,
            AnalyticMap::Distorted,
        ] {
            assert_eq!(
                format!("{map:?}").to_lowercase().parse::<AnalyticMap>(),
                Ok(map)
            );
        }
        assert!("swirl".parse::<AnalyticMap>().is_err());
    }

    #[test]
    fn bump_fixes_zero_one_and_the_outside() {
        let m = AnalyticMap::Bump;
        assert_eq!(m.eval(C64::new(0.0, 0.0)), C64::new(0.0, 0.0));
        assert_eq!(m.eval(C64::new(1.0, 0.0)), C64::new(1.0, 0.0));
        assert_eq!(m.eval(C64::new(0.5, -0.8)), C64::new(0.5, -0.8));
    }
}
