//! The main job as separate processes for a workflow engine: `bhf plan`, `bhf solve`,
//! `bhf assemble` (one job each; the same outputs as `bhf run`).

use crate::config::{read_job, Job};
use crate::shown;
use crate::summary::{self, Brief};
use anyhow::{bail, Result};
use bhf_io::OutputSet;
use clap::Args;
use std::path::PathBuf;

#[derive(Debug, Args)]
pub struct PlanArgs {
    /// A cortex job's config file.
    pub config: PathBuf,
    /// The work folder: plan.bin, units/K.bin and manifest.json are written there.
    #[arg(long)]
    pub work: PathBuf,
}

#[derive(Debug, Args)]
pub struct SolveArgs {
    /// A unit file written by `bhf plan` (WORK/units/K.bin).
    pub unit: PathBuf,
    /// Where the solution goes (by convention WORK/solutions/K.bin); written atomically.
    #[arg(long)]
    pub output: PathBuf,
}

#[derive(Debug, Args)]
pub struct AssembleArgs {
    /// The work folder of `bhf plan`, with every unit's solution in solutions/.
    pub work: PathBuf,
    /// Where the outputs go (default: the config's output_dir).
    #[arg(long)]
    pub output_dir: Option<PathBuf>,
}

pub fn plan(args: &PlanArgs) -> Result<()> {
    let (job, text) = read_job(&args.config)?;
    let Job::Cortex(job) = job else {
        bail!(
            "{}: bhf plan takes a cortex job (job = \"cortex\")",
            shown(&args.config)
        );
    };
    let mut outputs = OutputSet::new();
    let manifest = bhf_cortex::plan_to_dir(&job, text.as_bytes(), &args.work, &mut outputs)?;
    let brief = Brief::new("plan")
        .figure("units", "/units")
        .figure("plan id", "/plan_id");
    summary::emit(outputs, &manifest, None, brief)
}

pub fn solve(args: &SolveArgs) -> Result<()> {
    let mut outputs = OutputSet::new();
    let report = bhf_cortex::solve_file(&args.unit, &args.output, &mut outputs)?;
    let brief = Brief::new(format!("solve unit {}", report.unit))
        .figure("solves", "/solves")
        .figure("stages", "/stages")
        .figure("landmark error", "/landmark_max_error")
        .figure("seconds", "/seconds");
    summary::emit(outputs, &report, None, brief)
}

pub fn assemble(args: &AssembleArgs) -> Result<()> {
    let mut outputs = OutputSet::new();
    let (s, _) = bhf_cortex::assemble_dir(&args.work, args.output_dir.as_deref(), &mut outputs)?;
    let path = PathBuf::from(s.outputs.last().expect("the summary is an output"));
    let brief = crate::commands::run::cortex_brief(&s);
    summary::emit(outputs, &s, Some(&path), brief)
}

#[derive(Debug, Args)]
pub struct TargetsArgs {
    /// The template's cortex config (its curves by name, e.g. from a landmark set).
    pub config: PathBuf,
    /// The targets file (JSON): each named curve's target polyline in the disk.
    #[arg(long)]
    pub output: PathBuf,
    /// Also store the template's own disk under this name (BIDS `space-<NAME>`, e.g.
    /// `fsaverage5`): every job given these targets then writes its sulcal depth at the
    /// template's vertices too (`space-<NAME>_sulc.shape.gii`).
    #[arg(long, value_name = "NAME")]
    pub space: Option<String>,
}

pub fn targets(args: &TargetsArgs) -> Result<()> {
    let (job, text) = read_job(&args.config)?;
    let Job::Cortex(job) = job else {
        bail!(
            "{}: bhf targets takes a cortex job (job = \"cortex\")",
            shown(&args.config)
        );
    };
    let targets = bhf_cortex::compute_targets(&job, text.as_bytes(), args.space.as_deref())?;
    let outputs = OutputSet::new();
    let brief = Brief::new("targets").figure("curves", "/curves");
    summary::emit(outputs, &targets, Some(&args.output), brief)
}

#[derive(Debug, Args)]
pub struct ResampleArgs {
    /// The output folder of the main job on the subject the data is on.
    #[arg(long)]
    pub from: PathBuf,
    /// The output folder of the main job on the subject the data goes to.
    #[arg(long)]
    pub to: PathBuf,
    /// Per-vertex data on the first subject's surface (GIFTI, FreeSurfer curv).
    #[arg(long)]
    pub data: PathBuf,
    /// `.gii` (GIFTI data) or any other name (FreeSurfer curv); NaN on the medial wall.
    #[arg(long)]
    pub output: PathBuf,
    /// Through the landmark-matching maps (`final`) or the conformal flattenings alone.
    #[arg(long, value_enum, default_value = "final")]
    pub map: MapArg,
}

#[derive(Debug, Clone, Copy, clap::ValueEnum)]
pub enum MapArg {
    Final,
    Flattening,
}

pub fn resample(args: &ResampleArgs) -> Result<()> {
    let kind = match args.map {
        MapArg::Final => bhf_cortex::DiskMapKind::Final,
        MapArg::Flattening => bhf_cortex::DiskMapKind::Flattening,
    };
    let from = bhf_cortex::read_disk_map(&args.from, kind)?;
    let to = bhf_cortex::read_disk_map(&args.to, kind)?;
    let arrays = bhf_io::read_vertex_data(&args.data)?;
    let Some(data) = arrays.into_iter().next() else {
        bail!("{}: holds no per-vertex array", shown(&args.data));
    };
    if data.components != 1 {
        bail!(
            "{}: the array '{}' has {} components; expected 1",
            shown(&args.data),
            data.name,
            data.components
        );
    }
    let r = bhf_cortex::resample(&from, &to, &data.values)
        .map_err(|e| anyhow::anyhow!("{}: {e}", shown(&args.data)))?;
    let mut outputs = OutputSet::new();
    let staged = outputs.stage(&args.output)?;
    let gifti = args
        .output
        .to_string_lossy()
        .to_ascii_lowercase()
        .contains(".gii");
    if gifti {
        bhf_io::write_gifti_data(
            &staged,
            &[bhf_io::DataArray::new(data.name, 1, r.values.clone())],
            r.vertices,
        )?;
    } else {
        // A closed triangulated sphere-like surface has 2V − 4 faces.
        bhf_io::write_curv(&staged, &r.values, 2 * r.vertices - 4)?;
    }
    let brief = Brief::new("resample")
        .figure("vertices", "/vertices")
        .figure("medial wall vertices", "/medial_wall_vertices")
        .figure("not-a-number vertices", "/not_a_number_vertices")
        .figure("nearest-vertex fallbacks", "/nearest_vertex_fallbacks");
    summary::emit(outputs, &r, None, brief)
}
