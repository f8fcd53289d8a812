//! Carrying per-vertex data from one subject to another through their common disk: each
//! vertex of the target subject is located in the source subject's disk triangulation and
//! takes the barycentric blend of the source's values there.

use crate::inputs::shown;
use anyhow::{bail, Context, Result};
use bhf_mesh::C64;
use rstar::primitives::{GeomWithData, Rectangle};
use rstar::{RTree, AABB};
use serde::Serialize;
use std::path::Path;

/// Which map of a main job's output places the vertices in the disk.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DiskMapKind {
    /// The landmark-matching map (`flat.vtp`'s points).
    Final,
    /// The conformal flattening alone (`flat.vtp`'s `flattening` array).
    Flattening,
}

/// A subject's disk: the patch's triangles in the disk and the surface id of each vertex.
#[derive(Debug, Clone)]
pub struct DiskMap {
    pub uv: Vec<C64>,
    pub faces: Vec<[usize; 3]>,
    /// Surface id of each patch vertex.
    pub surface_vertex: Vec<usize>,
    /// Vertices of the surface the job ran on.
    pub surface_vertices: usize,
}

/// At most this many surface vertices per disk vertex in a main job's output (the cut keeps
/// far more than a sixteenth of a hemisphere).
const MAX_SURFACE_PER_DISK_VERTEX: usize = 16;

/// The disk map of a main job's output folder (`flat.vtp` and `summary.json`).
pub fn read_disk_map(dir: &Path, kind: DiskMapKind) -> Result<DiskMap> {
    let flat_path = dir.join("flat.vtp");
    let flat = bhf_io::read_mesh(&flat_path)?;
    let summary_path = dir.join("summary.json");
    let summary: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(&summary_path)
            .with_context(|| format!("{}: cannot read the summary", shown(&summary_path)))?,
    )
    .with_context(|| format!("{}: not a JSON summary", shown(&summary_path)))?;
    let surface_vertices = summary["surface_vertices"]
        .as_u64()
        .with_context(|| format!("{}: no `surface_vertices`", shown(&summary_path)))?
        as usize;
    let array = |name: &str| {
        flat.point_array(name)
            .with_context(|| format!("{}: no point array `{name}`", shown(&flat_path)))
    };
    let uv: Vec<C64> = match kind {
        DiskMapKind::Final => flat.points.iter().map(|p| C64::new(p[0], p[1])).collect(),
        DiskMapKind::Flattening => {
            let a = array("flattening")?;
            (0..a.len())
                .map(|i| C64::new(a.tuple(i)[0], a.tuple(i)[1]))
                .collect()
        }
    };
    if let Some(k) = uv
        .iter()
        .position(|z| !(z.re.is_finite() && z.im.is_finite()))
    {
        bail!(
            "{}: the disk position of vertex {k} is not finite",
            shown(&flat_path)
        );
    }
    // A main job keeps most of its surface: a count far beyond the disk's vertices is not a
    // summary of this output (and would be allocated below).
    if surface_vertices < uv.len() || surface_vertices > MAX_SURFACE_PER_DISK_VERTEX * uv.len() {
        bail!(
            "{}: `surface_vertices` {surface_vertices} does not fit the {} vertices of {}",
            shown(&summary_path),
            uv.len(),
            shown(&flat_path)
        );
    }
    let ids = array("surface_vertex")?;
    if let Some(k) = ids
        .values
        .iter()
        .position(|&v| !(v >= 0.0 && v.fract() == 0.0))
    {
        bail!(
            "{}: `surface_vertex` of vertex {k} is {}, not a vertex id",
            shown(&flat_path),
            ids.values[k]
        );
    }
    let surface_vertex: Vec<usize> = ids.values.iter().map(|&v| v as usize).collect();
    if let Some(&v) = surface_vertex.iter().find(|&&v| v >= surface_vertices) {
        bail!(
            "{}: surface vertex {v} is beyond the {surface_vertices} of its summary",
            shown(&flat_path)
        );
    }
    Ok(DiskMap {
        uv,
        faces: flat.triangles,
        surface_vertex,
        surface_vertices,
    })
}

/// What a resampling did.
#[derive(Debug, Clone, Serialize)]
pub struct Resampling {
    /// Per target surface vertex (NaN where the target's medial wall was cut away).
    #[serde(skip)]
    pub values: Vec<f64>,
    pub vertices: usize,
    /// Target vertices outside the cut (medial wall): NaN.
    pub medial_wall_vertices: usize,
    /// Target vertices inside the cut whose value is NaN (NaN in the data around them).
    pub not_a_number_vertices: usize,
    /// Target vertices outside every source triangle (on the circle's edge), given the value
    /// of the nearest source vertex.
    pub nearest_vertex_fallbacks: usize,
}

/// `data` (one value per source surface vertex) carried to every target surface vertex.
pub fn resample(from: &DiskMap, to: &DiskMap, data: &[f64]) -> Result<Resampling> {
    let mut one = resample_each(from, to, &[data])?;
    Ok(one.pop().expect("one resampling per array"))
}

/// Each array of `data` (one value per source surface vertex) carried to every target
/// surface vertex; the target's positions are located in the source's triangles once.
pub fn resample_each(from: &DiskMap, to: &DiskMap, data: &[&[f64]]) -> Result<Vec<Resampling>> {
    if let Some(bad) = data.iter().find(|d| d.len() != from.surface_vertices) {
        bail!(
            "the data has {} values, but the source surface has {} vertices",
            bad.len(),
            from.surface_vertices
        );
    }
    let samples = located(from, to);
    let fallbacks = samples
        .iter()
        .filter(|s| matches!(s, Sample::Nearest(_)))
        .count();
    Ok(data
        .iter()
        .map(|data| {
            let value = |v: usize| data[from.surface_vertex[v]];
            let mut values = vec![f64::NAN; to.surface_vertices];
            for (&i, sample) in to.surface_vertex.iter().zip(&samples) {
                values[i] = match *sample {
                    Sample::Inside(f, w) => (0..3).map(|k| w[k] * value(f[k])).sum(),
                    Sample::Nearest(v) => value(v),
                };
            }
            Resampling {
                medial_wall_vertices: to.surface_vertices - to.surface_vertex.len(),
                not_a_number_vertices: to
                    .surface_vertex
                    .iter()
                    .filter(|&&v| values[v].is_nan())
                    .count(),
                vertices: to.surface_vertices,
                nearest_vertex_fallbacks: fallbacks,
                values,
            }
        })
        .collect())
}

/// Where a target disk position falls in the source disk.
enum Sample {
    /// In the source triangle with these vertices, at these barycentric coordinates.
    Inside([usize; 3], [f64; 3]),
    /// Outside every source triangle (on the circle's edge): the nearest source vertex.
    Nearest(usize),
}

/// Each of `to`'s disk positions located in `from`'s triangles.
fn located(from: &DiskMap, to: &DiskMap) -> Vec<Sample> {
    let triangles: RTree<GeomWithData<Rectangle<[f64; 2]>, usize>> = RTree::bulk_load(
        from.faces
            .iter()
            .enumerate()
            .map(|(t, f)| {
                let p = f.map(|v| [from.uv[v].re, from.uv[v].im]);
                let lo = [0, 1].map(|k| p.iter().map(|q| q[k]).fold(f64::INFINITY, f64::min));
                let hi = [0, 1].map(|k| p.iter().map(|q| q[k]).fold(f64::NEG_INFINITY, f64::max));
                GeomWithData::new(Rectangle::from_corners(lo, hi), t)
            })
            .collect(),
    );
    let points: RTree<GeomWithData<[f64; 2], usize>> = RTree::bulk_load(
        from.uv
            .iter()
            .enumerate()
            .map(|(v, z)| GeomWithData::new([z.re, z.im], v))
            .collect(),
    );
    to.uv
        .iter()
        .map(|&z| {
            let q = [z.re, z.im];
            triangles
                .locate_in_envelope_intersecting(AABB::from_point(q))
                .find_map(|t| {
                    let f = from.faces[t.data];
                    barycentric(f.map(|v| from.uv[v]), z).map(|w| Sample::Inside(f, w))
                })
                .unwrap_or_else(|| {
                    let nearest = points.nearest_neighbor(q).expect("the source has vertices");
                    Sample::Nearest(nearest.data)
                })
        })
        .collect()
}

/// Barycentric coordinates of `z` in the triangle `t`, if it lies inside (or on an edge).
fn barycentric(t: [C64; 3], z: C64) -> Option<[f64; 3]> {
    let cross = |a: C64, b: C64| a.re * b.im - a.im * b.re;
    let area = cross(t[1] - t[0], t[2] - t[0]);
    if area == 0.0 {
        return None;
    }
    let w = [
        cross(t[1] - z, t[2] - z) / area,
        cross(t[2] - z, t[0] - z) / area,
        cross(t[0] - z, t[1] - z) / area,
    ];
    let tolerance = -1e-12;
    w.iter().all(|&x| x >= tolerance).then_some(w)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square() -> DiskMap {
        DiskMap {
            uv: vec![
                C64::new(0.0, 0.0),
                C64::new(1.0, 0.0),
                C64::new(1.0, 1.0),
                C64::new(0.0, 1.0),
            ],
            faces: vec![[0, 1, 2], [0, 2, 3]],
            surface_vertex: vec![0, 1, 2, 3],
            surface_vertices: 5,
        }
    }

    #[test]
    fn linear_data_is_reproduced_and_the_cut_away_vertex_is_nan() {
        let from = square();
        // Data linear in the disk: 1 + 2x + 3y; vertex 4 was cut away on the source.
        let data = vec![1.0, 3.0, 6.0, 4.0, 99.0];
        let mut to = square();
        to.uv = vec![
            C64::new(0.25, 0.5),
            C64::new(0.9, 0.1),
            C64::new(1.0, 1.0),
            C64::new(1.2, 0.5),
        ];
        let r = resample(&from, &to, &data).unwrap();
        assert!((r.values[0] - (1.0 + 0.5 + 1.5)).abs() < 1e-12);
        assert!((r.values[1] - (1.0 + 1.8 + 0.3)).abs() < 1e-12);
        assert_eq!(r.values[2], 6.0);
        assert_eq!(r.nearest_vertex_fallbacks, 1);
        assert!(r.values[4].is_nan());
        assert_eq!(r.medial_wall_vertices, 1);
        assert!(resample(&from, &to, &data[..3]).is_err());
    }
}
