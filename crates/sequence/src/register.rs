//! Registering the visible part of frame 2 to frame 1 from the marked correspondences, by the
//! landmark-matching solver of the main job (`bhf_landmarks::match_landmarks`).
//!
//! The solver runs on the whole image domain from the thin-plate spline through the
//! correspondences (or from the identity, if the spline folds a face): the border is held by
//! the start and each correspondence's vertex is sent exactly to its frame-1 point. Only the
//! visible vertices' values are kept: inside the occlusion the solver has no data, and that
//! part is what inpainting replaces.

use crate::grid::ImageGrid;
use crate::inputs::Correspondence;
use crate::spline::ThinPlateSpline;
use anyhow::{bail, Result};
use bhf_landmarks::{match_landmarks, LandmarkError};
use bhf_mesh::{count_flipped, C64};
use serde::Serialize;

/// The registration: a map of the whole domain (`V`, plane values) and how it was solved.
#[derive(Debug, Clone)]
pub struct Registration {
    pub map: Vec<C64>,
    /// `(vertex, target)` of each correspondence.
    pub landmarks: Vec<(usize, C64)>,
    pub start: Start,
    pub solves: usize,
    pub stages: usize,
}

/// The map the landmark matching started from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Start {
    ThinPlateSpline,
    /// The spline could not be fitted or folded this many faces.
    Identity {
        spline_flipped_faces: usize,
    },
}

/// The landmarks of `correspondences` on `grid`: each frame-2 point's nearest vertex, with
/// the frame-1 point moved by that vertex's offset from the frame-2 point (exact where the
/// motion is locally a translation, so snapping to the grid costs little).
/// Errors (naming `file` and the line): a point within half a cell of the border, where the
/// map is held, and two points sharing a vertex.
pub fn landmarks(
    grid: &ImageGrid,
    correspondences: &[Correspondence],
    file: &str,
) -> Result<Vec<(usize, C64)>> {
    let mut owner = vec![None; grid.mesh.num_vertices()];
    let mut out = Vec::with_capacity(correspondences.len());
    let vertices = grid.mesh.source_points();
    for c in correspondences {
        let v = grid.nearest_vertex(c.frame2);
        if grid.on_border(v) {
            bail!(
                "{file}: line {}: the frame-2 point ({}, {}) is within half a cell of the image border, where the map is held by its start; move it inward or lower cell_pixels",
                c.line, c.frame2[0], c.frame2[1]
            );
        }
        if let Some(first) = owner[v] {
            bail!(
                "{file}: lines {first} and {}: both frame-2 points snap to the same grid vertex; lower cell_pixels or drop one",
                c.line
            );
        }
        owner[v] = Some(c.line);
        let offset = vertices[v] - grid.to_plane(c.frame2);
        out.push((v, grid.to_plane(c.frame1) + offset));
    }
    Ok(out)
}

/// The landmark-matching map of the whole domain from the spline (or the identity).
pub fn register(
    grid: &ImageGrid,
    correspondences: &[Correspondence],
    file: &str,
) -> Result<Registration> {
    let landmarks = landmarks(grid, correspondences, file)?;
    let mesh = &grid.mesh;
    let (start_map, start) = start(grid, &landmarks);
    let region = vec![true; mesh.num_faces()];
    let matching = match_landmarks(mesh, &start_map, &region, &landmarks).map_err(|e| match e {
        LandmarkError::Unreachable { vertex, .. } => {
            let line = landmarks
                .iter()
                .zip(correspondences)
                .find(|((v, _), _)| *v == vertex)
                .map_or(0, |(_, c)| c.line);
            anyhow::anyhow!(
                "{file}: the correspondences cannot all be matched without folding the map (line {line} stays farthest from its target): {e}"
            )
        }
        other => anyhow::anyhow!("{file}: the registration failed: {other}"),
    })?;
    Ok(Registration {
        map: matching.map,
        landmarks,
        start,
        solves: matching.solves,
        stages: matching.stages,
    })
}

/// The spline through the landmarks at every vertex, if it folds no face; else the identity.
fn start(grid: &ImageGrid, landmarks: &[(usize, C64)]) -> (Vec<C64>, Start) {
    let z = grid.mesh.source_points();
    let points: Vec<(C64, C64)> = landmarks.iter().map(|&(v, t)| (z[v], t)).collect();
    let flipped = match ThinPlateSpline::fit(&points) {
        Some(spline) => {
            let map: Vec<C64> = z.iter().map(|&w| spline.eval(w)).collect();
            match count_flipped(&grid.mesh, &map) {
                0 => return (map, Start::ThinPlateSpline),
                n => n,
            }
        }
        None => 0,
    };
    (
        z,
        Start::Identity {
            spline_flipped_faces: flipped,
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use bhf_mesh::count_flipped;

    fn c(line: usize, frame1: [f64; 2], frame2: [f64; 2]) -> Correspondence {
        Correspondence {
            line,
            frame1,
            frame2,
        }
    }

    #[test]
    fn each_correspondence_lands_on_its_target_without_a_fold() {
        let grid = ImageGrid::new(64, 48, 4.0);
        let cs = [
            c(1, [20.0, 20.0], [22.0, 19.0]),
            c(2, [40.0, 30.0], [41.3, 28.9]),
            c(3, [30.0, 12.0], [30.0, 10.0]),
        ];
        let r = register(&grid, &cs, "p.csv").unwrap();
        assert_eq!(count_flipped(&grid.mesh, &r.map), 0);
        for (&(v, target), c) in r.landmarks.iter().zip(&cs) {
            assert_eq!(r.map[v], target);
            // The target is the frame-1 point shifted by the snapping offset.
            let p = grid.to_pixel(target);
            let q = grid.vertex_pixel(v);
            let expect = [
                c.frame1[0] + q[0] - c.frame2[0],
                c.frame1[1] + q[1] - c.frame2[1],
            ];
            assert!((p[0] - expect[0]).abs() < 1e-9 && (p[1] - expect[1]).abs() < 1e-9);
        }
        // Three landmarks: the spline is affine, and the border keeps it.
        assert_eq!(r.start, Start::ThinPlateSpline);
        let (start_map, _) = start(&grid, &r.landmarks);
        for v in (0..grid.mesh.num_vertices()).filter(|&v| grid.on_border(v)) {
            assert_eq!(r.map[v], start_map[v]);
        }
    }

    #[test]
    fn points_on_the_border_or_on_one_vertex_are_refused_by_line() {
        let grid = ImageGrid::new(64, 48, 4.0);
        let border = [c(7, [1.0, 10.0], [0.5, 10.0])];
        let e = register(&grid, &border, "p.csv").unwrap_err().to_string();
        assert!(
            e.starts_with("p.csv: line 7:") && e.contains("border"),
            "{e}"
        );
        let shared = [
            c(2, [20.0, 20.0], [20.0, 20.0]),
            c(5, [21.0, 20.0], [20.6, 20.2]),
        ];
        let e = register(&grid, &shared, "p.csv").unwrap_err().to_string();
        assert!(e.starts_with("p.csv: lines 2 and 5:"), "{e}");
    }
}
