//! The validated triangle mesh every stage works on.

use crate::frames::{local_triangle, planar_triangle, signed_double_area};
use crate::{MeshError, Topology, C64};
use std::sync::Arc;

/// A manifold, consistently oriented triangle mesh in 2D (all `z = 0`) or 3D.
///
/// Planar meshes keep their global coordinates as the source domain (`x + iy`) and must be
/// counter-clockwise; 3D faces are expressed in a local orthonormal frame of their plane
/// (see [`TriMesh::source_triangle`]).
///
/// Meshes made by [`TriMesh::with_positions`] share their triangles and topology (reference
/// counted): on a native-resolution hemisphere those are 40 MB per surface measured.
#[derive(Debug, Clone)]
pub struct TriMesh {
    positions: Vec<[f64; 3]>,
    faces: Arc<Vec<[usize; 3]>>,
    topology: Arc<Topology>,
    source: Vec<[C64; 3]>,
    areas: Vec<f64>,
    planar: bool,
}

/// Each face's source triangle and area.
struct Frames {
    source: Vec<[C64; 3]>,
    areas: Vec<f64>,
    planar: bool,
}

impl Frames {
    /// The frames of checked ids and coordinates, refusing degenerate and (planar) clockwise
    /// faces.
    fn new(positions: &[[f64; 3]], faces: &[[usize; 3]]) -> Result<Self, MeshError> {
        let planar = positions.iter().all(|p| p[2] == 0.0);
        let mut source = Vec::with_capacity(faces.len());
        let mut areas = Vec::with_capacity(faces.len());
        for (f, face) in faces.iter().enumerate() {
            let p = face.map(|v| positions[v]);
            let longest = longest_edge_squared(&p);
            let tri = if planar {
                planar_triangle(p)
            } else {
                local_triangle(p)
            };
            let double_area = signed_double_area(&tri);
            if !(double_area.abs() > DEGENERATE_AREA_RATIO * longest) {
                return Err(MeshError::DegenerateFace(f));
            }
            if double_area < 0.0 {
                return Err(MeshError::ClockwiseFace(f));
            }
            source.push(tri);
            areas.push(0.5 * double_area);
        }
        Ok(Self {
            source,
            areas,
            planar,
        })
    }
}

/// Faces whose area is below this fraction of their longest edge squared are degenerate.
const DEGENERATE_AREA_RATIO: f64 = 1e-14;

impl TriMesh {
    /// Checks and builds a mesh from `positions` (`V × 3`) and `faces` (`F × 3` vertex ids).
    ///
    /// Errors: no faces, non-finite coordinates, ids out of range, repeated ids, zero-area
    /// faces, vertices in no face, non-manifold edges or vertices, inconsistent orientation,
    /// and, for planar meshes, clockwise faces.
    pub fn new(positions: Vec<[f64; 3]>, faces: Vec<[usize; 3]>) -> Result<Self, MeshError> {
        check_ids_and_coordinates(&positions, &faces)?;
        // The topology and the faces' frames are independent; a topology error is the one
        // reported when both fail.
        let (topology, frames) = rayon::join(
            || Topology::new(positions.len(), &faces),
            || Frames::new(&positions, &faces),
        );
        let topology = topology?;
        Ok(Self::with_frames(
            positions,
            Arc::new(faces),
            Arc::new(topology),
            frames?,
        ))
    }

    /// The same triangles and topology with other vertex positions (`V × 3`), checked as
    /// [`TriMesh::new`] checks them; the topology is not rebuilt, which on a large mesh is
    /// most of the cost of a new mesh.
    pub fn with_positions(&self, positions: Vec<[f64; 3]>) -> Result<Self, MeshError> {
        assert_eq!(
            positions.len(),
            self.num_vertices(),
            "one position per vertex"
        );
        check_ids_and_coordinates(&positions, &self.faces)?;
        let frames = Frames::new(&positions, &self.faces)?;
        Ok(Self::with_frames(
            positions,
            Arc::clone(&self.faces),
            Arc::clone(&self.topology),
            frames,
        ))
    }

    fn with_frames(
        positions: Vec<[f64; 3]>,
        faces: Arc<Vec<[usize; 3]>>,
        topology: Arc<Topology>,
        frames: Frames,
    ) -> Self {
        Self {
            positions,
            faces,
            topology,
            source: frames.source,
            areas: frames.areas,
            planar: frames.planar,
        }
    }

    /// Number of vertices `V`.
    pub fn num_vertices(&self) -> usize {
        self.positions.len()
    }

    /// Number of faces `F`.
    pub fn num_faces(&self) -> usize {
        self.faces.len()
    }

    /// Vertex positions, `V × 3`.
    pub fn positions(&self) -> &[[f64; 3]] {
        &self.positions
    }

    /// Faces as vertex ids, `F × 3`, counter-clockwise.
    pub fn faces(&self) -> &[[usize; 3]] {
        &self.faces
    }

    /// Edges, adjacency, boundary loops.
    pub fn topology(&self) -> &Topology {
        &self.topology
    }

    /// Whether every vertex has `z = 0`: the mesh is a planar domain and its points are `x + iy`.
    pub fn is_planar(&self) -> bool {
        self.planar
    }

    /// Face `f`'s source triangle in its own plane (global `x + iy` for a planar mesh).
    pub fn source_triangle(&self, f: usize) -> &[C64; 3] {
        &self.source[f]
    }

    /// Source area of each face, `F`.
    pub fn face_areas(&self) -> &[f64] {
        &self.areas
    }

    /// Vertex positions as `x + iy` (the identity map of a planar domain), `V`.
    pub fn source_points(&self) -> Vec<C64> {
        self.positions
            .iter()
            .map(|p| C64::new(p[0], p[1]))
            .collect()
    }

    /// The vertex nearest to the point `z` of the plane (by `x + iy`).
    pub fn nearest_vertex(&self, z: C64) -> usize {
        let dist = |p: &[f64; 3]| (C64::new(p[0], p[1]) - z).norm_sqr();
        (0..self.positions.len())
            .min_by(|&a, &b| dist(&self.positions[a]).total_cmp(&dist(&self.positions[b])))
            .expect("a mesh has vertices")
    }
}

fn check_ids_and_coordinates(
    positions: &[[f64; 3]],
    faces: &[[usize; 3]],
) -> Result<(), MeshError> {
    if faces.is_empty() {
        return Err(MeshError::Empty);
    }
    if let Some(v) = positions
        .iter()
        .position(|p| p.iter().any(|c| !c.is_finite()))
    {
        return Err(MeshError::NonFinitePoint(v));
    }
    for (f, face) in faces.iter().enumerate() {
        if let Some(&vertex) = face.iter().find(|&&v| v >= positions.len()) {
            return Err(MeshError::VertexOutOfRange {
                face: f,
                vertex,
                count: positions.len(),
            });
        }
        if face[0] == face[1] || face[1] == face[2] || face[0] == face[2] {
            return Err(MeshError::RepeatedVertex(f));
        }
    }
    Ok(())
}

fn longest_edge_squared(p: &[[f64; 3]; 3]) -> f64 {
    let d2 = |a: &[f64; 3], b: &[f64; 3]| (0..3).map(|k| (a[k] - b[k]).powi(2)).sum::<f64>();
    d2(&p[0], &p[1]).max(d2(&p[1], &p[2])).max(d2(&p[2], &p[0]))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square_points() -> Vec<[f64; 3]> {
        vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
        ]
    }

    #[test]
    fn planar_square_is_accepted_with_its_areas() {
        let m = TriMesh::new(square_points(), vec![[0, 1, 2], [0, 2, 3]]).unwrap();
        assert!(m.is_planar());
        assert_eq!(m.face_areas(), &[0.5, 0.5]);
    }

    #[test]
    fn other_positions_on_the_same_topology_equal_a_new_mesh_and_are_checked() {
        let faces = vec![[0, 1, 2], [0, 2, 3]];
        let flat = TriMesh::new(square_points(), faces.clone()).unwrap();
        let bent = vec![
            [0.0, 0.0, 0.0],
            [2.0, 0.0, 0.5],
            [1.0, 1.0, 1.0],
            [0.0, 1.5, 0.0],
        ];
        let moved = flat.with_positions(bent.clone()).unwrap();
        let fresh = TriMesh::new(bent, faces).unwrap();
        assert!(!moved.is_planar());
        assert_eq!(moved.face_areas(), fresh.face_areas());
        assert_eq!(moved.source_triangle(1), fresh.source_triangle(1));
        assert_eq!(moved.topology().edges(), fresh.topology().edges());
        let mut collapsed = square_points();
        collapsed[2] = [0.5, 0.0, 0.0];
        assert_eq!(
            flat.with_positions(collapsed).unwrap_err(),
            MeshError::DegenerateFace(0)
        );
    }

    #[test]
    fn clockwise_planar_domain_is_rejected() {
        let err = TriMesh::new(square_points(), vec![[0, 2, 1], [0, 3, 2]]).unwrap_err();
        assert_eq!(err, MeshError::ClockwiseFace(0));
    }

    #[test]
    fn bad_inputs_are_named() {
        let mut nan = square_points();
        nan[2][1] = f64::NAN;
        assert_eq!(
            TriMesh::new(nan, vec![[0, 1, 2], [0, 2, 3]]).unwrap_err(),
            MeshError::NonFinitePoint(2)
        );
        assert_eq!(
            TriMesh::new(square_points(), vec![[0, 1, 7]]).unwrap_err(),
            MeshError::VertexOutOfRange {
                face: 0,
                vertex: 7,
                count: 4
            }
        );
        assert_eq!(
            TriMesh::new(square_points(), vec![[0, 1, 1]]).unwrap_err(),
            MeshError::RepeatedVertex(0)
        );
        let mut flat = square_points();
        flat[2] = [2.0, 0.0, 0.0];
        assert_eq!(
            TriMesh::new(flat, vec![[0, 1, 2], [0, 2, 3]]).unwrap_err(),
            MeshError::DegenerateFace(0)
        );
        assert_eq!(
            TriMesh::new(square_points(), vec![]).unwrap_err(),
            MeshError::Empty
        );
    }

    #[test]
    fn surface_faces_get_positive_local_area() {
        let p = vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.5],
            [1.0, 1.0, 1.0],
            [0.0, 1.0, 0.5],
        ];
        let m = TriMesh::new(p, vec![[0, 1, 2], [0, 2, 3]]).unwrap();
        assert!(!m.is_planar());
        assert!(m.face_areas().iter().all(|&a| a > 0.0));
    }
}
