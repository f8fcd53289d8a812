//! Restoring `f = f0` on the known vertices without folding a face, and the extensions of
//! known-vertex values into the unknown region that it and the projected flow step use.

use crate::InpaintError;
use bhf_flow::fold_threshold;
use bhf_mesh::{
    beltrami_coefficients, beltrami_pattern, cotan_weights, DirichletPattern, DirichletSolver,
    LinearBeltramiSolver, TriMesh, C64,
};
use std::sync::Arc;

/// Extends values given on the known vertices into the unknown ones, either harmonically (the
/// factorization is computed once) or by the linear Beltrami solver of a map's own μ, which
/// perturbs that μ far less: adding to `f` a correction that solves `f`'s own Beltrami system
/// keeps `f` close to quasiconformal with the same coefficient.
pub struct Restorer {
    solver: DirichletSolver,
    /// The linear Beltrami system's pattern and symbolic factorization, built once: each
    /// extension only factors it numerically with a map's μ.
    beltrami: Option<Arc<DirichletPattern>>,
    known: Vec<bool>,
}

impl Restorer {
    /// `known`: `V` flags. The Laplacian uses the cotangent weights of the source mesh, clamped
    /// at 0 so that the extension obeys a maximum principle on non-Delaunay meshes.
    pub fn new(mesh: &TriMesh, known: &[bool]) -> Result<Self, InpaintError> {
        let edges: Vec<(usize, usize, f64)> = mesh
            .topology()
            .edges()
            .iter()
            .zip(cotan_weights(mesh))
            .map(|(&[a, b], w)| (a, b, w.max(0.0)))
            .collect();
        Ok(Self {
            solver: DirichletSolver::new(&edges, known)?,
            beltrami: beltrami_pattern(mesh, known).ok(),
            known: known.to_vec(),
        })
    }

    /// The harmonic extension of `values` from the known vertices (`V` in and out).
    pub fn extend(&self, values: &[C64]) -> Vec<C64> {
        self.solver.solve(values)
    }

    /// The extension of `values` from the known vertices by the linear Beltrami solver of
    /// `μ(f)` (`f`: a diffeomorphism, `V`); the harmonic one if that system is not positive
    /// definite.
    pub fn extend_along(&self, mesh: &TriMesh, f: &[C64], values: &[C64]) -> Vec<C64> {
        let mu = beltrami_coefficients(mesh, f);
        match self
            .beltrami
            .as_ref()
            .map(|pattern| LinearBeltramiSolver::with_pattern(pattern, mesh, &mu))
        {
            Some(Ok(solver)) => solver.solve(values),
            _ => self.extend(values),
        }
    }

    /// Moves `f` (`V`, a diffeomorphism) toward `f0` on the known vertices: by the whole
    /// correction when half the first folding fraction is at least 1 (then `f = f0` there
    /// exactly, bit for bit), else by that half. Returns the fraction used, in `(0, 1]`.
    pub fn restore(&self, mesh: &TriMesh, f: &mut [C64], f0: &[C64]) -> f64 {
        let delta: Vec<C64> = f0.iter().zip(f.iter()).map(|(a, b)| a - b).collect();
        let correction = self.extend_along(mesh, f, &self.on_known(&delta));
        let fraction = (0.5 * fold_threshold(mesh, f, &correction)).min(1.0);
        for (v, value) in f.iter_mut().enumerate() {
            *value = if fraction == 1.0 && self.known[v] {
                f0[v]
            } else {
                *value + fraction * correction[v]
            };
        }
        fraction
    }

    /// `values` on the known vertices, 0 on the unknown ones.
    pub fn on_known(&self, values: &[C64]) -> Vec<C64> {
        values
            .iter()
            .zip(&self.known)
            .map(|(&v, &k)| if k { v } else { C64::new(0.0, 0.0) })
            .collect()
    }

    /// Largest `|f − f0|` over the known vertices.
    pub fn known_deviation(&self, f: &[C64], f0: &[C64]) -> f64 {
        (0..f.len())
            .filter(|&v| self.known[v])
            .map(|v| (f[v] - f0[v]).norm())
            .fold(0.0, f64::max)
    }
}
