//! The main job (the paper's §5.4) in stages with plain-data inputs and outputs, so that one
//! process ([`run`]) and a workflow engine running each stage as its own job share them:
//!
//! 1. [`read_inputs`]: the hemisphere's surfaces, per-vertex data and curves ([`Inputs`]);
//! 2. [`prepare`]: cut to a disk, flatten, trace and check the curves, give them targets,
//!    split them into subproblems: [`Prepared`] and one [`bhf_stitch::Unit`] per subproblem;
//! 3. [`bhf_stitch::solve_unit`]: each unit's landmark matching;
//! 4. [`assemble_map`]: the solutions placed, the bands inpainted, every promise checked;
//! 5. [`write_outputs`] and [`Summary`].
//!
//! [`plan_to_dir`], [`solve_file`] and [`assemble_dir`] run the same stages as separate
//! processes through work files (`bhf plan`, `bhf solve`, `bhf assemble`); their outputs are
//! the same bytes as [`run`]'s.
//!
//! Owns the cortex job's config schema ([`CortexJob`]) and the subdivision of its inputs.
//! Depends on `bhf-io` (files), `bhf-landmarks`, `bhf-stitch`, `bhf-inpaint`, `bhf-mesh` and
//! `bhf-render` (the figure); only the command line depends on it.

mod assemble;
mod inputs;
mod job;
mod outputs;
mod prepare;
mod run;
mod subdivision;
mod summary;
mod work;

pub use assemble::{assemble_map, measure, BandReport, Distortion, Outcome, MAX_ABS_MU};
pub use inputs::{read_inputs, CurveInput, Inputs};
pub use job::{CortexJob, CurveSource, CurveSpec, CurveTarget, MedialWall, Mode, SurfaceKind};
pub use outputs::{write_outputs, OUTPUTS};
pub use prepare::{prepare, FlatteningReport, PlannedCurve, Prepared, TrimmedFaces};
pub use run::{finish, run};
pub use subdivision::Subdivision;
pub use summary::{hex, Quality, Summary};
pub use work::{
    assemble_dir, plan_to_dir, solve_file, FileEntry, Manifest, SolveReport, UnitEntry,
};
