//! Grouping landmark curves into subproblems and giving each a region of the disk.

use bhf_landmarks::Curve;
use bhf_mesh::{TriMesh, C64};
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Why curves cannot be split into subproblems.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum PlanError {
    #[error("curve {0} is in groups {1} and {2}: groups must not overlap")]
    OverlappingGroups(String, usize, usize),
    #[error("curve {0} is in no group")]
    Ungrouped(String),
    #[error("group {group} names curve index {index}, but there are {count} curves")]
    CurveOutOfRange {
        group: usize,
        index: usize,
        count: usize,
    },
    #[error("the regions of subproblems {0} and {1} overlap at face {2}: lower the region radius or group the curves together")]
    OverlappingRegions(usize, usize, usize),
    #[error("there are no landmark curves")]
    NoCurves,
}

/// One subproblem: some curves and the faces of their neighbourhood.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Subproblem {
    pub id: usize,
    /// Indices into the curve list.
    pub curves: Vec<usize>,
    /// Faces of the patch the subproblem solves on.
    pub region_faces: Vec<usize>,
}

/// The split of the landmark problem.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Plan {
    pub subproblems: Vec<Subproblem>,
}

/// Groups `curves` (as given by `groups`, curve indices per group, or else by proximity in
/// the disk: curves closer than `2 · radius` share a subproblem) and gives each group the
/// faces with a vertex within `radius` (disk distance) of one of its curves' vertices.
/// `uv`: disk position of every patch vertex. Regions of different subproblems must not
/// overlap.
pub fn plan(
    mesh: &TriMesh,
    uv: &[C64],
    curves: &[Curve],
    groups: Option<&[Vec<usize>]>,
    radius: f64,
) -> Result<Plan, PlanError> {
    if curves.is_empty() {
        return Err(PlanError::NoCurves);
    }
    let groups = match groups {
        Some(g) => check_groups(curves, g)?,
        None => group_by_proximity(uv, curves, 2.0 * radius),
    };
    let mut owner: Vec<Option<usize>> = vec![None; mesh.num_faces()];
    let mut subproblems = Vec::new();
    for (id, group) in groups.into_iter().enumerate() {
        let points: Vec<C64> = group
            .iter()
            .flat_map(|&c| curves[c].vertices.iter().map(|&v| uv[v]))
            .collect();
        let near = |v: usize| points.iter().any(|p| (uv[v] - p).norm() < radius);
        let mut region_faces = Vec::new();
        for (t, face) in mesh.faces().iter().enumerate() {
            if face.iter().any(|&v| near(v)) {
                if let Some(other) = owner[t] {
                    return Err(PlanError::OverlappingRegions(other, id, t));
                }
                owner[t] = Some(id);
                region_faces.push(t);
            }
        }
        subproblems.push(Subproblem {
            id,
            curves: group,
            region_faces,
        });
    }
    Ok(Plan { subproblems })
}

fn check_groups(curves: &[Curve], groups: &[Vec<usize>]) -> Result<Vec<Vec<usize>>, PlanError> {
    let mut group_of: Vec<Option<usize>> = vec![None; curves.len()];
    for (g, group) in groups.iter().enumerate() {
        for &c in group {
            if c >= curves.len() {
                return Err(PlanError::CurveOutOfRange {
                    group: g,
                    index: c,
                    count: curves.len(),
                });
            }
            if let Some(other) = group_of[c] {
                return Err(PlanError::OverlappingGroups(
                    curves[c].name.clone(),
                    other,
                    g,
                ));
            }
            group_of[c] = Some(g);
        }
    }
    if let Some(c) = group_of.iter().position(Option::is_none) {
        return Err(PlanError::Ungrouped(curves[c].name.clone()));
    }
    Ok(groups.to_vec())
}

/// Single-linkage clusters of curves whose closest vertices are nearer than `gap`.
fn group_by_proximity(uv: &[C64], curves: &[Curve], gap: f64) -> Vec<Vec<usize>> {
    let distance = |a: &Curve, b: &Curve| {
        a.vertices
            .iter()
            .flat_map(|&u| b.vertices.iter().map(move |&v| (uv[u] - uv[v]).norm()))
            .fold(f64::INFINITY, f64::min)
    };
    let mut label: Vec<usize> = (0..curves.len()).collect();
    for i in 0..curves.len() {
        for j in i + 1..curves.len() {
            if distance(&curves[i], &curves[j]) < gap {
                let (a, b) = (label[i], label[j]);
                for l in label.iter_mut() {
                    if *l == b {
                        *l = a;
                    }
                }
            }
        }
    }
    let mut groups: Vec<Vec<usize>> = Vec::new();
    let mut seen: Vec<usize> = Vec::new();
    for (c, &l) in label.iter().enumerate() {
        match seen.iter().position(|&s| s == l) {
            Some(g) => groups[g].push(c),
            None => {
                seen.push(l);
                groups.push(vec![c]);
            }
        }
    }
    groups
}

#[cfg(test)]
mod tests {
    use super::*;
    use bhf_landmarks::trace_curve;
    use bhf_mesh::grid;

    fn setup() -> (TriMesh, Vec<Curve>) {
        let mesh = grid(20);
        let flat = vec![0.0; mesh.num_vertices()];
        let v = |x: f64, y: f64| mesh.nearest_vertex(C64::new(x, y));
        let curves = vec![
            trace_curve(&mesh, &flat, v(-0.6, 0.5), v(-0.2, 0.5), "a").unwrap(),
            trace_curve(&mesh, &flat, v(-0.6, 0.3), v(-0.2, 0.3), "b").unwrap(),
            trace_curve(&mesh, &flat, v(0.3, -0.5), v(0.6, -0.5), "c").unwrap(),
        ];
        (mesh, curves)
    }

    #[test]
    fn proximity_groups_near_curves_and_regions_are_disjoint() {
        let (mesh, curves) = setup();
        let uv = mesh.source_points();
        let p = plan(&mesh, &uv, &curves, None, 0.15).unwrap();
        assert_eq!(
            p.subproblems
                .iter()
                .map(|s| s.curves.clone())
                .collect::<Vec<_>>(),
            vec![vec![0, 1], vec![2]]
        );
        assert!(p.subproblems.iter().all(|s| !s.region_faces.is_empty()));
    }

    #[test]
    fn overlapping_groups_and_regions_are_errors() {
        let (mesh, curves) = setup();
        let uv = mesh.source_points();
        let groups = vec![vec![0, 1], vec![1, 2]];
        assert_eq!(
            plan(&mesh, &uv, &curves, Some(&groups), 0.1).unwrap_err(),
            PlanError::OverlappingGroups("b".into(), 0, 1)
        );
        let split = vec![vec![0], vec![1], vec![2]];
        assert!(matches!(
            plan(&mesh, &uv, &curves, Some(&split), 0.15),
            Err(PlanError::OverlappingRegions(0, 1, _))
        ));
        let missing = vec![vec![0, 1]];
        assert_eq!(
            plan(&mesh, &uv, &curves, Some(&missing), 0.1).unwrap_err(),
            PlanError::Ungrouped("c".into())
        );
        let out = vec![vec![0, 1, 2, 7]];
        assert!(matches!(
            plan(&mesh, &uv, &curves, Some(&out), 0.1),
            Err(PlanError::CurveOutOfRange { index: 7, .. })
        ));
    }
}
