//! Shared targets (`bhf targets`): where each named curve of a template goes in the disk, so
//! that a curve lands at the same disk positions on every subject.

use crate::assemble::{assemble_map, groundwork_on, Groundwork};
use crate::inputs::read_inputs;
use crate::job::{CortexJob, CurveTarget, Flatmap, Hemi};
use crate::prepare::{prepare, PlannedCurve, Prepared};
use crate::summary::hex;
use anyhow::Result;
use bhf_landmarks::{surface_fractions, Curve};
use bhf_stitch::solve_units_beside;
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
    /// The template's own disk (`bhf targets --space NAME`): a job given these targets also
    /// writes its data at the template's vertices (`space-NAME_…` outputs).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub disk: Option<TemplateDisk>,
    /// The kind of disk the targets are in (conformal when absent): a job on another kind
    /// refuses them.
    #[serde(default, skip_serializing_if = "Flatmap::is_conformal")]
    pub flatmap: Flatmap,
}

/// Where the template's vertices are in the disk its curves' targets are in (its
/// landmark-matching map): a subject's data is sampled there, through the subject's own map,
/// to put it on the template's vertices.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TemplateDisk {
    /// The template's name, as in BIDS `space-<space>` (letters and digits).
    pub space: String,
    /// Vertices of the template's surface.
    pub surface_vertices: usize,
    /// Per disk vertex: its template surface vertex and its disk position.
    pub surface_vertex: Vec<usize>,
    pub uv: Vec<[f64; 2]>,
    /// The disk's triangles (disk vertex ids).
    pub faces: Vec<[usize; 3]>,
}

impl TemplateDisk {
    /// What is wrong with it, if anything: a name that is no BIDS label, ids out of range,
    /// positions not finite or off the disk.
    pub fn problem(&self) -> Option<String> {
        let n = self.uv.len();
        if self.space.is_empty() || !self.space.chars().all(|c| c.is_ascii_alphanumeric()) {
            return Some(format!(
                "its space {:?} is not letters and digits",
                self.space
            ));
        }
        if self.surface_vertex.len() != n {
            return Some(format!(
                "has {} surface ids for {n} disk vertices",
                self.surface_vertex.len()
            ));
        }
        if let Some(v) = self
            .surface_vertex
            .iter()
            .find(|&&v| v >= self.surface_vertices)
        {
            return Some(format!(
                "names surface vertex {v} of {}",
                self.surface_vertices
            ));
        }
        if let Some(k) = self
            .uv
            .iter()
            .position(|&[x, y]| !(x.is_finite() && y.is_finite() && x * x + y * y <= 1.0 + 1e-9))
        {
            return Some(format!("puts disk vertex {k} off the unit disk"));
        }
        if let Some(t) = self.faces.iter().find(|t| t.iter().any(|&v| v >= n)) {
            return Some(format!("has a triangle {t:?} beyond its {n} vertices"));
        }
        None
    }
}

/// What a cohort reads of a targets file before its jobs read it whole.
#[derive(Debug, Clone, PartialEq)]
pub struct TargetsHeader {
    /// The name of the template disk it carries (`bhf targets --space`), if any.
    pub space: Option<String>,
    /// The kind of disk the targets are in.
    pub flatmap: Flatmap,
}

/// The [`TargetsHeader`] of the targets file at `path`.
pub fn targets_header(path: &std::path::Path) -> Result<TargetsHeader> {
    /// Only these fields are read; the rest of the file is checked by the jobs.
    #[derive(Deserialize)]
    struct Header {
        disk: Option<SpaceOnly>,
        #[serde(default)]
        flatmap: Flatmap,
    }
    #[derive(Deserialize)]
    struct SpaceOnly {
        space: String,
    }
    use anyhow::Context;
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("{}: cannot read the targets", path.display()))?;
    let header: Header = serde_json::from_str(&text)
        .with_context(|| format!("{}: not a targets file of bhf targets", path.display()))?;
    Ok(TargetsHeader {
        space: header.disk.map(|d| d.space),
        flatmap: header.flatmap,
    })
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
/// target), with the fraction of the curve's surface arc length at that vertex; with `space`,
/// also the template's own disk under that name (its landmark-matching map, solved and
/// assembled here, no file written).
pub fn compute_targets(job: &CortexJob, config: &[u8], space: Option<&str>) -> Result<Targets> {
    let mut inputs = read_inputs(job, config)?;
    let (prepared, _, _) = prepare(job, &inputs)?;
    let mut targets = targets_of(&prepared)?;
    if let Some(space) = space {
        // The template's disk is the map a job of the template itself gets from these
        // targets, alignment and all: then a subject that is the template lands on it exactly.
        for curve in &mut inputs.curves {
            curve.target = CurveTarget::Polyline(targets.curves[&curve.name].clone());
            curve.fractions = targets.fractions.get(&curve.name).cloned();
        }
        let (prepared, units, patch) = prepare(job, &inputs)?;
        let (solutions, groundwork) =
            solve_units_beside(&units, |_| {}, || groundwork_on(&prepared, patch));
        let Groundwork { mesh, bands, .. } = groundwork?;
        let outcome = assemble_map(&prepared, &mesh, bands, &solutions?)?;
        let disk = TemplateDisk {
            space: space.to_string(),
            surface_vertices: prepared.surface_vertices,
            surface_vertex: prepared.original.clone(),
            uv: outcome.map.iter().map(|z| [z.re, z.im]).collect(),
            faces: prepared.faces.clone(),
        };
        if let Some(problem) = disk.problem() {
            anyhow::bail!("--space {space}: the template's disk {problem}");
        }
        targets.disk = Some(disk);
    }
    Ok(targets)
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
        disk: None,
        flatmap: prepared.flattening.flatmap,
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
