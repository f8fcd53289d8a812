//! The main job in one process: read, prepare, solve every unit in parallel (results streamed
//! as they finish), assemble, write; and the part after the solves that `bhf assemble` shares.

use crate::assemble::{assemble_map, groundwork_on, measure, Groundwork, Outcome};
use crate::inputs::read_inputs;
use crate::job::CortexJob;
use crate::outputs::write_outputs;
use crate::prepare::{prepare, Prepared};
use crate::summary::{peak_resident_mb, Stage, StageClock, Summary};
use anyhow::Result;
use bhf_io::OutputSet;
use bhf_stitch::{solve_units_beside, LocalSolution};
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
    let mut read = StageClock::new();
    let inputs = read_inputs(job, config)?;
    read.lap("read");
    let (mut prepared, units, patch) = prepare(job, &inputs)?;
    prepared.stages.splice(0..0, read.stages);
    let clock = Instant::now();
    // The units differ in size: what the assembly needs of the plan alone takes the threads
    // the smaller ones leave idle.
    let (solutions, groundwork) = solve_units_beside(
        &units,
        |s| on_unit(s.id, s.seconds),
        || groundwork_on(&prepared, patch),
    );
    let (solutions, groundwork) = (solutions?, groundwork?);
    let solve = clock.elapsed().as_secs_f64();
    // Not needed any more: assembly and the files take the most memory, so free these first.
    drop((units, inputs));
    let (outcome, summary) = finish_keeping(
        &prepared,
        groundwork,
        StageClock::new(),
        &solutions,
        solve,
        &job.output_dir,
        outputs,
    )?;
    Ok((prepared, outcome, summary))
}

/// Everything after the solves: assembly, the checks, the distortion figures, the files in
/// `output_dir` (staged in `outputs`), the summary. `solve` is the solves' seconds (the
/// process's peak memory so far is taken as theirs).
pub fn finish(
    prepared: &Prepared,
    solutions: &[LocalSolution],
    solve: f64,
    output_dir: &Path,
    outputs: &mut OutputSet,
) -> Result<Summary> {
    // Here the groundwork is part of the assembly: its stage's clock starts before it.
    let clock = StageClock::new();
    let groundwork = groundwork_on(prepared, prepared.mesh()?)?;
    finish_keeping(
        prepared, groundwork, clock, solutions, solve, output_dir, outputs,
    )
    .map(|(_, summary)| summary)
}

/// [`finish`] with the groundwork made; `clock` started when the assembly did.
fn finish_keeping(
    prepared: &Prepared,
    groundwork: Groundwork,
    mut clock: StageClock,
    solutions: &[LocalSolution],
    solve: f64,
    output_dir: &Path,
    outputs: &mut OutputSet,
) -> Result<(Outcome, Summary)> {
    clock.stages.push(Stage {
        name: "solve".into(),
        seconds: solve,
        peak_mb: peak_resident_mb(),
    });
    let Groundwork {
        mesh,
        bands,
        flattening,
    } = groundwork;
    let mesh = &mesh;
    let outcome = assemble_map(prepared, mesh, bands, solutions)?;
    clock.lap("assemble");
    let parts = outcome.band_seconds;
    for (part, seconds) in [
        ("fill_mu", parts.fill_mu),
        ("flow", parts.flow),
        ("restore", parts.restore),
    ] {
        clock.stages.push(Stage {
            name: format!("assemble.{part}"),
            seconds,
            peak_mb: None,
        });
    }
    let distortion = measure(prepared, mesh, flattening, &outcome);
    clock.lap("measure");
    let outputs = write_outputs(outputs, output_dir, prepared, mesh, &outcome, &distortion)?;
    clock.lap("write");
    let summary = Summary::new(
        prepared,
        solutions,
        &outcome,
        &distortion,
        &clock.stages,
        outputs,
    );
    Ok((outcome, summary))
}
