//! Landmark matching on a region of the patch: quasi-conformal landmark registration
//! (Lam & Lui 2014) on the region, with a continuation on the targets when it does not settle
//! (`docs/method.md` §7.5).
//!
//! From the flattening, the first map is the quasi-harmonic one: the linear Beltrami solution
//! with the flattening's own μ (the surface's conformal structure), the region's boundary
//! kept and every landmark vertex on its target. Where that folds or nearly folds a face, the
//! map is rebuilt with its μ truncated below the face's cap, under the same values, until no
//! face is left above its cap. A face's cap is [`MATCHING_MAX_ABS_MU`], or where the start is
//! already that anisotropic (the rim of an area-balanced disk), the start's own `|μ|` plus
//! [`MATCHING_HEADROOM`], up to the flattening's cap: the matching can move a curve there too. When the rebuilds do not settle, the targets are
//! approached in stages (a fraction of the way from where the landmarks are, each stage
//! settled by the same rebuilds from the last stage's μ), halving a stage that does not settle.

use crate::LandmarkError;
use crate::FLATTENING_MAX_ABS_MU;
use bhf_mesh::{differentials, reindexed, LinearBeltramiSolver, TriMesh, C64};

/// A local landmark-matching map on a region.
#[derive(Debug, Clone, PartialEq)]
pub struct Matching {
    /// Values on every patch vertex, `V`: the solved map in the region, `start` elsewhere.
    pub map: Vec<C64>,
    /// Linear Beltrami solves it took (1: the quasi-harmonic map was fold-free at once).
    pub solves: usize,
    /// Stages of the continuation on the targets (1: the targets were reached in one).
    pub stages: usize,
}

/// No face of a landmark map gets a larger `|μ|` (against the surface)…
pub const MATCHING_MAX_ABS_MU: f64 = 0.9;
/// … unless its start is within this of it: then its start's `|μ|` plus this, at most
/// [`FLATTENING_MAX_ABS_MU`].
const MATCHING_HEADROOM: f64 = 0.05;
/// Truncated coefficients get this fraction of the cap, so that the rebuilt map lands under it.
const TRUNCATION: f64 = 0.98;
/// Rebuilds one stage may take before it counts as unsettled.
const REBUILDS_PER_STAGE: usize = 30;
/// The continuation gives up when a stage would have to be shorter than this.
const SMALLEST_STAGE: f64 = 1.0 / 1024.0;

/// The map on the faces flagged `region` (`F`) that keeps `start` (`V`, a diffeomorphism of
/// the region) on the region's boundary, sends each
/// landmark vertex `(v, target)` exactly to its target, and has no face folded or above the
/// cap, by the rebuilds and stages of the module doc.
/// Errors: a landmark off the region's interior, a region that is no manifold mesh, targets
/// that cannot be reached under the cap (the landmark farthest from its target is named).
pub fn match_landmarks(
    mesh: &TriMesh,
    start: &[C64],
    region: &[bool],
    landmarks: &[(usize, C64)],
) -> Result<Matching, LandmarkError> {
    match_landmarks_under(mesh, start, region, landmarks, MATCHING_MAX_ABS_MU)
}

/// [`match_landmarks`] with the base cap `max_abs_mu` instead of [`MATCHING_MAX_ABS_MU`].
pub fn match_landmarks_under(
    mesh: &TriMesh,
    start: &[C64],
    region: &[bool],
    landmarks: &[(usize, C64)],
    max_abs_mu: f64,
) -> Result<Matching, LandmarkError> {
    let (sub, original) = submesh(mesh, region)?;
    let mut local = vec![usize::MAX; mesh.num_vertices()];
    for (i, &v) in original.iter().enumerate() {
        local[v] = i;
    }
    let mut fixed = sub.topology().boundary_vertex_mask();
    let mut goals = Vec::with_capacity(landmarks.len());
    for &(v, target) in landmarks {
        let i = local[v];
        if i == usize::MAX || fixed[i] {
            return Err(LandmarkError::LandmarkOffRegion(v));
        }
        fixed[i] = true;
        goals.push((i, target));
    }
    let mut f: Vec<C64> = original.iter().map(|&v| start[v]).collect();
    let start_mu = coefficients(&sub, &f);
    let caps: Vec<f64> = start_mu
        .iter()
        .map(|m| face_cap(m.norm(), max_abs_mu))
        .collect();
    let mut solver = LinearBeltramiSolver::new(&sub, &start_mu, &fixed)?;
    let (mut reached, mut stage, mut solves, mut stages) = (0.0f64, 1.0f64, 0, 0);
    while reached < 1.0 {
        let goal = (reached + stage).min(1.0);
        let mut values = f.clone();
        for &(i, target) in &goals {
            // At the end, the targets themselves, bit for bit.
            values[i] = if goal == 1.0 {
                target
            } else {
                f[i] + (goal - reached) / (1.0 - reached) * (target - f[i])
            };
        }
        match settle(&sub, &mut solver, &values, &caps, &mut solves)? {
            Some(settled) => {
                f = settled;
                reached = goal;
                stages += 1;
                stage *= 2.0;
            }
            None if stage > SMALLEST_STAGE => stage *= 0.5,
            None => {
                let (vertex, distance) = farthest_from_target(&f, &goals);
                return Err(LandmarkError::Unreachable {
                    vertex: original[vertex],
                    distance,
                    solves,
                    max_abs_mu,
                });
            }
        }
    }
    let mut map = start.to_vec();
    for (i, &v) in original.iter().enumerate() {
        map[v] = f[i];
    }
    Ok(Matching {
        map,
        solves,
        stages,
    })
}

/// The cap of a face whose start has `|μ|` `start`, under the base cap `base` (module doc).
fn face_cap(start: f64, base: f64) -> f64 {
    let raised = (start + MATCHING_HEADROOM).min(FLATTENING_MAX_ABS_MU);
    base.max(raised).max(start)
}

/// The linear Beltrami solution with `solver`'s coefficient and `values` at the fixed
/// vertices, rebuilt with its own μ truncated below each face's cap (`caps`, `F`) until no
/// face is above its cap (a folded face has `|μ| > 1`); `None` if [`REBUILDS_PER_STAGE`]
/// rebuilds do not get there.
fn settle(
    sub: &TriMesh,
    solver: &mut LinearBeltramiSolver,
    values: &[C64],
    caps: &[f64],
    solves: &mut usize,
) -> Result<Option<Vec<C64>>, LandmarkError> {
    let mut f = solver.solve(values);
    *solves += 1;
    for _ in 0..REBUILDS_PER_STAGE {
        let mu = coefficients(sub, &f);
        if within(&mu, caps) {
            return Ok(Some(f));
        }
        let mu: Vec<C64> = mu
            .into_iter()
            .zip(caps)
            .map(|(m, cap)| truncated(m, TRUNCATION * cap))
            .collect();
        *solver = solver.with_mu(sub, &mu)?;
        f = solver.solve(values);
        *solves += 1;
    }
    Ok(within(&coefficients(sub, &f), caps).then_some(f))
}

/// Every face's `|μ|` at most its cap (false where it is not a number: a degenerate image).
fn within(mu: &[C64], caps: &[f64]) -> bool {
    mu.iter().zip(caps).all(|(m, &cap)| m.norm() <= cap)
}

fn coefficients(sub: &TriMesh, f: &[C64]) -> Vec<C64> {
    differentials(sub, f).iter().map(|d| d.mu()).collect()
}

/// `μ` with its modulus cut to `cap` (0 where it is not finite).
fn truncated(mu: C64, cap: f64) -> C64 {
    let r = mu.norm();
    if !r.is_finite() {
        C64::new(0.0, 0.0)
    } else if r > cap {
        mu * (cap / r)
    } else {
        mu
    }
}

/// The landmark (its region id) farthest from its target, and that distance.
fn farthest_from_target(f: &[C64], goals: &[(usize, C64)]) -> (usize, f64) {
    goals
        .iter()
        .map(|&(i, target)| (i, (f[i] - target).norm()))
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap_or((0, 0.0))
}

/// The region's faces as a mesh of their own, and each of its vertices' patch id.
fn submesh(mesh: &TriMesh, region: &[bool]) -> Result<(TriMesh, Vec<usize>), LandmarkError> {
    let kept: Vec<usize> = (0..mesh.num_faces()).filter(|&t| region[t]).collect();
    let (faces, original) = reindexed(mesh.faces(), &kept, mesh.num_vertices());
    let positions = original.iter().map(|&v| mesh.positions()[v]).collect();
    Ok((TriMesh::new(positions, faces)?, original))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{target_positions, trace_curve};
    use bhf_mesh::{grid, map_quality};

    fn arc_landmarks(mesh: &TriMesh, height: f64) -> Vec<(usize, C64)> {
        let flat = vec![0.0; mesh.num_vertices()];
        let v = |x: f64, y: f64| mesh.nearest_vertex(C64::new(x, y));
        let curve = trace_curve(mesh, &flat, v(-0.4, -0.1), v(0.4, 0.1), "c").unwrap();
        let arc: Vec<C64> = (0..=16)
            .map(|k| {
                let s = -0.4 + 0.8 * k as f64 / 16.0;
                C64::new(s, height * (1.0 - (s / 0.4).powi(2)))
            })
            .collect();
        let targets = target_positions(mesh, &curve, &arc);
        curve.vertices.iter().copied().zip(targets).collect()
    }

    fn disk_region(mesh: &TriMesh, radius: f64) -> Vec<bool> {
        (0..mesh.num_faces())
            .map(|t| (mesh.source_triangle(t).iter().sum::<C64>() / 3.0).norm() < radius)
            .collect()
    }

    #[test]
    fn landmarks_reach_their_targets_the_boundary_stays_and_nothing_folds() {
        let mesh = grid(24);
        let start = mesh.source_points();
        // Bend the curve into an arc above it: large enough that plain harmonic maps fold.
        let landmarks = arc_landmarks(&mesh, 0.35);
        let region = disk_region(&mesh, 0.8);
        let result = match_landmarks(&mesh, &start, &region, &landmarks).unwrap();
        for &(v, target) in &landmarks {
            assert_eq!(result.map[v], target);
        }
        let q = map_quality(&mesh, &result.map);
        assert_eq!(q.flipped_faces, 0);
        assert!(q.max_abs_mu <= MATCHING_MAX_ABS_MU, "{q:?}");
        assert!(result.solves > 1, "this arc needs rebuilds");
        // Outside the region the start map is kept.
        assert_eq!(result.map[0], start[0]);
    }

    #[test]
    fn a_small_displacement_is_one_quasi_harmonic_step() {
        let mesh = grid(24);
        let start = mesh.source_points();
        let landmarks = arc_landmarks(&mesh, 0.02);
        let result = match_landmarks(&mesh, &start, &disk_region(&mesh, 0.8), &landmarks).unwrap();
        assert_eq!((result.solves, result.stages), (1, 1));
        assert_eq!(map_quality(&mesh, &result.map).flipped_faces, 0);
    }

    #[test]
    fn targets_outside_the_region_are_unreachable_and_named() {
        let mesh = grid(16);
        let start = mesh.source_points();
        let v = mesh.nearest_vertex(C64::new(0.0, 0.0));
        // Pushing one vertex beyond the region's boundary would have to fold it.
        let landmarks = [(v, C64::new(0.9, 0.0))];
        let err = match_landmarks(&mesh, &start, &disk_region(&mesh, 0.5), &landmarks).unwrap_err();
        assert!(
            matches!(err, LandmarkError::Unreachable { vertex, .. } if vertex == v),
            "{err}"
        );
        let edge = mesh.nearest_vertex(C64::new(0.5, 0.0));
        let err = match_landmarks(
            &mesh,
            &start,
            &disk_region(&mesh, 0.5),
            &[(edge, C64::new(0.4, 0.0))],
        )
        .unwrap_err();
        assert_eq!(err, LandmarkError::LandmarkOffRegion(edge));
    }
}
