//! The main job on a finer copy of its surfaces: midpoint subdivision applied alike to the
//! surface, the display surface and every per-vertex array, so that vertex ids (landmark
//! curves, labels) keep their meaning.

use bhf_mesh::{subdivide_midpoints, MeshError};
use std::collections::HashMap;

/// The new vertices of each subdivision step: `levels[s][i]` holds the two parents of vertex
/// `n_s + i`, `n_s` being the vertex count before step `s`.
#[derive(Debug, Clone, Default)]
pub struct Subdivision {
    original: usize,
    levels: Vec<Vec<[usize; 2]>>,
}

impl Subdivision {
    /// Subdivides the triangles `steps` times; returns the steps and the fine triangles.
    pub fn new(
        steps: usize,
        num_vertices: usize,
        triangles: Vec<[usize; 3]>,
    ) -> Result<(Self, Vec<[usize; 3]>), MeshError> {
        let mut levels = Vec::with_capacity(steps);
        let (mut count, mut faces) = (num_vertices, triangles);
        for _ in 0..steps {
            let fine = subdivide_midpoints(count, &faces)?;
            count += fine.parents.len();
            faces = fine.faces;
            levels.push(fine.parents);
        }
        Ok((
            Self {
                original: num_vertices,
                levels,
            },
            faces,
        ))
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

    /// A path of original vertices, consecutive ones joined by an edge, as the path of the
    /// subdivided mesh along the same edges. Errors with the first pair of original vertices
    /// that no edge joins (every pair of a path is checked on the original mesh first).
    pub fn refine_path(&self, path: &[usize]) -> Result<Vec<usize>, (usize, usize)> {
        let mut path = path.to_vec();
        let mut first = self.original;
        for parents in &self.levels {
            let midpoint: HashMap<[usize; 2], usize> = parents
                .iter()
                .enumerate()
                .map(|(i, &[a, b])| ([a.min(b), a.max(b)], first + i))
                .collect();
            let mut fine = Vec::with_capacity(2 * path.len());
            for pair in path.windows(2) {
                let (a, b) = (pair[0], pair[1]);
                let m = *midpoint.get(&[a.min(b), a.max(b)]).ok_or((a, b))?;
                fine.extend([a, m]);
            }
            fine.extend(path.last().copied());
            first += parents.len();
            path = fine;
        }
        Ok(path)
    }

    /// An original vertex of which `v` descends (`v` itself if it is one).
    pub fn ancestor(&self, mut v: usize) -> usize {
        let mut first: Vec<usize> = Vec::new();
        let mut count = self.original;
        for parents in &self.levels {
            first.push(count);
            count += parents.len();
        }
        for (level, parents) in self.levels.iter().enumerate().rev() {
            if v >= first[level] {
                v = parents[v - first[level]][0];
            }
        }
        v
    }

    /// Subdivision steps.
    pub fn steps(&self) -> usize {
        self.levels.len()
    }

    /// Vertices of the original surface.
    pub fn original_count(&self) -> usize {
        self.original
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
        let (s, fine) = Subdivision::new(2, 6, triangles).unwrap();
        let fine_points = s.points(points.clone());
        // V − E + F = 2 each time: 6 → 6 + 12 = 18 → 18 + 48 = 66 vertices, 8 · 16 faces.
        assert_eq!(fine_points.len(), 66);
        assert_eq!(fine.len(), 128);
        assert_eq!(&fine_points[..6], &points[..]);
        let height: Vec<f64> = fine_points.iter().map(|p| p[2]).collect();
        assert_eq!(s.values(vec![0.0, 0.0, 0.0, 0.0, 1.0, -1.0]), height);
        // The path 0 → 4 → 1 runs along two edges: 4 new vertices on them after two steps,
        // evenly spaced on the straight segments.
        let path = s.refine_path(&[0, 4, 1]).unwrap();
        assert_eq!(path.len(), 9);
        assert_eq!((path[0], path[4], path[8]), (0, 4, 1));
        for (k, &v) in path[..5].iter().enumerate() {
            let t = k as f64 / 4.0;
            let expected = [1.0 - t, 0.0, t];
            assert!((0..3).all(|c| (fine_points[v][c] - expected[c]).abs() < 1e-15));
        }
        assert!(path[1..4]
            .iter()
            .chain(&path[5..8])
            .all(|&v| s.ancestor(v) < 6));
        // 0 and 1 are opposite: no edge.
        assert_eq!(s.refine_path(&[0, 1]), Err((0, 1)));
    }
}
