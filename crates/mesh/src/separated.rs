//! A large Dirichlet free block factored as two halves side by side.
//!
//! A level set of a breadth-first search splits the free nodes into two halves with no edge
//! between them and the separator between. Each half with the separator, ordered last, is a
//! principal submatrix of the free block, so positive definite; faer factors it on its own
//! (sequentially), and the trailing corner of its factor is the Cholesky factor of the
//! separator's Schur complement *in that half*. The whole block's Schur complement on the
//! separator is the sum of the two minus the separator's own block, small and dense.
//!
//! Why by hand: faer's sparse Cholesky parallelizes only the dense kernels inside a supernode,
//! which on two threads was twice as slow as one on a 160k-vertex mesh; splitting at the top
//! of the elimination tree instead gives two whole tasks. No maintained Rust crate offers a
//! tree-parallel sparse Cholesky.
//!
//! With `A = [[A₁, 0, B₁], [0, A₂, B₂], [B₁ᵀ, B₂ᵀ, Aₛ]]` and each half's factor
//! `[[L_h, 0], [W_hᵀ, C_h]]` (so `C_h C_hᵀ = Aₛ − W_hᵀ W_h`), the whole factor is
//! `[[L₁, 0, 0], [0, L₂, 0], [W₁ᵀ, W₂ᵀ, Lₛ]]` with `Lₛ Lₛᵀ = C₁C₁ᵀ + C₂C₂ᵀ − Aₛ`. A solve runs
//! each half's forward substitution with a zero separator part, which leaves `−C_h⁻¹ W_hᵀ y_h`
//! there; the dense separator system; then each half's back substitution with `C_hᵀ xₛ` in
//! the separator part, which makes the half's rows exact.

use crate::dirichlet::DirichletError;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::solvers::{Llt, Solve};
use faer::perm::PermRef;
use faer::sparse::linalg::amd;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, SymbolicCholesky, SymbolicCholeskyRaw,
    SymmetricOrdering,
};
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::{SparseColMatRef, SymbolicSparseColMat};
use faer::{Accum, Conj, Mat, MatMut, Par, Side};

/// Free nodes from which a Dirichlet block is split: the 158,857-vertex flattening gains
/// about a third of its factorization on two threads; the 40k-vertex subproblem systems,
/// which already run beside each other, would only pay the separator.
pub(crate) const SPLIT_MIN_NODES: usize = 100_000;

/// The halves, the separator, and each half's symbolic factorization.
pub(crate) struct SeparatedPattern {
    halves: [Half; 2],
    /// Free indices of the separator's nodes, in the order of both halves' trailing rows.
    separator: Vec<usize>,
}

/// One half with the separator.
struct Half {
    /// Free indices of the half's own nodes, in the order of its leading rows.
    own: Vec<usize>,
    /// The pattern of the half's rows and columns of the free block: own nodes, then the
    /// separator.
    matrix: SymbolicSparseColMat<usize>,
    /// Per stored entry of `matrix`, the index of the same entry in the whole free block
    /// (32 bits: this is the largest array a split keeps).
    gather: Vec<u32>,
    /// Ordered by AMD over the own nodes, the separator last (so its corner is the Schur
    /// complement's factor); always supernodal, which the corner's extraction reads.
    symbolic: SymbolicCholesky<usize>,
}

/// The numeric factorization of a [`SeparatedPattern`].
pub(crate) struct SeparatedFactor {
    /// Each half's factor values, laid out by its symbolic factorization.
    values: [Vec<f64>; 2],
    /// Each half's trailing corner `C_h` (lower triangular, separator × separator).
    corners: [Mat<f64>; 2],
    /// The separator's Schur complement in the whole block, factored.
    schur: Llt<f64>,
}

impl SeparatedPattern {
    /// The split of the free block with pattern `matrix` (symmetric, both triangles and the
    /// diagonal stored), or `None` when its graph is not connected or no level set divides
    /// it into two non-empty halves.
    pub(crate) fn new(
        matrix: &SymbolicSparseColMat<usize>,
    ) -> Option<Result<Self, DirichletError>> {
        let side = split_sides(matrix)?;
        let separator: Vec<usize> = (0..side.len()).filter(|&i| side[i] == SEPARATOR).collect();
        let own = |h: u8| {
            (0..side.len())
                .filter(|&i| side[i] == h)
                .collect::<Vec<_>>()
        };
        let (first, second) = rayon::join(
            || Half::new(matrix, own(0), &separator),
            || Half::new(matrix, own(1), &separator),
        );
        Some(match (first, second) {
            (Ok(a), Ok(b)) => Ok(Self {
                halves: [a, b],
                separator,
            }),
            (Err(e), _) | (_, Err(e)) => Err(e),
        })
    }

    /// The number of values of both halves' factors.
    pub(crate) fn factor_len(&self) -> usize {
        self.halves.iter().map(|h| h.symbolic.len_val()).sum()
    }

    /// Factors the free block whose stored values (laid out as the `matrix` this pattern was
    /// made from) are `values`.
    pub(crate) fn factor(&self, values: &[f64]) -> Result<SeparatedFactor, DirichletError> {
        let [a, b] = &self.halves;
        let (first, second) = rayon::join(|| a.factor(values), || b.factor(values));
        let ((va, ca, sa), (vb, cb, sb)) = (first?, second?);
        let mut schur = self.separator_block(values);
        schur += sa;
        schur += sb;
        let schur = schur
            .llt(Side::Lower)
            .map_err(|_| DirichletError::Singular)?;
        Ok(SeparatedFactor {
            values: [va, vb],
            corners: [ca, cb],
            schur,
        })
    }

    /// `−Aₛ`, dense: the separator's rows and columns of the free block, negated.
    fn separator_block(&self, values: &[f64]) -> Mat<f64> {
        let half = &self.halves[0];
        let n_own = half.own.len();
        let k = self.separator.len();
        let mut block = Mat::<f64>::zeros(k, k);
        let (col_ptr, row_idx) = (half.matrix.col_ptr(), half.matrix.row_idx());
        for j in 0..k {
            for p in col_ptr[n_own + j]..col_ptr[n_own + j + 1] {
                if row_idx[p] >= n_own {
                    block[(row_idx[p] - n_own, j)] = -values[half.gather[p] as usize];
                }
            }
        }
        block
    }

    /// Solves the free block's system for the columns of `rhs` (free nodes × k), in place.
    pub(crate) fn solve_in_place(&self, factor: &SeparatedFactor, mut rhs: MatMut<'_, f64>) {
        let k = rhs.ncols();
        let rhs_ref = rhs.as_ref();
        // Forward substitution in each half, the separator part starting at zero.
        let forward = |h: usize| {
            let half = &self.halves[h];
            let mut local = Mat::<f64>::zeros(half.size(), k);
            for (i, &node) in half.own.iter().enumerate() {
                for c in 0..k {
                    local[(i, c)] = rhs_ref[(node, c)];
                }
            }
            half.l_solve(&factor.values[h], local.as_mut());
            local
        };
        let (mut first, mut second) = rayon::join(|| forward(0), || forward(1));
        // The separator's right-hand side `bₛ − W₁ᵀ y₁ − W₂ᵀ y₂`: the forward substitution
        // left `−C_h⁻¹ W_hᵀ y_h` in each half's separator rows.
        let n_sep = self.separator.len();
        let mut separator = Mat::<f64>::zeros(n_sep, k);
        for (s, &node) in self.separator.iter().enumerate() {
            for c in 0..k {
                separator[(s, c)] = rhs_ref[(node, c)];
            }
        }
        for (h, local) in [&first, &second].into_iter().enumerate() {
            let tail = local.as_ref().subrows(self.halves[h].own.len(), n_sep);
            faer::linalg::matmul::matmul(
                separator.as_mut(),
                Accum::Add,
                factor.corners[h].as_ref(),
                tail,
                1.0,
                Par::Seq,
            );
        }
        factor.schur.solve_in_place(separator.as_mut());
        // Back substitution in each half with `C_hᵀ xₛ` in the separator part.
        let backward = |h: usize, local: &mut Mat<f64>| {
            let half = &self.halves[h];
            let mut tail = local.as_mut().subrows_mut(half.own.len(), n_sep);
            faer::linalg::matmul::matmul(
                tail.as_mut(),
                Accum::Replace,
                factor.corners[h].transpose(),
                separator.as_ref(),
                1.0,
                Par::Seq,
            );
            half.lt_solve(&factor.values[h], local.as_mut());
        };
        rayon::join(|| backward(0, &mut first), || backward(1, &mut second));
        for (h, local) in [&first, &second].into_iter().enumerate() {
            for (i, &node) in self.halves[h].own.iter().enumerate() {
                for c in 0..k {
                    rhs[(node, c)] = local[(i, c)];
                }
            }
        }
        for (s, &node) in self.separator.iter().enumerate() {
            for c in 0..k {
                rhs[(node, c)] = separator[(s, c)];
            }
        }
    }
}

/// Where a free node goes: half 0, half 1, or the separator.
const SEPARATOR: u8 = 2;

/// Each node's side of a level-set separator of `matrix`'s graph, taken from a search
/// started at a pseudo-peripheral node: the level of the median node, or a level less than
/// half its size that leaves at least [`LEAST_SHARE`] of the nodes on each side; separator
/// nodes with no neighbour beyond it go to the near half. `None` when the graph is not connected or has too few levels.
fn split_sides(matrix: &SymbolicSparseColMat<usize>) -> Option<Vec<u8>> {
    let n = matrix.nrows();
    let far = *bfs_levels(matrix, 0).0.last()?;
    let (order, level) = bfs_levels(matrix, far);
    if order.len() != n {
        return None;
    }
    let levels = level[*order.last()?] + 1;
    let mut count = vec![0usize; levels];
    for &l in &level {
        count[l] += 1;
    }
    let least = (LEAST_SHARE * n as f64).ceil() as usize;
    let (mut below, mut median, mut smallest) = (0, None, None::<usize>);
    for l in 0..levels {
        let above = n - below - count[l];
        if below >= least && above >= least && smallest.is_none_or(|b| count[l] < count[b]) {
            smallest = Some(l);
        }
        if median.is_none() && below + count[l] > n / 2 {
            median = Some(l);
        }
        below += count[l];
    }
    // The halves cost most: the median level, unless a neck nearby is less than half its size.
    let (median, smallest) = (median?, smallest?);
    let cut = if 2 * count[smallest] < count[median] {
        smallest
    } else {
        median
    };
    let mut side: Vec<u8> = level
        .iter()
        .map(|&l| match l.cmp(&cut) {
            std::cmp::Ordering::Less => 0,
            std::cmp::Ordering::Equal => SEPARATOR,
            std::cmp::Ordering::Greater => 1,
        })
        .collect();
    for (v, s) in side.iter_mut().enumerate() {
        if *s == SEPARATOR && !neighbours(matrix, v).any(|u| level[u] > cut) {
            *s = 0;
        }
    }
    Some(side)
}

/// The least share of the nodes in each half when the separator is moved to a neck.
const LEAST_SHARE: f64 = 0.4;

/// The nodes in breadth-first order from `start` and each node's level (`usize::MAX` where
/// unreached).
fn bfs_levels(matrix: &SymbolicSparseColMat<usize>, start: usize) -> (Vec<usize>, Vec<usize>) {
    let n = matrix.nrows();
    let mut level = vec![usize::MAX; n];
    let mut order = Vec::with_capacity(n);
    if n == 0 {
        return (order, level);
    }
    level[start] = 0;
    order.push(start);
    let mut head = 0;
    while head < order.len() {
        let v = order[head];
        head += 1;
        for u in neighbours(matrix, v) {
            if level[u] == usize::MAX {
                level[u] = level[v] + 1;
                order.push(u);
            }
        }
    }
    (order, level)
}

fn neighbours(matrix: &SymbolicSparseColMat<usize>, v: usize) -> impl Iterator<Item = usize> + '_ {
    matrix.row_idx()[matrix.col_ptr()[v]..matrix.col_ptr()[v + 1]]
        .iter()
        .copied()
        .filter(move |&u| u != v)
}

impl Half {
    /// The half of `matrix` made of the nodes `own` and `separator` (free indices, each
    /// sorted), with its ordering and symbolic factorization.
    fn new(
        matrix: &SymbolicSparseColMat<usize>,
        own: Vec<usize>,
        separator: &[usize],
    ) -> Result<Self, DirichletError> {
        let mut local = vec![usize::MAX; matrix.nrows()];
        for (i, &node) in own.iter().chain(separator).enumerate() {
            local[node] = i;
        }
        let size = own.len() + separator.len();
        let (mut col_ptr, mut row_idx, mut gather) = (vec![0], Vec::new(), Vec::new());
        let mut column = Vec::new();
        for &node in own.iter().chain(separator) {
            column.clear();
            for p in matrix.col_ptr()[node]..matrix.col_ptr()[node + 1] {
                let row = local[matrix.row_idx()[p]];
                if row != usize::MAX {
                    column.push((row, u32::try_from(p).expect("under 2³² stored entries")));
                }
            }
            column.sort_unstable();
            row_idx.extend(column.iter().map(|e| e.0));
            gather.extend(column.iter().map(|e| e.1));
            col_ptr.push(row_idx.len());
        }
        let sub = SymbolicSparseColMat::new_checked(size, size, col_ptr, None, row_idx);
        let symbolic = ordered_last(&sub, own.len())?;
        Ok(Self {
            own,
            matrix: sub,
            gather,
            symbolic,
        })
    }

    fn size(&self) -> usize {
        self.matrix.nrows()
    }

    fn supernodal(
        &self,
    ) -> &faer::sparse::linalg::cholesky::supernodal::SymbolicSupernodalCholesky<usize> {
        match self.symbolic.raw() {
            SymbolicCholeskyRaw::Supernodal(s) => s,
            SymbolicCholeskyRaw::Simplicial(_) => unreachable!("halves are forced supernodal"),
        }
    }

    /// The half's numeric factor from the whole block's `values`, its trailing corner `C`,
    /// and `C Cᵀ` (dense: with a separator of 600 nodes it costs a tenth of the half's
    /// factorization, so each half computes its own, side by side).
    #[allow(clippy::type_complexity)]
    fn factor(&self, values: &[f64]) -> Result<(Vec<f64>, Mat<f64>, Mat<f64>), DirichletError> {
        let own_values: Vec<f64> = self.gather.iter().map(|&p| values[p as usize]).collect();
        let matrix = SparseColMatRef::new(self.matrix.as_ref(), &own_values);
        let mut factor = vec![0.0; self.symbolic.len_val()];
        let mut scratch = MemBuffer::new(
            self.symbolic
                .factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default()),
        );
        self.symbolic
            .factorize_numeric_llt(
                &mut factor,
                matrix,
                Side::Lower,
                Default::default(),
                Par::Seq,
                MemStack::new(&mut scratch),
                Default::default(),
            )
            .map_err(|_| DirichletError::Singular)?;
        let corner = self.corner(&factor);
        let k = corner.nrows();
        let mut product = Mat::<f64>::zeros(k, k);
        faer::linalg::matmul::matmul(
            product.as_mut(),
            Accum::Replace,
            corner.as_ref(),
            corner.transpose(),
            1.0,
            Par::Seq,
        );
        Ok((factor, corner, product))
    }

    /// The factor's rows and columns past the own nodes (the separator's), dense.
    fn corner(&self, factor: &[f64]) -> Mat<f64> {
        let symbolic = self.supernodal();
        let lref =
            faer::sparse::linalg::cholesky::supernodal::SupernodalLltRef::new(symbolic, factor);
        let first = self.own.len();
        let k = self.size() - first;
        let mut corner = Mat::<f64>::zeros(k, k);
        for s in 0..symbolic.n_supernodes() {
            if symbolic.supernode_end()[s] <= first {
                continue;
            }
            let node = lref.supernode(s);
            let (start, val, below) = (node.start(), node.val(), node.pattern());
            let width = val.ncols();
            for j in 0..width {
                let col = start + j;
                if col < first {
                    continue;
                }
                for i in j..width {
                    corner[(start + i - first, col - first)] = val[(i, j)];
                }
                for (r, &row) in below.iter().enumerate() {
                    corner[(row - first, col - first)] = val[(width + r, j)];
                }
            }
        }
        corner
    }

    /// `L⁻¹ x` in place, `x` in the half's local order.
    fn l_solve(&self, factor: &[f64], x: MatMut<'_, f64>) {
        self.triangular_solve(factor, x, false);
    }

    /// `L⁻ᵀ x` in place.
    fn lt_solve(&self, factor: &[f64], x: MatMut<'_, f64>) {
        self.triangular_solve(factor, x, true);
    }

    /// The half's custom ordering keeps the separator last, so only the own nodes move:
    /// permuted into the factor's order, substituted, and moved back.
    fn triangular_solve(&self, factor: &[f64], mut x: MatMut<'_, f64>, transposed: bool) {
        let symbolic = self.supernodal();
        let lref =
            faer::sparse::linalg::cholesky::supernodal::SupernodalLltRef::new(symbolic, factor);
        let perm = self.symbolic.perm().expect("a custom ordering");
        let (fwd, _) = perm.arrays();
        let k = x.ncols();
        let mut permuted = Mat::<f64>::zeros(self.size(), k);
        for (i, &from) in fwd.iter().enumerate() {
            for c in 0..k {
                permuted[(i, c)] = x[(from, c)];
            }
        }
        let mut scratch = MemBuffer::new(symbolic.solve_in_place_scratch::<f64>(k, Par::Seq));
        let stack = MemStack::new(&mut scratch);
        if transposed {
            lref.l_transpose_solve_with_conj(Conj::No, permuted.as_mut(), Par::Seq, stack);
        } else {
            lref.l_solve_with_conj(Conj::No, permuted.as_mut(), Par::Seq, stack);
        }
        for (i, &to) in fwd.iter().enumerate() {
            for c in 0..k {
                x[(to, c)] = permuted[(i, c)];
            }
        }
    }
}

/// The symbolic factorization of `matrix` ordered by AMD over its first `first` nodes, the
/// rest kept last in their order; supernodal.
fn ordered_last(
    matrix: &SymbolicSparseColMat<usize>,
    first: usize,
) -> Result<SymbolicCholesky<usize>, DirichletError> {
    let leading = leading_block(matrix, first);
    let mut fwd = vec![0usize; matrix.nrows()];
    let mut inv = vec![0usize; matrix.nrows()];
    let mut scratch = MemBuffer::new(amd::order_scratch::<usize>(first, leading.compute_nnz()));
    amd::order(
        &mut fwd[..first],
        &mut inv[..first],
        leading.as_ref(),
        amd::Control::default(),
        MemStack::new(&mut scratch),
    )
    .map_err(|_| DirichletError::Singular)?;
    for i in first..matrix.nrows() {
        fwd[i] = i;
        inv[i] = i;
    }
    let perm = PermRef::new_checked(&fwd, &inv, matrix.nrows());
    let params = CholeskySymbolicParams {
        supernodal_flop_ratio_threshold: SupernodalThreshold::FORCE_SUPERNODAL,
        ..Default::default()
    };
    factorize_symbolic_cholesky(
        matrix.as_ref(),
        Side::Lower,
        SymmetricOrdering::Custom(perm),
        params,
    )
    .map_err(|_| DirichletError::Singular)
}

/// The pattern of `matrix`'s leading `first` rows and columns.
fn leading_block(
    matrix: &SymbolicSparseColMat<usize>,
    first: usize,
) -> SymbolicSparseColMat<usize> {
    let (mut col_ptr, mut row_idx) = (vec![0], Vec::new());
    for j in 0..first {
        row_idx.extend(
            matrix.row_idx()[matrix.col_ptr()[j]..matrix.col_ptr()[j + 1]]
                .iter()
                .filter(|&&i| i < first),
        );
        col_ptr.push(row_idx.len());
    }
    SymbolicSparseColMat::new_checked(first, first, col_ptr, None, row_idx)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The symmetric pattern (with diagonal) of the graph with `edges` on `n` nodes.
    fn pattern(n: usize, edges: &[[usize; 2]]) -> SymbolicSparseColMat<usize> {
        let mut columns: Vec<Vec<usize>> = (0..n).map(|v| vec![v]).collect();
        for &[a, b] in edges {
            columns[a].push(b);
            columns[b].push(a);
        }
        let (mut col_ptr, mut row_idx) = (vec![0], Vec::new());
        for mut c in columns {
            c.sort_unstable();
            row_idx.extend(c);
            col_ptr.push(row_idx.len());
        }
        SymbolicSparseColMat::new_checked(n, n, col_ptr, None, row_idx)
    }

    fn grid_edges(w: usize, h: usize) -> Vec<[usize; 2]> {
        let mut edges = Vec::new();
        for j in 0..h {
            for i in 0..w {
                if i + 1 < w {
                    edges.push([w * j + i, w * j + i + 1]);
                }
                if j + 1 < h {
                    edges.push([w * j + i, w * (j + 1) + i]);
                }
            }
        }
        edges
    }

    #[test]
    fn a_grid_splits_into_balanced_halves_with_no_edge_between() {
        let (w, h) = (30, 20);
        let edges = grid_edges(w, h);
        let side = split_sides(&pattern(w * h, &edges)).unwrap();
        for &[a, b] in &edges {
            assert!(side[a] + side[b] != 1, "edge {a}-{b} joins the halves");
        }
        let count = |s: u8| side.iter().filter(|&&x| x == s).count();
        for half in [0, 1] {
            assert!(count(half) as f64 >= LEAST_SHARE * (w * h) as f64);
        }
        // A level set across the short side of the grid is as small as a separator can be.
        assert!(
            count(SEPARATOR) <= h + 1,
            "{} separator nodes",
            count(SEPARATOR)
        );
        // Every separator node touches half 1 (the others moved to half 0).
        for v in (0..w * h).filter(|&v| side[v] == SEPARATOR) {
            let p = pattern(w * h, &edges);
            assert!(neighbours(&p, v).any(|u| side[u] == 1));
        }
    }

    #[test]
    fn a_disconnected_graph_is_not_split() {
        let mut edges = grid_edges(10, 10);
        edges.extend(grid_edges(10, 10).iter().map(|&[a, b]| [a + 100, b + 100]));
        assert!(split_sides(&pattern(200, &edges)).is_none());
        assert!(split_sides(&pattern(2, &[[0, 1]])).is_none());
    }
}
