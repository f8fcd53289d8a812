//! The main job's JSON summary: what went in, what the program did at every stage (repairs,
//! fallbacks, iterations), and the distortion of the flattening and of the map against every
//! surface given.

use crate::assemble::{BandReport, Distortion, Outcome};
use crate::inputs::{shown, InputFile, Inputs};
use crate::job::{CortexJob, Hemi, Mode, SurfaceKind};
use crate::prepare::{AlignmentReport, FlatteningReport, Prepared, TrimmedFaces};
use bhf_mesh::MapQuality;
use bhf_stitch::LocalSolution;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::time::Instant;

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
    /// Relaxation cuts of a cut patch given back to the cortex: their vertices.
    pub closed_cut_vertices: usize,
    pub trimmed_faces: TrimmedFaces,
    pub patch_vertices: usize,
    pub patch_faces: usize,
    pub flattening: Flattening,
    /// With shared targets: the disk automorphism the flattening was moved by first.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub alignment: Option<AlignmentReport>,
    pub curves: Vec<CurveSummary>,
    pub subproblems: Vec<SubproblemSummary>,
    pub bands: Vec<BandReport>,
    pub map: MapSummary,
    /// Seconds and peak memory of each stage, in order ([`Stage`]).
    pub stages: Vec<Stage>,
    pub outputs: Vec<String>,
    pub provenance: Provenance,
}

/// What made a result: the program, the config, every input file, the subject.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Provenance {
    pub program: String,
    pub version: String,
    /// The config file, as given on the command line (absent when not read from a file).
    pub config: Option<String>,
    pub config_sha256: String,
    /// Every input file, in the order read, with its size and SHA-256.
    pub inputs: Vec<InputFile>,
    /// The BIDS participant label, when the config gives one.
    pub participant: Option<String>,
    pub hemi: Option<Hemi>,
    /// The surfaces were mirrored (a right hemisphere seen as a left one).
    pub mirror: bool,
    /// When the summary was made (UTC, RFC 3339); absent until then.
    pub created: Option<String>,
}

impl Provenance {
    /// The provenance of `job` read as `inputs`.
    pub fn of(job: &CortexJob, inputs: &Inputs) -> Self {
        Self {
            program: "bhf-stitch".into(),
            version: env!("CARGO_PKG_VERSION").into(),
            config: job.config_path.as_deref().map(shown),
            config_sha256: inputs.config_sha256.clone(),
            inputs: inputs.files.clone(),
            participant: job.participant.clone(),
            hemi: inputs.hemi,
            mirror: job.mirror,
            created: None,
        }
    }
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
    /// How far its target bends from the chord between its ends (0: the chord itself; a
    /// straightened curve bent far from its chord goes to an arc, docs/method.md §7.4).
    pub target_bend: f64,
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

/// One row of the stage table. The parts of `assemble` (`assemble.fill_mu`, `assemble.flow`,
/// `assemble.restore`) are summed over the bands, which run in parallel: thread-seconds, not
/// wall-clock, and without a peak of their own.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Stage {
    pub name: String,
    pub seconds: f64,
    /// The process's peak resident memory by the end of this stage, in MB (10⁶ bytes). It is
    /// a high-water mark (Linux's `VmHWM`) that cannot be reset: a stage's figure is the
    /// largest reached so far, so it grows along the table. `None` where it cannot be read.
    pub peak_mb: Option<f64>,
}

/// Times consecutive stages: each [`StageClock::lap`] closes one.
pub struct StageClock {
    clock: Instant,
    pub stages: Vec<Stage>,
}

impl Default for StageClock {
    fn default() -> Self {
        Self::new()
    }
}

impl StageClock {
    pub fn new() -> Self {
        Self {
            clock: Instant::now(),
            stages: Vec::new(),
        }
    }

    /// Closes the stage `name`, begun at the previous lap (or at the start).
    pub fn lap(&mut self, name: &str) {
        self.stages.push(Stage {
            name: name.to_string(),
            seconds: self.clock.elapsed().as_secs_f64(),
            peak_mb: peak_resident_mb(),
        });
        self.clock = Instant::now();
    }
}

/// Makes every thread allocate from one heap (glibc's arena). With a heap per thread, what one
/// stage frees on one thread is not reused by the next stage's allocations on another, and
/// the peak grows with the work that runs side by side (measured at 160k vertices: 365 MB
/// instead of 322 MB, on 1 thread as on 2, once the flattening's setup ran on the pool; with
/// one heap, handing freed memory back to the system after the assembly, as `malloc_trim`
/// did, no longer lowered the peak). Call before any thread is started.
pub fn share_one_heap() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: mallopt only sets an allocator parameter; called before other threads exist.
    unsafe {
        libc::mallopt(libc::M_ARENA_MAX, 1);
    }
}

/// The process's peak resident memory so far in MB, from `/proc/self/status` (`VmHWM`, kB).
pub fn peak_resident_mb() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024.0 / 1e6)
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
    /// The summary of a finished run; `stages` are the later stages, after the first
    /// stage's own.
    pub fn new(
        prepared: &Prepared,
        solutions: &[LocalSolution],
        outcome: &Outcome,
        distortion: &Distortion,
        stages: &[Stage],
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
            closed_cut_vertices: prepared.closed_cut_vertices,
            trimmed_faces: prepared.trimmed,
            patch_vertices: prepared.uv.len(),
            patch_faces: prepared.faces.len(),
            flattening: Flattening {
                repair: prepared.flattening,
                distortion: by_surface(&distortion.flattening),
            },
            alignment: prepared.alignment.clone(),
            curves: prepared
                .curves
                .iter()
                .zip(&curve_group)
                .map(|(c, &g)| CurveSummary {
                    name: c.name.clone(),
                    vertices: c.vertices.len(),
                    subproblem: g,
                    target_bend: bend(&c.polyline),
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
            stages: prepared.stages.iter().chain(stages).cloned().collect(),
            outputs,
            provenance: Provenance {
                created: Some(
                    humantime::format_rfc3339_seconds(std::time::SystemTime::now()).to_string(),
                ),
                ..prepared.provenance.clone()
            },
        }
    }
}

/// Lower-case hexadecimal.
pub fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// The largest distance of a polyline's points from the chord between its ends.
fn bend(polyline: &[[f64; 2]]) -> f64 {
    let (Some(&[ax, ay]), Some(&[bx, by])) = (polyline.first(), polyline.last()) else {
        return 0.0;
    };
    let length = (bx - ax).hypot(by - ay);
    if length == 0.0 {
        return 0.0;
    }
    polyline
        .iter()
        .map(|&[x, y]| ((bx - ax) * (y - ay) - (by - ay) * (x - ax)).abs() / length)
        .fold(0.0, f64::max)
}
