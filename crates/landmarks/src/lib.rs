//! Flattening and landmark matching: the local solver of the stitching pipeline
//! (`shared/math/bhf.md` §7).
//!
//! Owns: cutting a surface down to a topological disk ([`cut_to_disk`]) and its conformal
//! map onto the unit disk ([`flatten_to_disk`]). Still to come here (issue 5): landmark
//! curves traced along sulcal fundi, and the harmonic landmark-matching map with fold repair.
//!
//! Depends on `bhf-mesh` only; the stitching stage calls it once per subproblem.

mod disk;
mod error;
mod flatten;

pub use disk::{cut_to_disk, Patch};
pub use error::LandmarkError;
pub use flatten::{flatten_to_disk, Flattening};
