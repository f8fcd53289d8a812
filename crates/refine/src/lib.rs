//! Refinement (super-resolution) of a diffeomorphism known on a coarse grid (paper §4.4,
//! Algorithm 2; `docs/method.md` §5).
//!
//! Owns: the coarse grid's Beltrami coefficient per cell ([`cell_mu`]), its bicubic
//! interpolation to fine faces ([`bicubic_at`]), the bilinear restore of the coarse nodes
//! ([`restore_coarse_nodes`]), the refinement loop ([`refine`]) and what it is compared
//! against: one linear Beltrami solve toward the same μ ([`linear_beltrami_refinement`], also
//! `refine` with `solver = "lbs"`) and interpolating the coordinates
//! ([`interpolate_grid_map`]).
//!
//! Meshes follow the layout of [`bhf_mesh::grid`]: vertex `(i, j)` at index `j (n+1) + i`
//! over `[-1,1]²`; a fine mesh may lift those points to a surface (a texture map). Depends on
//! `bhf-mesh` and `bhf-flow`.

mod bicubic;
mod refine;

pub use bicubic::{bicubic_at, cell_mu, interpolate_grid_map, GridInterpolation};
pub use refine::{
    linear_beltrami_refinement, refine, restore_coarse_nodes, LinearBeltramiRefinement,
    RefineError, RefineOptions, RefineRecord, Refinement,
};
