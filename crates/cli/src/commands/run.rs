//! `bhf run CONFIG.toml`: any job, from its config file.

use crate::config::{read_job, Job};
use crate::{experiments, summary};
use anyhow::{Context, Result};
use bhf_io::OutputSet;
use clap::Args;
use std::path::PathBuf;

#[derive(Debug, Args)]
pub struct RunArgs {
    /// The job's config file (TOML). Its `job` key names the kind: `cortex` (the main job),
    /// `registration`, `sequence`, `inpaint`, `refine`, `inpaint_experiment`,
    /// `refine_experiment`; configs/ has a worked example of each, and unknown keys are errors.
    pub config: PathBuf,
}

pub fn run(args: &RunArgs) -> Result<()> {
    let (job, text) = read_job(&args.config)?;
    match job {
        Job::Inpaint(job) => {
            let mut outputs = OutputSet::new();
            let s = crate::commands::inpaint::inpaint_file(
                &job.input,
                &job.output,
                &job.unknown_field,
                &job.options,
                &mut outputs,
            )?;
            summary::emit(outputs, &s, job.summary.as_deref())
        }
        Job::InpaintExperiment(job) => experiments::inpaint_distorted::run(&job),
        Job::Refine(job) => {
            let mut outputs = OutputSet::new();
            let s = crate::commands::refine::refine_file(
                &job.input,
                job.factor,
                job.fine,
                &job.output,
                &job.options,
                &mut outputs,
            )?;
            summary::emit(outputs, &s, job.summary.as_deref())
        }
        Job::RefineExperiment(job) => experiments::refine::run(&job),
        Job::Cortex(job) => {
            cortex(&job, text.as_bytes()).with_context(|| crate::shown(&args.config))
        }
        Job::Registration(job) => {
            let mut outputs = OutputSet::new();
            let s = bhf_cortex::register(&job, &mut outputs)?;
            summary::emit(outputs, &s, Some(&job.output_dir.join("summary.json")))
        }
        Job::Sequence(job) => {
            let mut outputs = OutputSet::new();
            let s = bhf_sequence::run(&job, &mut outputs)?;
            summary::emit(outputs, &s, Some(&job.output_dir.join("summary.json")))
        }
    }
}

/// The main job in this process, with a progress bar over its subproblems.
fn cortex(job: &bhf_cortex::CortexJob, config: &[u8]) -> Result<()> {
    let bar = crate::progress::iteration_bar(0, "subproblems");
    let mut outputs = OutputSet::new();
    let summary = bhf_cortex::run(job, config, &mut outputs, |id, seconds| {
        bar.inc(1);
        bar.set_message(format!("subproblem {id} done in {seconds:.2} s"));
    });
    bar.finish_and_clear();
    let summary = summary?;
    let path = PathBuf::from(summary.outputs.last().expect("the summary is an output"));
    summary::emit(outputs, &summary, Some(&path))
}
