//! The main job's config: `bhf run CONFIG.toml` with `job = "cortex"`.

use bhf_flow::StepOptions;
use bhf_inpaint::{Direction, InpaintOptions, MuFill, TvOptions};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// A hemisphere and its landmark curves in, a landmark-matching parameterization of the disk
/// out. The hemisphere's files are given by `subject` or one by one; its curves by a landmark
/// set (`landmarks`) or one by one (`[[curves]]`). Relative paths are taken from the current
/// folder.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct CortexJob {
    pub output_dir: PathBuf,
    /// A BIDS participant label (`01` for `sub-01`): the outputs take BIDS-derivatives names
    /// (`sub-01_hemi-L_space-disk_flat.surf.gii`, …) and the summary names the subject.
    pub participant: Option<String>,
    /// Where the config was read from, for the summary's provenance (not a config key).
    #[serde(skip)]
    pub config_path: Option<PathBuf>,
    /// A FreeSurfer subject folder or an HCP-style set of GIFTI files.
    pub subject: Option<Subject>,
    /// The white-matter surface (GIFTI, FreeSurfer or VTK).
    pub white: Option<PathBuf>,
    /// The pial surface of the same hemisphere (same vertices and triangles).
    pub pial: Option<PathBuf>,
    /// The inflated surface of the same hemisphere, for display.
    pub inflated: Option<PathBuf>,
    /// The spherical registration to the template (FreeSurfer's `sphere.reg`): how a landmark
    /// set's end points reach this hemisphere.
    pub sphere: Option<PathBuf>,
    pub medial_wall: Option<MedialWall>,
    /// Per-vertex sulcal depth (GIFTI shape or FreeSurfer sulc): deep is large.
    pub sulc: Option<PathBuf>,
    /// More per-vertex data sampled at the template's vertices beside the sulcal depth, when
    /// the shared targets carry a template disk: files by name (`{ thickness = FILE }`), or
    /// names of a FreeSurfer `subject`'s `surf/?h.<name>` files (`["curv", "thickness"]`).
    #[serde(default)]
    pub measures: Measures,
    /// The surfaces written on the template's vertices and triangles, when the shared targets
    /// carry a template disk (`space-<template>_<surface>.surf.gii`): white by default; pial
    /// and mid-thickness need `pial`, inflated `inflated`.
    #[serde(default = "CortexJob::default_template_surfaces")]
    pub template_surfaces: Vec<SurfaceKind>,
    /// Which hemisphere (`lh` or `rh`): picks a landmark set's end points; given by a
    /// FreeSurfer `subject` too.
    pub hemi: Option<Hemi>,
    /// Mirror every surface (x → −x, triangles reversed): a right hemisphere seen as a left one.
    #[serde(default)]
    pub mirror: bool,
    /// The surface flattened and measured against (default: the mid-thickness surface
    /// (white + pial)/2 when `pial` is given, else `white`).
    pub flatten: Option<SurfaceKind>,
    /// Where `surface.vtp` puts the vertices (default: the flattened surface).
    pub display: Option<SurfaceKind>,
    #[serde(default)]
    pub mode: Mode,
    /// The disk map every subproblem starts from: conformal, or area-balanced.
    #[serde(default)]
    pub flatmap: Flatmap,
    /// Faces within this disk distance of a subproblem's curves form its region.
    #[serde(default = "default_region_radius")]
    pub region_radius: f64,
    /// Curve indices per subproblem; by proximity when absent.
    pub groups: Option<Vec<Vec<usize>>>,
    /// A landmark set (`landmarks.toml`): named curves defined on a template.
    pub landmarks: Option<PathBuf>,
    #[serde(default)]
    pub curves: Vec<CurveSpec>,
    /// Shared targets (`bhf targets`): each named curve goes to the template's target.
    pub targets: Option<PathBuf>,
    /// Midpoint subdivision steps applied to every surface (and alike to every per-vertex
    /// input) before anything else: each multiplies the triangles by 4; vertex ids stay.
    #[serde(default)]
    pub subdivide: usize,
    /// The BHF inpainting of the bands between the local solutions and the flattening.
    #[serde(default)]
    pub bands: BandOptions,
}

/// Per-vertex data files by name, or names found in a FreeSurfer subject folder.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(untagged)]
pub enum Measures {
    InFolder(Vec<String>),
    Files(std::collections::BTreeMap<String, PathBuf>),
}

impl Default for Measures {
    fn default() -> Self {
        Self::InFolder(Vec::new())
    }
}

impl Measures {
    /// The measures' names, in the order their files are read.
    pub fn names(&self) -> Vec<String> {
        match self {
            Self::InFolder(names) => names.clone(),
            Self::Files(files) => files.keys().cloned().collect(),
        }
    }
}

/// A subject's files, found by convention.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Subject {
    /// A FreeSurfer subject folder (`surf/`, `label/`), with `hemi`.
    pub freesurfer: Option<PathBuf>,
    pub hemi: Option<Hemi>,
    /// HCP-style GIFTI files.
    pub gifti: Option<GiftiSubject>,
}

/// The GIFTI files of one hemisphere.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct GiftiSubject {
    pub white: PathBuf,
    pub pial: Option<PathBuf>,
    pub inflated: Option<PathBuf>,
    pub sphere: Option<PathBuf>,
    pub sulc: PathBuf,
    /// A per-vertex mask: non-zero on the medial wall.
    pub medial_wall: PathBuf,
}

/// A cerebral hemisphere.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Hemi {
    Lh,
    Rh,
}

impl Hemi {
    pub fn name(self) -> &'static str {
        match self {
            Self::Lh => "lh",
            Self::Rh => "rh",
        }
    }
}

/// How each band between a local solution and the flattening is inpainted (Algorithm 1 on
/// the surface): the fill of μ across it, and the flow's limits.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct BandOptions {
    /// `conformal` (μ = 0 against the flattened surface: the band as conformal as its held
    /// edges allow); `harmonic` blends the local solution's μ smoothly into the flattening's,
    /// `tv` keeps edges (the paper's fill for holes) — both out of reach of a band whose edges
    /// are held (docs/method.md §7.6).
    pub fill: MuFill,
    pub tv: TvOptions,
    pub max_iterations: usize,
    pub stall_tolerance: f64,
    pub step: StepOptions,
    /// `held` (the band's edges held while μ is moved toward the fill) or `plane` (the
    /// paper's plane BHF step with the edges put back after it; stalls on a band).
    pub direction: Direction,
}

impl Default for BandOptions {
    fn default() -> Self {
        let flow = InpaintOptions::default();
        Self {
            fill: MuFill::Conformal,
            tv: flow.tv,
            max_iterations: flow.max_iterations,
            stall_tolerance: flow.stall_tolerance,
            step: StepOptions {
                max_abs_mu: crate::assemble::MAX_ABS_MU,
                ..flow.step
            },
            direction: Direction::Held,
        }
    }
}

impl BandOptions {
    /// The ranges the flow needs, each naming its key.
    fn check(&self) -> Result<(), String> {
        if self.max_iterations == 0 {
            return Err("max_iterations must be at least 1".into());
        }
        self.tv.check()?;
        if !(self.stall_tolerance >= 0.0 && self.stall_tolerance < 1.0) {
            return Err(format!(
                "stall_tolerance must be in [0, 1), got {}",
                self.stall_tolerance
            ));
        }
        let m = self.step.max_abs_mu;
        if !(m > 0.0 && m < 1.0) {
            return Err(format!("step.max_abs_mu must be in (0, 1), got {m}"));
        }
        Ok(())
    }

    /// The inpainting options these stand for.
    pub fn inpaint_options(&self) -> InpaintOptions {
        InpaintOptions {
            mu_fill: self.fill,
            tv: self.tv,
            max_iterations: self.max_iterations,
            stall_tolerance: self.stall_tolerance,
            step: self.step,
            direction: self.direction,
            ..InpaintOptions::default()
        }
    }
}

/// One of a hemisphere's surfaces.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum SurfaceKind {
    White,
    /// Halfway between white and pial, vertex by vertex.
    Midthickness,
    Pial,
    Inflated,
}

impl SurfaceKind {
    pub fn name(self) -> &'static str {
        match self {
            Self::White => "white",
            Self::Midthickness => "midthickness",
            Self::Pial => "pial",
            Self::Inflated => "inflated",
        }
    }

    /// The input key the surface is made from (mid-thickness: halfway from white to pial).
    pub fn input_key(self) -> &'static str {
        match self {
            Self::White => "white",
            Self::Midthickness | Self::Pial => "pial",
            Self::Inflated => "inflated",
        }
    }
}

/// Where the medial wall is: thickness 0 in a per-vertex file, a non-zero mask, every vertex
/// outside a label of the cortex (FreeSurfer's `?h.cortex.label`), or every vertex in no
/// triangle of a cut patch of the same vertices (a flat map made with hand cuts, such as
/// FreeSurfer's `?h.full.flat.patch.3d` written as a surface, or pycortex's `flat_?h.gii`).
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields, rename_all = "lowercase")]
pub enum MedialWall {
    Thickness(PathBuf),
    Mask(PathBuf),
    Cortex(PathBuf),
    Patch(PathBuf),
}

/// Stitched subproblems, or one global landmark matching for comparison.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Mode {
    #[default]
    Stitched,
    Single,
}

/// The flattening's kind: conformal (angles kept, areas crushed toward the disk's centre), or
/// balanced (areas evened out at some cost in angle).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Flatmap {
    #[default]
    Conformal,
    Balanced,
}

impl Flatmap {
    /// The config's word for it.
    pub fn name(self) -> &'static str {
        match self {
            Self::Conformal => "conformal",
            Self::Balanced => "balanced",
        }
    }

    pub fn is_conformal(&self) -> bool {
        *self == Self::Conformal
    }
}

/// A landmark curve: surface vertex ids and a target in the disk.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct CurveSpec {
    pub name: String,
    #[serde(flatten)]
    pub source: CurveSource,
    #[serde(default)]
    pub target: CurveTarget,
}

/// How a curve's vertices are given.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum CurveSource {
    /// Traced along the sulcal fundus between two surface vertices.
    Trace([usize; 2]),
    /// An ordered list of surface vertex ids, consecutive ones joined by an edge.
    Vertices(Vec<usize>),
    /// A FreeSurfer .label, a JSON array or a CSV list of ordered vertex ids.
    File(PathBuf),
}

/// Where a curve goes: the chord between its end points, or a polyline of the disk.
#[derive(Debug, Clone, Default, PartialEq, Deserialize, Serialize)]
#[serde(untagged)]
pub enum CurveTarget {
    #[default]
    #[serde(deserialize_with = "straighten", serialize_with = "straighten_word")]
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

fn straighten_word<S: serde::Serializer>(s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str("straighten")
}

fn default_region_radius() -> f64 {
    0.08
}

impl CortexJob {
    /// The value checks serde cannot make, each naming its key.
    pub fn check(&self) -> Result<(), String> {
        let r = self.region_radius;
        if !(r > 0.0 && r <= 2.0) {
            return Err(format!(
                "region_radius must be in (0, 2] (a distance in the unit disk), got {r}"
            ));
        }
        if self.subdivide > 4 {
            return Err(format!(
                "subdivide must be at most 4 (each step makes 4 times the triangles), got {}",
                self.subdivide
            ));
        }
        if let Some(k) = self.groups.iter().flatten().position(Vec::is_empty) {
            return Err(format!(
                "groups: group {k} is empty; every subproblem needs a curve"
            ));
        }
        if let Some(c) = self.curves.iter().find(|c| c.name.trim().is_empty()) {
            return Err(format!("curves: a curve has an empty name ({:?})", c.name));
        }
        let names = self.measures.names();
        if let Some(name) = names
            .iter()
            .find(|n| n.is_empty() || !n.chars().all(|c| c.is_ascii_alphanumeric()))
        {
            return Err(format!(
                "measures: a name is a BIDS suffix, letters and digits only (`thickness`), got {name:?}"
            ));
        }
        if names.iter().any(|n| n == "sulc") {
            return Err(
                "measures: `sulc` is sampled at the template's vertices already; name other data"
                    .into(),
            );
        }
        if let Some((_, name)) = names
            .iter()
            .enumerate()
            .find(|(k, n)| names[..*k].contains(n))
        {
            return Err(format!("measures: {name:?} is named twice"));
        }
        let surfaces = &self.template_surfaces;
        if let Some((_, kind)) = surfaces
            .iter()
            .enumerate()
            .find(|(k, s)| surfaces[..*k].contains(s))
        {
            return Err(format!(
                "template_surfaces: {:?} is named twice",
                kind.name()
            ));
        }
        if let Some(label) = &self.participant {
            if label.is_empty() || !label.chars().all(|c| c.is_ascii_alphanumeric()) {
                return Err(format!(
                    "participant must be a BIDS label, letters and digits only (`01` for sub-01), got {label:?}"
                ));
            }
        }
        self.bands.check().map_err(|e| format!("bands.{e}"))
    }

    /// The surfaces written on the template's vertices unless the config says: white, which
    /// every subject has.
    pub fn default_template_surfaces() -> Vec<SurfaceKind> {
        vec![SurfaceKind::White]
    }

    /// The surface flattened: as configured, else mid-thickness with a pial surface, else white.
    pub fn flattened(&self) -> SurfaceKind {
        self.flatten.unwrap_or(if self.pial.is_some() {
            SurfaceKind::Midthickness
        } else {
            SurfaceKind::White
        })
    }
}
