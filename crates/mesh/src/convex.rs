//! Convex-combination maps of a disk (Tutte, Floater): every free vertex placed at a
//! weighted mean of its neighbours with positive weights. With the boundary on a convex curve
//! such a map is one-to-one whatever the weights (Floater, "One-to-one piecewise linear
//! mappings over triangulations", 2003), so it is the flattening's guarantee against folds on
//! real meshes, where cotangent weights go negative at obtuse triangles and creases.
//!
//! The weights are per row, not per edge: a vertex whose cotangent weights are all positive
//! keeps them (there the map is the discrete harmonic, conformal one), any other vertex takes
//! Floater's mean-value weights, which are positive by construction and reproduce a planar
//! star exactly. The rows differ, so the system is not symmetric: it is factored by sparse LU.

use crate::dirichlet::DirichletError;
use crate::{cotan_weights, TriMesh, C64};
use faer::linalg::solvers::Solve;
use faer::sparse::linalg::solvers::{Lu, SymbolicLu};
use faer::sparse::{SparseColMat, Triplet};
use faer::Mat;

/// Positive weights along every edge `[a, b]` of a mesh's topology, one per direction.
#[derive(Debug, Clone, PartialEq)]
pub struct ConvexWeights {
    /// The weight of `b` in `a`'s row, per edge.
    pub forward: Vec<f64>,
    /// The weight of `a` in `b`'s row, per edge.
    pub backward: Vec<f64>,
    /// Per vertex: its row holds mean-value weights (a cotangent weight there was not positive).
    pub mean_value: Vec<bool>,
}

/// The rows of [`ConvexWeights`]: cotangent where all of a vertex's cotangent weights are
/// positive, Floater's mean-value weights `(tan(α/2) + tan(β/2)) / |e|` (α, β the angles at
/// the vertex on either side of the edge) elsewhere.
pub fn convex_weights(mesh: &TriMesh) -> ConvexWeights {
    let topology = mesh.topology();
    let edges = topology.edges();
    let cotan = cotan_weights(mesh);
    let mut mean_value = vec![false; mesh.num_vertices()];
    for (&[a, b], &w) in edges.iter().zip(&cotan) {
        if !(w > 0.0) {
            mean_value[a] = true;
            mean_value[b] = true;
        }
    }
    with_mean_value_rows(mesh, cotan, mean_value)
}

/// `cotan` along every edge, replaced by mean-value weights in the rows flagged `mean_value`.
fn with_mean_value_rows(mesh: &TriMesh, cotan: Vec<f64>, mean_value: Vec<bool>) -> ConvexWeights {
    let topology = mesh.topology();
    let edges = topology.edges();
    // Half-angle tangents at each end of each edge, summed over its faces.
    let mut at_first = vec![0.0; edges.len()];
    let mut at_second = vec![0.0; edges.len()];
    for (f, sides) in topology.face_edges().iter().enumerate() {
        let t = mesh.source_triangle(f);
        let corners = mesh.faces()[f];
        let half_tan = |k: usize| {
            let (u, v) = (t[(k + 1) % 3] - t[k], t[(k + 2) % 3] - t[k]);
            let angle = (u.re * v.im - u.im * v.re)
                .abs()
                .atan2(u.re * v.re + u.im * v.im);
            (0.5 * angle).tan()
        };
        for (k, &e) in sides.iter().enumerate() {
            // Side k joins corners k and k+1; each end adds the face's angle at itself.
            for corner in [k, (k + 1) % 3] {
                let slot = if edges[e][0] == corners[corner] {
                    &mut at_first[e]
                } else {
                    &mut at_second[e]
                };
                *slot += half_tan(corner);
            }
        }
    }
    let p = mesh.positions();
    let length = |a: usize, b: usize| {
        (0..3)
            .map(|k| (p[a][k] - p[b][k]).powi(2))
            .sum::<f64>()
            .sqrt()
    };
    let mut forward = cotan.clone();
    let mut backward = cotan;
    for (e, &[a, b]) in edges.iter().enumerate() {
        if mean_value[a] {
            forward[e] = at_first[e] / length(a, b);
        }
        if mean_value[b] {
            backward[e] = at_second[e] / length(a, b);
        }
    }
    ConvexWeights {
        forward,
        backward,
        mean_value,
    }
}

/// The map whose free vertices are each the weighted mean of their neighbours, the fixed
/// ones given: `Σ_j w_ij (x_i − x_j) = 0` at every free `i`. The free block is factored once
/// (sparse LU) and serves every placement of the fixed nodes, and its transpose the exit
/// probabilities ([`ConvexMapSolver::exit_probabilities`]).
pub struct ConvexMapSolver {
    /// Per node: its index among the free nodes, or `None` if fixed.
    free_index: Vec<Option<usize>>,
    /// Per free node, its couplings `(fixed node, weight)`.
    boundary: Vec<Vec<(usize, f64)>>,
    symbolic: SymbolicLu<usize>,
    lu: Lu<usize, f64>,
}

/// The free block's matrix and its right-hand-side couplings, before factorization.
struct Assembled {
    free_index: Vec<Option<usize>>,
    boundary: Vec<Vec<(usize, f64)>>,
    matrix: SparseColMat<usize, f64>,
}

impl ConvexMapSolver {
    /// `edges` are the mesh topology's edges with `weights` along them (every weight positive
    /// and finite); `fixed` flags the nodes whose values are given.
    /// Errors: no node fixed, a weight not positive, a free node cut off from every fixed one.
    pub fn new(
        edges: &[[usize; 2]],
        weights: &ConvexWeights,
        fixed: &[bool],
    ) -> Result<Self, DirichletError> {
        let assembled = assemble(edges, weights, fixed)?;
        let symbolic = SymbolicLu::try_new(assembled.matrix.symbolic())
            .map_err(|_| DirichletError::Singular)?;
        Self::factored(assembled, symbolic)
    }

    /// The solver of new `weights` on the same edges and fixed nodes: the ordering and the
    /// symbolic analysis (most of a factorization's time at this size) are kept, the old
    /// factor freed before the new one is made (at 150,000 nodes each is hundreds of MB).
    pub fn reweighted(
        self,
        edges: &[[usize; 2]],
        weights: &ConvexWeights,
        fixed: &[bool],
    ) -> Result<Self, DirichletError> {
        let Self { symbolic, lu, .. } = self;
        drop(lu);
        Self::factored(assemble(edges, weights, fixed)?, symbolic)
    }

    fn factored(assembled: Assembled, symbolic: SymbolicLu<usize>) -> Result<Self, DirichletError> {
        let lu = Lu::try_new_with_symbolic(symbolic.clone(), assembled.matrix.as_ref())
            .map_err(|_| DirichletError::Singular)?;
        Ok(Self {
            free_index: assembled.free_index,
            boundary: assembled.boundary,
            symbolic,
            lu,
        })
    }

    /// The map with the fixed nodes' `values` (`N`; free nodes' entries ignored).
    pub fn solve(&self, values: &[C64]) -> Vec<C64> {
        let mut rhs = Mat::<f64>::zeros(self.boundary.len(), 2);
        for (fi, couplings) in self.boundary.iter().enumerate() {
            let s: C64 = couplings.iter().map(|&(j, w)| w * values[j]).sum();
            rhs[(fi, 0)] = s.re;
            rhs[(fi, 1)] = s.im;
        }
        self.lu.solve_in_place(rhs.as_mut());
        let mut out = values.to_vec();
        for (v, fi) in self.free_index.iter().enumerate() {
            if let Some(fi) = *fi {
                out[v] = C64::new(rhs[(fi, 0)], rhs[(fi, 1)]);
            }
        }
        out
    }

    /// Per node, the probability that the random walk from `start` (steps to a neighbour with
    /// probability proportional to the row's weights) first reaches the fixed nodes at that
    /// node: the discrete harmonic measure seen from `start`, non-negative and summing to 1
    /// over the fixed nodes (0 on free nodes). One solve with the transposed block: the
    /// measure of `b` is the value at `start` of the map that is 1 at `b`, 0 at the other
    /// fixed nodes, `e_startᵀ A⁻¹ (W_fb e_b) = (A⁻ᵀ e_start)ᵀ W_fb e_b`.
    pub fn exit_probabilities(&self, start: usize) -> Vec<f64> {
        let n = self.free_index.len();
        let mut measure = vec![0.0; n];
        let Some(s) = self.free_index[start] else {
            measure[start] = 1.0;
            return measure;
        };
        let mut g = Mat::<f64>::zeros(self.boundary.len(), 1);
        g[(s, 0)] = 1.0;
        self.lu.solve_transpose_in_place(g.as_mut());
        for (fi, couplings) in self.boundary.iter().enumerate() {
            for &(j, w) in couplings {
                measure[j] += g[(fi, 0)] * w;
            }
        }
        measure
    }
}

/// The free block of `weights` on `edges` with `fixed` nodes (see [`ConvexMapSolver::new`]).
fn assemble(
    edges: &[[usize; 2]],
    weights: &ConvexWeights,
    fixed: &[bool],
) -> Result<Assembled, DirichletError> {
    if !fixed.iter().any(|&x| x) {
        return Err(DirichletError::NothingFixed);
    }
    let directed = weights.forward.iter().chain(&weights.backward);
    if let Some((e, &w)) = directed
        .enumerate()
        .find(|(_, &w)| !(w > 0.0 && w.is_finite()))
    {
        return Err(DirichletError::BadWeight(e % edges.len(), w));
    }
    let mut free_index = vec![None; fixed.len()];
    let mut count = 0;
    for (v, &f) in fixed.iter().enumerate() {
        if !f {
            free_index[v] = Some(count);
            count += 1;
        }
    }
    let mut diagonal = vec![0.0; count];
    let mut boundary = vec![Vec::new(); count];
    let mut entries = Vec::with_capacity(2 * edges.len() + count);
    let mut couple = |i: usize, j: usize, w: f64, entries: &mut Vec<_>| {
        if let Some(fi) = free_index[i] {
            diagonal[fi] += w;
            match free_index[j] {
                Some(fj) => entries.push(Triplet::new(fi, fj, -w)),
                None => boundary[fi].push((j, w)),
            }
        }
    };
    for (e, &[a, b]) in edges.iter().enumerate() {
        couple(a, b, weights.forward[e], &mut entries);
        couple(b, a, weights.backward[e], &mut entries);
    }
    entries.extend(
        diagonal
            .iter()
            .enumerate()
            .map(|(i, &d)| Triplet::new(i, i, d)),
    );
    let matrix = SparseColMat::<usize, f64>::try_new_from_triplets(count, count, &entries)
        .map_err(|_| DirichletError::Singular)?;
    Ok(Assembled {
        free_index,
        boundary,
        matrix,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{count_flipped, grid};

    /// A planar grid with its corners pulled out of plane (a fold) and one vertex pushed
    /// across its neighbours: cotangent weights go negative there, the convex map stays
    /// one-to-one.
    fn creased() -> TriMesh {
        let mesh = grid(12);
        let mut p = mesh.positions().to_vec();
        for (v, q) in p.iter_mut().enumerate() {
            // A sharp crease along x = 0.1: the half beyond it folded up by 150°.
            if q[0] > 0.1 {
                let s = q[0] - 0.1;
                let (c, d) = (150f64.to_radians().cos(), 150f64.to_radians().sin());
                q[0] = 0.1 + s * c;
                q[2] = s * d;
            }
            if v == 40 {
                q[1] += 0.12;
            }
        }
        mesh.with_positions(p).unwrap()
    }

    fn on_circle(mesh: &TriMesh, weights: &ConvexWeights) -> (Vec<C64>, ConvexMapSolver) {
        let topology = mesh.topology();
        let boundary = &topology.boundary_loops()[0];
        let fixed = topology.boundary_vertex_mask();
        let solver = ConvexMapSolver::new(topology.edges(), weights, &fixed).unwrap();
        let mut values = vec![C64::new(0.0, 0.0); mesh.num_vertices()];
        for (k, &v) in boundary.iter().enumerate() {
            let theta = std::f64::consts::TAU * k as f64 / boundary.len() as f64;
            values[v] = C64::from_polar(1.0, theta);
        }
        (solver.solve(&values), solver)
    }

    #[test]
    fn every_weight_is_positive_and_cotangent_where_those_are() {
        let mesh = creased();
        let w = convex_weights(&mesh);
        assert!(w.forward.iter().chain(&w.backward).all(|&x| x > 0.0));
        assert!(
            w.mean_value.iter().any(|&m| m),
            "the crease makes negative weights"
        );
        let cotan = cotan_weights(&mesh);
        for (e, &[a, b]) in mesh.topology().edges().iter().enumerate() {
            if !w.mean_value[a] {
                assert_eq!(w.forward[e], cotan[e]);
            }
            if !w.mean_value[b] {
                assert_eq!(w.backward[e], cotan[e]);
            }
        }
    }

    #[test]
    fn a_creased_mesh_maps_one_to_one_and_each_free_vertex_is_its_weighted_mean() {
        let mesh = creased();
        let w = convex_weights(&mesh);
        let (f, _) = on_circle(&mesh, &w);
        assert_eq!(count_flipped(&mesh, &f), 0);
        let fixed = mesh.topology().boundary_vertex_mask();
        let mut sum = vec![C64::new(0.0, 0.0); mesh.num_vertices()];
        let mut total = vec![0.0; mesh.num_vertices()];
        for (e, &[a, b]) in mesh.topology().edges().iter().enumerate() {
            sum[a] += w.forward[e] * f[b];
            total[a] += w.forward[e];
            sum[b] += w.backward[e] * f[a];
            total[b] += w.backward[e];
        }
        for v in (0..f.len()).filter(|&v| !fixed[v]) {
            assert!((sum[v] / total[v] - f[v]).norm() < 1e-12, "vertex {v}");
        }
    }

    #[test]
    fn a_planar_mesh_with_its_own_boundary_is_reproduced_by_mean_value_rows() {
        // Linear precision: a planar star is reproduced exactly by Floater's weights.
        let mesh = grid(8);
        let w = with_mean_value_rows(&mesh, cotan_weights(&mesh), vec![true; mesh.num_vertices()]);
        assert_ne!(w.forward, cotan_weights(&mesh));
        let fixed = mesh.topology().boundary_vertex_mask();
        let solver = ConvexMapSolver::new(mesh.topology().edges(), &w, &fixed).unwrap();
        let own = mesh.source_points();
        let f = solver.solve(&own);
        let worst = f
            .iter()
            .zip(&own)
            .map(|(a, b)| (a - b).norm())
            .fold(0.0, f64::max);
        assert!(worst < 1e-12, "{worst}");
    }

    #[test]
    fn exit_probabilities_are_a_measure_and_the_maps_value_at_the_start() {
        let mesh = creased();
        let w = convex_weights(&mesh);
        let (_, solver) = on_circle(&mesh, &w);
        let start = 70;
        let measure = solver.exit_probabilities(start);
        let fixed = mesh.topology().boundary_vertex_mask();
        assert!(measure.iter().all(|&m| m >= -1e-15));
        let total: f64 = measure.iter().sum();
        assert!((total - 1.0).abs() < 1e-12, "{total}");
        // Against the map solved forward with one fixed node at 1.
        let b = (0..fixed.len())
            .find(|&v| fixed[v] && measure[v] > 1e-3)
            .unwrap();
        let mut values = vec![C64::new(0.0, 0.0); fixed.len()];
        values[b] = C64::new(1.0, 0.0);
        let u = solver.solve(&values);
        assert!((u[start].re - measure[b]).abs() < 1e-12);
    }
}
