//! Config files for `bhf run`: one TOML file per job, its `job` key naming the kind. Unknown
//! keys are errors, so a typo never silently falls back to a default. Relative paths are
//! taken from the current directory (where the user, or the workflow engine, runs `bhf`).

use crate::shown;
use anyhow::{Context, Result};
use bhf_inpaint::InpaintOptions;
use bhf_refine::RefineOptions;
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// One job of the pipeline: the config's `job` key names the kind, the other keys are that
/// kind's fields.
#[derive(Debug)]
pub enum Job {
    Inpaint(InpaintJob),
    InpaintExperiment(InpaintExperimentJob),
    Refine(RefineJob),
    RefineExperiment(RefineExperimentJob),
    Cortex(CortexJob),
}

impl Job {
    /// The job a config's text describes. The `job` key is taken first and the rest is read
    /// as that kind's table, so that an error names the key it is about (``in
    /// `options.solver` ``): a serde internally tagged enum buffers the table and loses it.
    fn parse(text: &str) -> Result<Self, String> {
        let mut table: toml::Table = toml::from_str(text).map_err(|e| e.to_string())?;
        let kind = match table.remove("job") {
            Some(toml::Value::String(kind)) => kind,
            Some(other) => return Err(format!("`job` must be a string, not {other}")),
            None => return Err("missing field `job`".into()),
        };
        let job = match kind.as_str() {
            "inpaint" => table.try_into().map(Self::Inpaint),
            "inpaint_experiment" => table.try_into().map(Self::InpaintExperiment),
            "refine" => table.try_into().map(Self::Refine),
            "refine_experiment" => table.try_into().map(Self::RefineExperiment),
            "cortex" => table.try_into().map(Self::Cortex),
            other => return Err(format!(
                "unknown job `{other}`, expected one of `inpaint`, `inpaint_experiment`, `refine`, `refine_experiment`, `cortex`"
            )),
        };
        job.map_err(|e| e.to_string())
    }
}

/// The main job: a hemisphere and its landmark curves in, a landmark-matching
/// parameterization of the disk out (`bhf run configs/cortex_fsaverage5.toml`).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CortexJob {
    pub output_dir: PathBuf,
    /// The cortical surface the parameterization is computed on (GIFTI, FreeSurfer or VTK);
    /// the inflated surface flattens with far less distortion than white or pial.
    pub surface: PathBuf,
    /// Another surface of the same hemisphere (same vertices) whose positions `surface.vtp`
    /// shows, e.g. the pial surface; the arrays stay those of `surface`.
    pub display_surface: Option<PathBuf>,
    pub medial_wall: MedialWall,
    /// Per-vertex sulcal depth (GIFTI shape or FreeSurfer sulc): deep is large.
    pub sulc: PathBuf,
    #[serde(default)]
    pub mode: Mode,
    /// Faces within this disk distance of a subproblem's curves form its region.
    #[serde(default = "default_region_radius")]
    pub region_radius: f64,
    /// Curve indices per subproblem; by proximity when absent.
    pub groups: Option<Vec<Vec<usize>>>,
    pub curves: Vec<CurveSpec>,
    /// Midpoint subdivision steps applied to the surface (and alike to every per-vertex
    /// input) before anything else: each multiplies the triangles by 4; vertex ids stay.
    #[serde(default)]
    pub subdivide: usize,
    #[serde(default)]
    pub options: InpaintOptions,
}

/// Where the medial wall is: thickness 0 in a per-vertex file, or a non-zero mask.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "lowercase")]
pub enum MedialWall {
    Thickness(PathBuf),
    Mask(PathBuf),
}

/// Stitched subproblems, or one global landmark matching for comparison.
#[derive(Debug, Clone, Copy, Default, Deserialize, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Mode {
    #[default]
    Stitched,
    Single,
}

/// A landmark curve: surface vertex ids and a target in the disk.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CurveSpec {
    pub name: String,
    #[serde(flatten)]
    pub source: CurveSource,
    #[serde(default)]
    pub target: CurveTarget,
}

/// How a curve's vertices are given.
#[derive(Debug, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CurveSource {
    /// Traced along the sulcal fundus between two surface vertices.
    Trace([usize; 2]),
    /// An ordered list of surface vertex ids.
    Vertices(Vec<usize>),
    /// A FreeSurfer .label, a JSON array or a CSV list of ordered vertex ids.
    File(PathBuf),
}

/// Where a curve goes: the chord between its end points, or a polyline of the disk.
#[derive(Debug, Default, Deserialize)]
#[serde(untagged)]
pub enum CurveTarget {
    #[default]
    #[serde(deserialize_with = "straighten")]
    Straighten,
    Polyline(Vec<[f64; 2]>),
}

fn straighten<'de, D: serde::Deserializer<'de>>(d: D) -> Result<(), D::Error> {
    let word = String::deserialize(d)?;
    if word == "straighten" {
        Ok(())
    } else {
        Err(serde::de::Error::custom(format!(
            "unknown target '{word}': use \"straighten\" or a list of [x, y] points"
        )))
    }
}

fn default_region_radius() -> f64 {
    0.05
}

/// `bhf refine` from a config file: `factor` or `fine` sets the fine grid.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RefineJob {
    pub input: PathBuf,
    pub output: PathBuf,
    pub summary: Option<PathBuf>,
    pub factor: Option<usize>,
    pub fine: Option<usize>,
    #[serde(default)]
    pub options: RefineOptions,
}

/// Which §5.3 case: a map of the plane, or a texture map of a curved surface.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RefineCase {
    Plane,
    Texture,
}

/// The paper's §5.3 experiments: the distorted diffeomorphism known on a coarse grid, refined
/// by `factor`, compared with bilinear and bicubic interpolation of its coordinates.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RefineExperimentJob {
    pub output_dir: PathBuf,
    pub case: RefineCase,
    /// Coarse cells per side ((coarse+1)² known points).
    pub coarse: usize,
    pub factor: usize,
    #[serde(default = "default_panel_pixels")]
    pub panel_pixels: usize,
    #[serde(default)]
    pub options: RefineOptions,
}

/// `bhf inpaint` from a config file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InpaintJob {
    pub input: PathBuf,
    pub output: PathBuf,
    pub summary: Option<PathBuf>,
    #[serde(default = "default_unknown_field")]
    pub unknown_field: String,
    #[serde(default)]
    pub options: InpaintOptions,
}

/// The paper's §5.1 experiment: a highly distorted diffeomorphism of [-1,1]² generated by
/// code, inpainted on a square around its most distorted point, and compared with
/// interpolating its coordinates directly.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InpaintExperimentJob {
    pub output_dir: PathBuf,
    /// Cells per side of the grid: (n+1)² vertices.
    pub n: usize,
    /// Half the side of the square hole.
    pub hole_half_width: f64,
    /// Image size of each panel of the figure, in pixels.
    #[serde(default = "default_panel_pixels")]
    pub panel_pixels: usize,
    #[serde(default)]
    pub options: InpaintOptions,
}

fn default_unknown_field() -> String {
    "unknown".into()
}

fn default_panel_pixels() -> usize {
    480
}

/// Reads and checks a config file.
pub fn read_job(path: &Path) -> Result<Job> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("{}: cannot read the config", shown(path)))?;
    Job::parse(&text).map_err(|e| anyhow::anyhow!("{}: {}", shown(path), e.trim_end()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_typo_in_a_key_is_an_error() {
        let good = "job = \"inpaint\"\ninput = \"a.vtp\"\noutput = \"b.vtp\"\n[options]\nmu_fill = \"harmonic\"\n";
        assert!(Job::parse(good).is_ok());
        let typo = good.replace("mu_fill", "mu_fil");
        assert!(Job::parse(&typo).unwrap_err().contains("mu_fil"));
        let top =
            format!("{good}\nouptut = 3\n").replace("\n[options]\nmu_fill = \"harmonic\"\n", "");
        assert!(Job::parse(&top).unwrap_err().contains("ouptut"));
        assert!(Job::parse("job = \"paint\"").unwrap_err().contains("paint"));
        assert!(Job::parse("input = \"a.vtp\"").unwrap_err().contains("job"));
    }

    #[test]
    fn the_solver_is_an_option_and_a_bad_name_names_its_key() {
        let lbs = "job = \"refine\"\ninput = \"a.vtp\"\noutput = \"b.vtp\"\n[options]\nsolver = \"lbs\"\n";
        match Job::parse(lbs) {
            Ok(Job::Refine(job)) => assert_eq!(job.options.solver, bhf_flow::Solver::Lbs),
            other => panic!("{other:?}"),
        }
        let inpaint = lbs.replace("\"refine\"", "\"inpaint\"");
        match Job::parse(&inpaint) {
            Ok(Job::Inpaint(job)) => assert_eq!(job.options.solver, bhf_flow::Solver::Lbs),
            other => panic!("{other:?}"),
        }
        let err = Job::parse(&lbs.replace("\"lbs\"", "\"flow\"")).unwrap_err();
        assert!(
            err.contains("options.solver") && err.contains("flow") && err.contains("`lbs`"),
            "{err}"
        );
    }
}
