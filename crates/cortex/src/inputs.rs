//! Reading a cortex job's files: the hemisphere's surfaces and per-vertex data, its curves
//! (one by one, or a landmark set carried to it by its spherical registration), shared
//! targets, and a digest of everything read, which names the plan made from them.

use crate::files::files;
use crate::job::{CortexJob, CurveSource, CurveTarget, Hemi, MedialWall};
use crate::landmark_set::{read_landmark_set, transfer};
use crate::subdivision::Subdivision;
use anyhow::{bail, Context, Result};
use rayon::prelude::*;
use sha2::{Digest, Sha256};
use std::collections::BTreeMap;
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
    pub sulc: Vec<f64>,
    /// The landmark curves, in order.
    pub curves: Vec<InputCurve>,
    /// The vertices sent to the disk's centre and onto its positive real axis (a landmark
    /// set's `centre` and `axis`), if given.
    pub anchors: Option<[usize; 2]>,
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
}

/// A landmark curve as given: its name, vertices and target.
#[derive(Debug, Clone, PartialEq)]
pub struct InputCurve {
    pub name: String,
    pub vertices: CurveInput,
    pub target: CurveTarget,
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
    let mut digest = Sha256::new();
    digest.update(config);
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
        .chain(files.sulc.as_ref());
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
    let inflated = other(&files.inflated)?;
    let sphere = other(&files.sphere)?;
    let medial_wall = wall_mask(&files.medial_wall, wall?, count)?;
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
    let (curves, anchors) = curves(job, files.hemi, sphere.as_deref(), count, &mut digest)?;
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
        sulc,
        curves,
        anchors,
        subdivision,
        hemi: files.hemi,
        surface: shown(&files.white),
        pial_file: files.pial.as_deref().map(shown),
        inflated_file: files.inflated.as_deref().map(shown),
        digest: digest.finalize().into(),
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
    digest: &mut Sha256,
) -> Result<(Vec<InputCurve>, Option<[usize; 2]>)> {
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
                    })
                })
                .collect::<Result<Vec<_>>>()?;
            (curves, None)
        }
        (Some(path), true) => from_landmark_set(path, hemi, sphere, digest)?,
    };
    if let Some(path) = &job.targets {
        let shared = read_targets(path, digest)?;
        for curve in &mut curves {
            let Some(polyline) = shared.get(&curve.name) else {
                bail!("{}: no target for the curve {}", shown(path), curve.name);
            };
            curve.target = CurveTarget::Polyline(polyline.clone());
        }
    }
    Ok((curves, anchors))
}

/// A landmark set's curves carried to this hemisphere through its sphere.
fn from_landmark_set(
    path: &Path,
    hemi: Option<Hemi>,
    sphere: Option<&[[f64; 3]]>,
    digest: &mut Sha256,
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
        })
        .collect();
    let anchors = anchored.map(|_| [moved[moved.len() - 2], moved[moved.len() - 1]]);
    Ok((curves, anchors))
}

/// Shared targets written by `bhf targets`: each curve's target polyline, by name.
fn read_targets(path: &Path, digest: &mut Sha256) -> Result<BTreeMap<String, Vec<[f64; 2]>>> {
    read_bytes(path, digest)?;
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("{}: cannot read the targets", shown(path)))?;
    let targets: crate::targets::Targets = serde_json::from_str(&text)
        .with_context(|| format!("{}: not a targets file of bhf targets", shown(path)))?;
    Ok(targets.curves)
}

/// The file's bytes, added to the digest.
fn read_bytes(path: &Path, digest: &mut Sha256) -> Result<()> {
    let bytes = std::fs::read(path).with_context(|| {
        format!(
            "{}: cannot read the file (relative paths are taken from the current folder, {})",
            shown(path),
            std::env::current_dir().map_or_else(|_| "unknown".into(), |d| d.display().to_string())
        )
    })?;
    digest.update((bytes.len() as u64).to_le_bytes());
    digest.update(&bytes);
    Ok(())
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
fn read_curve_file(path: &Path, digest: &mut Sha256) -> Result<Vec<usize>> {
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
        let mut digest = Sha256::new();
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
