//! The unit of work of the pipeline: one subproblem's landmark matching, as plain data in and
//! out, so that the same unit can run in this process or as a cluster job. A unit carries its
//! region as a mesh of its own (positions, faces, the flattening's values), so a solve needs
//! nothing else.

use crate::Subproblem;
use bhf_landmarks::{match_landmarks, LandmarkError};
use bhf_mesh::{count_flipped, reindexed, MeshError, TriMesh, C64};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::time::Instant;
use thiserror::Error;

/// One subproblem to solve: its region and where its curves' vertices go.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Unit {
    pub id: usize,
    /// Patch id of each region vertex; the region's own ids index this list.
    pub vertices: Vec<usize>,
    /// Surface position of each region vertex.
    pub positions: Vec<[f64; 3]>,
    /// The region's faces, in region ids.
    pub faces: Vec<[usize; 3]>,
    /// The flattening at each region vertex: kept on the region's edge, the start inside.
    pub start: Vec<[f64; 2]>,
    pub curves: Vec<UnitCurve>,
}

/// A curve of a unit: its vertices in order (region ids) and the target of each.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct UnitCurve {
    pub name: String,
    pub vertices: Vec<usize>,
    /// `[x, y]` in the disk, one per vertex.
    pub targets: Vec<[f64; 2]>,
}

impl Unit {
    /// The unit of `subproblem` on the patch `mesh` flattened to `uv` (`V`); `curves` give
    /// each of the subproblem's curves as `(name, patch vertices, targets)`.
    pub fn new(
        mesh: &TriMesh,
        uv: &[C64],
        subproblem: &Subproblem,
        curves: &[(String, Vec<usize>, Vec<C64>)],
    ) -> Self {
        let (faces, vertices) =
            reindexed(mesh.faces(), &subproblem.region_faces, mesh.num_vertices());
        let mut local = vec![usize::MAX; mesh.num_vertices()];
        for (i, &v) in vertices.iter().enumerate() {
            local[v] = i;
        }
        Self {
            id: subproblem.id,
            positions: vertices.iter().map(|&v| mesh.positions()[v]).collect(),
            start: vertices.iter().map(|&v| [uv[v].re, uv[v].im]).collect(),
            vertices,
            faces,
            curves: curves
                .iter()
                .map(|(name, ids, targets)| UnitCurve {
                    name: name.clone(),
                    vertices: ids.iter().map(|&v| local[v]).collect(),
                    targets: targets.iter().map(|z| [z.re, z.im]).collect(),
                })
                .collect(),
        }
    }

    /// Checks what a unit read from a file must hold before a solve indexes it: one position and
    /// one start value per vertex, all finite; face and curve ids in range; one target per
    /// curve vertex, finite.
    pub fn check(&self) -> Result<(), UnitError> {
        let bad = |what: String| Err(UnitError::Inconsistent(self.id, what));
        let n = self.vertices.len();
        if self.positions.len() != n || self.start.len() != n {
            return bad(format!(
                "{n} vertices, {} positions and {} start values",
                self.positions.len(),
                self.start.len()
            ));
        }
        let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
        if !self.positions.iter().all(|p| finite(p)) || !self.start.iter().all(|p| finite(p)) {
            return bad("a position or start value is not finite".into());
        }
        if let Some(f) = self.faces.iter().position(|f| f.iter().any(|&v| v >= n)) {
            return bad(format!("face {f} refers to a vertex beyond its {n}"));
        }
        for c in &self.curves {
            if c.vertices.len() != c.targets.len() || c.vertices.iter().any(|&v| v >= n) {
                return bad(format!(
                    "curve {}: its vertices and targets do not match",
                    c.name
                ));
            }
            if !c.targets.iter().all(|t| finite(t)) {
                return bad(format!("curve {}: a target is not finite", c.name));
            }
        }
        Ok(())
    }

    /// Every `(region vertex, target)` of the unit's curves.
    pub fn landmarks(&self) -> impl Iterator<Item = (usize, C64)> + '_ {
        self.curves.iter().flat_map(|c| {
            c.vertices
                .iter()
                .zip(&c.targets)
                .map(|(&v, &[x, y])| (v, C64::new(x, y)))
        })
    }
}

/// A solved unit: the local map on the region's vertices.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LocalSolution {
    pub id: usize,
    /// `(patch vertex, value [x, y])` for every vertex of the region.
    pub values: Vec<(usize, [f64; 2])>,
    /// Linear Beltrami solves of the landmark matching.
    pub solves: usize,
    /// Stages of its continuation on the targets (1: none needed).
    pub stages: usize,
    pub flipped_faces: usize,
    /// Largest distance of a landmark vertex from its target.
    pub landmark_max_error: f64,
    pub seconds: f64,
}

/// Why a unit has no solution.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum UnitError {
    #[error("subproblem {0}: its region is not a valid mesh: {1}")]
    Region(usize, MeshError),
    #[error("subproblem {0}: the unit is inconsistent: {1}")]
    Inconsistent(usize, String),
    #[error("subproblem {unit}{}: {cause}", curve_note(.curve))]
    Matching {
        unit: usize,
        /// The curve, and the position along it of the vertex, the error is about.
        curve: Option<(String, usize, usize)>,
        cause: LandmarkError,
    },
}

fn curve_note(curve: &Option<(String, usize, usize)>) -> String {
    match curve {
        Some((name, k, n)) => format!(" (curve {name}, its vertex {} of {n})", k + 1),
        None => String::new(),
    }
}

/// Solves one unit: the landmark matching on its region.
pub fn solve_unit(unit: &Unit) -> Result<LocalSolution, UnitError> {
    let clock = Instant::now();
    unit.check()?;
    let mesh = TriMesh::new(unit.positions.clone(), unit.faces.clone())
        .map_err(|e| UnitError::Region(unit.id, e))?;
    let start: Vec<C64> = unit.start.iter().map(|&[x, y]| C64::new(x, y)).collect();
    let landmarks: Vec<(usize, C64)> = unit.landmarks().collect();
    let region = vec![true; mesh.num_faces()];
    let matching = match_landmarks(&mesh, &start, &region, &landmarks)
        .map_err(|source| matching_error(unit, source))?;
    let landmark_max_error = landmarks
        .iter()
        .map(|&(v, t)| (matching.map[v] - t).norm())
        .fold(0.0, f64::max);
    Ok(LocalSolution {
        id: unit.id,
        values: unit
            .vertices
            .iter()
            .zip(&matching.map)
            .map(|(&v, z)| (v, [z.re, z.im]))
            .collect(),
        solves: matching.solves,
        stages: matching.stages,
        flipped_faces: count_flipped(&mesh, &matching.map),
        landmark_max_error,
        seconds: clock.elapsed().as_secs_f64(),
    })
}

/// The matching's error, with the curve of the vertex it names.
fn matching_error(unit: &Unit, cause: LandmarkError) -> UnitError {
    let vertex = match cause {
        LandmarkError::Unreachable { vertex, .. } | LandmarkError::LandmarkOffRegion(vertex) => {
            Some(vertex)
        }
        _ => None,
    };
    let curve = vertex.and_then(|v| {
        unit.curves.iter().find_map(|c| {
            let k = c.vertices.iter().position(|&u| u == v)?;
            Some((c.name.clone(), k, c.vertices.len()))
        })
    });
    UnitError::Matching {
        unit: unit.id,
        curve,
        cause,
    }
}

/// Solves all units in parallel; each result is streamed through a channel to `on_done` on
/// the calling thread as soon as it is ready (progress, logging). Returns the solutions in
/// unit order, whatever order they finished in; on failure, the error of the first failing
/// unit in that order.
pub fn solve_units(
    units: &[Unit],
    on_done: impl FnMut(&LocalSolution),
) -> Result<Vec<LocalSolution>, UnitError> {
    solve_units_beside(units, on_done, || ()).0
}

/// [`solve_units`], with `beside` run on the same thread pool meanwhile: work that needs no
/// solution takes the threads that the units, unequal in size, leave idle. Returns its result
/// too.
pub fn solve_units_beside<R: Send>(
    units: &[Unit],
    mut on_done: impl FnMut(&LocalSolution),
    beside: impl FnOnce() -> R + Send,
) -> (Result<Vec<LocalSolution>, UnitError>, R) {
    let (sender, receiver) = crossbeam::channel::unbounded();
    let mut results: Vec<Option<Result<LocalSolution, UnitError>>> = vec![None; units.len()];
    // The solving runs on the rayon pool from a plain thread, so that the receiving loop here
    // never holds a pool worker (with one worker, that would deadlock).
    let other = std::thread::scope(|scope| {
        let worker = scope.spawn(|| {
            rayon::join(
                || {
                    units
                        .par_iter()
                        .enumerate()
                        .for_each_with(sender, |s, (k, unit)| {
                            let _ = s.send((k, solve_unit(unit)));
                        })
                },
                beside,
            )
            .1
        });
        for (k, result) in receiver.iter() {
            if let Ok(solution) = &result {
                on_done(solution);
            }
            results[k] = Some(result);
        }
        worker
            .join()
            .unwrap_or_else(|panic| std::panic::resume_unwind(panic))
    });
    let solutions = results
        .into_iter()
        .map(|r| r.expect("every unit reported"))
        .collect();
    (solutions, other)
}
