//! Harmonic landmark matching on a region of the patch, with quasi-conformal fold repair
//! (`shared/math/bhf.md` §7; Lam & Lui 2014).

use crate::LandmarkError;
use bhf_mesh::{
    beltrami_coefficients, cotan_weights, count_flipped, DirichletSolver, LinearBeltramiSolver,
    TriMesh, C64,
};

/// A local landmark-matching map on a region.
#[derive(Debug, Clone, PartialEq)]
pub struct Matching {
    /// Values on every patch vertex, `V`: the solved map in the region, `start` elsewhere.
    pub map: Vec<C64>,
    /// Linear Beltrami re-solves it took to remove every fold.
    pub repair_rounds: usize,
}

/// Repair rounds before giving up.
const MAX_REPAIR_ROUNDS: usize = 30;
/// Folded or nearly folded faces get their |μ| clamped to this.
const MAX_ABS_MU: f64 = 0.9;

/// The map on the faces flagged `region` (`F`) that keeps `start` (`V`) on the region's
/// boundary, sends each landmark vertex `(v, target)` to its target and is harmonic (cotangent
/// weights of the surface) elsewhere; folds are then repaired by clamping `|μ|` below 1 and
/// re-solving the linear Beltrami system under the same Dirichlet values, until none is left.
pub fn match_landmarks(
    mesh: &TriMesh,
    start: &[C64],
    region: &[bool],
    landmarks: &[(usize, C64)],
) -> Result<Matching, LandmarkError> {
    let (sub, original) = submesh(mesh, region)?;
    let mut local = vec![usize::MAX; mesh.num_vertices()];
    for (i, &v) in original.iter().enumerate() {
        local[v] = i;
    }
    let mut fixed = sub.topology().boundary_vertex_mask();
    let mut values: Vec<C64> = original.iter().map(|&v| start[v]).collect();
    for &(v, target) in landmarks {
        let i = local[v];
        if i == usize::MAX {
            return Err(LandmarkError::OnBoundary(
                format!("landmark vertex {v} (outside the region)"),
                v,
            ));
        }
        fixed[i] = true;
        values[i] = target;
    }
    let edges: Vec<(usize, usize, f64)> = sub
        .topology()
        .edges()
        .iter()
        .zip(cotan_weights(&sub))
        .map(|(&[a, b], w)| (a, b, w))
        .collect();
    let mut f = DirichletSolver::new(&edges, &fixed)?.solve(&values);
    let mut rounds = 0;
    while count_flipped(&sub, &f) > 0 {
        if rounds == MAX_REPAIR_ROUNDS {
            return Err(LandmarkError::Folded(count_flipped(&sub, &f), rounds));
        }
        let mu: Vec<C64> = beltrami_coefficients(&sub, &f)
            .into_iter()
            .map(|m| {
                if m.norm() > MAX_ABS_MU || !m.norm().is_finite() {
                    clamp(m)
                } else {
                    m
                }
            })
            .collect();
        f = LinearBeltramiSolver::new(&sub, &mu, &fixed)?.solve(&values);
        rounds += 1;
    }
    let mut map = start.to_vec();
    for (i, &v) in original.iter().enumerate() {
        map[v] = f[i];
    }
    Ok(Matching {
        map,
        repair_rounds: rounds,
    })
}

fn clamp(m: C64) -> C64 {
    if m.norm().is_finite() && m.norm() > 0.0 {
        m * (MAX_ABS_MU / m.norm())
    } else {
        C64::new(0.0, 0.0)
    }
}

/// The region's faces as a mesh of their own, and each of its vertices' patch id.
fn submesh(mesh: &TriMesh, region: &[bool]) -> Result<(TriMesh, Vec<usize>), LandmarkError> {
    let mut local = vec![usize::MAX; mesh.num_vertices()];
    let mut original = Vec::new();
    let mut faces = Vec::new();
    for (_, face) in mesh.faces().iter().enumerate().filter(|&(t, _)| region[t]) {
        faces.push(face.map(|v| {
            if local[v] == usize::MAX {
                local[v] = original.len();
                original.push(v);
            }
            local[v]
        }));
    }
    let positions = original.iter().map(|&v| mesh.positions()[v]).collect();
    Ok((TriMesh::new(positions, faces)?, original))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{target_positions, trace_curve};
    use bhf_mesh::grid;

    #[test]
    fn landmarks_reach_their_targets_the_boundary_stays_and_nothing_folds() {
        let mesh = grid(24);
        let start = mesh.source_points();
        let flat = vec![0.0; mesh.num_vertices()];
        let v = |x: f64, y: f64| mesh.nearest_vertex(C64::new(x, y));
        let curve = trace_curve(&mesh, &flat, v(-0.4, -0.1), v(0.4, 0.1), "c").unwrap();
        // Bend the curve into an arc above it: large enough that plain harmonic maps can fold.
        let arc: Vec<C64> = (0..=16)
            .map(|k| {
                let s = -0.4 + 0.8 * k as f64 / 16.0;
                C64::new(s, 0.35 * (1.0 - (s / 0.4).powi(2)))
            })
            .collect();
        let targets = target_positions(&mesh, &curve, &arc);
        let landmarks: Vec<(usize, C64)> = curve.vertices.iter().copied().zip(targets).collect();
        let region: Vec<bool> = (0..mesh.num_faces())
            .map(|t| (mesh.source_triangle(t).iter().sum::<C64>() / 3.0).norm() < 0.8)
            .collect();
        let result = match_landmarks(&mesh, &start, &region, &landmarks).unwrap();
        for &(v, target) in &landmarks {
            assert_eq!(result.map[v], target);
        }
        assert_eq!(count_flipped(&mesh, &result.map), 0);
        // Outside the region the start map is kept.
        assert_eq!(result.map[0], start[0]);
        eprintln!("repair rounds: {}", result.repair_rounds);
    }
}
