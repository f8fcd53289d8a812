//! Rebuilding a map from a Beltrami coefficient by iterating flow steps from a start map.

use crate::{flow_step, FixedPoints, StepOptions};
use bhf_mesh::{beltrami_coefficients, count_flipped, TriMesh, C64};
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// When to stop iterating.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ReconstructOptions {
    pub max_iterations: usize,
    /// Stop when one step lowers the residual by less than this fraction of all that the
    /// steps so far have gained (`E` stalls: further steps buy nothing worth their cost).
    pub stall_tolerance: f64,
    /// Stop when the residual `‖μ(f) − μ‖₂` falls below this.
    pub residual_tolerance: f64,
    pub step: StepOptions,
}

impl Default for ReconstructOptions {
    fn default() -> Self {
        Self {
            max_iterations: 100,
            stall_tolerance: 1e-3,
            residual_tolerance: 1e-12,
            step: StepOptions::default(),
        }
    }
}

/// One iteration's figures, for progress and the JSON summary.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct IterationRecord {
    pub iteration: usize,
    /// `‖μ(f) − μ‖₂ = sqrt(Σ_T area_T |μ(f)_T − μ_T|²)` after the step.
    pub mu_residual_l2: f64,
    pub t: f64,
    pub t_threshold: f64,
    pub seconds: f64,
}

/// The reconstructed map and how it got there.
#[derive(Debug, Clone, PartialEq)]
pub struct Reconstruction {
    /// The map, `V`.
    pub map: Vec<C64>,
    /// The residual of the start map.
    pub initial_mu_residual_l2: f64,
    pub history: Vec<IterationRecord>,
}

impl Reconstruction {
    /// The residual of the returned map.
    pub fn mu_residual_l2(&self) -> f64 {
        self.history
            .last()
            .map_or(self.initial_mu_residual_l2, |r| r.mu_residual_l2)
    }
}

/// `‖μ(f) − target‖₂` with the face areas as weights.
pub fn mu_residual_l2(mesh: &TriMesh, f: &[C64], target: &[C64]) -> f64 {
    beltrami_coefficients(mesh, f)
        .iter()
        .zip(target)
        .zip(mesh.face_areas())
        .map(|((m, t), a)| a * (m - t).norm_sqr())
        .sum::<f64>()
        .sqrt()
}

/// Flows the diffeomorphism `start` (`V`) toward the Beltrami coefficient `target` (`F`,
/// `|μ| < 1`) over all faces, every vertex but the two `fixed` moving, until the residual
/// stalls. `progress` sees each iteration as it ends.
///
/// Panics if `start` has a flipped face (callers check their input first).
pub fn reconstruct(
    mesh: &TriMesh,
    start: Vec<C64>,
    target: &[C64],
    fixed: FixedPoints,
    options: &ReconstructOptions,
    mut progress: impl FnMut(&IterationRecord),
) -> Reconstruction {
    assert_eq!(
        count_flipped(mesh, &start),
        0,
        "the start map must be a diffeomorphism"
    );
    let moving = vec![true; mesh.num_vertices()];
    let mut f = start;
    let initial = mu_residual_l2(mesh, &f, target);
    let mut history: Vec<IterationRecord> = Vec::new();
    let mut residual = initial;
    let clock = Instant::now();
    for iteration in 1..=options.max_iterations {
        if residual <= options.residual_tolerance {
            break;
        }
        let step = flow_step(
            mesh,
            &mut f,
            target,
            mesh.face_areas(),
            fixed,
            &moving,
            options.step,
        );
        let next = step.energy_after.sqrt();
        let record = IterationRecord {
            iteration,
            mu_residual_l2: next,
            t: step.t,
            t_threshold: step.t_threshold,
            seconds: clock.elapsed().as_secs_f64(),
        };
        progress(&record);
        history.push(record);
        let stalled = step.t == 0.0 || residual - next < options.stall_tolerance * (initial - next);
        residual = next;
        if stalled {
            break;
        }
    }
    Reconstruction {
        map: f,
        initial_mu_residual_l2: initial,
        history,
    }
}
