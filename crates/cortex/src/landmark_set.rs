//! Landmark sets: named curves defined once on a template hemisphere by their end points,
//! traced on every subject along its own fundus; the end points reach a subject through its
//! spherical registration (the nearest vertex of its `sphere.reg` to the template's vertex).

use crate::inputs::shown;
use crate::job::Hemi;
use anyhow::{bail, Context, Result};
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// A `landmarks.toml` file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LandmarkSet {
    /// The template's name, for the reader.
    pub template: Option<String>,
    /// The template's spheres, relative to the landmark file.
    pub spheres: PerHemi<PathBuf>,
    /// A vertex sent to the disk's centre, and one sent onto its positive real axis, so that
    /// every subject's disk is normalized alike.
    pub centre: Option<PerHemi<usize>>,
    pub axis: Option<PerHemi<usize>>,
    pub curves: Vec<NamedCurve>,
}

/// Something per hemisphere.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PerHemi<T> {
    pub lh: T,
    pub rh: T,
}

impl<T: Clone> PerHemi<T> {
    pub fn of(&self, hemi: Hemi) -> T {
        match hemi {
            Hemi::Lh => self.lh.clone(),
            Hemi::Rh => self.rh.clone(),
        }
    }
}

/// A named curve: its end points on each hemisphere of the template (vertex ids).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NamedCurve {
    pub name: String,
    #[serde(deserialize_with = "two_ends")]
    pub lh: [usize; 2],
    #[serde(deserialize_with = "two_ends")]
    pub rh: [usize; 2],
}

/// A curve's two end points: a list of exactly two vertex ids (TOML's reader would fill a
/// pair from the first two of a longer list and drop the rest without a word).
fn two_ends<'de, D: serde::Deserializer<'de>>(d: D) -> Result<[usize; 2], D::Error> {
    let ends = Vec::<usize>::deserialize(d)?;
    <[usize; 2]>::try_from(ends.as_slice()).map_err(|_| {
        serde::de::Error::custom(format!(
            "a curve has two end points, not {} ({ends:?})",
            ends.len()
        ))
    })
}

impl NamedCurve {
    /// The end points on `hemi`.
    pub fn rh_or_lh(&self, hemi: Hemi) -> [usize; 2] {
        match hemi {
            Hemi::Lh => self.lh,
            Hemi::Rh => self.rh,
        }
    }
}

/// A landmark set read, with its spheres' paths made relative to the current folder.
pub fn read_landmark_set(path: &Path) -> Result<LandmarkSet> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("{}: cannot read the landmark set", shown(path)))?;
    let mut set: LandmarkSet = toml::from_str(&text)
        .map_err(|e| anyhow::anyhow!("{}: {}", shown(path), one_line(&e.to_string())))?;
    let dir = path.parent().unwrap_or(Path::new(""));
    set.spheres.lh = dir.join(&set.spheres.lh);
    set.spheres.rh = dir.join(&set.spheres.rh);
    if set.curves.is_empty() {
        bail!("{}: the landmark set names no curve", shown(path));
    }
    if let (Some(c), Some(a)) = (&set.centre, &set.axis) {
        for (hemi, c, a) in [("lh", c.lh, a.lh), ("rh", c.rh, a.rh)] {
            if c == a {
                bail!(
                    "{}: `centre` and `axis` are both vertex {c} on {hemi}: the axis must be another vertex (it turns the disk)",
                    shown(path)
                );
            }
        }
    }
    Ok(set)
}

fn one_line(message: &str) -> String {
    message.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// The vertex of `subject_sphere` nearest, in direction, to each `template` vertex of
/// `template_sphere` (both spheres centred at the origin; their radii need not agree).
pub fn transfer(
    template: &[usize],
    template_sphere: &[[f64; 3]],
    subject_sphere: &[[f64; 3]],
) -> Vec<usize> {
    let unit = |p: [f64; 3]| {
        let r = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
        p.map(|c| c / r)
    };
    let subject: Vec<[f64; 3]> = subject_sphere.iter().map(|&p| unit(p)).collect();
    template
        .iter()
        .map(|&v| {
            let t = unit(template_sphere[v]);
            let cos = |p: &[f64; 3]| p[0] * t[0] + p[1] * t[1] + p[2] * t[2];
            (0..subject.len())
                .max_by(|&a, &b| cos(&subject[a]).total_cmp(&cos(&subject[b])))
                .expect("a sphere has vertices")
        })
        .collect()
}
