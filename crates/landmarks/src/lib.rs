//! Flattening and landmark matching: the local solver of the stitching pipeline
//! (`docs/method.md` §7).
//!
//! Owns: cutting a surface down to a topological disk ([`cut_to_disk`]), its conformal map
//! onto the unit disk ([`flatten_to_disk`]), landmark curves traced along sulcal fundi
//! ([`trace_curve`]; [`FundusTracer`] for many curves on one patch), checked against each other ([`check_curves`]) and sent to their targets
//! ([`straightened`], [`target_positions`]), and the harmonic landmark-matching map with fold repair
//! ([`match_landmarks`]).
//!
//! A coarse matching of the whole disk ([`match_coarsely`]) first moves curves that are far
//! from shared targets.
//!
//! Depends on `bhf-mesh` (and `spade` for the coarse Delaunay triangulation); the stitching stage calls it once per subproblem.

mod align;
mod balance;
mod coarse;
mod convex_flatten;
mod curves;
mod disk;
mod error;
mod flatten;
mod matching;
mod straighten;
mod targets;

pub use align::{align_to_targets, Alignment, Mobius};
pub use balance::{balance_areas, BalanceReport, Balanced, BALANCE_ROUNDS, REBUILD_ABS_MU};
pub use coarse::{match_coarsely, CoarseMatching, COARSE_SPACING};
pub use curves::{
    check_curves, surface_fractions, target_positions, target_positions_at,
    target_positions_in_disk, trace_curve, Curve, FundusTracer,
};
pub use disk::{cut_to_disk, disk_faces, patch_of_faces, Patch, Trimmed, PENINSULA_FRACTION};
pub use error::LandmarkError;
pub use flatten::{
    flatten_to_disk, mend_bad_faces, Flattening, FlatteningRepair, FLATTENING_MAX_ABS_MU,
    MIN_JACOBIAN_RATIO,
};
pub use matching::{match_landmarks, match_landmarks_under, Matching, MATCHING_MAX_ABS_MU};
pub use straighten::straightened;
pub use targets::check_targets;
