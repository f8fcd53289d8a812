//! Dirichlet problems of a weighted graph Laplacian: harmonic extension on mesh vertices,
//! harmonic and reweighted (TV) fills on the face graph.

use crate::C64;
use faer::linalg::solvers::Solve;
use faer::sparse::linalg::solvers::{Llt, SymbolicLlt};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMat};
use faer::{Mat, Side};
use std::sync::Arc;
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
/// factorization of the free block is computed once and reused for every right-hand side;
/// [`DirichletSolver::reweighted`] refactors new weights on the same graph without redoing
/// the ordering and the symbolic analysis.
pub struct DirichletSolver {
    /// Per node: its index among the free nodes, or `None` if fixed.
    free_index: Vec<Option<usize>>,
    /// Per free node, its couplings `(fixed node, weight)`.
    boundary: Vec<Vec<(usize, f64)>>,
    pattern: Arc<Pattern>,
    llt: Llt<usize, f64>,
}

/// What depends on the graph but not on its weights: the free block's sparsity, where each
/// edge's weight lands in it, and the symbolic factorization.
struct Pattern {
    edges: Vec<[usize; 2]>,
    matrix: SymbolicSparseColMat<usize>,
    /// Per edge: the stored entries it adds `+w` to (diagonals of its free ends) and `−w` to
    /// (the two off-diagonal entries when both ends are free); [`NO_SLOT`] where there is none.
    /// Plain indices, not `Option`s: half the memory, which on a large mesh is tens of MB.
    plus: Vec<[usize; 2]>,
    minus: Vec<[usize; 2]>,
    symbolic: SymbolicLlt<usize>,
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
        check_weights(edges)?;
        let pattern = Arc::new(Pattern::new(edges, &free_index, count)?);
        Self::factor(free_index, pattern, edges)
    }

    /// The solver of the same graph and fixed nodes with new weights: `edges` must list the
    /// same `(a, b)` pairs in the same order as the ones this solver was built from.
    pub fn reweighted(&self, edges: &[(usize, usize, f64)]) -> Result<Self, DirichletError> {
        self.check_same_graph(edges)?;
        Self::factor(self.free_index.clone(), Arc::clone(&self.pattern), edges)
    }

    /// [`DirichletSolver::reweighted`] in place of this solver: its numeric factorization is
    /// freed before the new one is made, so only one is ever held (on a large mesh each is
    /// hundreds of MB).
    pub fn into_reweighted(self, edges: &[(usize, usize, f64)]) -> Result<Self, DirichletError> {
        self.check_same_graph(edges)?;
        let Self {
            free_index,
            pattern,
            llt,
            ..
        } = self;
        drop(llt);
        Self::factor(free_index, pattern, edges)
    }

    fn check_same_graph(&self, edges: &[(usize, usize, f64)]) -> Result<(), DirichletError> {
        assert!(
            edges.len() == self.pattern.edges.len()
                && edges
                    .iter()
                    .zip(&self.pattern.edges)
                    .all(|(&(a, b, _), &[pa, pb])| (a, b) == (pa, pb)),
            "reweighted needs the edges the solver was built from"
        );
        check_weights(edges)
    }

    /// The numeric factorization of the free block with the weights of `edges`.
    fn factor(
        free_index: Vec<Option<usize>>,
        pattern: Arc<Pattern>,
        edges: &[(usize, usize, f64)],
    ) -> Result<Self, DirichletError> {
        let mut values = vec![0.0; pattern.matrix.compute_nnz()];
        let mut boundary = vec![Vec::new(); count_free(&free_index)];
        for (e, &(a, b, w)) in edges.iter().enumerate() {
            for &slot in pattern.plus[e].iter().filter(|&&s| s != NO_SLOT) {
                values[slot] += w;
            }
            for &slot in pattern.minus[e].iter().filter(|&&s| s != NO_SLOT) {
                values[slot] -= w;
            }
            for (i, j) in [(a, b), (b, a)] {
                if let (Some(fi), None) = (free_index[i], free_index[j]) {
                    boundary[fi].push((j, w));
                }
            }
        }
        let matrix = SparseColMatRef::new(pattern.matrix.as_ref(), &values);
        let llt = Llt::try_new_with_symbolic(pattern.symbolic.clone(), matrix, Side::Lower)
            .map_err(|_| DirichletError::Singular)?;
        Ok(Self {
            free_index,
            boundary,
            pattern,
            llt,
        })
    }

    /// The solution: `values` at the fixed nodes (`N`, other entries ignored) extended to
    /// the free nodes. Returns all `N` values, fixed ones copied.
    pub fn solve(&self, values: &[C64]) -> Vec<C64> {
        self.solve_with_sources(values, None)
    }

    /// The minimizer of `Σ_e w_e |x_a − x_b|² − 2 Re Σ_i conj(s_i) x_i` over the free nodes:
    /// [`DirichletSolver::solve`] with `sources` (`N`, fixed nodes' entries ignored) added to
    /// the right-hand side, `L_ff x_f = s_f − L_fk x_k`.
    pub fn solve_with_sources(&self, values: &[C64], sources: Option<&[C64]>) -> Vec<C64> {
        let mut rhs = Mat::<f64>::zeros(self.boundary.len(), 2);
        for (fi, couplings) in self.boundary.iter().enumerate() {
            let s: C64 = couplings.iter().map(|&(j, w)| w * values[j]).sum();
            rhs[(fi, 0)] = s.re;
            rhs[(fi, 1)] = s.im;
        }
        if let Some(sources) = sources {
            for (node, fi) in self.free_index.iter().enumerate() {
                if let Some(fi) = *fi {
                    rhs[(fi, 0)] += sources[node].re;
                    rhs[(fi, 1)] += sources[node].im;
                }
            }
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

fn check_weights(edges: &[(usize, usize, f64)]) -> Result<(), DirichletError> {
    match edges.iter().position(|e| !e.2.is_finite()) {
        Some(e) => Err(DirichletError::BadWeight(e, edges[e].2)),
        None => Ok(()),
    }
}

fn count_free(free_index: &[Option<usize>]) -> usize {
    free_index.iter().filter(|f| f.is_some()).count()
}

/// No stored entry.
const NO_SLOT: usize = usize::MAX;

impl Pattern {
    fn new(
        edges: &[(usize, usize, f64)],
        free_index: &[Option<usize>],
        count: usize,
    ) -> Result<Self, DirichletError> {
        // Assembled once with unit entries, only for the layout: sprs sorts and merges.
        let mut triplets = sprs::TriMat::new((count, count));
        for fi in 0..count {
            triplets.add_triplet(fi, fi, 1.0);
        }
        for &(a, b, _) in edges {
            if let (Some(fa), Some(fb)) = (free_index[a], free_index[b]) {
                triplets.add_triplet(fa, fb, 1.0);
                triplets.add_triplet(fb, fa, 1.0);
            }
        }
        let csc: sprs::CsMat<f64> = triplets.to_csc();
        let slot = |i: usize, j: usize| csc.nnz_index(i, j).map_or(NO_SLOT, |n| n.0);
        let diagonal = |f: Option<usize>| f.map_or(NO_SLOT, |f| slot(f, f));
        let (mut plus, mut minus) = (Vec::with_capacity(edges.len()), Vec::new());
        for &(a, b, _) in edges {
            let (fa, fb) = (free_index[a], free_index[b]);
            plus.push([diagonal(fa), diagonal(fb)]);
            minus.push(match (fa, fb) {
                (Some(fa), Some(fb)) => [slot(fa, fb), slot(fb, fa)],
                _ => [NO_SLOT; 2],
            });
        }
        let matrix = SymbolicSparseColMat::new_checked(
            count,
            count,
            csc.indptr().to_owned().into_raw_storage(),
            None,
            csc.indices().to_vec(),
        );
        let symbolic = SymbolicLlt::try_new(matrix.as_ref(), Side::Lower)
            .map_err(|_| DirichletError::Singular)?;
        Ok(Self {
            edges: edges.iter().map(|&(a, b, _)| [a, b]).collect(),
            matrix,
            plus,
            minus,
            symbolic,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reweighting_equals_building_anew() {
        // A 3 × 3 grid graph, corners fixed; new weights on the same edges.
        let node = |i: usize, j: usize| 3 * j + i;
        let mut edges = Vec::new();
        for j in 0..3 {
            for i in 0..3 {
                if i < 2 {
                    edges.push((node(i, j), node(i + 1, j), 1.0 + 0.1 * (i + j) as f64));
                }
                if j < 2 {
                    edges.push((node(i, j), node(i, j + 1), 2.0 - 0.2 * i as f64));
                }
            }
        }
        let fixed: Vec<bool> = (0..9).map(|v| [0, 2, 6, 8].contains(&v)).collect();
        let values: Vec<C64> = (0..9).map(|v| C64::new(v as f64, (v * v) as f64)).collect();
        let first = DirichletSolver::new(&edges, &fixed).unwrap();
        let heavier: Vec<_> = edges
            .iter()
            .map(|&(a, b, w)| (a, b, w * (1.0 + a as f64)))
            .collect();
        let reused = first.reweighted(&heavier).unwrap().solve(&values);
        let fresh = DirichletSolver::new(&heavier, &fixed)
            .unwrap()
            .solve(&values);
        for (r, f) in reused.iter().zip(&fresh) {
            assert!((r - f).norm() < 1e-13, "{r} vs {f}");
        }
        assert!(
            (reused[4] - first.solve(&values)[4]).norm() > 1e-3,
            "the weights matter"
        );
        let in_place = first
            .reweighted(&edges)
            .unwrap()
            .into_reweighted(&heavier)
            .unwrap();
        assert_eq!(
            in_place.solve(&values),
            reused,
            "in place or not, the same bits"
        );
        let bad: Vec<_> = edges.iter().map(|&(a, b, _)| (a, b, f64::NAN)).collect();
        assert!(matches!(
            first.reweighted(&bad),
            Err(DirichletError::BadWeight(0, _))
        ));
    }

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
