//! The main job's JSON summary: what went in, what the program did at every stage (repairs,
//! fallbacks, iterations), and the distortion of the flattening and of the map against every
//! surface given.

use crate::assemble::{BandReport, Distortion, Outcome};
use crate::job::{Mode, SurfaceKind};
use crate::prepare::{FlatteningReport, Prepared, TrimmedFaces};
use bhf_mesh::MapQuality;
use bhf_stitch::LocalSolution;
use serde::Serialize;
use std::collections::BTreeMap;

#[derive(Debug, Serialize)]
pub struct Summary {
    pub job: &'static str,
    pub mode: Mode,
    /// The plan's id: SHA-256 of the config and every input file.
    pub plan_id: String,
    pub flattened_surface: SurfaceKind,
    pub input_vertices: usize,
    pub surface_vertices: usize,
    pub medial_wall_vertices: usize,
    pub trimmed_faces: TrimmedFaces,
    pub patch_vertices: usize,
    pub patch_faces: usize,
    pub flattening: Flattening,
    pub curves: Vec<CurveSummary>,
    pub subproblems: Vec<SubproblemSummary>,
    pub bands: Vec<BandReport>,
    pub map: MapSummary,
    /// Seconds of each stage, in order.
    pub stages: Vec<Stage>,
    pub outputs: Vec<String>,
}

#[derive(Debug, Serialize)]
pub struct Flattening {
    pub repair: FlatteningReport,
    /// Against each surface given (the flattened one is `flattened_surface`).
    pub distortion: BTreeMap<&'static str, Quality>,
}

#[derive(Debug, Serialize)]
pub struct CurveSummary {
    pub name: String,
    pub vertices: usize,
    pub subproblem: usize,
}

#[derive(Debug, Serialize)]
pub struct SubproblemSummary {
    pub id: usize,
    pub curves: Vec<String>,
    pub region_faces: usize,
    pub band_vertices: usize,
    /// Linear Beltrami solves of the landmark matching, and stages of its continuation.
    pub solves: usize,
    pub stages: usize,
    pub landmark_max_error: f64,
    pub seconds: f64,
}

#[derive(Debug, Serialize)]
pub struct MapSummary {
    pub landmark_max_error: f64,
    pub gap_vertices: usize,
    pub distortion: BTreeMap<&'static str, Quality>,
}

/// The distortion figures of one map against one surface.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Quality {
    pub mean_abs_mu: f64,
    pub p90_abs_mu: f64,
    pub max_abs_mu: f64,
    pub mean_abs_log_area_ratio: f64,
    pub min_jacobian_ratio: f64,
    pub flipped_faces: usize,
}

#[derive(Debug, Clone, Serialize)]
pub struct Stage {
    pub name: String,
    pub seconds: f64,
}

impl From<MapQuality> for Quality {
    fn from(q: MapQuality) -> Self {
        Self {
            mean_abs_mu: q.mean_abs_mu,
            p90_abs_mu: q.p90_abs_mu,
            max_abs_mu: q.max_abs_mu,
            mean_abs_log_area_ratio: q.mean_abs_log_area_ratio,
            min_jacobian_ratio: q.min_jacobian_ratio,
            flipped_faces: q.flipped_faces,
        }
    }
}

fn by_surface(q: &[(SurfaceKind, MapQuality)]) -> BTreeMap<&'static str, Quality> {
    q.iter().map(|&(k, q)| (k.name(), q.into())).collect()
}

impl Summary {
    /// The summary of a finished run; `stages` are the later stages' seconds, after the
    /// first stage's own.
    pub fn new(
        prepared: &Prepared,
        solutions: &[LocalSolution],
        outcome: &Outcome,
        distortion: &Distortion,
        stages: &[(String, f64)],
        outputs: Vec<String>,
    ) -> Self {
        let mut curve_group = vec![0; prepared.curves.len()];
        for s in &prepared.plan.subproblems {
            for &c in &s.curves {
                curve_group[c] = s.id;
            }
        }
        Self {
            job: "cortex",
            mode: prepared.mode,
            plan_id: hex(&prepared.digest),
            flattened_surface: prepared.flattened,
            input_vertices: prepared.input_vertices,
            surface_vertices: prepared.surface_vertices,
            medial_wall_vertices: prepared.medial_wall_vertices,
            trimmed_faces: prepared.trimmed,
            patch_vertices: prepared.uv.len(),
            patch_faces: prepared.faces.len(),
            flattening: Flattening {
                repair: prepared.flattening,
                distortion: by_surface(&distortion.flattening),
            },
            curves: prepared
                .curves
                .iter()
                .zip(&curve_group)
                .map(|(c, &g)| CurveSummary {
                    name: c.name.clone(),
                    vertices: c.vertices.len(),
                    subproblem: g,
                })
                .collect(),
            subproblems: prepared
                .plan
                .subproblems
                .iter()
                .zip(solutions)
                .map(|(s, sol)| SubproblemSummary {
                    id: s.id,
                    curves: s
                        .curves
                        .iter()
                        .map(|&c| prepared.curves[c].name.clone())
                        .collect(),
                    region_faces: s.region_faces.len(),
                    band_vertices: s.band_vertices.len(),
                    solves: sol.solves,
                    stages: sol.stages,
                    landmark_max_error: sol.landmark_max_error,
                    seconds: sol.seconds,
                })
                .collect(),
            bands: outcome.bands.clone(),
            map: MapSummary {
                landmark_max_error: outcome.landmark_max_error,
                gap_vertices: outcome.subproblem.iter().filter(|s| s.is_none()).count(),
                distortion: by_surface(&distortion.map),
            },
            stages: prepared
                .stages
                .iter()
                .chain(stages)
                .map(|(name, seconds)| Stage {
                    name: name.clone(),
                    seconds: *seconds,
                })
                .collect(),
            outputs,
        }
    }
}

/// Lower-case hexadecimal.
pub fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}
