//! Refinement (super-resolution) of a diffeomorphism known on a coarse grid (paper §4.4,
//! Algorithm 2; `shared/math/bhf.md` §5).
//!
//! Owns: the coarse grid's Beltrami coefficient per cell ([`cell_mu`]), its bicubic
//! interpolation to fine faces ([`bicubic_at`]), the bilinear restore of the coarse nodes
//! ([`restore_coarse_nodes`]), the refinement loop ([`refine`]) and the baselines it is
//! compared against ([`interpolate_grid_map`]).
//!
//! Meshes follow the layout of [`bhf_mesh::grid`]: vertex `(i, j)` at index `j (n+1) + i`
//! over `[-1,1]²`; a fine mesh may lift those points to a surface (a texture map). Depends on
//! `bhf-mesh` and `bhf-flow`.

mod bicubic;
mod refine;

pub use bicubic::{bicubic_at, cell_mu, interpolate_grid_map, GridInterpolation};
pub use refine::{
    refine, restore_coarse_nodes, RefineError, RefineOptions, RefineRecord, Refinement,
};
