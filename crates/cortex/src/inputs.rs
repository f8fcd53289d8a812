//! Reading a cortex job's files: the hemisphere's surfaces and per-vertex data, its curves,
//! and a digest of everything read, which names the plan made from them.

use crate::job::{CortexJob, CurveSource, MedialWall};
use crate::subdivision::Subdivision;
use anyhow::{bail, Context, Result};
use sha2::{Digest, Sha256};
use std::path::Path;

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
    /// Per config curve, its vertices as given: trace ends or a path (subdivided ids).
    pub curves: Vec<CurveInput>,
    pub subdivision: Subdivision,
    /// SHA-256 of the config text and of every input file's bytes, in a fixed order.
    pub digest: [u8; 32],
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
    let mut digest = Sha256::new();
    digest.update(config);
    let white = read_surface(&job.white, &mut digest)?;
    let count = white.points.len();
    let other = |path: &Option<std::path::PathBuf>, digest: &mut Sha256| -> Result<_> {
        path.as_deref()
            .map(|p| {
                let s = read_surface(p, digest)?;
                same_mesh(p, &s, &job.white, &white)?;
                Ok(s.points)
            })
            .transpose()
    };
    let pial = other(&job.pial, &mut digest)?;
    let inflated = other(&job.inflated, &mut digest)?;
    let medial_wall = medial_wall(&job.medial_wall, count, &mut digest)?;
    let sulc = read_array(&job.sulc, count, &mut digest)?;
    if let Some(v) = sulc.iter().position(|s| !s.is_finite()) {
        bail!(
            "{}: the value at vertex {v} is not a number",
            shown(&job.sulc)
        );
    }
    let input_triangles = white.triangles.clone();
    let (subdivision, triangles) = Subdivision::new(job.subdivide, count, white.triangles)
        .with_context(|| format!("{}: cannot subdivide", shown(&job.white)))?;
    let curves = job
        .curves
        .iter()
        .map(|spec| {
            let check = |v: usize| -> Result<usize> {
                if v >= count {
                    bail!(
                        "curve {}: vertex id {v} is out of range (the surface has {count} vertices)",
                        spec.name
                    );
                }
                Ok(v)
            };
            let path = |ids: Vec<usize>| -> Result<CurveInput> {
                let ids = ids.into_iter().map(check).collect::<Result<Vec<_>>>()?;
                subdivision
                    .refine_path(&ids)
                    .map(CurveInput::Path)
                    .map_err(|(a, b)| {
                        anyhow::anyhow!(
                            "curve {}: vertices {a} and {b} are not joined by an edge",
                            spec.name
                        )
                    })
            };
            match &spec.source {
                CurveSource::Trace([a, b]) => Ok(CurveInput::Trace([check(*a)?, check(*b)?])),
                CurveSource::Vertices(ids) => path(ids.clone()),
                CurveSource::File(file) => path(read_curve_file(file, &mut digest)?),
            }
        })
        .collect::<Result<_>>()?;
    Ok(Inputs {
        input_triangles,
        triangles,
        white: subdivision.points(white.points),
        pial: pial.map(|p| subdivision.points(p)),
        inflated: inflated.map(|p| subdivision.points(p)),
        medial_wall,
        sulc: subdivision.values(sulc),
        curves,
        subdivision,
        digest: digest.finalize().into(),
    })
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

fn read_surface(path: &Path, digest: &mut Sha256) -> Result<bhf_io::MeshData> {
    read_bytes(path, digest)?;
    Ok(bhf_io::read_surface(path)?)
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

/// The one per-vertex array of `path`, which must have `count` values.
fn read_array(path: &Path, count: usize, digest: &mut Sha256) -> Result<Vec<f64>> {
    read_bytes(path, digest)?;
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
    if first.values.len() != count {
        bail!(
            "{}: {} values, but the surface has {count} vertices",
            shown(path),
            first.values.len()
        );
    }
    Ok(first.values)
}

/// Per-vertex flags of the medial wall: thickness 0, or a non-zero mask.
fn medial_wall(wall: &MedialWall, count: usize, digest: &mut Sha256) -> Result<Vec<bool>> {
    let (path, is_wall): (&Path, fn(f64) -> bool) = match wall {
        MedialWall::Thickness(path) => (path, |t| t == 0.0),
        MedialWall::Mask(path) => (path, |m| m != 0.0),
    };
    Ok(read_array(path, count, digest)?
        .into_iter()
        .map(is_wall)
        .collect())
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
