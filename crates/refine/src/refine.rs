//! Algorithm 2 of the paper: refine a diffeomorphism known on a coarse grid.

use crate::{bicubic_at, cell_mu};
use bhf_flow::{flow_step, fold_threshold, mu_residual_l2, FixedPoints, Solver, StepOptions};
use bhf_mesh::{count_flipped, DirichletError, LinearBeltramiSolver, TriMesh, C64};
use serde::{Deserialize, Serialize};
use std::time::Instant;
use thiserror::Error;

/// Why a refinement cannot run.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum RefineError {
    #[error("max_iterations is 0: the flow needs at least one iteration")]
    NoIterations,
    #[error("the fine grid must have a whole number of cells per coarse cell: {fine} is not a multiple of {coarse}")]
    NotDivisible { fine: usize, coarse: usize },
    #[error("the coarse map folds {0} of its faces: it is not a diffeomorphism")]
    FoldedCoarse(usize),
    #[error("the coarse grid has {0} cells per side; the bicubic μ needs at least 3")]
    TooCoarse(usize),
    #[error("the linear Beltrami solve toward the bicubic μ has no unique solution: {0}")]
    LinearBeltrami(#[from] DirichletError),
    #[error("the linear Beltrami solution folds {0} faces; use solver = \"bhf\"")]
    LinearBeltramiFolds(usize),
    #[error("could not restore the coarse nodes without folding a face in {iterations} iterations (largest deviation left {deviation:e})")]
    RestoreFailed { iterations: usize, deviation: f64 },
}

/// Options of [`refine`]; the config file's `[options]` table.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RefineOptions {
    pub max_iterations: usize,
    /// Stop (once the coarse nodes are restored) when an iteration lowers the residual by less
    /// than this fraction of itself.
    pub stall_tolerance: f64,
    pub step: StepOptions,
    /// `Bhf`: the flow loop. `Lbs`: one linear Beltrami solve toward the same bicubic μ with
    /// `f0` at the coarse nodes, no flow steps (the loop options are then unused).
    pub solver: Solver,
}

impl Default for RefineOptions {
    fn default() -> Self {
        Self {
            max_iterations: 50,
            stall_tolerance: 1e-2,
            step: StepOptions::default(),
            solver: Solver::Bhf,
        }
    }
}

/// One iteration: a flow step, then the restore of the coarse nodes.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RefineRecord {
    pub iteration: usize,
    pub mu_residual_l2: f64,
    pub t: f64,
    /// Fraction of the bilinear restore applied (1: the coarse nodes are exact).
    pub restore_fraction: f64,
    /// Largest `|f − f0|` over the coarse nodes after the restore.
    pub coarse_max_deviation: f64,
    pub seconds: f64,
}

/// The refined map and how it got there.
#[derive(Debug, Clone, PartialEq)]
pub struct Refinement {
    /// The fine map, `(H+1)²`: `f0` at every coarse node, no face flipped.
    pub map: Vec<C64>,
    /// The target μ on the fine faces: the bicubic interpolation of the coarse cells' μ.
    pub target_mu: Vec<C64>,
    pub initial_mu_residual_l2: f64,
    /// Empty for [`Solver::Lbs`]: its one solve gives the map, `initial_mu_residual_l2` its
    /// residual.
    pub history: Vec<RefineRecord>,
    pub solver: Solver,
}

impl Refinement {
    pub fn mu_residual_l2(&self) -> f64 {
        self.history
            .last()
            .map_or(self.initial_mu_residual_l2, |r| r.mu_residual_l2)
    }

    /// Largest `|f − f0|` over the coarse nodes (0: reproduced exactly).
    pub fn coarse_max_deviation(&self) -> f64 {
        self.history.last().map_or(0.0, |r| r.coarse_max_deviation)
    }
}

/// Refines `f0`, known on the coarse grid-layout mesh `coarse` (`L × L` cells), onto `fine`
/// (`H × H` cells, `H` a multiple of `L`, the same grid layout, planar or lifted to a surface).
///
/// The target μ of the fine faces is the bicubic interpolation of the coarse cells' μ. With
/// [`Solver::Bhf`] the fine map starts as the fine mesh's `x + iy`, flows toward it, and after
/// each step every fine vertex is sent by its coarse cell's bilinear coordinates in the
/// current quad to the same coordinates in `f0`'s quad (so `f = f0` at the coarse nodes), as
/// far as no face folds. With [`Solver::Lbs`] the map is the one linear Beltrami solve of
/// [`linear_beltrami_refinement`], refused if it folds.
pub fn refine(
    coarse: &TriMesh,
    f0: &[C64],
    fine: &TriMesh,
    options: &RefineOptions,
    progress: impl FnMut(&RefineRecord),
) -> Result<Refinement, RefineError> {
    if options.max_iterations == 0 && options.solver == Solver::Bhf {
        return Err(RefineError::NoIterations);
    }
    let grids = Grids::new(coarse, f0, fine)?;
    match options.solver {
        Solver::Bhf => flow_refinement(coarse, f0, fine, grids, options, progress),
        Solver::Lbs => grids.linear_beltrami(f0, fine)?.checked(),
    }
}

/// The linear Beltrami solution of the refinement problem: the bicubic target μ of
/// [`refine`], Dirichlet values `f0` at the coarse nodes only, one sparse solve. The fine
/// boundary vertices between coarse nodes get the natural (zero conormal flux) condition:
/// the coarse data says nothing about them, and pinning them to, say, the bilinear boundary
/// would impose a shape the target μ does not ask for. The price: values at isolated points
/// hold a 2D elliptic solution only weakly, so the free boundary scallops between the nodes and
/// the map may fold there, the more so the larger `H / L`. The comparison experiments report a
/// folded result like the interpolation baselines, while [`refine`] with [`Solver::Lbs`]
/// refuses it.
pub fn linear_beltrami_refinement(
    coarse: &TriMesh,
    f0: &[C64],
    fine: &TriMesh,
) -> Result<LinearBeltramiRefinement, RefineError> {
    Grids::new(coarse, f0, fine)?.linear_beltrami(f0, fine)
}

/// What [`linear_beltrami_refinement`] makes: a fine map equal to `f0` at the coarse nodes
/// (bit for bit), possibly folded.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearBeltramiRefinement {
    /// `(H+1)²`; not a diffeomorphism when `flipped_faces > 0`.
    pub map: Vec<C64>,
    pub target_mu: Vec<C64>,
    pub mu_residual_l2: f64,
    /// Faces with `J ≤ 0`.
    pub flipped_faces: usize,
}

impl LinearBeltramiRefinement {
    /// The refinement, if the solution folds nothing.
    fn checked(self) -> Result<Refinement, RefineError> {
        if self.flipped_faces > 0 {
            return Err(RefineError::LinearBeltramiFolds(self.flipped_faces));
        }
        Ok(Refinement {
            map: self.map,
            target_mu: self.target_mu,
            initial_mu_residual_l2: self.mu_residual_l2,
            history: Vec::new(),
            solver: Solver::Lbs,
        })
    }
}

/// The checked sizes of a refinement and its target μ on the fine faces, which both solvers
/// share.
struct Grids {
    /// Coarse cells per side.
    l: usize,
    /// Fine cells per coarse cell.
    k: usize,
    target: Vec<C64>,
}

impl Grids {
    fn new(coarse: &TriMesh, f0: &[C64], fine: &TriMesh) -> Result<Self, RefineError> {
        let (l, h) = (cells_per_side(coarse), cells_per_side(fine));
        if l < 3 {
            return Err(RefineError::TooCoarse(l));
        }
        if h % l != 0 {
            return Err(RefineError::NotDivisible { fine: h, coarse: l });
        }
        let flipped = count_flipped(coarse, f0);
        if flipped > 0 {
            return Err(RefineError::FoldedCoarse(flipped));
        }
        let centroids: Vec<C64> = (0..fine.num_faces())
            .map(|t| {
                fine.faces()[t]
                    .iter()
                    .map(|&v| C64::new(fine.positions()[v][0], fine.positions()[v][1]))
                    .sum::<C64>()
                    / 3.0
            })
            .collect();
        let target = bicubic_at(&cell_mu(coarse, f0), l, &centroids);
        Ok(Self {
            l,
            k: h / l,
            target,
        })
    }

    /// The fine vertex of coarse node `(i, j)`.
    fn node(&self, i: usize, j: usize) -> usize {
        (j * self.k) * (self.l * self.k + 1) + i * self.k
    }

    fn linear_beltrami(
        self,
        f0: &[C64],
        fine: &TriMesh,
    ) -> Result<LinearBeltramiRefinement, RefineError> {
        let mut at_node = vec![false; fine.num_vertices()];
        let mut values = vec![C64::new(0.0, 0.0); fine.num_vertices()];
        for j in 0..=self.l {
            for i in 0..=self.l {
                at_node[self.node(i, j)] = true;
                values[self.node(i, j)] = f0[j * (self.l + 1) + i];
            }
        }
        let map = LinearBeltramiSolver::new(fine, &self.target, &at_node)?.solve(&values);
        Ok(LinearBeltramiRefinement {
            mu_residual_l2: mu_residual_l2(fine, &map, &self.target),
            flipped_faces: count_flipped(fine, &map),
            map,
            target_mu: self.target,
        })
    }
}

/// Algorithm 2: flow steps from the identity, each followed by the bilinear restore of the
/// coarse nodes, until the residual stalls.
fn flow_refinement(
    coarse: &TriMesh,
    f0: &[C64],
    fine: &TriMesh,
    grids: Grids,
    options: &RefineOptions,
    mut progress: impl FnMut(&RefineRecord),
) -> Result<Refinement, RefineError> {
    let (l, k) = (grids.l, grids.k);
    let node = |i: usize, j: usize| grids.node(i, j);
    let fixed = fixed_nodes(coarse, l, &node);
    let moving = vec![true; fine.num_vertices()];
    let mut f = fine.source_points();
    let initial = mu_residual_l2(fine, &f, &grids.target);
    let mut history: Vec<RefineRecord> = Vec::new();
    let clock = Instant::now();
    restore_coarse_nodes(fine, &mut f, f0, l, k);
    for iteration in 1..=options.max_iterations {
        let step = flow_step(
            fine,
            &mut f,
            &grids.target,
            fine.face_areas(),
            fixed,
            &moving,
            options.step,
        );
        let restore_fraction = restore_coarse_nodes(fine, &mut f, f0, l, k);
        let next = mu_residual_l2(fine, &f, &grids.target);
        let coarse_max_deviation = (0..=l)
            .flat_map(|j| (0..=l).map(move |i| (i, j)))
            .map(|(i, j)| (f[node(i, j)] - f0[j * (l + 1) + i]).norm())
            .fold(0.0, f64::max);
        let record = RefineRecord {
            iteration,
            mu_residual_l2: next,
            t: step.t,
            restore_fraction,
            coarse_max_deviation,
            seconds: clock.elapsed().as_secs_f64(),
        };
        progress(&record);
        let previous = history.last().map_or(initial, |r| r.mu_residual_l2);
        history.push(record);
        let stalled = step.t == 0.0 || previous - next < options.stall_tolerance * previous;
        if restore_fraction == 1.0 && stalled {
            break;
        }
    }
    let last = history.last().expect("at least one iteration");
    if last.coarse_max_deviation != 0.0 {
        return Err(RefineError::RestoreFailed {
            iterations: history.len(),
            deviation: last.coarse_max_deviation,
        });
    }
    Ok(Refinement {
        map: f,
        target_mu: grids.target,
        initial_mu_residual_l2: initial,
        history,
        solver: Solver::Bhf,
    })
}

fn cells_per_side(mesh: &TriMesh) -> usize {
    (mesh.num_vertices() as f64).sqrt().round() as usize - 1
}

/// The fine vertices of the coarse nodes nearest the points 0 and 1.
fn fixed_nodes(coarse: &TriMesh, l: usize, node: &impl Fn(usize, usize) -> usize) -> FixedPoints {
    let at = |z: C64| {
        let v = coarse.nearest_vertex(z);
        node(v % (l + 1), v / (l + 1))
    };
    FixedPoints {
        p: at(C64::new(0.0, 0.0)),
        q: at(C64::new(1.0, 0.0)),
    }
}

/// Sends every fine vertex of each coarse cell from the current quad of the cell's corners to
/// the same bilinear coordinates in `f0`'s quad, as far along that move as no face folds
/// (half the first folding fraction, at most 1). At a fraction of 1 the coarse nodes get
/// `f0` exactly. Returns the fraction. `f`: `(H+1)²`; `f0`: `(L+1)²`; `k = H / L`.
pub fn restore_coarse_nodes(fine: &TriMesh, f: &mut [C64], f0: &[C64], l: usize, k: usize) -> f64 {
    let h = l * k;
    let side = h + 1;
    let node = |i: usize, j: usize| (j * k) * side + i * k;
    let target: Vec<C64> = (0..side * side)
        .map(|v| {
            let (i, j) = (v % side, v / side);
            let (ci, cj) = ((i / k).min(l - 1), (j / k).min(l - 1));
            let current = [
                node(ci, cj),
                node(ci + 1, cj),
                node(ci + 1, cj + 1),
                node(ci, cj + 1),
            ]
            .map(|n| f[n]);
            let goal = [(ci, cj), (ci + 1, cj), (ci + 1, cj + 1), (ci, cj + 1)]
                .map(|(a, b)| f0[b * (l + 1) + a]);
            let guess = (
                ((i - ci * k) as f64 / k as f64),
                ((j - cj * k) as f64 / k as f64),
            );
            let (s, t) = inverse_bilinear(&current, f[v], guess);
            bilinear(&goal, s, t)
        })
        .collect();
    let delta: Vec<C64> = target.iter().zip(f.iter()).map(|(a, b)| a - b).collect();
    let fraction = (0.5 * fold_threshold(fine, f, &delta)).min(1.0);
    for (v, value) in f.iter_mut().enumerate() {
        *value = if fraction == 1.0 {
            target[v]
        } else {
            *value + fraction * delta[v]
        };
    }
    if fraction == 1.0 {
        for j in 0..=l {
            for i in 0..=l {
                f[node(i, j)] = f0[j * (l + 1) + i];
            }
        }
    }
    fraction
}

fn bilinear(q: &[C64; 4], s: f64, t: f64) -> C64 {
    q[0] * (1.0 - s) * (1.0 - t) + q[1] * s * (1.0 - t) + q[2] * s * t + q[3] * (1.0 - s) * t
}

/// `(s, t)` with `bilinear(q, s, t) = w`, by Newton's method from `guess` (the vertex's place
/// in its cell of the source grid, exact for the identity).
fn inverse_bilinear(q: &[C64; 4], w: C64, guess: (f64, f64)) -> (f64, f64) {
    let (mut s, mut t) = guess;
    for _ in 0..30 {
        let r = bilinear(q, s, t) - w;
        let ds = (q[1] - q[0]) * (1.0 - t) + (q[2] - q[3]) * t;
        let dt = (q[3] - q[0]) * (1.0 - s) + (q[2] - q[1]) * s;
        let det = ds.re * dt.im - ds.im * dt.re;
        if det == 0.0 {
            break;
        }
        let (us, ut) = (
            (r.re * dt.im - r.im * dt.re) / det,
            (ds.re * r.im - ds.im * r.re) / det,
        );
        s -= us;
        t -= ut;
        if us.abs().max(ut.abs()) < 1e-15 {
            break;
        }
    }
    (s, t)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inverse_bilinear_inverts() {
        let q = [
            C64::new(0.0, 0.0),
            C64::new(1.2, 0.1),
            C64::new(1.0, 1.3),
            C64::new(-0.1, 0.9),
        ];
        for (s, t) in [(0.3, 0.7), (0.0, 1.0), (0.9, 0.05)] {
            let (a, b) = inverse_bilinear(&q, bilinear(&q, s, t), (0.5, 0.5));
            assert!((a - s).abs() < 1e-12 && (b - t).abs() < 1e-12);
        }
    }
}
