//! Dirichlet problems of a weighted graph Laplacian: harmonic extension on mesh vertices,
//! harmonic and reweighted (TV) fills on the face graph.

use crate::separated::{SeparatedFactor, SeparatedPattern, SPLIT_MIN_NODES};
use crate::C64;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, LltRef, SymbolicCholesky,
    SymmetricOrdering,
};
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::{SparseColMatRef, SymbolicSparseColMat};
use faer::{get_global_parallelism, Conj, Mat, Side};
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
/// the ordering and the symbolic analysis, which a [`DirichletPattern`] holds.
pub struct DirichletSolver {
    pattern: Arc<DirichletPattern>,
    /// Per free node, its couplings `(fixed node, weight)`.
    boundary: Vec<Vec<(usize, f64)>>,
    factor: Factor,
}

/// A numeric factorization, of the kind the pattern's [`Ordering`] makes.
enum Factor {
    /// The Cholesky factor's values, laid out by the symbolic factorization.
    Whole(Vec<f64>),
    Separated(SeparatedFactor),
}

/// What a Dirichlet problem's solver needs of the graph and its fixed nodes but not of the
/// weights: the free block's sparsity, where each edge's weight lands in it, and the ordering
/// and symbolic factorization. Built once, it serves every weighting of the graph, and it can
/// be built while the weights are being computed.
pub struct DirichletPattern {
    /// Per node: its index among the free nodes, or `None` if fixed.
    free_index: Vec<Option<usize>>,
    free_count: usize,
    edges: Vec<[usize; 2]>,
    /// The number of stored entries of the free block (both triangles and the diagonal).
    stored: usize,
    /// Per edge: the stored entries it adds `+w` to (diagonals of its free ends) and `−w` to
    /// (the two off-diagonal entries when both ends are free); [`NO_SLOT`] where there is none.
    /// Plain indices, not `Option`s: half the memory, which on a large mesh is tens of MB.
    plus: Vec<[usize; 2]>,
    minus: Vec<[usize; 2]>,
    ordering: Ordering,
}

/// How the free block is factored: whole, or (from [`SPLIT_MIN_NODES`] free nodes) in two
/// halves side by side.
enum Ordering {
    Whole(Box<WholeBlock>),
    Separated(Box<SeparatedPattern>),
}

/// The free block's pattern and its symbolic factorization (AMD-ordered).
struct WholeBlock {
    matrix: SymbolicSparseColMat<usize>,
    symbolic: SymbolicCholesky<usize>,
}

impl DirichletSolver {
    /// `edges` are `(a, b, w)` over nodes `0..fixed.len()`; `fixed` flags the nodes with given
    /// values. Weights may be negative (cotangent and Beltrami stiffness weights are) as long
    /// as the free block stays positive definite; otherwise the error is `Singular`.
    pub fn new(edges: &[(usize, usize, f64)], fixed: &[bool]) -> Result<Self, DirichletError> {
        check_weights(edges)?;
        let pairs: Vec<[usize; 2]> = edges.iter().map(|&(a, b, _)| [a, b]).collect();
        let pattern = Arc::new(DirichletPattern::new(&pairs, fixed)?);
        Self::factor(pattern, edges.iter().map(|e| e.2))
    }

    /// The solver of `pattern`'s graph with `weights`, one per edge in the pattern's order.
    pub fn with_pattern(
        pattern: Arc<DirichletPattern>,
        weights: &[f64],
    ) -> Result<Self, DirichletError> {
        assert_eq!(weights.len(), pattern.edges.len(), "one weight per edge");
        if let Some(e) = weights.iter().position(|w| !w.is_finite()) {
            return Err(DirichletError::BadWeight(e, weights[e]));
        }
        Self::factor(pattern, weights.iter().copied())
    }

    /// The solver of the same graph and fixed nodes with new weights: `edges` must list the
    /// same `(a, b)` pairs in the same order as the ones this solver was built from.
    pub fn reweighted(&self, edges: &[(usize, usize, f64)]) -> Result<Self, DirichletError> {
        self.check_same_graph(edges)?;
        Self::factor(Arc::clone(&self.pattern), edges.iter().map(|e| e.2))
    }

    /// [`DirichletSolver::reweighted`] in place of this solver: its numeric factorization is
    /// freed before the new one is made, so only one is ever held (on a large mesh each is
    /// hundreds of MB).
    pub fn into_reweighted(self, edges: &[(usize, usize, f64)]) -> Result<Self, DirichletError> {
        self.check_same_graph(edges)?;
        let Self {
            pattern, factor, ..
        } = self;
        drop(factor);
        Self::factor(pattern, edges.iter().map(|e| e.2))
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

    /// The numeric factorization of the free block with `weights` (one per pattern edge).
    fn factor(
        pattern: Arc<DirichletPattern>,
        weights: impl Iterator<Item = f64>,
    ) -> Result<Self, DirichletError> {
        let free_index = &pattern.free_index;
        let mut values = vec![0.0; pattern.stored];
        let mut boundary = vec![Vec::new(); pattern.free_count];
        for (e, w) in weights.enumerate() {
            for &slot in pattern.plus[e].iter().filter(|&&s| s != NO_SLOT) {
                values[slot] += w;
            }
            for &slot in pattern.minus[e].iter().filter(|&&s| s != NO_SLOT) {
                values[slot] -= w;
            }
            let [a, b] = pattern.edges[e];
            for (i, j) in [(a, b), (b, a)] {
                if let (Some(fi), None) = (free_index[i], free_index[j]) {
                    boundary[fi].push((j, w));
                }
            }
        }
        if pattern.ordering.factor_len() >= TRIM_FROM_FACTOR_VALUES {
            return_free_heap();
        }
        let factor = match &pattern.ordering {
            Ordering::Whole(block) => {
                Factor::Whole(factor_whole(&block.matrix, &block.symbolic, &values)?)
            }
            Ordering::Separated(split) => Factor::Separated(split.factor(&values)?),
        };
        Ok(Self {
            pattern,
            boundary,
            factor,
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
        let free_index = &self.pattern.free_index;
        let mut rhs = Mat::<f64>::zeros(self.boundary.len(), 2);
        for (fi, couplings) in self.boundary.iter().enumerate() {
            let s: C64 = couplings.iter().map(|&(j, w)| w * values[j]).sum();
            rhs[(fi, 0)] = s.re;
            rhs[(fi, 1)] = s.im;
        }
        if let Some(sources) = sources {
            for (node, fi) in free_index.iter().enumerate() {
                if let Some(fi) = *fi {
                    rhs[(fi, 0)] += sources[node].re;
                    rhs[(fi, 1)] += sources[node].im;
                }
            }
        }
        match (&self.pattern.ordering, &self.factor) {
            (Ordering::Whole(block), Factor::Whole(factor)) => {
                let symbolic = &block.symbolic;
                let par = get_global_parallelism();
                let mut scratch = MemBuffer::new(symbolic.solve_in_place_scratch::<f64>(2, par));
                LltRef::new(symbolic, factor).solve_in_place_with_conj(
                    Conj::No,
                    rhs.as_mut(),
                    par,
                    MemStack::new(&mut scratch),
                );
            }
            (Ordering::Separated(split), Factor::Separated(factor)) => {
                split.solve_in_place(factor, rhs.as_mut());
            }
            _ => unreachable!("a factor is made by its pattern's ordering"),
        }
        let mut out = values.to_vec();
        for (node, fi) in free_index.iter().enumerate() {
            if let Some(fi) = *fi {
                out[node] = C64::new(rhs[(fi, 0)], rhs[(fi, 1)]);
            }
        }
        out
    }
}

impl Ordering {
    /// The number of values of the Cholesky factor.
    fn factor_len(&self) -> usize {
        match self {
            Ordering::Whole(block) => block.symbolic.len_val(),
            Ordering::Separated(split) => split.factor_len(),
        }
    }
}

/// Factor values (8 bytes each) from which [`return_free_heap`] runs first: the 158,857-vertex
/// flattening's factor has 14 million.
const TRIM_FROM_FACTOR_VALUES: usize = 4_000_000;

/// Hands the heap's free pages back to the system. A large factorization is the job's peak,
/// and its factor is mapped afresh, so it cannot reuse the holes the pattern's temporaries
/// left in the heap: at 160k vertices this lowered the peak by 20–25 MB (354 → 331 MB on one
/// thread, 375 → 354 MB on two) at no measurable cost.
fn return_free_heap() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: malloc_trim only returns free memory to the system.
    unsafe {
        libc::malloc_trim(0);
    }
}

/// The numeric factor of the block `pattern` with stored `values`, ordered by `symbolic`.
fn factor_whole(
    pattern: &SymbolicSparseColMat<usize>,
    symbolic: &SymbolicCholesky<usize>,
    values: &[f64],
) -> Result<Vec<f64>, DirichletError> {
    let matrix = SparseColMatRef::new(pattern.as_ref(), values);
    let mut factor = vec![0.0; symbolic.len_val()];
    let par = get_global_parallelism();
    let mut scratch =
        MemBuffer::new(symbolic.factorize_numeric_llt_scratch::<f64>(par, Default::default()));
    symbolic
        .factorize_numeric_llt(
            &mut factor,
            matrix,
            Side::Lower,
            Default::default(),
            par,
            MemStack::new(&mut scratch),
            Default::default(),
        )
        .map_err(|_| DirichletError::Singular)?;
    Ok(factor)
}

fn check_weights(edges: &[(usize, usize, f64)]) -> Result<(), DirichletError> {
    match edges.iter().position(|e| !e.2.is_finite()) {
        Some(e) => Err(DirichletError::BadWeight(e, edges[e].2)),
        None => Ok(()),
    }
}

/// faer factors supernodally when its flop count per factor entry exceeds 40 × this. With its
/// default of 1, the 40k-vertex region of a 160k-vertex hemisphere's subproblem stays
/// simplicial, and its landmark matching takes 0.63 s instead of 0.46 s; below 0.5 the small
/// systems (a 10k-vertex hemisphere's) go supernodal too and get slower.
const SUPERNODAL_THRESHOLD: SupernodalThreshold = SupernodalThreshold(0.5);

/// No stored entry.
const NO_SLOT: usize = usize::MAX;

impl DirichletPattern {
    /// The pattern of the graph `edges` (pairs of nodes `0..fixed.len()`, each once) with the
    /// nodes flagged in `fixed` given. Errors: nothing fixed; a free block that cannot be
    /// factored.
    pub fn new(edges: &[[usize; 2]], fixed: &[bool]) -> Result<Self, DirichletError> {
        Self::split_from(edges, fixed, SPLIT_MIN_NODES)
    }

    /// [`DirichletPattern::new`], split in halves from `split_min` free nodes.
    fn split_from(
        edges: &[[usize; 2]],
        fixed: &[bool],
        split_min: usize,
    ) -> Result<Self, DirichletError> {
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
        let csc = free_block_layout(edges, &free_index, count);
        let matrix = SymbolicSparseColMat::new_checked(
            count,
            count,
            csc.indptr().to_owned().into_raw_storage(),
            None,
            csc.indices().to_vec(),
        );
        // The ordering and the slot lookups are independent: on a large graph each is a
        // sizeable share of the setup. The lookups go first on this thread, so that the
        // ordering's halves are the tasks another thread finds when it comes free.
        let stored = matrix.compute_nnz();
        let ((plus, minus), ordering) = rayon::join(
            || slots(&csc, edges, &free_index),
            || ordering(matrix, split_min),
        );
        Ok(Self {
            free_index,
            free_count: count,
            edges: edges.to_vec(),
            stored,
            plus,
            minus,
            ordering: ordering?,
        })
    }

    /// The number of edges, the length of the weights [`DirichletSolver::with_pattern`] takes.
    pub fn num_edges(&self) -> usize {
        self.edges.len()
    }
}

/// The free block's [`Ordering`]: separated from `split_min` nodes when its graph splits
/// (the whole pattern is then no longer needed).
fn ordering(
    matrix: SymbolicSparseColMat<usize>,
    split_min: usize,
) -> Result<Ordering, DirichletError> {
    if matrix.nrows() >= split_min {
        if let Some(split) = SeparatedPattern::new(&matrix) {
            return split.map(|s| Ordering::Separated(Box::new(s)));
        }
    }
    let symbolic = symbolic_cholesky(&matrix)?;
    Ok(Ordering::Whole(Box::new(WholeBlock { matrix, symbolic })))
}

fn symbolic_cholesky(
    matrix: &SymbolicSparseColMat<usize>,
) -> Result<SymbolicCholesky<usize>, DirichletError> {
    let params = CholeskySymbolicParams {
        supernodal_flop_ratio_threshold: SUPERNODAL_THRESHOLD,
        ..Default::default()
    };
    factorize_symbolic_cholesky(matrix.as_ref(), Side::Lower, SymmetricOrdering::Amd, params)
        .map_err(|_| DirichletError::Singular)
}

/// The free block's layout as an sprs matrix (unit entries): per free node's column, itself
/// and its free neighbours, sorted, each once. Counted and placed straight from the edges:
/// sprs's triplet conversion sorts all the entries and took 0.11 s of the 160k-vertex
/// flattening's critical path; this takes a tenth of that.
fn free_block_layout(
    edges: &[[usize; 2]],
    free_index: &[Option<usize>],
    count: usize,
) -> sprs::CsMat<u8> {
    let free_pairs = || {
        edges
            .iter()
            .filter_map(|&[a, b]| Some((free_index[a]?, free_index[b]?)))
    };
    let mut indptr = vec![0usize; count + 1];
    for (fa, fb) in free_pairs() {
        indptr[fa + 1] += 1;
        indptr[fb + 1] += 1;
    }
    for j in 0..count {
        indptr[j + 1] += indptr[j] + 1;
    }
    let mut next: Vec<usize> = indptr[..count].to_vec();
    let mut indices = vec![0usize; indptr[count]];
    for (j, at) in next.iter_mut().enumerate() {
        indices[*at] = j;
        *at += 1;
    }
    for (fa, fb) in free_pairs() {
        indices[next[fa]] = fb;
        next[fa] += 1;
        indices[next[fb]] = fa;
        next[fb] += 1;
    }
    // Sorted, and an edge listed twice kept once (the columns close up behind).
    let mut kept = 0;
    let mut start = 0;
    for j in 0..count {
        let end = indptr[j + 1];
        indices[start..end].sort_unstable();
        let column_start = kept;
        for k in start..end {
            if kept == column_start || indices[kept - 1] != indices[k] {
                indices[kept] = indices[k];
                kept += 1;
            }
        }
        start = end;
        indptr[j + 1] = kept;
    }
    indices.truncate(kept);
    let ones = vec![1u8; kept];
    sprs::CsMat::new_csc((count, count), indptr, indices, ones)
}

/// Per edge, the stored entries of `csc` its weight adds to and subtracts from.
#[allow(clippy::type_complexity)]
fn slots(
    csc: &sprs::CsMat<u8>,
    edges: &[[usize; 2]],
    free_index: &[Option<usize>],
) -> (Vec<[usize; 2]>, Vec<[usize; 2]>) {
    let slot = |i: usize, j: usize| csc.nnz_index(i, j).map_or(NO_SLOT, |n| n.0);
    let diagonal = |f: Option<usize>| f.map_or(NO_SLOT, |f| slot(f, f));
    let (mut plus, mut minus) = (Vec::with_capacity(edges.len()), Vec::new());
    for &[a, b] in edges {
        let (fa, fb) = (free_index[a], free_index[b]);
        plus.push([diagonal(fa), diagonal(fb)]);
        minus.push(match (fa, fb) {
            (Some(fa), Some(fb)) => [slot(fa, fb), slot(fb, fa)],
            _ => [NO_SLOT; 2],
        });
    }
    (plus, minus)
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

    /// A `w × h` grid graph with both diagonals' one direction, weights varying, the
    /// outer ring fixed.
    fn weighted_grid(w: usize, h: usize) -> (Vec<(usize, usize, f64)>, Vec<bool>) {
        let node = |i: usize, j: usize| w * j + i;
        let mut edges = Vec::new();
        for j in 0..h {
            for i in 0..w {
                let weight = |k: usize| 1.0 + 0.5 * ((i * 7 + j * 3 + k) % 5) as f64;
                if i + 1 < w {
                    edges.push((node(i, j), node(i + 1, j), weight(0)));
                }
                if j + 1 < h {
                    edges.push((node(i, j), node(i, j + 1), weight(1)));
                }
                if i + 1 < w && j + 1 < h {
                    edges.push((node(i, j), node(i + 1, j + 1), weight(2)));
                }
            }
        }
        let fixed = (0..w * h)
            .map(|v| v % w == 0 || v % w == w - 1 || v / w == 0 || v / w == h - 1)
            .collect();
        (edges, fixed)
    }

    #[test]
    fn a_block_split_in_halves_solves_as_the_whole_block_does() {
        let (edges, fixed) = weighted_grid(41, 29);
        let pairs: Vec<[usize; 2]> = edges.iter().map(|&(a, b, _)| [a, b]).collect();
        let weights: Vec<f64> = edges.iter().map(|e| e.2).collect();
        let split = Arc::new(DirichletPattern::split_from(&pairs, &fixed, 0).unwrap());
        let whole = Arc::new(DirichletPattern::split_from(&pairs, &fixed, usize::MAX).unwrap());
        assert!(matches!(split.ordering, Ordering::Separated(_)));
        assert!(matches!(whole.ordering, Ordering::Whole(_)));
        let n = fixed.len();
        let values: Vec<C64> = (0..n)
            .map(|v| C64::new((v as f64 * 0.37).sin(), (v as f64 * 0.11).cos()))
            .collect();
        let sources: Vec<C64> = (0..n)
            .map(|v| C64::new(0.01 * (v % 13) as f64, -0.02))
            .collect();
        let halves = DirichletSolver::with_pattern(split, &weights).unwrap();
        let one = DirichletSolver::with_pattern(whole, &weights).unwrap();
        let x = halves.solve_with_sources(&values, Some(&sources));
        let y = one.solve_with_sources(&values, Some(&sources));
        let largest = y.iter().map(|z| z.norm()).fold(0.0, f64::max);
        for v in 0..n {
            assert!(
                (x[v] - y[v]).norm() < 1e-12 * largest,
                "node {v}: {} vs {}",
                x[v],
                y[v]
            );
        }
        // And the equations themselves: at every free node, Σ w (x_v − x_u) = s_v.
        let mut residual = vec![C64::default(); n];
        for &(a, b, w) in &edges {
            residual[a] += w * (x[a] - x[b]);
            residual[b] += w * (x[b] - x[a]);
        }
        for v in (0..n).filter(|&v| !fixed[v]) {
            assert!((residual[v] - sources[v]).norm() < 1e-10, "node {v}");
        }
    }

    #[test]
    fn a_shared_pattern_factors_as_a_fresh_solver_does() {
        let edges = [(0, 1, 2.0), (1, 2, 1.0), (2, 3, 3.0), (1, 3, 0.5)];
        let fixed = [true, false, false, true];
        let pairs: Vec<[usize; 2]> = edges.iter().map(|&(a, b, _)| [a, b]).collect();
        let pattern = Arc::new(DirichletPattern::new(&pairs, &fixed).unwrap());
        assert_eq!(pattern.num_edges(), 4);
        let weights: Vec<f64> = edges.iter().map(|e| e.2).collect();
        let values = [
            C64::new(1.0, 0.0),
            C64::default(),
            C64::default(),
            C64::new(0.0, 2.0),
        ];
        let shared = DirichletSolver::with_pattern(Arc::clone(&pattern), &weights).unwrap();
        let fresh = DirichletSolver::new(&edges, &fixed).unwrap();
        assert_eq!(shared.solve(&values), fresh.solve(&values));
        assert!(matches!(
            DirichletSolver::with_pattern(pattern, &[1.0, f64::INFINITY, 1.0, 1.0]),
            Err(DirichletError::BadWeight(1, _))
        ));
    }

    #[test]
    fn an_edge_listed_twice_counts_twice() {
        let fixed = [true, false, false, true];
        let values = [
            C64::new(1.0, 0.0),
            C64::default(),
            C64::default(),
            C64::new(0.0, 2.0),
        ];
        let twice = [(0, 1, 2.0), (1, 2, 1.0), (2, 3, 3.0), (2, 1, 1.0)];
        let summed = [(0, 1, 2.0), (1, 2, 2.0), (2, 3, 3.0)];
        let a = DirichletSolver::new(&twice, &fixed).unwrap().solve(&values);
        let b = DirichletSolver::new(&summed, &fixed)
            .unwrap()
            .solve(&values);
        for (x, y) in a.iter().zip(&b) {
            assert!((x - y).norm() < 1e-14, "{x} vs {y}");
        }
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
