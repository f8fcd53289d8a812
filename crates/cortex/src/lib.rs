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
//! `bhf-render` (the figures: `flat.png` and the QA page `qa.png`, in `qa`); only the command
//! line depends on it.

mod assemble;
mod carried;
mod cuts;
mod files;
mod inputs;
mod job;
mod landmark_set;
mod orient;
mod outputs;
mod prepare;
mod qa;
mod registration;
mod resample;
mod run;
mod subdivision;
mod sulc;
mod summary;
mod targets;
mod work;

pub use assemble::{
    assemble_map, groundwork_on, measure, BandReport, Distortion, Groundwork, Outcome, MAX_ABS_MU,
};
pub use files::{files, Files};
pub use inputs::{read_inputs, CurveInput, InputCurve, InputFile, Inputs};
pub use job::{
    BandOptions, CortexJob, CurveSource, CurveSpec, CurveTarget, Flatmap, GiftiSubject, Hemi,
    Measures, MedialWall, Mode, Subject, SurfaceKind,
};
pub use landmark_set::{read_landmark_set, LandmarkSet, NamedCurve};
pub use outputs::{output_files, output_name, output_paths, write_outputs, OUTPUTS};
pub use prepare::{prepare, FlatteningReport, PlannedCurve, Prepared, TrimmedFaces};
pub use registration::{register, Alignment, RegistrationJob, RegistrationSummary};
pub use resample::{read_disk_map, resample, DiskMap, DiskMapKind, Resampling};
pub use run::{finish, run, run_keeping};
pub use subdivision::Subdivision;
pub use summary::{hex, peak_resident_mb, share_one_heap, Provenance, Quality, Stage, Summary};
pub use targets::{compute_targets, targets_header, Targets, TargetsHeader, TemplateDisk};
pub use work::{
    assemble_dir, plan_to_dir, solve_file, FileEntry, Manifest, SolveReport, UnitEntry,
};
