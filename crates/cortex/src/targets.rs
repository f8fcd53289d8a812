//! Shared targets (`bhf targets`): where each named curve of a template goes in the disk, so
//! that a curve lands at the same disk positions on every subject.

use crate::inputs::read_inputs;
use crate::job::CortexJob;
use crate::prepare::prepare;
use crate::summary::hex;
use anyhow::Result;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// A targets file: each curve's target polyline in the disk, by name.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Targets {
    /// The id of the template plan they come from.
    pub template_plan_id: String,
    pub curves: BTreeMap<String, Vec<[f64; 2]>>,
}

/// The targets of the template `job` (its config text `config`): each of its curves' target
/// polyline in its disk (the chord of its end points, unless the config gives one).
pub fn compute_targets(job: &CortexJob, config: &[u8]) -> Result<Targets> {
    let inputs = read_inputs(job, config)?;
    let (prepared, _, _) = prepare(job, &inputs)?;
    Ok(Targets {
        template_plan_id: hex(&prepared.digest),
        curves: prepared
            .curves
            .iter()
            .map(|c| (c.name.clone(), c.polyline.clone()))
            .collect(),
    })
}
