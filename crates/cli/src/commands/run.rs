//! `bhf run CONFIG.toml`: any job, from its config file.

use crate::config::{read_job, Job};
use crate::{experiments, summary};
use anyhow::Result;
use clap::Args;
use std::path::PathBuf;

#[derive(Debug, Args)]
pub struct RunArgs {
    /// The job's config file (TOML); see configs/ for worked examples.
    pub config: PathBuf,
}

pub fn run(args: &RunArgs) -> Result<()> {
    match read_job(&args.config)? {
        Job::Inpaint(job) => {
            let s = crate::commands::inpaint::inpaint_file(
                &job.input,
                &job.output,
                &job.unknown_field,
                &job.options,
            )?;
            summary::emit(&s, job.summary.as_deref())
        }
        Job::InpaintExperiment(job) => experiments::inpaint_distorted::run(&job),
        Job::Refine(job) => {
            let s = crate::commands::refine::refine_file(
                &job.input,
                job.factor,
                job.fine,
                &job.output,
                &job.options,
            )?;
            summary::emit(&s, job.summary.as_deref())
        }
        Job::RefineExperiment(job) => experiments::refine::run(&job),
        Job::Cortex(job) => experiments::cortex::run(&job),
    }
}
