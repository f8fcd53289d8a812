//! The cohort's maps on the template's vertices: per hemisphere and measure (the sulcal depth
//! and the config's `measures`), the mean and the standard deviation of every good subject's
//! `space-<template>` map, vertex by vertex (a right hemisphere's on the left template's
//! vertices, as its disk shows a left one).

use crate::entries::Entry;
use crate::group::Row;
use anyhow::{bail, Result};
use bhf_cortex::{Targets, TemplateDisk};
use bhf_render::{
    colorbar, draw_scalar_field, hstack, titled, vstack, Colormap, Image, View2, BLACK, WHITE,
};
use std::path::{Path, PathBuf};

/// One measure of the cohort on the template's vertices.
#[derive(Debug, Clone, PartialEq)]
pub struct GroupMap {
    /// The mean and the sample standard deviation (`n − 1`) over the subjects with a finite
    /// value at each vertex (NaN where none has one; the deviation NaN below two).
    pub mean: Vec<f64>,
    pub sd: Vec<f64>,
    /// Subjects taken.
    pub subjects: usize,
}

/// Mean and standard deviation of `maps` (each one value per template vertex), vertex by
/// vertex, in the order given (the same bytes for the same inputs).
///
/// ```
/// # use bhf_cohort::group_map;
/// let copies = vec![vec![1.0, f64::NAN, 3.0]; 4];
/// let g = group_map(&copies).unwrap();
/// assert_eq!(g.mean[0], 1.0);
/// assert!(g.mean[1].is_nan());
/// assert_eq!(g.sd[2], 0.0);
/// ```
pub fn group_map(maps: &[Vec<f64>]) -> Result<GroupMap> {
    let Some(first) = maps.first() else {
        bail!("no subject has a map");
    };
    let n = first.len();
    if let Some(m) = maps.iter().find(|m| m.len() != n) {
        bail!("the maps have {} and {} vertices", n, m.len());
    }
    let (mut mean, mut sd) = (vec![f64::NAN; n], vec![f64::NAN; n]);
    for v in 0..n {
        let values: Vec<f64> = maps
            .iter()
            .map(|m| m[v])
            .filter(|x| x.is_finite())
            .collect();
        if values.is_empty() {
            continue;
        }
        let count = values.len() as f64;
        let m = values.iter().sum::<f64>() / count;
        mean[v] = m;
        if values.len() > 1 {
            let squares: f64 = values.iter().map(|x| (x - m).powi(2)).sum();
            sd[v] = (squares / (count - 1.0)).sqrt();
        }
    }
    Ok(GroupMap {
        mean,
        sd,
        subjects: maps.len(),
    })
}

/// For each hemisphere and each measure its good rows have on the template
/// (`…_space-<template>_<measure>.shape.gii`: the sulcal depth and the config's `measures`):
/// its mean and standard deviation written as
/// `group/hemi-<L|R>_space-<template>_desc-<mean|sd>_<measure>.shape.gii` in `output_dir`, and a
/// figure of the sulcal depth's on the template's disk (`group/space-<template>_sulc.png`).
/// Returns the files written, the figure last.
pub fn write_group_maps(
    entries: &[Entry],
    rows: &[Row],
    output_dir: &Path,
) -> Result<Vec<PathBuf>> {
    let mut written = Vec::new();
    let mut panels = Vec::new();
    let mut disk = None;
    for (hemi, side) in [("lh", "L"), ("rh", "R")] {
        // Each measure's files, in the order of the first good entry's outputs.
        let mut measures: Vec<(String, String, Vec<&str>)> = Vec::new();
        for (entry, row) in entries.iter().zip(rows) {
            if entry.hemi != hemi || row.status != "ok" {
                continue;
            }
            for output in &entry.outputs {
                let Some((space, measure)) = on_template(output) else {
                    continue;
                };
                if disk.is_none() {
                    disk = entry
                        .config
                        .as_deref()
                        .map(template_disk)
                        .transpose()?
                        .flatten();
                }
                match measures.iter_mut().find(|(_, m, _)| *m == measure) {
                    Some((_, _, paths)) => paths.push(output),
                    None => measures.push((space, measure, vec![output])),
                }
            }
        }
        for (space, measure, paths) in measures {
            let maps = paths
                .iter()
                .map(|path| {
                    let arrays = bhf_io::read_vertex_data(Path::new(path))?;
                    Ok(arrays
                        .into_iter()
                        .next()
                        .map(|a| a.values)
                        .unwrap_or_default())
                })
                .collect::<Result<Vec<_>>>()?;
            let group = group_map(&maps)?;
            if let (Some(disk), "sulc") = (&disk, measure.as_str()) {
                panels.push(hemisphere_panels(disk, side, &group));
            }
            written.extend(write_mean_and_sd(
                output_dir, side, &space, &measure, group,
            )?);
        }
    }
    if let Some(space) = disk
        .as_ref()
        .map(|d| d.space.clone())
        .filter(|_| !panels.is_empty())
    {
        let path = output_dir
            .join("group")
            .join(format!("space-{space}_sulc.png"));
        bhf_io::write_atomic(&path, &vstack(&panels, 12, WHITE).to_png())?;
        written.push(path);
    }
    Ok(written)
}

/// `group`'s mean and deviation of `measure` as
/// `group/hemi-<side>_space-<space>_desc-<mean|sd>_<measure>.shape.gii` in `output_dir`.
fn write_mean_and_sd(
    output_dir: &Path,
    side: &str,
    space: &str,
    measure: &str,
    group: GroupMap,
) -> Result<Vec<PathBuf>> {
    // A cohort's disks all show a left hemisphere (a right one is mirrored onto the left
    // template's targets, as FreeSurfer's xhemi does): both hemispheres' maps are on the left
    // template's vertices.
    let meta = [("AnatomicalStructurePrimary", "CortexLeft")];
    let mut written = Vec::new();
    for (desc, values) in [("mean", group.mean), ("sd", group.sd)] {
        let path = output_dir.join("group").join(format!(
            "hemi-{side}_space-{space}_desc-{desc}_{measure}.shape.gii"
        ));
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent)?;
        }
        let n = values.len();
        bhf_io::write_gifti_data_with_metadata(
            &path,
            &[bhf_io::DataArray::new(
                format!("{measure}_{desc}"),
                1,
                values,
            )],
            n,
            &meta,
        )?;
        written.push(path);
    }
    Ok(written)
}

/// The template's disk of the shared targets that the job config at `config` names.
fn template_disk(config: &str) -> Result<Option<TemplateDisk>> {
    let text = std::fs::read_to_string(config)?;
    let table: toml::Table = toml::from_str(&text)?;
    let Some(toml::Value::String(targets)) = table.get("targets") else {
        return Ok(None);
    };
    let targets: Targets = serde_json::from_str(&std::fs::read_to_string(targets)?)?;
    Ok(targets.disk)
}

/// One hemisphere's row of the figure: the mean (greys, dark = deep) and the standard
/// deviation (viridis) on the template's disk, each with its colour bar.
fn hemisphere_panels(disk: &TemplateDisk, side: &str, group: &GroupMap) -> Image {
    const SIZE: usize = 520;
    let points: Vec<[f64; 2]> = disk.uv.clone();
    let at_disk =
        |values: &[f64]| -> Vec<f64> { disk.surface_vertex.iter().map(|&v| values[v]).collect() };
    let (mean, sd) = (at_disk(&group.mean), at_disk(&group.sd));
    let reach = mean
        .iter()
        .filter(|x| x.is_finite())
        .fold(0.0f64, |m, x| m.max(x.abs()));
    let top = sd
        .iter()
        .filter(|x| x.is_finite())
        .fold(0.0f64, |m, &x| m.max(x));
    let panel =
        |values: &[f64], range: [f64; 2], colormap: Colormap, label: &str, title: String| {
            let view = View2::fit(&points, SIZE, SIZE, 0.02);
            let mut img = Image::new(SIZE, SIZE, WHITE);
            draw_scalar_field(
                &mut img,
                &view,
                &disk.faces,
                &points,
                values,
                range,
                colormap,
            );
            let bar = colorbar(90, SIZE, range, colormap, label);
            titled(&hstack(&[img, bar], 8, WHITE), &title, BLACK, WHITE, 2)
        };
    let n = group.subjects;
    hstack(
        &[
            panel(
                &mean,
                [-reach, reach],
                Colormap::Greys,
                "sulc (mm)",
                format!("hemi-{side}: mean sulcal depth of {n} (dark = deep), anterior left"),
            ),
            panel(
                &sd,
                [0.0, top.max(f64::MIN_POSITIVE)],
                Colormap::Viridis,
                "sulc SD (mm)",
                format!("hemi-{side}: its standard deviation, dorsal up"),
            ),
        ],
        16,
        WHITE,
    )
}

/// The template's name and the measure in an output named
/// `…_space-<template>_<measure>.shape.gii`.
fn on_template(output: &str) -> Option<(String, String)> {
    let name = Path::new(output).file_name()?.to_str()?;
    let stem = name.strip_suffix(".shape.gii")?;
    let (_, tail) = stem.rsplit_once("_space-")?;
    let (space, measure) = tail.split_once('_')?;
    let word = |w: &str| !w.is_empty() && w.chars().all(|c| c.is_ascii_alphanumeric());
    (word(space) && word(measure)).then(|| (space.to_string(), measure.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_mean_of_copies_is_the_copy_and_their_spread_zero() {
        let one: Vec<f64> = (0..50).map(|k| (k as f64 * 0.37).sin()).collect();
        let g = group_map(&vec![one.clone(); 5]).unwrap();
        for (m, x) in g.mean.iter().zip(&one) {
            assert!((m - x).abs() <= 1e-15 * x.abs().max(1.0));
        }
        assert!(g.sd.iter().all(|&s| s <= 1e-15));
        assert_eq!(g.subjects, 5);
    }

    #[test]
    fn mean_and_deviation_against_their_definitions() {
        let g = group_map(&[vec![1.0, 2.0], vec![3.0, f64::NAN], vec![5.0, 4.0]]).unwrap();
        assert_eq!(g.mean, vec![3.0, 3.0]);
        assert_eq!(g.sd[0], 2.0);
        assert_eq!(g.sd[1], 2f64.sqrt());
        assert!(group_map(&[vec![1.0], vec![1.0, 2.0]]).is_err());
    }

    #[test]
    fn the_template_and_the_measure_are_read_from_the_file_name() {
        let named = |space: &str, measure: &str| Some((space.to_string(), measure.to_string()));
        assert_eq!(
            on_template("/o/sub-01/anat/sub-01_hemi-L_space-fsaverage5_sulc.shape.gii"),
            named("fsaverage5", "sulc")
        );
        assert_eq!(
            on_template("/o/sub-01/anat/sub-01_hemi-R_space-fsaverage5_thickness.shape.gii"),
            named("fsaverage5", "thickness")
        );
        assert_eq!(
            on_template("/o/sub-01_hemi-L_space-disk_flat.surf.gii"),
            None
        );
        assert_eq!(
            on_template("/o/sub-01_hemi-L_desc-cortex_mask.shape.gii"),
            None
        );
    }
}
