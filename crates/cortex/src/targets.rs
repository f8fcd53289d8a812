//! Shared targets (`bhf targets`): where each named curve of a template goes in the disk, so
//! that a curve lands at the same disk positions on every subject.

use crate::inputs::read_inputs;
use crate::job::{CortexJob, Hemi};
use crate::prepare::{prepare, PlannedCurve, Prepared};
use crate::summary::hex;
use anyhow::Result;
use bhf_landmarks::{surface_fractions, Curve};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// A targets file: each curve's target polyline in the disk, by name.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Targets {
    /// The id of the template plan they come from.
    pub template_plan_id: String,
    pub curves: BTreeMap<String, Vec<[f64; 2]>>,
    /// For each curve, the fraction of the template curve's arc length on its surface at each
    /// point of its polyline: a subject's curve vertex at the same fraction of its own goes to
    /// the same place (without them, points are spread by the polyline's own arc length).
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub fractions: BTreeMap<String, Vec<f64>>,
    /// The hemisphere the template's disk shows (a mirrored right one shows a left one), when
    /// known: a job seen as the other refuses these targets.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seen_as: Option<Hemi>,
}

/// The hemisphere a disk shows: `hemi`, or the other one when mirrored.
pub fn seen_as(hemi: Option<Hemi>, mirror: bool) -> Option<Hemi> {
    hemi.map(|h| match (h, mirror) {
        (Hemi::Lh, false) | (Hemi::Rh, true) => Hemi::Lh,
        _ => Hemi::Rh,
    })
}

/// The targets of the template `job` (its config text `config`): where each vertex of each
/// of its curves goes in its disk (on the straightened curve, unless the config gives a
/// target), with the fraction of the curve's surface arc length at that vertex.
pub fn compute_targets(job: &CortexJob, config: &[u8]) -> Result<Targets> {
    let inputs = read_inputs(job, config)?;
    let (prepared, _, _) = prepare(job, &inputs)?;
    targets_of(&prepared)
}

/// The targets of a prepared template (see [`compute_targets`]).
pub fn targets_of(prepared: &Prepared) -> Result<Targets> {
    let mesh = prepared.mesh()?;
    let fractions = |c: &PlannedCurve| {
        let curve = Curve {
            name: c.name.clone(),
            vertices: c.vertices.clone(),
        };
        surface_fractions(&mesh, &curve)
    };
    Ok(Targets {
        template_plan_id: hex(&prepared.digest),
        curves: prepared
            .curves
            .iter()
            .map(|c| (c.name.clone(), c.targets.clone()))
            .collect(),
        fractions: prepared
            .curves
            .iter()
            .map(|c| (c.name.clone(), fractions(c)))
            .collect(),
        seen_as: seen_as(prepared.hemi, prepared.mirror),
    })
}

/// What is wrong with the `fractions` of a target of `points` points, if anything: they
/// must be as many, finite, non-decreasing, from 0 to 1.
pub fn fractions_problem(fractions: &[f64], points: usize) -> Option<String> {
    if fractions.len() != points {
        return Some(format!(
            "are {} for {points} target points",
            fractions.len()
        ));
    }
    if fractions.iter().any(|f| !f.is_finite()) {
        return Some("are not all finite".into());
    }
    if fractions.windows(2).any(|w| w[1] < w[0]) {
        return Some("decrease".into());
    }
    if fractions.first() != Some(&0.0) || fractions.last() != Some(&1.0) {
        return Some("do not run from 0 to 1".into());
    }
    None
}
