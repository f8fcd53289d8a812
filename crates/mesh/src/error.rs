use thiserror::Error;

/// Why a set of points and triangles is not a mesh the pipeline can work on.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum MeshError {
    #[error("the mesh has no triangles")]
    Empty,
    #[error("point {0} has a non-finite coordinate")]
    NonFinitePoint(usize),
    #[error("face {face} refers to vertex {vertex}, but there are only {count} vertices")]
    VertexOutOfRange {
        face: usize,
        vertex: usize,
        count: usize,
    },
    #[error("face {0} repeats a vertex")]
    RepeatedVertex(usize),
    #[error("face {0} has zero area")]
    DegenerateFace(usize),
    #[error("vertex {0} belongs to no triangle")]
    IsolatedVertex(usize),
    #[error("edge ({0}, {1}) is shared by more than two faces: the mesh is not manifold")]
    NonManifoldEdge(usize, usize),
    #[error("vertex {0} joins separate fans of triangles: the mesh is not manifold there")]
    NonManifoldVertex(usize),
    #[error("faces {0} and {1} traverse edge ({2}, {3}) in the same direction: the orientation is inconsistent")]
    InconsistentOrientation(usize, usize, usize, usize),
    #[error("face {0} of the planar domain is clockwise: the domain is folded or wound clockwise (reverse the faces)")]
    ClockwiseFace(usize),
}
