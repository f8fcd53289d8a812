//! The main job in one process: read, prepare, solve every unit in parallel (results streamed
//! as they finish), assemble, write; and the part after the solves that `bhf assemble` shares.

use crate::assemble::{assemble_map, measure, Outcome};
use crate::inputs::read_inputs;
use crate::job::CortexJob;
use crate::outputs::write_outputs;
use crate::prepare::{prepare, Prepared};
use crate::summary::Summary;
use anyhow::Result;
use bhf_io::OutputSet;
use bhf_stitch::{solve_units, LocalSolution};
use std::path::Path;
use std::time::Instant;

/// Runs `job` (its config's text is `config`) and returns its summary; its files are staged in
/// `outputs`; `on_unit` hears of each unit as it is solved (id, seconds). The summary is not written here.
pub fn run(
    job: &CortexJob,
    config: &[u8],
    outputs: &mut OutputSet,
    on_unit: impl FnMut(usize, f64),
) -> Result<Summary> {
    run_keeping(job, config, outputs, on_unit).map(|(_, _, summary)| summary)
}

/// [`run`], also returning the first stage's data and the map.
pub fn run_keeping(
    job: &CortexJob,
    config: &[u8],
    outputs: &mut OutputSet,
    mut on_unit: impl FnMut(usize, f64),
) -> Result<(Prepared, Outcome, Summary)> {
    let clock = Instant::now();
    let inputs = read_inputs(job, config)?;
    let read = clock.elapsed().as_secs_f64();
    let (mut prepared, units) = prepare(job, &inputs)?;
    prepared.stages.insert(0, ("read".into(), read));
    let clock = Instant::now();
    let solutions = solve_units(&units, |s| on_unit(s.id, s.seconds))?;
    let solve = clock.elapsed().as_secs_f64();
    let (outcome, summary) =
        finish_keeping(&prepared, &solutions, solve, &job.output_dir, outputs)?;
    Ok((prepared, outcome, summary))
}

/// Everything after the solves: assembly, the checks, the distortion figures, the files in
/// `output_dir` (staged in `outputs`), the summary. `solve` is the solves' seconds.
pub fn finish(
    prepared: &Prepared,
    solutions: &[LocalSolution],
    solve: f64,
    output_dir: &Path,
    outputs: &mut OutputSet,
) -> Result<Summary> {
    finish_keeping(prepared, solutions, solve, output_dir, outputs).map(|(_, summary)| summary)
}

fn finish_keeping(
    prepared: &Prepared,
    solutions: &[LocalSolution],
    solve: f64,
    output_dir: &Path,
    outputs: &mut OutputSet,
) -> Result<(Outcome, Summary)> {
    let mut clock = Instant::now();
    let lap = |clock: &mut Instant| {
        let seconds = clock.elapsed().as_secs_f64();
        *clock = Instant::now();
        seconds
    };
    let outcome = assemble_map(prepared, solutions)?;
    let assemble = lap(&mut clock);
    let distortion = measure(prepared, &outcome);
    let measured = lap(&mut clock);
    let outputs = write_outputs(outputs, output_dir, prepared, &outcome, &distortion)?;
    let stages = vec![
        ("solve".to_string(), solve),
        ("assemble".to_string(), assemble),
        ("measure".to_string(), measured),
        ("write".to_string(), lap(&mut clock)),
    ];
    let summary = Summary::new(prepared, solutions, &outcome, &distortion, &stages, outputs);
    Ok((outcome, summary))
}
