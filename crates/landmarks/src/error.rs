use bhf_mesh::{DirichletError, MeshError};
use thiserror::Error;

/// Why a patch cannot be cut out or flattened, or its landmarks matched.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum LandmarkError {
    #[error("the mask removes every vertex")]
    NothingLeft,
    #[error("the patch is not a mesh the pipeline can use: {0}")]
    Mesh(#[from] MeshError),
    #[error("the patch is not a topological disk: {loops} boundary loops and Euler characteristic {euler} (a disk has 1 and 1)")]
    NotADisk { loops: usize, euler: i64 },
    #[error("a linear solve failed: {0}")]
    Solve(#[from] DirichletError),
    #[error("curve {curve}: vertex id {vertex} is out of range (the patch has {count} vertices)")]
    VertexOutOfRange {
        curve: String,
        vertex: usize,
        count: usize,
    },
    #[error("curve {0} has fewer than two vertices")]
    TooShort(String),
    #[error("curve {curve}: vertices {a} and {b} are not joined by an edge")]
    NotAPath { curve: String, a: usize, b: usize },
    #[error("curves {0} and {1} cross or touch at vertex {2}")]
    Crossing(String, String, usize),
    #[error("curve {0}: no path joins its end points on the patch")]
    NoPath(String),
    #[error("curve {0} touches the patch boundary at vertex {1}; landmarks must lie inside")]
    OnBoundary(String, usize),
    #[error("the landmark matching still folds {0} faces after {1} repair rounds")]
    Folded(usize, usize),
}
