//! The unit of work of the pipeline: one subproblem's landmark matching, as plain data in and
//! out, so that the same unit can run in this process or as a cluster job.

use bhf_landmarks::{match_landmarks, LandmarkError};
use bhf_mesh::{count_flipped, TriMesh, C64};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// One subproblem to solve: its region and where its landmark vertices go.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Unit {
    pub id: usize,
    pub region_faces: Vec<usize>,
    /// `(patch vertex, target [x, y] in the disk)`.
    pub landmarks: Vec<(usize, [f64; 2])>,
}

/// A solved unit: the local map on the region's vertices.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LocalSolution {
    pub id: usize,
    /// `(patch vertex, value [x, y])` for every vertex of the region.
    pub values: Vec<(usize, [f64; 2])>,
    pub repair_rounds: usize,
    pub flipped_faces: usize,
    /// Largest distance of a landmark vertex from its target.
    pub landmark_max_error: f64,
    pub seconds: f64,
}

/// Solves one unit on the patch `mesh` whose disk map is `uv`.
pub fn solve_unit(mesh: &TriMesh, uv: &[C64], unit: &Unit) -> Result<LocalSolution, LandmarkError> {
    let clock = Instant::now();
    let mut region = vec![false; mesh.num_faces()];
    for &t in &unit.region_faces {
        region[t] = true;
    }
    let landmarks: Vec<(usize, C64)> = unit
        .landmarks
        .iter()
        .map(|&(v, [x, y])| (v, C64::new(x, y)))
        .collect();
    let matching = match_landmarks(mesh, uv, &region, &landmarks)?;
    let mut in_region = vec![false; mesh.num_vertices()];
    for &t in &unit.region_faces {
        for &v in &mesh.faces()[t] {
            in_region[v] = true;
        }
    }
    let values = (0..mesh.num_vertices())
        .filter(|&v| in_region[v])
        .map(|v| (v, [matching.map[v].re, matching.map[v].im]))
        .collect();
    let landmark_max_error = landmarks
        .iter()
        .map(|&(v, t)| (matching.map[v] - t).norm())
        .fold(0.0, f64::max);
    Ok(LocalSolution {
        id: unit.id,
        values,
        repair_rounds: matching.repair_rounds,
        flipped_faces: count_flipped(mesh, &matching.map),
        landmark_max_error,
        seconds: clock.elapsed().as_secs_f64(),
    })
}

/// Solves all units in parallel; each result is streamed through a channel to `on_done` on
/// the calling thread as soon as it is ready (progress, logging). Returns the solutions in
/// unit order, whatever order they finished in.
pub fn solve_units(
    mesh: &TriMesh,
    uv: &[C64],
    units: &[Unit],
    mut on_done: impl FnMut(&LocalSolution),
) -> Result<Vec<LocalSolution>, LandmarkError> {
    let (sender, receiver) = crossbeam::channel::unbounded();
    let mut solutions: Vec<Option<LocalSolution>> = vec![None; units.len()];
    let mut first_error = None;
    // The solving runs on the rayon pool from a plain thread, so that the receiving loop here
    // never holds a pool worker (with one worker, that would deadlock).
    std::thread::scope(|scope| {
        scope.spawn(|| {
            units
                .par_iter()
                .enumerate()
                .for_each_with(sender, |s, (k, unit)| {
                    let _ = s.send((k, solve_unit(mesh, uv, unit)));
                });
        });
        for (k, result) in receiver.iter() {
            match result {
                Ok(solution) => {
                    on_done(&solution);
                    solutions[k] = Some(solution);
                }
                Err(e) => {
                    first_error.get_or_insert((k, e));
                }
            }
        }
    });
    if let Some((_, e)) = first_error {
        return Err(e);
    }
    Ok(solutions
        .into_iter()
        .map(|s| s.expect("every unit reported"))
        .collect())
}
