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
    #[error("curve {0} visits vertex {1} twice; a landmark curve is a simple path")]
    RevisitsVertex(String, usize),
    #[error("curve {curve}: bad target: {problem}")]
    BadTarget { curve: String, problem: String },
    #[error("the targets of curves {0} and {1} cross or touch; targets must be disjoint simple polylines")]
    TargetsCross(String, String),
    #[error("the target of curve {0} crosses itself; targets must be simple polylines")]
    TargetCrossesItself(String),
    #[error("curve {0}: no path joins its end points on the patch")]
    NoPath(String),
    #[error("curve {0} touches the patch boundary at vertex {1}; landmarks must lie inside")]
    OnBoundary(String, usize),
    #[error("a landmark vertex is not inside its subproblem's region")]
    LandmarkOffRegion(usize),
    #[error("the flattening leaves {0} faces folded or nearly degenerate after its repair")]
    FlatteningDegenerate(usize),
    #[error("curve {curve}: vertices {a}, {b} and {c} follow each other on the curve and are the corners of one triangle; a straight target would flatten it (drop {b})")]
    TriangleOnCurve {
        curve: String,
        a: usize,
        b: usize,
        c: usize,
    },
    #[error("the coarse triangulation of the disk failed: {0}")]
    Triangulation(String),
    #[error("the landmarks cannot reach their targets inside the region without |mu| above {max_abs_mu} (a little more where the start has more): after {solves} solves, a landmark vertex is still {distance:.3e} from its target")]
    Unreachable {
        vertex: usize,
        distance: f64,
        solves: usize,
        max_abs_mu: f64,
    },
}
