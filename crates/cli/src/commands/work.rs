//! The main job as separate processes for a workflow engine: `bhf plan`, `bhf solve`,
//! `bhf assemble` (one job each; the same outputs as `bhf run`).

use crate::config::{read_job, Job};
use crate::{shown, summary};
use anyhow::{bail, Result};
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
    let manifest = bhf_cortex::plan_to_dir(&job, text.as_bytes(), &args.work)?;
    summary::emit(&manifest, None)
}

pub fn solve(args: &SolveArgs) -> Result<()> {
    summary::emit(&bhf_cortex::solve_file(&args.unit, &args.output)?, None)
}

pub fn assemble(args: &AssembleArgs) -> Result<()> {
    let (s, dir) = bhf_cortex::assemble_dir(&args.work, args.output_dir.as_deref())?;
    summary::emit(&s, Some(&dir.join("summary.json")))
}
