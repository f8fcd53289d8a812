use bhf_mesh::{DirichletError, MeshError};
use thiserror::Error;

/// Why a patch cannot be cut out or flattened.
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
}
