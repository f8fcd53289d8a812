//! A coarse landmark matching of the whole disk, between the alignment to shared targets and
//! the local matchings (`docs/method.md` §7.3).
//!
//! Why: two subjects' flattenings differ by more than a disk automorphism (each is the
//! conformal map of its own cortex and medial wall), so after the alignment a subject's
//! curves can still be a fifth of the radius from the template's targets. A local matching
//! moves a curve only inside its subproblem's region, which is sized for the residual of one
//! subject to itself, and fails there. This step moves every curve most of the way at once,
//! over the whole disk, on a coarse triangulation of it: the same quasi-conformal landmark
//! registration (fold-free, |μ| capped) on a few thousand vertices instead of the patch's
//! hundred thousand, composed with the flattening by barycentric interpolation. The local
//! matchings then close what is left between the coarse samples of the curves.

use crate::{match_landmarks_under, mend_bad_faces, LandmarkError};
use bhf_mesh::{TriMesh, C64};
use spade::{DelaunayTriangulation, Point2, PositionInTriangulation, Triangulation};

/// Spacing of the coarse triangulation in disk units (about 9,000 vertices for the unit disk).
pub const COARSE_SPACING: f64 = 0.02;
/// The coarse map's `|μ|` cap, below the local matchings' 0.9: a fine face that straddles
/// coarse faces of different shape gets a `|μ|` past its coarse faces', and stays under the
/// flattening's 0.95 this way.
const COARSE_MAX_ABS_MU: f64 = 0.8;

/// A coarse matching and what it took.
#[derive(Debug, Clone, PartialEq)]
pub struct CoarseMatching {
    /// The disk positions moved by the coarse map, `V` (one per position given).
    pub uv: Vec<C64>,
    /// Vertices of the coarse triangulation.
    pub vertices: usize,
    /// Curve vertices held on their targets in it.
    pub samples: usize,
    /// Linear Beltrami solves and continuation stages of its matching.
    pub solves: usize,
    pub stages: usize,
    /// Faces of `mesh` the composed map left folded or nearly degenerate, then mended.
    pub mended_faces: usize,
}

/// Moves the disk positions `uv` (`V`, a map of `mesh` inside the unit disk) by a fold-free map of the disk
/// to itself that keeps the unit circle and sends the curves' vertices, sampled every
/// [`COARSE_SPACING`] along each curve, exactly to their targets. Each curve is given in
/// order as `(vertex, target)` pairs, vertex ids into `uv`.
///
/// The map is piecewise linear on a Delaunay triangulation of the samples, a triangular
/// lattice and points on the circle; positions outside its hull (slivers at the circle, where
/// the map is the identity) stay where they are. A face of `mesh` that straddles coarse faces
/// of very different shape can fold although the coarse map does not: such faces are mended
/// as the flattening mends its own, the boundary and the curves held.
/// Errors: targets the coarse matching cannot reach with |μ| under the cap.
///
/// ```
/// use bhf_landmarks::match_coarsely;
/// use bhf_mesh::{grid, map_quality, C64};
/// // A 40 x 40 grid inside the disk; its middle column from row 10 to 30 moved 0.2 right.
/// let mesh = grid(40);
/// let uv: Vec<C64> = mesh.source_points().iter().map(|&z| 0.7 * z).collect();
/// let curve: Vec<(usize, C64)> = (10..=30).map(|j| (j * 41 + 20, uv[j * 41 + 20] + 0.2)).collect();
/// let moved = match_coarsely(&mesh, &uv, &[curve.clone()]).unwrap();
/// assert_eq!(moved.uv[curve[0].0], curve[0].1);
/// assert_eq!(map_quality(&mesh, &moved.uv).flipped_faces, 0);
/// ```
pub fn match_coarsely(
    mesh: &TriMesh,
    uv: &[C64],
    curves: &[Vec<(usize, C64)>],
) -> Result<CoarseMatching, LandmarkError> {
    let samples: Vec<(usize, C64)> = curves
        .iter()
        .flat_map(|curve| sampled(uv, curve, COARSE_SPACING))
        .collect();
    let curve_points: Vec<C64> = curves.iter().flatten().map(|&(v, _)| uv[v]).collect();
    let mut points: Vec<C64> = samples.iter().map(|&(v, _)| uv[v]).collect();
    points.extend(circle_points(COARSE_SPACING));
    points.extend(lattice_points(COARSE_SPACING, &curve_points));
    let triangulation = DelaunayTriangulation::<Point2<f64>>::bulk_load_stable(
        points.iter().map(|z| Point2::new(z.re, z.im)).collect(),
    )
    .map_err(|e| LandmarkError::Triangulation(e.to_string()))?;
    if triangulation.num_vertices() != points.len() {
        return Err(LandmarkError::Triangulation(
            "two curve vertices share a disk position".into(),
        ));
    }
    let coarse = coarse_mesh(&triangulation)?;
    let start = coarse.source_points();
    let landmarks: Vec<(usize, C64)> = samples
        .iter()
        .enumerate()
        .map(|(i, &(_, target))| (i, target))
        .collect();
    let region = vec![true; coarse.num_faces()];
    let matching = match_landmarks_under(&coarse, &start, &region, &landmarks, COARSE_MAX_ABS_MU)?;
    let mut moved = composed(&triangulation, &matching.map, uv);
    let mut held = mesh.topology().boundary_vertex_mask();
    samples.iter().for_each(|&(v, _)| held[v] = true);
    let mended_faces = mend_bad_faces(mesh, &mut moved, &held)?;
    Ok(CoarseMatching {
        uv: moved,
        mended_faces,
        vertices: coarse.num_vertices(),
        samples: samples.len(),
        solves: matching.solves,
        stages: matching.stages,
    })
}

/// The curve's vertices every `spacing` along it (by disk distance from the last kept), both
/// ends always.
fn sampled(uv: &[C64], curve: &[(usize, C64)], spacing: f64) -> Vec<(usize, C64)> {
    let mut kept: Vec<(usize, C64)> = Vec::new();
    for (k, &(v, target)) in curve.iter().enumerate() {
        let last = k + 1 == curve.len();
        match kept.last() {
            None => kept.push((v, target)),
            Some(&(previous, _)) if last => {
                // The last vertex replaces a kept one too close to it (never the first).
                if (uv[v] - uv[previous]).norm() < 0.5 * spacing && kept.len() > 1 {
                    kept.pop();
                }
                kept.push((v, target));
            }
            Some(&(previous, _)) if (uv[v] - uv[previous]).norm() >= spacing => {
                kept.push((v, target))
            }
            Some(_) => {}
        }
    }
    kept
}

/// Points on the unit circle about `spacing` apart.
fn circle_points(spacing: f64) -> impl Iterator<Item = C64> {
    let n = (std::f64::consts::TAU / spacing).ceil() as usize;
    (0..n).map(move |k| C64::from_polar(1.0, std::f64::consts::TAU * k as f64 / n as f64))
}

/// A triangular lattice of `spacing` inside the disk, without the points nearer than 0.7 ×
/// `spacing` to the circle or to a curve vertex (whose samples take their place).
fn lattice_points(spacing: f64, curve_points: &[C64]) -> Vec<C64> {
    let clear = 0.7 * spacing;
    let row = spacing * 3f64.sqrt() / 2.0;
    let rows = (1.0 / row).ceil() as i64;
    let columns = (1.0 / spacing).ceil() as i64 + 1;
    let mut points = Vec::new();
    for j in -rows..=rows {
        let shift = if j.rem_euclid(2) == 1 { 0.5 } else { 0.0 };
        for i in -columns..=columns {
            let z = C64::new((i as f64 + shift) * spacing, j as f64 * row);
            if z.norm() < 1.0 - clear && curve_points.iter().all(|&c| (z - c).norm() >= clear) {
                points.push(z);
            }
        }
    }
    points
}

/// The triangulation's inner faces as a planar mesh (counterclockwise), vertex ids its own.
fn coarse_mesh(
    triangulation: &DelaunayTriangulation<Point2<f64>>,
) -> Result<TriMesh, LandmarkError> {
    let positions: Vec<[f64; 3]> = triangulation
        .vertices()
        .map(|v| [v.position().x, v.position().y, 0.0])
        .collect();
    let faces: Vec<[usize; 3]> = triangulation
        .inner_faces()
        .map(|f| f.vertices().map(|v| v.fix().index()))
        .map(|[a, b, c]| {
            let area = signed_area(&positions, [a, b, c]);
            if area < 0.0 {
                [a, c, b]
            } else {
                [a, b, c]
            }
        })
        .collect();
    Ok(TriMesh::new(positions, faces)?)
}

fn signed_area(p: &[[f64; 3]], [a, b, c]: [usize; 3]) -> f64 {
    (p[b][0] - p[a][0]) * (p[c][1] - p[a][1]) - (p[c][0] - p[a][0]) * (p[b][1] - p[a][1])
}

/// Each position moved by the piecewise-linear map with values `map` at the triangulation's
/// vertices (the identity outside its hull, where the hull's edges are held).
fn composed(
    triangulation: &DelaunayTriangulation<Point2<f64>>,
    map: &[C64],
    uv: &[C64],
) -> Vec<C64> {
    let mut hint = triangulation
        .vertices()
        .next()
        .map(|v| v.fix())
        .expect("the circle's points are vertices");
    uv.iter()
        .map(|&z| {
            let point = Point2::new(z.re, z.im);
            let located = triangulation.locate_with_hint(point, hint);
            let corners = match located {
                PositionInTriangulation::OnVertex(v) => {
                    hint = v;
                    return map[v.index()];
                }
                PositionInTriangulation::OnFace(f) => triangulation.face(f).vertices(),
                PositionInTriangulation::OnEdge(e) => {
                    let edge = triangulation.directed_edge(e);
                    match edge
                        .face()
                        .as_inner()
                        .or_else(|| edge.rev().face().as_inner())
                    {
                        Some(face) => face.vertices(),
                        None => return z,
                    }
                }
                PositionInTriangulation::OutsideOfConvexHull(_)
                | PositionInTriangulation::NoTriangulation => return z,
            };
            hint = corners[0].fix();
            let ids = corners.map(|v| v.fix().index());
            let p = corners.map(|v| C64::new(v.position().x, v.position().y));
            let [l0, l1, l2] = barycentric(p, z);
            l0 * map[ids[0]] + l1 * map[ids[1]] + l2 * map[ids[2]]
        })
        .collect()
}

/// The barycentric coordinates of `z` in the triangle `p`.
fn barycentric(p: [C64; 3], z: C64) -> [f64; 3] {
    let cross = |a: C64, b: C64| a.re * b.im - a.im * b.re;
    let whole = cross(p[1] - p[0], p[2] - p[0]);
    let l1 = cross(z - p[0], p[2] - p[0]) / whole;
    let l2 = cross(p[1] - p[0], z - p[0]) / whole;
    [1.0 - l1 - l2, l1, l2]
}

#[cfg(test)]
mod tests {
    use super::*;
    use bhf_mesh::{grid, map_quality};

    /// Curves as `(vertex, target)` runs.
    type Curves = Vec<Vec<(usize, C64)>>;

    /// A fine grid inside the disk (half-width 0.65) and two curves along its rows, to be
    /// moved a quarter of the radius and bent.
    fn far_curves() -> (TriMesh, Vec<C64>, Curves) {
        let n = 80;
        let mesh = grid(n);
        let uv: Vec<C64> = mesh.source_points().iter().map(|&z| 0.65 * z).collect();
        let row = |j: usize, columns: std::ops::Range<usize>, shift: C64| -> Vec<(usize, C64)> {
            columns
                .map(|i| {
                    let v = j * (n + 1) + i;
                    let s = uv[v].re;
                    (v, uv[v] + shift + C64::new(0.0, 0.3 * s * s))
                })
                .collect()
        };
        let curves = vec![
            row(50, 12..37, C64::new(0.25, 0.1)),
            row(25, 43..68, C64::new(-0.1, 0.2)),
        ];
        (mesh, uv, curves)
    }

    /// The grid at its disk positions.
    fn fine(mesh: &TriMesh, uv: &[C64]) -> TriMesh {
        mesh.with_positions(uv.iter().map(|z| [z.re, z.im, 0.0]).collect())
            .unwrap()
    }

    #[test]
    fn samples_reach_their_targets_and_no_face_folds() {
        let (mesh, uv, curves) = far_curves();
        let moved = match_coarsely(&fine(&mesh, &uv), &uv, &curves).unwrap();
        for curve in &curves {
            for &(v, target) in [curve[0], curve[curve.len() - 1]].iter() {
                assert_eq!(moved.uv[v], target, "an end is a sample, held bit for bit");
            }
            let worst = curve
                .iter()
                .map(|&(v, target)| (moved.uv[v] - target).norm())
                .fold(0.0, f64::max);
            // Between samples 0.02 apart, what is left for the local matchings: about 1 % of
            // the 0.25 moved.
            assert!(worst < 5e-3, "{worst}");
        }
        let q = map_quality(&fine(&mesh, &uv), &moved.uv);
        assert_eq!(q.flipped_faces, 0);
        assert!(q.max_abs_mu <= crate::FLATTENING_MAX_ABS_MU, "{q:?}");
        assert!(
            moved.samples >= 4 && moved.samples < 80,
            "{}",
            moved.samples
        );
    }

    #[test]
    fn the_map_of_no_displacement_is_the_identity() {
        let (mesh, uv, curves) = far_curves();
        let still: Vec<Vec<(usize, C64)>> = curves
            .iter()
            .map(|c| c.iter().map(|&(v, _)| (v, uv[v])).collect())
            .collect();
        let moved = match_coarsely(&fine(&mesh, &uv), &uv, &still).unwrap();
        let worst = uv
            .iter()
            .zip(&moved.uv)
            .map(|(a, b)| (a - b).norm())
            .fold(0.0, f64::max);
        assert!(worst < 1e-12, "{worst}");
        assert_eq!(moved.solves, 1);
    }

    #[test]
    fn two_curve_vertices_at_one_position_are_refused() {
        let (mesh, mut uv, curves) = far_curves();
        // The unreachable targets of a coarse matching are those of `match_landmarks`,
        // tested with it; here the coarse triangulation's own refusal.
        let planar = fine(&mesh, &uv);
        let (a, b) = (curves[0][0].0, curves[1][0].0);
        uv[b] = uv[a];
        assert!(matches!(
            match_coarsely(&planar, &uv, &curves),
            Err(LandmarkError::Triangulation(_))
        ));
    }
}
