//! The core of bhf-stitch: triangle meshes and piecewise-linear (PL) maps on them.
//!
//! Owns: [`TriMesh`] (a validated, consistently oriented, manifold triangle mesh in 2D or 3D,
//! with each face's source triangle in its own plane), its [`Topology`] (edges, face adjacency,
//! boundary loops, Euler characteristic), the regular [`grid`] on `[-1,1]²`, and the per-face
//! quantities of a PL map `f: mesh → ℂ` (`f_z`, `f_z̄`, Beltrami coefficient μ, Jacobian),
//! and the sparse Dirichlet solvers every linear system of the pipeline goes through
//! ([`DirichletSolver`], [`LinearBeltramiSolver`]; large blocks factored in two halves side by
//! side, see docs/method.md §6).
//!
//! Depends on no other bhf crate; every other stage depends on this one.
//!
//! Complex numbers are [`C64`]; a PL map is one `C64` per vertex (`&[C64]`, length
//! `mesh.num_vertices()`); per-face data is one value per face, in face order.
//!
//! ```
//! use bhf_mesh::{grid, beltrami_coefficients, C64};
//! let mesh = grid(4);
//! // An affine map z + 0.3 z̄ has μ = 0.3 on every face.
//! let f: Vec<C64> = mesh.source_points().iter().map(|&z| z + 0.3 * z.conj()).collect();
//! let mu = beltrami_coefficients(&mesh, &f);
//! assert!(mu.iter().all(|m| (m - C64::new(0.3, 0.0)).norm() < 1e-14));
//! ```

mod analytic;
mod convex;
mod dirichlet;
mod error;
mod frames;
mod grid;
mod intrinsic_delaunay;
mod laplacian;
mod lbs;
mod mesh;
mod plmap;
mod reindex;
mod separated;
mod subdivide;
mod topology;

pub use analytic::AnalyticMap;
pub use convex::{convex_weights, ConvexMapSolver, ConvexWeights};
pub use dirichlet::{DirichletError, DirichletPattern, DirichletSolver};
pub use error::MeshError;
pub use grid::grid;
pub use intrinsic_delaunay::intrinsic_delaunay_weights;
pub use laplacian::{cotan_weights, dual_edges};
pub use lbs::{beltrami_pattern, beltrami_weights, beltrami_weights_around, LinearBeltramiSolver};
pub use mesh::TriMesh;
pub use plmap::{
    beltrami_coefficients, count_flipped, differential, differentials, distortion_threshold,
    first_reach, jacobians, map_quality, Differential, MapQuality,
};
pub use reindex::reindexed;
pub use subdivide::{subdivide_midpoints, Subdivided};
pub use topology::Topology;

/// Complex double: points of the plane, map values, Beltrami coefficients.
pub type C64 = num_complex::Complex64;
