//! Filling the Beltrami coefficient over the unknown faces from the known ones, on the face
//! graph of any mesh: harmonically, or by vectorial total variation (paper eq. 6).

use crate::InpaintError;
use bhf_mesh::{dual_edges, DirichletSolver, TriMesh, C64};
use serde::{Deserialize, Serialize};

/// How μ continues into the unknown faces.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum MuFill {
    /// Vectorial total variation: edges of μ survive, flat parts stay flat (the paper's choice).
    #[default]
    Tv,
    /// The smoothest fill: discrete harmonic on the face graph.
    Harmonic,
}

impl std::str::FromStr for MuFill {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "tv" => Ok(Self::Tv),
            "harmonic" => Ok(Self::Harmonic),
            _ => Err(format!("unknown mu fill '{s}' (known: tv, harmonic)")),
        }
    }
}

/// Iteratively reweighted least squares for the TV fill.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TvOptions {
    pub max_iterations: usize,
    /// Smoothing of `|μ_a − μ_b|` near 0, so the weights stay finite.
    pub epsilon: f64,
    /// Stop when no face's μ moves by more than this.
    pub tolerance: f64,
}

impl Default for TvOptions {
    fn default() -> Self {
        Self {
            max_iterations: 100,
            epsilon: 1e-4,
            tolerance: 1e-8,
        }
    }
}

/// μ on every face: `mu` where `known_face`, filled elsewhere by `fill`.
///
/// Minimizes over the unknown faces `Σ_{dual edges} w |μ_a − μ_b|` (TV) or
/// `Σ w |μ_a − μ_b|²` (harmonic), `w` = shared edge length / centroid distance. Each IRLS step
/// is a weighted harmonic problem, so every filled value is a convex combination of known
/// ones: `|μ|` stays below the largest known `|μ|`, hence below 1.
/// Inputs: `mu`, `known_face` (`F`). Errors if some unknown faces touch no known face.
pub fn fill_mu(
    mesh: &TriMesh,
    mu: &[C64],
    known_face: &[bool],
    fill: MuFill,
    tv: &TvOptions,
) -> Result<Vec<C64>, InpaintError> {
    let edges = dual_edges(mesh);
    let harmonic = DirichletSolver::new(&edges, known_face)?;
    let mut current = harmonic.solve(mu);
    if fill == MuFill::Harmonic {
        return Ok(current);
    }
    for _ in 0..tv.max_iterations {
        let reweighted: Vec<(usize, usize, f64)> = edges
            .iter()
            .map(|&(a, b, w)| {
                (
                    a,
                    b,
                    w / ((current[a] - current[b]).norm_sqr() + tv.epsilon * tv.epsilon).sqrt(),
                )
            })
            .collect();
        // Same graph, new weights: only the numeric factorization is redone.
        let next = harmonic.reweighted(&reweighted)?.solve(mu);
        let change = next
            .iter()
            .zip(&current)
            .map(|(a, b)| (a - b).norm())
            .fold(0.0, f64::max);
        current = next;
        if change < tv.tolerance {
            break;
        }
    }
    Ok(current)
}

#[cfg(test)]
mod tests {
    use super::*;
    use bhf_mesh::grid;

    /// Faces of the grid whose centroid has |x| < 0.5 are unknown.
    fn band(mesh: &TriMesh) -> Vec<bool> {
        (0..mesh.num_faces())
            .map(|t| (mesh.source_triangle(t).iter().sum::<C64>() / 3.0).re.abs() >= 0.5)
            .collect()
    }

    #[test]
    fn known_faces_keep_their_values_and_a_constant_fills_with_itself() {
        let mesh = grid(8);
        let known = band(&mesh);
        let mu = vec![C64::new(0.3, -0.2); mesh.num_faces()];
        for fill in [MuFill::Harmonic, MuFill::Tv] {
            let out = fill_mu(&mesh, &mu, &known, fill, &TvOptions::default()).unwrap();
            assert!(out.iter().all(|m| (m - mu[0]).norm() < 1e-12), "{fill:?}");
        }
    }

    #[test]
    fn fills_stay_inside_the_range_of_the_known_values() {
        let mesh = grid(12);
        let known = band(&mesh);
        let mu: Vec<C64> = (0..mesh.num_faces())
            .map(|t| {
                let c = mesh.source_triangle(t).iter().sum::<C64>() / 3.0;
                if c.re < 0.0 {
                    C64::new(0.6, 0.1)
                } else {
                    C64::new(-0.2, 0.5)
                }
            })
            .collect();
        for fill in [MuFill::Harmonic, MuFill::Tv] {
            let out = fill_mu(&mesh, &mu, &known, fill, &TvOptions::default()).unwrap();
            for t in 0..mesh.num_faces() {
                if known[t] {
                    assert_eq!(out[t], mu[t]);
                } else {
                    assert!(out[t].norm() <= 0.6f64.hypot(0.1) + 1e-12);
                }
            }
        }
    }

    #[test]
    fn tv_fill_has_less_total_variation_than_the_harmonic_fill() {
        // Known outside a disk, with a jump along x = 0: the TV fill continues the jump as an
        // edge, the harmonic fill smears it.
        let mesh = grid(16);
        let centroid = |t: usize| mesh.source_triangle(t).iter().sum::<C64>() / 3.0;
        let known: Vec<bool> = (0..mesh.num_faces())
            .map(|t| centroid(t).norm() > 0.6)
            .collect();
        let mu: Vec<C64> = (0..mesh.num_faces())
            .map(|t| C64::new(if centroid(t).re < 0.0 { 0.5 } else { -0.1 }, 0.0))
            .collect();
        let tv_energy = |m: &[C64]| -> f64 {
            dual_edges(&mesh)
                .iter()
                .map(|&(a, b, w)| w * (m[a] - m[b]).norm())
                .sum()
        };
        let harmonic =
            fill_mu(&mesh, &mu, &known, MuFill::Harmonic, &TvOptions::default()).unwrap();
        let tv = fill_mu(&mesh, &mu, &known, MuFill::Tv, &TvOptions::default()).unwrap();
        let (e_tv, e_h) = (tv_energy(&tv), tv_energy(&harmonic));
        assert!(e_tv < 0.95 * e_h, "TV {e_tv} vs harmonic {e_h}");
    }
}
