//! Midpoint subdivision: the same surface with four times the triangles.

use crate::{MeshError, Topology};

/// The result of [`subdivide_midpoints`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Subdivided {
    /// `4F × 3`, in the orientation of the input.
    pub faces: Vec<[usize; 3]>,
    /// `E × 2`: new vertex `V + i` lies halfway between `parents[i]`.
    pub parents: Vec<[usize; 2]>,
}

/// One step of midpoint subdivision of `faces` over `num_vertices` vertices: every triangle
/// becomes four, with a new vertex at the middle of each edge.
///
/// Output: the faces and, for each new vertex `num_vertices + i`, the two vertices it lies
/// between (in edge order). Old vertices keep their ids, so
/// data given by vertex id (landmarks, labels) stays valid; per-vertex data is carried over by
/// averaging each new vertex's two parents. Errors: those of [`Topology::new`].
///
/// ```
/// use bhf_mesh::subdivide_midpoints;
/// let fine = subdivide_midpoints(3, &[[0, 1, 2]]).unwrap();
/// assert_eq!(fine.faces.len(), 4);
/// assert_eq!(fine.parents, vec![[0, 1], [1, 2], [0, 2]]);
/// ```
pub fn subdivide_midpoints(
    num_vertices: usize,
    faces: &[[usize; 3]],
) -> Result<Subdivided, MeshError> {
    let topology = Topology::new(num_vertices, faces)?;
    let mid = |e: usize| num_vertices + e;
    let fine: Vec<[usize; 3]> = faces
        .iter()
        .zip(topology.face_edges())
        .flat_map(|(&[a, b, c], &[ab, bc, ca])| {
            let (ab, bc, ca) = (mid(ab), mid(bc), mid(ca));
            [[a, ab, ca], [ab, b, bc], [ca, bc, c], [ab, bc, ca]]
        })
        .collect();
    Ok(Subdivided {
        faces: fine,
        parents: topology.edges().to_vec(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{grid, TriMesh};

    #[test]
    fn a_subdivided_grid_is_the_finer_grid_with_the_same_area_and_topology() {
        let coarse = grid(4);
        let Subdivided { faces, parents } =
            subdivide_midpoints(coarse.num_vertices(), coarse.faces()).unwrap();
        let old = coarse.positions();
        let mut positions = old.to_vec();
        positions.extend(parents.iter().map(|&[a, b]| {
            let (p, q) = (old[a], old[b]);
            [0.5 * (p[0] + q[0]), 0.5 * (p[1] + q[1]), 0.0]
        }));
        let fine = TriMesh::new(positions, faces).unwrap();
        assert_eq!(fine.num_faces(), 4 * coarse.num_faces());
        assert_eq!(fine.num_vertices(), grid(8).num_vertices());
        let area = |m: &TriMesh| m.face_areas().iter().sum::<f64>();
        assert!((area(&fine) - area(&coarse)).abs() < 1e-12);
        let fine_topology = fine.topology();
        assert_eq!(fine_topology.euler_characteristic(), 1);
        assert_eq!(fine_topology.boundary_loops()[0].len(), 32);
    }
}
