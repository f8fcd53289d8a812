//! The main job on a finer copy of its surface: midpoint subdivision applied alike to the
//! surface, the display surface and every per-vertex array, so that vertex ids (landmark
//! curves, labels) keep their meaning.

use anyhow::{Context, Result};
use bhf_io::MeshData;
use bhf_mesh::subdivide_midpoints;
use std::path::Path;

/// The new vertices of each subdivision step: `levels[s][i]` holds the two parents of vertex
/// `n_s + i`, `n_s` being the vertex count before step `s`.
#[derive(Debug, Clone, Default)]
pub struct Subdivision {
    levels: Vec<Vec<[usize; 2]>>,
}

impl Subdivision {
    /// Subdivides `surface` (read from `path`) `steps` times; its points and triangles are
    /// replaced by the fine ones.
    pub fn apply(steps: usize, path: &Path, surface: &mut MeshData) -> Result<Self> {
        let mut levels = Vec::with_capacity(steps);
        for _ in 0..steps {
            let fine = subdivide_midpoints(surface.points.len(), &surface.triangles)
                .with_context(|| format!("{}: cannot subdivide", crate::shown(path)))?;
            let parents = fine.parents;
            surface.triangles = fine.faces;
            surface.points = extend(std::mem::take(&mut surface.points), &parents, midpoint);
            levels.push(parents);
        }
        Ok(Self { levels })
    }

    /// Positions of the same vertices on another surface of the same mesh.
    pub fn points(&self, points: Vec<[f64; 3]>) -> Vec<[f64; 3]> {
        self.levels
            .iter()
            .fold(points, |p, parents| extend(p, parents, midpoint))
    }

    /// A per-vertex value, averaged onto the new vertices.
    pub fn values(&self, values: Vec<f64>) -> Vec<f64> {
        self.levels.iter().fold(values, |v, parents| {
            extend(v, parents, |a, b| 0.5 * (a + b))
        })
    }

    /// A per-vertex flag, set on a new vertex when it is set on both parents.
    pub fn flags(&self, flags: Vec<bool>) -> Vec<bool> {
        self.levels
            .iter()
            .fold(flags, |f, parents| extend(f, parents, |a, b| a && b))
    }
}

fn extend<T: Copy>(mut items: Vec<T>, parents: &[[usize; 2]], mix: impl Fn(T, T) -> T) -> Vec<T> {
    let new: Vec<T> = parents
        .iter()
        .map(|&[a, b]| mix(items[a], items[b]))
        .collect();
    items.extend(new);
    items
}

fn midpoint(p: [f64; 3], q: [f64; 3]) -> [f64; 3] {
    [
        0.5 * (p[0] + q[0]),
        0.5 * (p[1] + q[1]),
        0.5 * (p[2] + q[2]),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_array_follows_the_surface_through_two_steps() {
        // An octahedron: 6 vertices, 12 edges, 8 faces, closed.
        let points = vec![
            [1.0, 0.0, 0.0],
            [-1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, -1.0, 0.0],
            [0.0, 0.0, 1.0],
            [0.0, 0.0, -1.0],
        ];
        let triangles = vec![
            [0, 2, 4],
            [2, 1, 4],
            [1, 3, 4],
            [3, 0, 4],
            [2, 0, 5],
            [1, 2, 5],
            [3, 1, 5],
            [0, 3, 5],
        ];
        let mut surface = MeshData {
            points: points.clone(),
            triangles,
            ..Default::default()
        };
        let s = Subdivision::apply(2, Path::new("octahedron.vtk"), &mut surface).unwrap();
        // V − E + F = 2 each time: 6 → 6 + 12 = 18 → 18 + 48 = 66 vertices, 8 · 16 faces.
        assert_eq!(surface.points.len(), 66);
        assert_eq!(surface.triangles.len(), 128);
        assert_eq!(&surface.points[..6], &points[..]);
        assert_eq!(s.points(points), surface.points);
        let height: Vec<f64> = surface.points.iter().map(|p| p[2]).collect();
        assert_eq!(s.values(vec![0.0, 0.0, 0.0, 0.0, 1.0, -1.0]), height);
        let top = s.flags(vec![false, false, false, false, true, false]);
        assert_eq!(
            top.iter().filter(|&&t| t).count(),
            1,
            "only the apex: no edge joins two"
        );
        let cap = s.flags(vec![true, true, true, true, true, false]);
        // Unset after step 1: the bottom apex and its 4 edge midpoints; after step 2 also
        // the midpoints of the 20 edges that touch one of those 5.
        assert_eq!(cap.iter().filter(|&&t| !t).count(), 5 + 20);
    }
}
