//! The adaptive step of the flow (`docs/method.md` §3, paper §4.2), and one whole flow
//! step: direction toward a target μ, then the best safe step along it.

use crate::{flow_direction_with, CauchyOptions, FixedPoints};
use bhf_mesh::{
    count_flipped, differentials, distortion_threshold, first_reach, Differential, TriMesh, C64,
};
use serde::{Deserialize, Serialize};

/// Limits of the step search, and how the direction is evaluated.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct StepOptions {
    /// The step never exceeds this fraction of the first time a face's Jacobian reaches 0
    /// (the paper's `t_thr / 2`).
    pub threshold_fraction: f64,
    /// Cap on the step when no face ever folds along the direction (`t_thr = ∞`).
    pub max_step: f64,
    /// `t_thr` is the first time a face reaches this `|μ|` (1: the time it folds). Below 1,
    /// no step takes a face there from below.
    pub max_abs_mu: f64,
    /// The evaluation of the direction's Cauchy sums.
    pub cauchy: CauchyOptions,
}

impl Default for StepOptions {
    fn default() -> Self {
        Self {
            threshold_fraction: 0.5,
            max_step: 1e3,
            max_abs_mu: 1.0,
            cauchy: CauchyOptions::default(),
        }
    }
}

/// The chosen step along a direction.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct AdaptiveStep {
    /// The step taken (0 if no step lowers the energy).
    pub t: f64,
    /// First time a face's `|μ|` reaches `max_abs_mu` (its Jacobian vanishes, for a face
    /// already past it) along the direction (`∞` if never).
    pub t_threshold: f64,
    /// `E(0) = Σ_T w_T |μ(f)_T − μ_T|²`.
    pub energy_before: f64,
    /// `E(t)`.
    pub energy_after: f64,
}

/// One face's Beltrami coefficient along `f + t ḟ`: `σ(t) = (b0 + t b1) / (a0 + t a1)`.
#[derive(Clone, Copy)]
struct FaceLine {
    at: Differential,
    slope: Differential,
}

impl FaceLine {
    fn sigma(&self, t: f64) -> C64 {
        (self.at.fzbar + t * self.slope.fzbar) / (self.at.fz + t * self.slope.fz)
    }

    /// Smallest `t > 0` with `|μ(t)| = max_abs_mu` (with 1: `J(t) = 0`), `∞` if none.
    fn first_reach(&self, max_abs_mu: f64) -> f64 {
        first_reach(self.at, self.slope, max_abs_mu)
    }
}

/// Chooses `t ∈ (0, threshold_fraction · t_thr]` (and `≤ max_step`) minimizing
/// `E(t) = Σ_T weights_T |σ_T(t) − target_T|²`, where `σ(t)` is the Beltrami coefficient of
/// `f + t ḟ`.
///
/// Inputs: `f`, `fdot` (`V`); `target`, `weights` (`F`; weights are usually face areas, 0 to
/// ignore a face). The search is safeguarded: `E` on a geometric ladder of steps down from
/// the cap, then golden-section refinement in the bracket of the best rung. The returned step
/// leaves no face flipped (it is halved while rounding would flip one).
pub fn adaptive_step(
    mesh: &TriMesh,
    f: &[C64],
    fdot: &[C64],
    target: &[C64],
    weights: &[f64],
    options: StepOptions,
) -> AdaptiveStep {
    let lines = face_lines(mesh, f, fdot);
    let energy = |t: f64| -> f64 {
        lines
            .iter()
            .zip(target)
            .zip(weights)
            .map(|((line, &mu), &w)| w * (line.sigma(t) - mu).norm_sqr())
            .sum()
    };
    let t_threshold = lines
        .iter()
        .map(|line| {
            // A face already past the cap is only kept from folding.
            let cap = if line.sigma(0.0).norm() < options.max_abs_mu {
                options.max_abs_mu
            } else {
                1.0
            };
            line.first_reach(cap)
        })
        .fold(f64::INFINITY, f64::min);
    let energy_before = energy(0.0);
    let cap = (options.threshold_fraction * t_threshold).min(options.max_step);
    let mut t = minimize_on_ladder(&energy, cap, energy_before);
    while t > 0.0 && count_flipped(mesh, &moved(f, fdot, t)) > 0 {
        t *= 0.5;
    }
    let energy_after = if t > 0.0 { energy(t) } else { energy_before };
    AdaptiveStep {
        t,
        t_threshold,
        energy_before,
        energy_after,
    }
}

fn face_lines(mesh: &TriMesh, f: &[C64], fdot: &[C64]) -> Vec<FaceLine> {
    differentials(mesh, f)
        .into_iter()
        .zip(differentials(mesh, fdot))
        .map(|(at, slope)| FaceLine { at, slope })
        .collect()
}

/// The first `t > 0` at which some face of `f + t·direction` has zero Jacobian (`∞` if none):
/// every `t` below it keeps the map a diffeomorphism. `f`, `direction`: `V` values.
pub fn fold_threshold(mesh: &TriMesh, f: &[C64], direction: &[C64]) -> f64 {
    distortion_threshold(mesh, f, direction, 1.0)
}

/// Rungs `cap · r^k`, `r = 2^{-1/2}`, down to `cap · 2^{-30}`.
const LADDER_RUNGS: i32 = 61;
const GOLDEN_ITERATIONS: usize = 60;

fn minimize_on_ladder(energy: &impl Fn(f64) -> f64, cap: f64, energy_at_zero: f64) -> f64 {
    if !(cap > 0.0) {
        return 0.0;
    }
    let rung = |k: i32| {
        if k < 0 {
            cap
        } else {
            cap * 0.5f64.powf(0.5 * k as f64)
        }
    };
    let values: Vec<f64> = (0..LADDER_RUNGS).map(|k| energy(rung(k))).collect();
    let (best, &best_value) = values
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(b.1))
        .expect("the ladder has rungs");
    if !(best_value < energy_at_zero) {
        return 0.0;
    }
    let best = best as i32;
    let hi = rung(best - 1);
    let lo = if best + 1 < LADDER_RUNGS {
        rung(best + 1)
    } else {
        0.0
    };
    let t = golden_section(energy, lo, hi);
    if energy(t) < best_value {
        t
    } else {
        rung(best)
    }
}

fn golden_section(energy: &impl Fn(f64) -> f64, mut lo: f64, mut hi: f64) -> f64 {
    let ratio = 0.5 * (5f64.sqrt() - 1.0);
    let mut x1 = hi - ratio * (hi - lo);
    let mut x2 = lo + ratio * (hi - lo);
    let (mut e1, mut e2) = (energy(x1), energy(x2));
    for _ in 0..GOLDEN_ITERATIONS {
        if e1 <= e2 {
            hi = x2;
            x2 = x1;
            e2 = e1;
            x1 = hi - ratio * (hi - lo);
            e1 = energy(x1);
        } else {
            lo = x1;
            x1 = x2;
            e1 = e2;
            x2 = lo + ratio * (hi - lo);
            e2 = energy(x2);
        }
    }
    if e1 <= e2 {
        x1
    } else {
        x2
    }
}

/// `f + t ḟ`.
pub(crate) fn moved(f: &[C64], fdot: &[C64], t: f64) -> Vec<C64> {
    f.iter().zip(fdot).map(|(&v, &d)| v + t * d).collect()
}

/// One flow step from `f` toward the coefficient `target`: `ν = target − μ(f)`, the exact
/// direction (only `moving` vertices move; `fixed` stay), the adaptive step, the update.
///
/// Inputs: `f` (`V`, updated in place), `target`, `weights` (`F`), `moving` (`V`).
pub fn flow_step(
    mesh: &TriMesh,
    f: &mut [C64],
    target: &[C64],
    weights: &[f64],
    fixed: FixedPoints,
    moving: &[bool],
    options: StepOptions,
) -> AdaptiveStep {
    let nu: Vec<C64> = differentials(mesh, f)
        .iter()
        .zip(target)
        .zip(weights)
        .map(|((d, &mu), &w)| {
            if w > 0.0 {
                mu - d.mu()
            } else {
                C64::new(0.0, 0.0)
            }
        })
        .collect();
    let fdot = flow_direction_with(mesh, f, &nu, fixed, moving, &options.cauchy);
    let step = adaptive_step(mesh, f, &fdot, target, weights, options);
    for (v, d) in f.iter_mut().zip(&fdot) {
        *v += step.t * d;
    }
    step
}

#[cfg(test)]
mod tests {
    use super::*;
    use bhf_mesh::grid;

    #[test]
    fn threshold_is_where_a_face_first_folds() {
        let mesh = grid(2);
        let f = mesh.source_points();
        // Push the centre vertex (index 4) to the right: some face folds at exactly t = 1.
        let mut fdot = vec![C64::new(0.0, 0.0); mesh.num_vertices()];
        fdot[4] = C64::new(1.0, 0.0);
        let step = adaptive_step(
            &mesh,
            &f,
            &fdot,
            &vec![C64::new(0.0, 0.0); mesh.num_faces()],
            mesh.face_areas(),
            StepOptions::default(),
        );
        assert!(
            (step.t_threshold - 1.0).abs() < 1e-14,
            "{}",
            step.t_threshold
        );
    }

    #[test]
    fn step_finds_the_exact_minimizer_of_an_affine_family() {
        // f = z, ḟ = z̄: σ(t) = t, so the target 0.3 is reached at t = 0.3 with E = 0.
        let mesh = grid(4);
        let f = mesh.source_points();
        let fdot: Vec<C64> = f.iter().map(|z| z.conj()).collect();
        let target = vec![C64::new(0.3, 0.0); mesh.num_faces()];
        let step = adaptive_step(
            &mesh,
            &f,
            &fdot,
            &target,
            mesh.face_areas(),
            StepOptions::default(),
        );
        assert!((step.t - 0.3).abs() < 1e-8, "t = {}", step.t);
        assert!(step.energy_after < 1e-14 && step.energy_before > 0.3);
        // The family folds at t = 1 (σ = 1); the cap is half of it.
        assert!((step.t_threshold - 1.0).abs() < 1e-12);
    }

    #[test]
    fn step_never_passes_half_the_threshold() {
        // Target beyond the fold (σ = 0.9 needs t = 0.9 > t_thr/2): the step stops at 0.5.
        let mesh = grid(4);
        let f = mesh.source_points();
        let fdot: Vec<C64> = f.iter().map(|z| z.conj()).collect();
        let target = vec![C64::new(0.9, 0.0); mesh.num_faces()];
        let step = adaptive_step(
            &mesh,
            &f,
            &fdot,
            &target,
            mesh.face_areas(),
            StepOptions::default(),
        );
        assert!(step.t <= 0.5 * step.t_threshold && step.t > 0.49);
        assert_eq!(count_flipped(&mesh, &moved(&f, &fdot, step.t)), 0);
    }
}
