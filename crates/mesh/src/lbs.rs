//! The linear Beltrami solver (`docs/method.md` §6; Lui, Lam, Wong, Gu 2013): the map with
//! a given Beltrami coefficient and given values on some vertices, from one sparse solve.

use crate::{DirichletError, DirichletPattern, DirichletSolver, TriMesh, C64};
use std::sync::Arc;

/// The P1 stiffness of `∇·(A_μ ∇u)` as graph weights `(a, b, −K_ab)`, one entry per edge of
/// the mesh (the sum over the faces on either side), in the topology's edge order: half the
/// entries of one per face side, which on a large mesh is tens of MB in each solver.
///
/// `A_μ = 1/(1−|μ|²) [[(ρ−1)²+τ², −2τ], [−2τ, (1+ρ)²+τ²]]` for `μ = ρ + iτ` (in each face's
/// source frame); with `μ = 0` these are the cotangent weights. `mu`: `F` values, `|μ| < 1`.
pub fn beltrami_weights(mesh: &TriMesh, mu: &[C64]) -> Vec<(usize, usize, f64)> {
    mesh.topology()
        .edges()
        .iter()
        .zip(beltrami_stiffness(mesh, mu))
        .map(|(&[a, b], w)| (a, b, w))
        .collect()
}

/// The entries of [`beltrami_weights`] whose edge has an end flagged in `free` (`V`), in the
/// same order and with the same bits, from the faces around those vertices only: a local
/// rebuild of a large mesh then costs what its region does.
pub fn beltrami_weights_around(
    mesh: &TriMesh,
    mu: &[C64],
    free: &[bool],
) -> Vec<(usize, usize, f64)> {
    assert_eq!(free.len(), mesh.num_vertices(), "one flag per vertex");
    let faces = (0..mesh.num_faces()).filter(|&t| mesh.faces()[t].iter().any(|&v| free[v]));
    let weights = stiffness_of(mesh, mu, faces);
    mesh.topology()
        .edges()
        .iter()
        .zip(weights)
        .filter(|(&[a, b], _)| free[a] || free[b])
        .map(|(&[a, b], w)| (a, b, w))
        .collect()
}

/// The weights of [`beltrami_weights`] alone, in the topology's edge order.
fn beltrami_stiffness(mesh: &TriMesh, mu: &[C64]) -> Vec<f64> {
    stiffness_of(mesh, mu, 0..mesh.num_faces())
}

/// The per-edge sums of the stiffness of `faces` (ascending, so that each edge adds its faces
/// in the same order whichever faces are listed), 0 on edges of no listed face.
fn stiffness_of(mesh: &TriMesh, mu: &[C64], faces: impl Iterator<Item = usize>) -> Vec<f64> {
    assert_eq!(mu.len(), mesh.num_faces(), "one μ per face");
    let face_edges = mesh.topology().face_edges();
    let mut weights = vec![0.0; mesh.topology().edges().len()];
    for t in faces {
        let z = mesh.source_triangle(t);
        let area = mesh.face_areas()[t];
        // ∇φ_i = rot90(z_{i+2} − z_{i+1}) / (2 area), for the counter-clockwise source triangle.
        let grad = [0, 1, 2].map(|i| {
            let e = z[(i + 2) % 3] - z[(i + 1) % 3];
            [-e.im / (2.0 * area), e.re / (2.0 * area)]
        });
        let (rho, tau) = (mu[t].re, mu[t].im);
        let s = 1.0 / (1.0 - mu[t].norm_sqr());
        let a = [
            [s * ((rho - 1.0).powi(2) + tau * tau), -2.0 * s * tau],
            [-2.0 * s * tau, s * ((1.0 + rho).powi(2) + tau * tau)],
        ];
        for i in 0..3 {
            let j = (i + 1) % 3;
            let (gi, gj) = (grad[i], grad[j]);
            let k = area
                * (gi[0] * (a[0][0] * gj[0] + a[0][1] * gj[1])
                    + gi[1] * (a[1][0] * gj[0] + a[1][1] * gj[1]));
            // Side i runs face[i] → face[j]; A_μ is symmetric, so K_ij = K_ji.
            weights[face_edges[t][i]] -= k;
        }
    }
    weights
}

/// The pattern of the linear Beltrami system of `mesh` with the vertices flagged `fixed` (`V`)
/// given, the same for every μ: held instead of a solver, it costs no numeric factor.
pub fn beltrami_pattern(
    mesh: &TriMesh,
    fixed: &[bool],
) -> Result<Arc<DirichletPattern>, DirichletError> {
    DirichletPattern::new(mesh.topology().edges(), fixed).map(Arc::new)
}

/// Solves `∇·(A_μ ∇u) = ∇·(A_μ ∇v) = 0` for `f = u + iv` on the free vertices, with the values
/// of the fixed vertices given; the factorization is reused across right-hand sides.
pub struct LinearBeltramiSolver {
    solver: DirichletSolver,
}

impl LinearBeltramiSolver {
    /// `mu`: `F` values (`|μ| < 1`); `fixed`: `V` flags.
    pub fn new(mesh: &TriMesh, mu: &[C64], fixed: &[bool]) -> Result<Self, DirichletError> {
        // The pattern needs only the graph: it is analysed while the weights are computed.
        let (weights, pattern) = rayon::join(
            || beltrami_stiffness(mesh, mu),
            || beltrami_pattern(mesh, fixed),
        );
        Ok(Self {
            solver: DirichletSolver::with_pattern(pattern?, &weights)?,
        })
    }

    /// The solver of `mesh` with coefficient `mu` (`F`) on `pattern`, the
    /// [`beltrami_pattern`] of the same mesh: only the numeric factorization is done.
    pub fn with_pattern(
        pattern: &Arc<DirichletPattern>,
        mesh: &TriMesh,
        mu: &[C64],
    ) -> Result<Self, DirichletError> {
        Ok(Self {
            solver: DirichletSolver::with_pattern(
                Arc::clone(pattern),
                &beltrami_stiffness(mesh, mu),
            )?,
        })
    }

    /// The solver of the same mesh and fixed vertices for another coefficient `mu` (`F`):
    /// only the numeric factorization is redone.
    pub fn with_mu(&self, mesh: &TriMesh, mu: &[C64]) -> Result<Self, DirichletError> {
        Ok(Self {
            solver: self.solver.reweighted(&beltrami_weights(mesh, mu))?,
        })
    }

    /// [`LinearBeltramiSolver::with_mu`] in place of this solver, holding one numeric
    /// factorization at a time.
    pub fn into_mu(self, mesh: &TriMesh, mu: &[C64]) -> Result<Self, DirichletError> {
        Ok(Self {
            solver: self.solver.into_reweighted(&beltrami_weights(mesh, mu))?,
        })
    }

    /// [`DirichletSolver::solve_with_sources`] of this system: `sources` (`V`) added to the
    /// free vertices' right-hand side.
    pub fn solve_with_sources(&self, values: &[C64], sources: &[C64]) -> Vec<C64> {
        self.solver.solve_with_sources(values, Some(sources))
    }

    /// The map: `values` on the fixed vertices (`V`, others ignored), solved elsewhere.
    pub fn solve(&self, values: &[C64]) -> Vec<C64> {
        self.solver.solve(values)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{beltrami_coefficients, cotan_weights, grid, AnalyticMap};

    #[test]
    fn zero_mu_gives_the_cotangent_weights() {
        let mesh = grid(3);
        let mut summed = std::collections::HashMap::new();
        for (a, b, w) in beltrami_weights(&mesh, &vec![C64::new(0.0, 0.0); mesh.num_faces()]) {
            *summed.entry([a.min(b), a.max(b)]).or_insert(0.0) += w;
        }
        for (edge, w) in mesh.topology().edges().iter().zip(cotan_weights(&mesh)) {
            assert!((summed[edge] - w).abs() < 1e-13);
        }
    }

    #[test]
    fn weights_around_some_vertices_are_the_full_ones_restricted() {
        let mesh = grid(12);
        let truth = AnalyticMap::Distorted.apply(&mesh.source_points());
        let mu = beltrami_coefficients(&mesh, &truth);
        let free: Vec<bool> = (0..mesh.num_vertices()).map(|v| v % 7 == 3).collect();
        let full: Vec<_> = beltrami_weights(&mesh, &mu)
            .into_iter()
            .filter(|&(a, b, _)| free[a] || free[b])
            .collect();
        let around = beltrami_weights_around(&mesh, &mu, &free);
        assert!(!around.is_empty());
        assert_eq!(around.len(), full.len());
        for (x, y) in around.iter().zip(&full) {
            assert_eq!((x.0, x.1, x.2.to_bits()), (y.0, y.1, y.2.to_bits()));
        }
    }

    #[test]
    fn a_pl_map_is_reproduced_exactly_from_its_mu_and_boundary_values() {
        // The discrete equations hold exactly for a PL map with its own per-face μ.
        let mesh = grid(16);
        for map in [AnalyticMap::Distorted, AnalyticMap::Quadratic] {
            let truth = map.apply(&mesh.source_points());
            let mu = beltrami_coefficients(&mesh, &truth);
            let boundary = mesh.topology().boundary_vertex_mask();
            let f = LinearBeltramiSolver::new(&mesh, &mu, &boundary)
                .unwrap()
                .solve(&truth);
            let err = f
                .iter()
                .zip(&truth)
                .map(|(a, b)| (a - b).norm())
                .fold(0.0, f64::max);
            assert!(err < 1e-11, "{map:?}: max error {err:e}");
        }
    }
}
