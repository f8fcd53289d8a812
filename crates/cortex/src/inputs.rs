//! Reading a cortex job's files: the hemisphere's surfaces and per-vertex data, its curves
//! (one by one, or a landmark set carried to it by its spherical registration), shared
//! targets, and a digest of everything read, which names the plan made from them.

use crate::files::files;
use crate::job::{CortexJob, CurveSource, CurveTarget, Hemi, MedialWall};
use crate::landmark_set::{read_landmark_set, transfer};
use crate::subdivision::Subdivision;
use crate::targets::TemplateDisk;
use anyhow::{bail, Context, Result};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::path::Path;

/// The most triangles the main job takes after subdivision: ~2.5 million vertices, an order of
/// magnitude above a native-resolution hemisphere, and what fits in a few GiB.
pub const MAX_FACES: usize = 5_000_000;

/// Everything the main job reads, as plain data on the (subdivided) surface's vertices.
#[derive(Debug, Clone)]
pub struct Inputs {
    /// Of the surface as read, and after the subdivision (each input triangle `t` becomes the
    /// triangles `t·4^s .. (t+1)·4^s` after `s` steps).
    pub input_triangles: Vec<[usize; 3]>,
    pub triangles: Vec<[usize; 3]>,
    pub white: Vec<[f64; 3]>,
    pub pial: Option<Vec<[f64; 3]>>,
    pub inflated: Option<Vec<[f64; 3]>>,
    /// On the input surface's vertices: the cut is made there, before subdivision.
    pub medial_wall: Vec<bool>,
    /// Vertices of a cut patch's relaxation cuts given back to the cortex (see `cuts`).
    pub closed_cut_vertices: usize,
    pub sulc: Vec<f64>,
    /// The config's `measures` by name, on the (subdivided) surface's vertices.
    pub measures: Vec<(String, Vec<f64>)>,
    /// The landmark curves, in order.
    pub curves: Vec<InputCurve>,
    /// The vertices sent to the disk's centre and onto its positive real axis (a landmark
    /// set's `centre` and `axis`), if given.
    pub anchors: Option<[usize; 2]>,
    /// The shared targets' template disk, when they carry one.
    pub template: Option<TemplateDisk>,
    pub subdivision: Subdivision,
    /// Which hemisphere, when the config or the subject says.
    pub hemi: Option<Hemi>,
    /// The white surface's path, as shown in messages.
    pub surface: String,
    /// The pial and inflated surfaces' paths, as shown in messages, when given.
    pub pial_file: Option<String>,
    pub inflated_file: Option<String>,
    /// SHA-256 of the config text and of every input file's bytes, in a fixed order.
    pub digest: [u8; 32],
    /// Every input file read, in that order, with its own SHA-256.
    pub files: Vec<InputFile>,
    /// SHA-256 of the config text alone.
    pub config_sha256: String,
}

/// An input file as the summary records it.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct InputFile {
    pub path: String,
    pub bytes: u64,
    pub sha256: String,
}

/// The plan's digest as the files are read, and the record of each file.
pub struct Hashed {
    digest: Sha256,
    pub files: Vec<InputFile>,
}

impl Hashed {
    /// A digest that starts with the config's text.
    pub fn new(config: &[u8]) -> Self {
        let mut digest = Sha256::new();
        digest.update(config);
        Self {
            digest,
            files: Vec::new(),
        }
    }

    /// Adds a file's bytes (its length first) and records it.
    fn add(&mut self, path: &Path, bytes: &[u8]) {
        self.digest.update((bytes.len() as u64).to_le_bytes());
        self.digest.update(bytes);
        self.files.push(InputFile {
            path: shown(path),
            bytes: bytes.len() as u64,
            sha256: crate::summary::hex(Sha256::digest(bytes).as_slice()),
        });
    }

    fn finish(self) -> [u8; 32] {
        self.digest.finalize().into()
    }
}

/// A landmark curve as given: its name, vertices and target.
#[derive(Debug, Clone, PartialEq)]
pub struct InputCurve {
    pub name: String,
    pub vertices: CurveInput,
    pub target: CurveTarget,
    /// With shared targets: the fraction of the template curve's surface arc length at each
    /// point of its target polyline.
    pub fractions: Option<Vec<f64>>,
}

/// A curve's vertices as the config gives them, in ids of the subdivided surface.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum CurveInput {
    Trace([usize; 2]),
    Path(Vec<usize>),
}

/// Reads and checks every input of `job`; `config` is the config file's text, part of the
/// digest. Errors name the file and the problem.
pub fn read_inputs(job: &CortexJob, config: &[u8]) -> Result<Inputs> {
    let files = files(job)?;
    let mut digest = Hashed::new(config);
    // The files are hashed one by one in a fixed order (the digest names the plan), then
    // parsed side by side: on a native-resolution hemisphere each takes tens of ms.
    let others = [&files.pial, &files.inflated, &files.sphere];
    let wall_path = match &files.medial_wall {
        MedialWall::Thickness(p)
        | MedialWall::Mask(p)
        | MedialWall::Cortex(p)
        | MedialWall::Patch(p) => p,
    };
    let hashed = std::iter::once(&files.white)
        .chain(others.iter().filter_map(|p| p.as_ref()))
        .chain([wall_path])
        .chain(files.sulc.as_ref())
        .chain(files.measures.iter().map(|(_, p)| p));
    for path in hashed {
        read_bytes(path, &mut digest)?;
    }
    // The white surface's subdivision needs only its triangles: it is made while the other
    // files are parsed (its errors are still reported after theirs).
    let (white, (surfaces, (wall, sulc))) = rayon::join(
        || {
            bhf_io::read_surface(&files.white).map(|white| {
                let subdivided =
                    subdivided(job, &files.white, white.points.len(), &white.triangles);
                (white, subdivided)
            })
        },
        || {
            rayon::join(
                || {
                    others
                        .par_iter()
                        .map(|p| p.as_ref().map(|p| bhf_io::read_surface(p)))
                        .collect::<Vec<_>>()
                },
                || {
                    rayon::join(
                        || read_medial_wall(&files.medial_wall),
                        || files.sulc.as_deref().map(first_array).transpose(),
                    )
                },
            )
        },
    );
    let mut surfaces = surfaces.into_iter();
    let (white, subdivided) = white?;
    let count = white.points.len();
    let mut other = |path: &Option<std::path::PathBuf>| -> Result<_> {
        let parsed = surfaces.next().flatten();
        path.as_deref()
            .zip(parsed)
            .map(|(p, s)| {
                let s = s?;
                same_mesh(p, &s, &files.white, &white)?;
                Ok(s.points)
            })
            .transpose()
    };
    let pial = other(&files.pial)?;
    if let (Some(path), Some(points)) = (&files.pial, &pial) {
        pial_beside_white(path, points, &files.white, &white.points, &white.triangles)?;
    }
    let inflated = other(&files.inflated)?;
    let sphere = other(&files.sphere)?;
    if let (Some(path), Some(points)) = (&files.sphere, &sphere) {
        check_sphere(path, points)?;
    }
    let mut medial_wall = wall_mask(&files.medial_wall, wall?, count)?;
    let mut closed_cut_vertices = 0;
    if let MedialWall::Patch(_) = files.medial_wall {
        (medial_wall, closed_cut_vertices) =
            crate::cuts::closed_relaxation_cuts(&white.triangles, &medial_wall);
    }
    if let Some(hemi) = files.hemi {
        warn_if_other_side(hemi, &files.white, &white.points, &medial_wall);
    }
    let sulc = match (&files.sulc, sulc?) {
        (Some(path), Some(values)) => {
            let sulc = with_count(path, values, count)?;
            if let Some(v) = sulc.iter().position(|s| !s.is_finite()) {
                bail!("{}: the value at vertex {v} is not a number", shown(path));
            }
            sulc
        }
        _ => match &inflated {
            Some(inflated) => crate::sulc::sulcal_depth(&white.points, inflated, &white.triangles),
            None => bail!(
                "the config needs `sulc`, or an `inflated` surface to compute the sulcal depth from"
            ),
        },
    };
    if let (Some(set), None, Some(dir)) = (&job.landmarks, &files.sphere, freesurfer_dir(job)) {
        let h = files.hemi.map_or("?h", Hemi::name);
        bail!(
            "{}: a landmark set reaches a subject through its spherical registration, and {} has neither surf/{h}.sphere.reg nor surf/{h}.sphere (FreeSurfer's recon-all makes them)",
            shown(set),
            shown(dir)
        );
    }
    let measures = files
        .measures
        .iter()
        .map(|(name, path)| Ok((name.clone(), with_count(path, first_array(path)?, count)?)))
        .collect::<Result<Vec<_>>>()?;
    let (curves, anchors, template) =
        curves(job, files.hemi, sphere.as_deref(), count, &mut digest)?;
    let input_triangles = white.triangles;
    let (subdivision, triangles) = subdivided?;
    let curves = curves
        .into_iter()
        .map(|c| {
            let vertices = match c.vertices {
                CurveInput::Path(ids) => {
                    CurveInput::Path(subdivision.refine_path(&ids).map_err(|(a, b)| {
                        anyhow::anyhow!(
                            "curve {}: vertices {a} and {b} are not joined by an edge",
                            c.name
                        )
                    })?)
                }
                trace => trace,
            };
            Ok(InputCurve { vertices, ..c })
        })
        .collect::<Result<_>>()?;
    let place = |p: Vec<[f64; 3]>| subdivision.points(if job.mirror { mirrored(p) } else { p });
    // Each array is extended on its own: at native size, tens of milliseconds together.
    let (white, (pial, (inflated, sulc))) = rayon::join(
        || place(white.points),
        || {
            rayon::join(
                || pial.map(place),
                || rayon::join(|| inflated.map(place), || subdivision.values(sulc)),
            )
        },
    );
    let measures = measures
        .into_iter()
        .map(|(name, values)| (name, subdivision.values(values)))
        .collect();
    Ok(Inputs {
        input_triangles: if job.mirror {
            reversed(input_triangles)
        } else {
            input_triangles
        },
        triangles,
        white,
        pial,
        inflated,
        medial_wall,
        closed_cut_vertices,
        sulc,
        measures,
        curves,
        anchors,
        template,
        subdivision,
        hemi: files.hemi,
        surface: shown(&files.white),
        pial_file: files.pial.as_deref().map(shown),
        inflated_file: files.inflated.as_deref().map(shown),
        files: digest.files.clone(),
        config_sha256: crate::summary::hex(Sha256::digest(config).as_slice()),
        digest: digest.finish(),
    })
}

/// The subdivision `job` asks for of the white surface's `triangles` over `count` vertices
/// (read from `white`), mirrored if the job is, and the triangles it makes.
fn subdivided(
    job: &CortexJob,
    white: &Path,
    count: usize,
    triangles: &[[usize; 3]],
) -> Result<(Subdivision, Vec<[usize; 3]>)> {
    let faces = 4usize
        .checked_pow(job.subdivide as u32)
        .and_then(|k| k.checked_mul(triangles.len()))
        .filter(|&f| f <= MAX_FACES);
    anyhow::ensure!(
        faces.is_some(),
        "{}: subdivide = {} would make more than {MAX_FACES} triangles from its {}",
        shown(white),
        job.subdivide,
        triangles.len()
    );
    let triangles = if job.mirror {
        reversed(triangles.to_vec())
    } else {
        triangles.to_vec()
    };
    Subdivision::new(job.subdivide, count, triangles)
        .with_context(|| format!("{}: cannot subdivide", shown(white)))
}

/// x → −x: a right hemisphere seen as a left one.
fn mirrored(points: Vec<[f64; 3]>) -> Vec<[f64; 3]> {
    points.into_iter().map(|[x, y, z]| [-x, y, z]).collect()
}

/// The other orientation, so that a mirrored surface keeps its outside out.
fn reversed(triangles: Vec<[usize; 3]>) -> Vec<[usize; 3]> {
    triangles.into_iter().map(|[a, b, c]| [a, c, b]).collect()
}

/// The job's curves (ids of the input surface) and the normalization anchors: from its
/// landmark set, or its `[[curves]]`; targets from its shared targets file, if any.
fn curves(
    job: &CortexJob,
    hemi: Option<Hemi>,
    sphere: Option<&[[f64; 3]]>,
    count: usize,
    digest: &mut Hashed,
) -> Result<CurvesIn> {
    let check = |name: &str, v: usize| -> Result<usize> {
        if v >= count {
            bail!("curve {name}: vertex id {v} is out of range (the surface has {count} vertices)");
        }
        Ok(v)
    };
    let (mut curves, anchors) = match (&job.landmarks, job.curves.is_empty()) {
        (Some(_), false) => {
            bail!("`landmarks` and `[[curves]]` are both given: name the curves one way")
        }
        (None, true) => bail!("the config lists no landmark curves (`[[curves]]` or `landmarks`)"),
        (None, false) => {
            let curves = job
                .curves
                .iter()
                .map(|spec| {
                    let vertices = match &spec.source {
                        CurveSource::Trace([a, b]) => {
                            CurveInput::Trace([check(&spec.name, *a)?, check(&spec.name, *b)?])
                        }
                        CurveSource::Vertices(ids) => CurveInput::Path(
                            ids.iter()
                                .map(|&v| check(&spec.name, v))
                                .collect::<Result<_>>()?,
                        ),
                        CurveSource::File(file) => CurveInput::Path(
                            read_curve_file(file, digest)?
                                .into_iter()
                                .map(|v| check(&spec.name, v))
                                .collect::<Result<_>>()?,
                        ),
                    };
                    Ok(InputCurve {
                        name: spec.name.clone(),
                        vertices,
                        target: spec.target.clone(),
                        fractions: None,
                    })
                })
                .collect::<Result<Vec<_>>>()?;
            (curves, None)
        }
        (Some(path), true) => from_landmark_set(path, hemi, sphere, digest)?,
    };
    let mut template = None;
    if let Some(path) = &job.targets {
        let shared = read_targets(path, digest)?;
        template = shared.disk.clone();
        let this = crate::targets::seen_as(hemi, job.mirror);
        if let (Some(theirs), Some(this)) = (shared.seen_as, this) {
            if theirs != this {
                bail!(
                    "{}: these targets are in the disk of a {} hemisphere and this job's is a {} one{}",
                    shown(path),
                    side_word(theirs),
                    side_word(this),
                    if job.mirror {
                        " (mirrored): drop `mirror = true`"
                    } else {
                        ": set `mirror = true` to see it as the other"
                    }
                );
            }
        }
        if shared.flatmap != job.flatmap {
            bail!(
                "{}: these targets are in a {} disk and this job's is {}: set `flatmap = \"{}\"` (targets made from a template job with it)",
                shown(path),
                shared.flatmap.name(),
                job.flatmap.name(),
                shared.flatmap.name()
            );
        }
        for curve in &mut curves {
            let Some(polyline) = shared.curves.get(&curve.name) else {
                bail!("{}: no target for the curve {}", shown(path), curve.name);
            };
            curve.target = CurveTarget::Polyline(polyline.clone());
            curve.fractions = shared.fractions.get(&curve.name).cloned();
        }
    }
    Ok((curves, anchors, template))
}

/// A job's curves, its normalization anchors and its shared targets' template disk.
type CurvesIn = (Vec<InputCurve>, Option<[usize; 2]>, Option<TemplateDisk>);

/// A landmark set's curves carried to this hemisphere through its sphere.
fn from_landmark_set(
    path: &Path,
    hemi: Option<Hemi>,
    sphere: Option<&[[f64; 3]]>,
    digest: &mut Hashed,
) -> Result<(Vec<InputCurve>, Option<[usize; 2]>)> {
    read_bytes(path, digest)?;
    let set = read_landmark_set(path)?;
    let Some(hemi) = hemi else {
        bail!(
            "{}: a landmark set needs the job's `hemi` (\"lh\" or \"rh\")",
            shown(path)
        );
    };
    let Some(sphere) = sphere else {
        bail!(
            "{}: a landmark set reaches a subject through its spherical registration: give `sphere` (FreeSurfer's ?h.sphere.reg)",
            shown(path)
        );
    };
    let template_path = set.spheres.of(hemi);
    read_bytes(&template_path, digest)?;
    let template = bhf_io::read_surface(&template_path)?.points;
    check_sphere(&template_path, &template)?;
    let mut ends: Vec<usize> = set.curves.iter().flat_map(|c| c.rh_or_lh(hemi)).collect();
    let anchored = set.centre.as_ref().zip(set.axis.as_ref());
    if let Some((centre, axis)) = anchored {
        ends.extend([centre.of(hemi), axis.of(hemi)]);
    }
    if let Some(&v) = ends.iter().find(|&&v| v >= template.len()) {
        bail!(
            "{}: vertex id {v} is out of range ({} has {} vertices)",
            shown(path),
            shown(&template_path),
            template.len()
        );
    }
    let moved = transfer(&ends, &template, sphere);
    let curves = set
        .curves
        .iter()
        .enumerate()
        .map(|(k, c)| InputCurve {
            name: c.name.clone(),
            vertices: CurveInput::Trace([moved[2 * k], moved[2 * k + 1]]),
            target: CurveTarget::Straighten,
            fractions: None,
        })
        .collect();
    let anchors = anchored.map(|_| [moved[moved.len() - 2], moved[moved.len() - 1]]);
    Ok((curves, anchors))
}

/// The hemisphere its shape says it is: the medial wall faces the midline, so it lies on
/// the +x (right) side of a left hemisphere's cortex in RAS coordinates, whatever the origin.
fn side_of(points: &[[f64; 3]], wall: &[bool]) -> Option<Hemi> {
    let mean_x = |on_wall: bool| {
        let xs: Vec<f64> = points
            .iter()
            .zip(wall)
            .filter(|(_, &w)| w == on_wall)
            .map(|(p, _)| p[0])
            .collect();
        (!xs.is_empty()).then(|| xs.iter().sum::<f64>() / xs.len() as f64)
    };
    let (wall_x, cortex_x) = (mean_x(true)?, mean_x(false)?);
    Some(if wall_x > cortex_x {
        Hemi::Lh
    } else {
        Hemi::Rh
    })
}

/// A warning when the surface looks like the other hemisphere than `hemi` says: the landmark
/// set would trace the other side's curves. Only a warning: surfaces in a left-handed (LPS)
/// space look mirrored.
fn warn_if_other_side(hemi: Hemi, white: &Path, points: &[[f64; 3]], wall: &[bool]) {
    if let Some(looks) = side_of(points, wall).filter(|&side| side != hemi) {
        tracing::warn!(
            "{}: its medial wall faces {} (x {} than the cortex), as on a {} hemisphere, but hemi = \"{}\": is it the other hemisphere's file?",
            shown(white),
            if looks == Hemi::Lh { "+x" } else { "-x" },
            if looks == Hemi::Lh { "larger" } else { "smaller" },
            side_word(looks),
            hemi.name()
        );
    }
}

fn freesurfer_dir(job: &CortexJob) -> Option<&Path> {
    job.subject.as_ref()?.freesurfer.as_deref()
}

/// A registration sphere is centred at the origin, every vertex at about one radius
/// (FreeSurfer's at 100 mm): the landmark set's end points are carried by direction.
fn check_sphere(path: &Path, points: &[[f64; 3]]) -> Result<()> {
    let radii: Vec<f64> = points
        .iter()
        .map(|p| (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt())
        .collect();
    let mut sorted: Vec<f64> = radii.iter().copied().filter(|r| r.is_finite()).collect();
    sorted.sort_by(f64::total_cmp);
    let median = sorted.get(sorted.len() / 2).copied().unwrap_or(0.0);
    let off = radii
        .iter()
        .position(|&r| !(r > 0.5 * median && r < 2.0 * median));
    if let Some(v) = off {
        bail!(
            "{}: not a sphere centred at the origin (vertex {v} is at distance {:.3e} from it, the median vertex at {median:.3e}): give the hemisphere's spherical registration (FreeSurfer's ?h.sphere.reg)",
            shown(path),
            radii[v]
        );
    }
    Ok(())
}

fn side_word(hemi: Hemi) -> &'static str {
    match hemi {
        Hemi::Lh => "left",
        Hemi::Rh => "right",
    }
}

/// Shared targets written by `bhf targets`: each curve's target polyline, by name, and the
/// fractions of arc length its points stand for, checked.
fn read_targets(path: &Path, digest: &mut Hashed) -> Result<crate::targets::Targets> {
    read_bytes(path, digest)?;
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("{}: cannot read the targets", shown(path)))?;
    let targets: crate::targets::Targets = serde_json::from_str(&text)
        .with_context(|| format!("{}: not a targets file of bhf targets", shown(path)))?;
    for (name, fractions) in &targets.fractions {
        let points = targets.curves.get(name).map_or(0, Vec::len);
        if let Some(problem) = crate::targets::fractions_problem(fractions, points) {
            bail!("{}: the fractions of curve {name} {problem}", shown(path));
        }
    }
    if let Some(problem) = targets.disk.as_ref().and_then(|d| d.problem()) {
        bail!("{}: the template's disk {problem}", shown(path));
    }
    Ok(targets)
}

/// The file's bytes, added to the digest.
fn read_bytes(path: &Path, digest: &mut Hashed) -> Result<()> {
    let bytes = std::fs::read(path).with_context(|| {
        let folder = std::env::current_dir().map_or_else(|_| "unknown".into(), |d| shown(&d));
        if path.is_relative() {
            format!(
                "{}: cannot read the file (relative paths are taken from the current folder, {folder})",
                shown(path)
            )
        } else {
            format!("{}: cannot read the file", shown(path))
        }
    })?;
    digest.add(path, &bytes);
    Ok(())
}

/// Most pial vertices must lie outside the white surface (along its normals) and near it:
/// else the two are of different subjects or hemispheres, or one is not a pial surface.
const PIAL_OUTWARD_FRACTION: f64 = 0.6;
/// ... near it: their mean distance at most this fraction of the white surface's size (the
/// diagonal of its bounding box; cortical thickness is about 1 % of it).
const PIAL_MEAN_DISTANCE: f64 = 0.05;

/// The pial surface (`points`, same vertices as white) lies just outside white, as
/// [`PIAL_OUTWARD_FRACTION`] and [`PIAL_MEAN_DISTANCE`] ask.
fn pial_beside_white(
    path: &Path,
    points: &[[f64; 3]],
    white_path: &Path,
    white: &[[f64; 3]],
    triangles: &[[usize; 3]],
) -> Result<()> {
    let mut normals = vec![[0.0f64; 3]; white.len()];
    for t in triangles {
        let [a, b, c] = t.map(|v| white[v]);
        let (u, w) = (sub(b, a), sub(c, a));
        // Area-weighted: the cross product's length is twice the face's area.
        let n = [
            u[1] * w[2] - u[2] * w[1],
            u[2] * w[0] - u[0] * w[2],
            u[0] * w[1] - u[1] * w[0],
        ];
        for &v in t {
            for k in 0..3 {
                normals[v][k] += n[k];
            }
        }
    }
    let (mut outward, mut moved, mut distance) = (0usize, 0usize, 0.0);
    for ((p, q), n) in points.iter().zip(white).zip(&normals) {
        let d = sub(*p, *q);
        let length = dot(d, d).sqrt();
        distance += length;
        if length > 0.0 {
            moved += 1;
            outward += usize::from(dot(d, *n) > 0.0);
        }
    }
    let mean = distance / white.len().max(1) as f64;
    let (lo, hi) = white.iter().fold(
        ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]),
        |(lo, hi), p| {
            (
                [0, 1, 2].map(|k| lo[k].min(p[k])),
                [0, 1, 2].map(|k| hi[k].max(p[k])),
            )
        },
    );
    let size = dot(sub(hi, lo), sub(hi, lo)).sqrt();
    let fraction = outward as f64 / moved.max(1) as f64;
    tracing::debug!(
        "pial: {fraction:.3} of the vertices outward, mean distance {mean:.3} of size {size:.1}"
    );
    if moved > 0 && (fraction < PIAL_OUTWARD_FRACTION || mean > PIAL_MEAN_DISTANCE * size) {
        bail!(
            "{}: does not lie just outside {} ({:.0} % of its vertices outward, mean distance {mean:.3}, {:.1} % of the surface's size): white and pial of different subjects or hemispheres?",
            shown(path),
            shown(white_path),
            100.0 * fraction,
            100.0 * mean / size
        );
    }
    Ok(())
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Another surface of the hemisphere must have the same vertices and triangles as white.
fn same_mesh(
    path: &Path,
    surface: &bhf_io::MeshData,
    white_path: &Path,
    white: &bhf_io::MeshData,
) -> Result<()> {
    if surface.points.len() != white.points.len() {
        bail!(
            "{}: {} vertices, but {} has {}; they must be the same hemisphere",
            shown(path),
            surface.points.len(),
            shown(white_path),
            white.points.len()
        );
    }
    if surface.triangles != white.triangles {
        bail!(
            "{}: its triangles differ from those of {}; they must be the same mesh",
            shown(path),
            shown(white_path)
        );
    }
    Ok(())
}

/// The first per-vertex array of `path`, which must have one component.
fn first_array(path: &Path) -> Result<Vec<f64>> {
    let arrays = bhf_io::read_vertex_data(path)?;
    let first = arrays
        .into_iter()
        .next()
        .with_context(|| format!("{}: holds no per-vertex array", shown(path)))?;
    if first.components != 1 {
        bail!(
            "{}: the array '{}' has {} components; expected 1",
            shown(path),
            first.name,
            first.components
        );
    }
    Ok(first.values)
}

/// `values` read from `path`, checked to be one per vertex of a surface of `count`.
fn with_count(path: &Path, values: Vec<f64>, count: usize) -> Result<Vec<f64>> {
    if values.len() != count {
        bail!(
            "{}: {} values, but the surface has {count} vertices",
            shown(path),
            values.len()
        );
    }
    Ok(values)
}

/// What a medial-wall file holds: per-vertex values, or a cortex label's vertices.
enum WallData {
    Values(Vec<f64>),
    Label(Vec<usize>),
    /// A patch's vertex count and triangles.
    Patch(usize, Vec<[usize; 3]>),
}

fn read_medial_wall(wall: &MedialWall) -> Result<WallData> {
    Ok(match wall {
        MedialWall::Thickness(path) | MedialWall::Mask(path) => {
            WallData::Values(first_array(path)?)
        }
        MedialWall::Cortex(path) => WallData::Label(bhf_io::read_label(path)?.vertices),
        MedialWall::Patch(path) => {
            let patch = bhf_io::read_surface(path)?;
            WallData::Patch(patch.points.len(), patch.triangles)
        }
    })
}

/// Per-vertex flags of the medial wall: thickness 0, a non-zero mask, or outside the cortex
/// label.
fn wall_mask(wall: &MedialWall, data: WallData, count: usize) -> Result<Vec<bool>> {
    if let (MedialWall::Thickness(path) | MedialWall::Mask(path), WallData::Values(v)) =
        (wall, &data)
    {
        if let Some(k) = v.iter().position(|x| !x.is_finite()) {
            bail!(
                "{}: the value at vertex {k} is not a number: a medial-wall mask or thickness must be finite everywhere",
                shown(path)
            );
        }
    }
    let mask = medial_wall_of(wall, data, count)?;
    if mask.iter().all(|&w| w) {
        let (MedialWall::Thickness(path)
        | MedialWall::Mask(path)
        | MedialWall::Cortex(path)
        | MedialWall::Patch(path)) = wall;
        bail!(
            "{}: every vertex is on the medial wall by this file (thickness 0, mask non-zero, or no cortex vertex): no cortex is left to flatten",
            shown(path)
        );
    }
    Ok(mask)
}

/// The medial-wall flags that `wall`'s file data give.
fn medial_wall_of(wall: &MedialWall, data: WallData, count: usize) -> Result<Vec<bool>> {
    match (wall, data) {
        (MedialWall::Thickness(path), WallData::Values(v)) => Ok(with_count(path, v, count)?
            .into_iter()
            .map(|t| t == 0.0)
            .collect()),
        (MedialWall::Mask(path), WallData::Values(v)) => Ok(with_count(path, v, count)?
            .into_iter()
            .map(|m| m != 0.0)
            .collect()),
        (MedialWall::Cortex(path), WallData::Label(vertices)) => {
            let mut wall = vec![true; count];
            for v in vertices {
                if v >= count {
                    bail!(
                        "{}: vertex {v} is out of range (the surface has {count})",
                        shown(path)
                    );
                }
                wall[v] = false;
            }
            Ok(wall)
        }
        (MedialWall::Patch(path), WallData::Patch(vertices, triangles)) => {
            if vertices != count {
                bail!(
                    "{}: the patch has {vertices} vertices, the surface {count}: a patch names the wall by the surface's vertex ids",
                    shown(path)
                );
            }
            let mut wall = vec![true; count];
            triangles.iter().flatten().for_each(|&v| wall[v] = false);
            Ok(wall)
        }
        _ => unreachable!("read_medial_wall reads what the config names"),
    }
}

/// Ordered vertex ids from a FreeSurfer `.label`, a `.json` array or a `.csv`/text list.
fn read_curve_file(path: &Path, digest: &mut Hashed) -> Result<Vec<usize>> {
    read_bytes(path, digest)?;
    let name = path.to_string_lossy().to_lowercase();
    if name.ends_with(".label") {
        return Ok(bhf_io::read_label(path)?.vertices);
    }
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("{}: cannot read the curve", shown(path)))?;
    if name.ends_with(".json") {
        return serde_json::from_str(&text)
            .with_context(|| format!("{}: expected a JSON array of vertex ids", shown(path)));
    }
    text.split(|c: char| c == ',' || c.is_whitespace())
        .filter(|t| !t.is_empty())
        .map(|t| {
            t.parse::<usize>()
                .with_context(|| format!("{}: '{t}' is not a vertex id", shown(path)))
        })
        .collect()
}

/// Paths printed in messages the way the user typed them.
pub fn shown(path: &Path) -> String {
    path.display().to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn curve_files_in_every_format_give_the_ordered_ids() {
        let dir = tempfile::tempdir().unwrap();
        let write = |name: &str, text: &str| {
            let path = dir.path().join(name);
            std::fs::write(&path, text).unwrap();
            path
        };
        let mut digest = Hashed::new(b"");
        let expected = vec![12, 7, 30];
        assert_eq!(
            read_curve_file(&write("c.json", "[12, 7, 30]"), &mut digest).unwrap(),
            expected
        );
        assert_eq!(
            read_curve_file(&write("c.csv", "12,7\n30\n"), &mut digest).unwrap(),
            expected
        );
        let label = "#!ascii label\n3\n12 0.0 0.0 0.0 0.0\n7 1.0 0.0 0.0 0.0\n30 2.0 0.0 0.0 0.0\n";
        assert_eq!(
            read_curve_file(&write("c.label", label), &mut digest).unwrap(),
            expected
        );
        let err = read_curve_file(&write("bad.csv", "12, x"), &mut digest)
            .unwrap_err()
            .to_string();
        assert!(err.contains("bad.csv") && err.contains("'x'"), "{err}");
    }
}
