//! The main job as separate processes, through work files (`bhf plan`, `bhf solve`,
//! `bhf assemble`): what a workflow engine runs as one job each.
//!
//! A work folder holds `plan.bin` (what assembly needs), `units/K.bin` (one per subproblem),
//! `manifest.json` (human-readable: format version, plan id, units with their curves, sizes
//! and checksums) and, once solved, `solutions/K.bin`. Every work file carries the plan's id:
//! a unit or a solution of another plan is refused by name.

use crate::inputs::{read_inputs, shown};
use crate::job::CortexJob;
use crate::prepare::{prepare, Prepared};
use crate::run::finish;
use crate::summary::{hex, StageClock, Summary};
use anyhow::{bail, Context, Result};
use bhf_io::OutputSet;
use bhf_stitch::codec::{self, Kind, PlanId, FORMAT_VERSION};
use bhf_stitch::{solve_unit, LocalSolution, Unit};
use serde::{de::DeserializeOwned, Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The manifest of a work folder.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Manifest {
    pub format_version: u32,
    /// SHA-256 of the config and every input file: the plan's id, in every work file.
    pub plan_id: String,
    pub output_dir: String,
    pub plan: FileEntry,
    pub units: Vec<UnitEntry>,
}

/// A work file: its path inside the work folder, size and CRC-32.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct FileEntry {
    pub file: String,
    pub bytes: usize,
    pub crc32: String,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct UnitEntry {
    pub id: usize,
    pub curves: Vec<String>,
    pub vertices: usize,
    pub faces: usize,
    pub landmarks: usize,
    #[serde(flatten)]
    pub file: FileEntry,
    /// Where `bhf solve` is asked to write its solution, by convention.
    pub solution: String,
}

/// `bhf plan`: reads and prepares `job` (config text `config`) and stages the work folder's
/// files in `outputs`.
pub fn plan_to_dir(
    job: &CortexJob,
    config: &[u8],
    dir: &Path,
    outputs: &mut OutputSet,
) -> Result<Manifest> {
    let mut read = StageClock::new();
    let inputs = read_inputs(job, config)?;
    read.lap("read");
    let (mut prepared, units, _) = prepare(job, &inputs)?;
    prepared.stages.splice(0..0, read.stages);
    let id = prepared.digest;
    let plan = write_work(outputs, dir, "plan.bin", Kind::Plan, &id, &prepared)?;
    let units = units
        .iter()
        .map(|unit| {
            let file = write_work(
                outputs,
                dir,
                &format!("units/{}.bin", unit.id),
                Kind::Unit,
                &id,
                unit,
            )?;
            Ok(UnitEntry {
                id: unit.id,
                curves: unit.curves.iter().map(|c| c.name.clone()).collect(),
                vertices: unit.vertices.len(),
                faces: unit.faces.len(),
                landmarks: unit.landmarks().count(),
                file,
                solution: format!("solutions/{}.bin", unit.id),
            })
        })
        .collect::<Result<_>>()?;
    let manifest = Manifest {
        format_version: FORMAT_VERSION,
        plan_id: hex(&id),
        output_dir: prepared.output_dir.clone(),
        plan,
        units,
    };
    let text = serde_json::to_string_pretty(&manifest)? + "\n";
    bhf_io::write_atomic(&outputs.stage(&dir.join("manifest.json"))?, text.as_bytes())?;
    Ok(manifest)
}

/// What `bhf solve` reports of one unit.
#[derive(Debug, Clone, Serialize)]
pub struct SolveReport {
    pub unit: usize,
    pub plan_id: String,
    pub solves: usize,
    pub stages: usize,
    pub landmark_max_error: f64,
    pub seconds: f64,
    pub output: String,
}

/// `bhf solve`: solves the unit in `unit_path` and stages its solution for `output`.
pub fn solve_file(unit_path: &Path, output: &Path, outputs: &mut OutputSet) -> Result<SolveReport> {
    let (id, unit): (PlanId, Unit) = read_work(unit_path, Kind::Unit)?;
    let solution = solve_unit(&unit).with_context(|| shown(unit_path))?;
    bhf_io::write_atomic(
        &outputs.stage(output)?,
        &codec::encode(Kind::Solution, &id, &solution),
    )?;
    Ok(SolveReport {
        unit: unit.id,
        plan_id: hex(&id),
        solves: solution.solves,
        stages: solution.stages,
        landmark_max_error: solution.landmark_max_error,
        seconds: solution.seconds,
        output: shown(output),
    })
}

/// `bhf assemble`: reads the plan and every solution of the work folder `dir` and writes
/// the outputs for `output_dir` (default: the config's) into `outputs`; returns the summary and
/// the folder.
pub fn assemble_dir(
    dir: &Path,
    output_dir: Option<&Path>,
    outputs: &mut OutputSet,
) -> Result<(Summary, PathBuf)> {
    let plan_path = dir.join("plan.bin");
    let (id, prepared): (PlanId, Prepared) = read_work(&plan_path, Kind::Plan)?;
    let solutions = prepared
        .plan
        .subproblems
        .iter()
        .map(|s| {
            let path = dir.join("solutions").join(format!("{}.bin", s.id));
            if !path.exists() {
                bail!(
                    "{}: missing: subproblem {} has not been solved (bhf solve {} --output {})",
                    shown(&path),
                    s.id,
                    shown(&dir.join("units").join(format!("{}.bin", s.id))),
                    shown(&path)
                );
            }
            let (found, solution): (PlanId, LocalSolution) = read_work(&path, Kind::Solution)?;
            if found != id {
                bail!(
                    "{}: the solution of another plan ({}), not of {} ({})",
                    shown(&path),
                    hex(&found),
                    shown(&plan_path),
                    hex(&id)
                );
            }
            if solution.id != s.id {
                bail!(
                    "{}: holds the solution of subproblem {}, not {}",
                    shown(&path),
                    solution.id,
                    s.id
                );
            }
            Ok(solution)
        })
        .collect::<Result<Vec<_>>>()?;
    let output_dir: PathBuf =
        output_dir.map_or_else(|| PathBuf::from(&prepared.output_dir), Path::to_path_buf);
    let solve = solutions.iter().map(|s| s.seconds).sum();
    let summary = finish(&prepared, &solutions, solve, &output_dir, outputs)?;
    Ok((summary, output_dir))
}

fn write_work<T: Serialize>(
    outputs: &mut OutputSet,
    dir: &Path,
    name: &str,
    kind: Kind,
    id: &PlanId,
    value: &T,
) -> Result<FileEntry> {
    let bytes = codec::encode(kind, id, value);
    bhf_io::write_atomic(&outputs.stage(&dir.join(name))?, &bytes)?;
    Ok(FileEntry {
        file: name.to_string(),
        bytes: bytes.len(),
        crc32: format!("{:08x}", codec::checksum(&bytes)),
    })
}

fn read_work<T: DeserializeOwned>(path: &Path, kind: Kind) -> Result<(PlanId, T)> {
    let bytes = std::fs::read(path)
        .with_context(|| format!("{}: cannot read the {} file", shown(path), kind.name()))?;
    codec::decode(&bytes, kind).map_err(|e| anyhow::anyhow!("{}: {e}", shown(path)))
}
