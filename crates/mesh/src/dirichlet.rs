//! Dirichlet problems of a weighted graph Laplacian: harmonic extension on mesh vertices,
//! harmonic and reweighted (TV) fills on the face graph.

use crate::C64;
use faer::linalg::solvers::Solve;
use faer::sparse::{SparseColMat, SymbolicSparseColMat};
use faer::{Mat, Side};
use thiserror::Error;

/// Why a Dirichlet problem has no unique solution.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum DirichletError {
    #[error("no node is fixed: the Dirichlet problem needs boundary values")]
    NothingFixed,
    #[error("edge {0} has a non-finite weight {1}")]
    BadWeight(usize, f64),
    #[error("the system is not positive definite (free nodes cut off from every fixed node, or weights too negative)")]
    Singular,
}

/// Minimizes `Σ_e w_e |x_a − x_b|²` over the free nodes with the fixed nodes' values given,
/// i.e. solves the weighted Laplace equation at every free node. The sparse Cholesky
/// factorization of the free block is computed once and reused for every right-hand side.
pub struct DirichletSolver {
    /// Per node: its index among the free nodes, or `None` if fixed.
    free_index: Vec<Option<usize>>,
    /// Per free node, its couplings `(fixed node, weight)`.
    boundary: Vec<Vec<(usize, f64)>>,
    llt: faer::sparse::linalg::solvers::Llt<usize, f64>,
}

impl DirichletSolver {
    /// `edges` are `(a, b, w)` over nodes `0..fixed.len()`; `fixed` flags the nodes with given
    /// values. Weights may be negative (cotangent and Beltrami stiffness weights are) as long
    /// as the free block stays positive definite; otherwise the error is `Singular`.
    pub fn new(edges: &[(usize, usize, f64)], fixed: &[bool]) -> Result<Self, DirichletError> {
        if !fixed.iter().any(|&f| f) {
            return Err(DirichletError::NothingFixed);
        }
        let mut free_index = vec![None; fixed.len()];
        let mut count = 0;
        for (node, &is_fixed) in fixed.iter().enumerate() {
            if !is_fixed {
                free_index[node] = Some(count);
                count += 1;
            }
        }
        let mut matrix = sprs::TriMat::new((count, count));
        let mut boundary = vec![Vec::new(); count];
        for (e, &(a, b, w)) in edges.iter().enumerate() {
            if !w.is_finite() {
                return Err(DirichletError::BadWeight(e, w));
            }
            for (i, j) in [(a, b), (b, a)] {
                if let Some(fi) = free_index[i] {
                    matrix.add_triplet(fi, fi, w);
                    match free_index[j] {
                        Some(fj) => matrix.add_triplet(fi, fj, -w),
                        None => boundary[fi].push((j, w)),
                    }
                }
            }
        }
        let llt = cholesky(&matrix.to_csc())?;
        Ok(Self {
            free_index,
            boundary,
            llt,
        })
    }

    /// The solution: `values` at the fixed nodes (`N`, other entries ignored) extended to
    /// the free nodes. Returns all `N` values, fixed ones copied.
    pub fn solve(&self, values: &[C64]) -> Vec<C64> {
        let mut rhs = Mat::<f64>::zeros(self.boundary.len(), 2);
        for (fi, couplings) in self.boundary.iter().enumerate() {
            let s: C64 = couplings.iter().map(|&(j, w)| w * values[j]).sum();
            rhs[(fi, 0)] = s.re;
            rhs[(fi, 1)] = s.im;
        }
        let x = self.llt.solve(&rhs);
        let mut out = values.to_vec();
        for (node, fi) in self.free_index.iter().enumerate() {
            if let Some(fi) = *fi {
                out[node] = C64::new(x[(fi, 0)], x[(fi, 1)]);
            }
        }
        out
    }
}

fn cholesky(
    csc: &sprs::CsMat<f64>,
) -> Result<faer::sparse::linalg::solvers::Llt<usize, f64>, DirichletError> {
    let n = csc.rows();
    let (indptr, indices, data) = (
        csc.indptr().to_owned().into_raw_storage(),
        csc.indices(),
        csc.data(),
    );
    let symbolic = SymbolicSparseColMat::new_checked(n, n, indptr, None, indices.to_vec());
    let matrix = SparseColMat::new(symbolic, data.to_vec());
    matrix
        .sp_cholesky(Side::Lower)
        .map_err(|_| DirichletError::Singular)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn path_graph_interpolates_linearly() {
        // 0 — 1 — 2 — 3 with the ends fixed at 0 and 3i: the middle gets i and 2i.
        let edges = [(0, 1, 1.0), (1, 2, 1.0), (2, 3, 1.0)];
        let solver = DirichletSolver::new(&edges, &[true, false, false, true]).unwrap();
        let x = solver.solve(&[
            C64::new(0.0, 0.0),
            C64::default(),
            C64::default(),
            C64::new(0.0, 3.0),
        ]);
        assert!((x[1] - C64::new(0.0, 1.0)).norm() < 1e-14);
        assert!((x[2] - C64::new(0.0, 2.0)).norm() < 1e-14);
    }

    #[test]
    fn weights_pull_toward_the_heavier_side() {
        // x1 = (4·0 + 1·5) / 5 = 1.
        let edges = [(0, 1, 4.0), (1, 2, 1.0)];
        let solver = DirichletSolver::new(&edges, &[true, false, true]).unwrap();
        let x = solver.solve(&[C64::new(0.0, 0.0), C64::default(), C64::new(5.0, 0.0)]);
        assert!((x[1] - C64::new(1.0, 0.0)).norm() < 1e-14);
    }

    #[test]
    fn disconnected_free_nodes_are_singular() {
        let edges = [(0, 1, 1.0), (2, 3, 1.0)];
        assert!(matches!(
            DirichletSolver::new(&edges, &[true, false, false, false]),
            Err(DirichletError::Singular)
        ));
        assert!(matches!(
            DirichletSolver::new(&edges, &[false; 4]),
            Err(DirichletError::NothingFixed)
        ));
    }
}
