//! The cortical stitching pipeline (paper §5.4): plan → solve one unit per subproblem →
//! assemble.
//!
//! Owns: the planner that groups landmark curves into subproblems and gives each a region of
//! the disk ([`plan`]), the serializable units and their solutions ([`Unit`],
//! [`LocalSolution`], encoded by [`codec`]), solving all units in parallel with results
//! streamed to the caller ([`solve_units`], or [`solve_units_beside`] other work), and the
//! placement of the local maps into the global disk with the gaps BHF-inpainted ([`assemble`];
//! [`set_up_bands`] and [`assemble_with`] split off what needs no local solution).
//!
//! Depends on `bhf-mesh`, `bhf-landmarks` (the local solver) and `bhf-inpaint` (the gaps).
//! Units are plain data so that a workflow engine can run each as a separate job.

mod assemble;
pub mod codec;
mod plan;
mod unit;

pub use assemble::{
    assemble, assemble_with, check_solutions, set_up_bands, Assembly, BandInpainting, BandSetup,
    StitchError,
};
pub use plan::{plan, Plan, PlanError, Subproblem, CORE_FRACTION, REACH_PER_DISPLACEMENT};
pub use unit::{
    solve_unit, solve_units, solve_units_beside, LocalSolution, Unit, UnitCurve, UnitError,
};
