//! Registering one hemisphere to another through the common disk, with the named landmarks
//! and without them (the plain conformal maps, normalized alike): how well the sulci and the
//! curvature line up. `job = "registration"`.

use crate::inputs::shown;
use crate::job::CortexJob;
use crate::prepare::Prepared;
use crate::resample::{resample, DiskMap};
use crate::run::run_keeping;
use crate::summary::Summary;
use crate::targets::targets_of;
use anyhow::{bail, Context, Result};
use bhf_io::OutputSet;
use bhf_mesh::C64;
use bhf_render::{
    colorbar, draw_polyline, draw_scalar_field, hstack, titled, vstack, Colormap, Image, View2,
    BLACK, WHITE,
};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The config of a registration: two cortex configs (the moving one takes the fixed one's
/// targets) and a per-vertex measure of each to compare (their curvature, say).
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RegistrationJob {
    pub output_dir: PathBuf,
    pub fixed: PathBuf,
    pub moving: PathBuf,
    pub fixed_data: PathBuf,
    pub moving_data: PathBuf,
}

/// How well the two hemispheres line up through one pair of maps.
#[derive(Debug, Clone, Serialize)]
pub struct Alignment {
    pub maps: &'static str,
    /// Pearson correlation of the fixed data and the moving data carried onto it.
    pub data_correlation: f64,
    /// Mean disk distance between corresponding points of each named curve (at equal
    /// fractions of arc length), and over all curves.
    pub curve_distance: Vec<(String, f64)>,
    pub mean_curve_distance: f64,
}

#[derive(Debug, Serialize)]
pub struct RegistrationSummary {
    pub job: &'static str,
    pub fixed: Summary,
    pub moving: Summary,
    pub alignment: Vec<Alignment>,
    pub outputs: Vec<String>,
}

/// Runs both cortex jobs (the moving one with the fixed one's targets, written to
/// `output_dir/targets.json`), carries `moving_data` onto the fixed hemisphere through the
/// landmark maps and through the conformal flattenings, and measures both; writes
/// `registration.png` and the hemispheres' outputs under `output_dir/fixed` and `/moving`.
pub fn register(job: &RegistrationJob, outputs: &mut OutputSet) -> Result<RegistrationSummary> {
    let dir = &job.output_dir;
    let (mut fixed_job, fixed_text) = read_cortex(&job.fixed)?;
    fixed_job.output_dir = dir.join("fixed");
    let (fixed, fixed_map, fixed_summary) =
        run_keeping(&fixed_job, &fixed_text, outputs, |_, _| {})?;
    let targets = targets_of(&fixed)?;
    // The moving job reads the targets where they are staged: the set is not committed yet.
    let targets_path = outputs.stage(&dir.join("targets.json"))?;
    bhf_io::write_atomic(
        &targets_path,
        (serde_json::to_string_pretty(&targets)? + "\n").as_bytes(),
    )?;
    let (mut moving_job, moving_text) = read_cortex(&job.moving)?;
    moving_job.output_dir = dir.join("moving");
    moving_job.targets = Some(targets_path.clone());
    let (moving, moving_map, moving_summary) =
        run_keeping(&moving_job, &moving_text, outputs, |_, _| {})?;
    let fixed_data = read_values(&job.fixed_data)?;
    let moving_data = read_values(&job.moving_data)?;
    let mut alignment = Vec::new();
    let mut panels = Vec::new();
    let pairs: [(&'static str, Vec<C64>, Vec<C64>); 2] = [
        ("conformal", fixed.uv(), moving.uv()),
        ("landmarks", fixed_map.map.clone(), moving_map.map.clone()),
    ];
    for (maps, fixed_uv, moving_uv) in pairs {
        let from = disk(&moving, &moving_uv);
        let to = disk(&fixed, &fixed_uv);
        let carried = resample(&from, &to, &moving_data)
            .map_err(|e| anyhow::anyhow!("{}: {e}", shown(&job.moving_data)))?;
        let a = Alignment {
            maps,
            data_correlation: correlation(&fixed_data, &carried.values),
            curve_distance: curve_distances(&fixed, &fixed_uv, &moving, &moving_uv)?,
            mean_curve_distance: 0.0,
        };
        let mean =
            a.curve_distance.iter().map(|c| c.1).sum::<f64>() / a.curve_distance.len() as f64;
        let a = Alignment {
            mean_curve_distance: mean,
            ..a
        };
        panels.push(panel(
            &fixed,
            &fixed_uv,
            &carried.values,
            &moving,
            &moving_uv,
            &a,
        ));
        alignment.push(a);
    }
    let reference = panel_of_fixed(&fixed, &fixed_map.map, &fixed_data);
    let figure = figure(reference, panels);
    bhf_io::write_atomic(
        &outputs.stage(&dir.join("registration.png"))?,
        &figure.to_png(),
    )?;
    Ok(RegistrationSummary {
        job: "registration",
        fixed: fixed_summary,
        moving: moving_summary,
        alignment,
        outputs: ["registration.png", "targets.json", "summary.json"]
            .iter()
            .map(|f| shown(&dir.join(f)))
            .collect(),
    })
}

fn read_cortex(path: &Path) -> Result<(CortexJob, Vec<u8>)> {
    let text =
        std::fs::read(path).with_context(|| format!("{}: cannot read the config", shown(path)))?;
    let mut table: toml::Table = toml::from_str(&String::from_utf8_lossy(&text))
        .map_err(|e| anyhow::anyhow!("{}: {}", shown(path), e.message()))?;
    if table
        .remove("job")
        .and_then(|j| j.as_str().map(str::to_string))
        .as_deref()
        != Some("cortex")
    {
        bail!(
            "{}: a registration takes two cortex configs (job = \"cortex\")",
            shown(path)
        );
    }
    let job: CortexJob = table
        .try_into()
        .map_err(|e: toml::de::Error| anyhow::anyhow!("{}: {}", shown(path), e.message()))?;
    Ok((job, text))
}

fn read_values(path: &Path) -> Result<Vec<f64>> {
    bhf_io::read_vertex_data(path)?
        .into_iter()
        .next()
        .map(|a| a.values)
        .with_context(|| format!("{}: holds no per-vertex array", shown(path)))
}

fn disk(prepared: &Prepared, uv: &[C64]) -> DiskMap {
    DiskMap {
        uv: uv.to_vec(),
        faces: prepared.faces.clone(),
        surface_vertex: prepared.original.clone(),
        surface_vertices: prepared.surface_vertices,
    }
}

/// Pearson correlation over the vertices where both values are numbers.
fn correlation(a: &[f64], b: &[f64]) -> f64 {
    let pairs: Vec<(f64, f64)> = a
        .iter()
        .zip(b)
        .filter(|(x, y)| x.is_finite() && y.is_finite())
        .map(|(&x, &y)| (x, y))
        .collect();
    let n = pairs.len() as f64;
    let (ma, mb) = (
        pairs.iter().map(|p| p.0).sum::<f64>() / n,
        pairs.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let cov: f64 = pairs.iter().map(|p| (p.0 - ma) * (p.1 - mb)).sum();
    let va: f64 = pairs.iter().map(|p| (p.0 - ma).powi(2)).sum();
    let vb: f64 = pairs.iter().map(|p| (p.1 - mb).powi(2)).sum();
    cov / (va * vb).sqrt()
}

/// Points per curve at which corresponding curves are compared.
const CURVE_SAMPLES: usize = 64;

fn curve_distances(
    fixed: &Prepared,
    fixed_uv: &[C64],
    moving: &Prepared,
    moving_uv: &[C64],
) -> Result<Vec<(String, f64)>> {
    fixed
        .curves
        .iter()
        .map(|c| {
            let Some(m) = moving.curves.iter().find(|m| m.name == c.name) else {
                bail!("curve {} is on the fixed hemisphere only", c.name);
            };
            let a = samples(&c.vertices.iter().map(|&v| fixed_uv[v]).collect::<Vec<_>>());
            let b = samples(&m.vertices.iter().map(|&v| moving_uv[v]).collect::<Vec<_>>());
            let d = a.iter().zip(&b).map(|(p, q)| (p - q).norm()).sum::<f64>() / a.len() as f64;
            Ok((c.name.clone(), d))
        })
        .collect()
}

/// A polyline at [`CURVE_SAMPLES`] equal fractions of its length.
fn samples(line: &[C64]) -> Vec<C64> {
    let mut length = vec![0.0];
    for w in line.windows(2) {
        length.push(length.last().expect("non-empty") + (w[1] - w[0]).norm());
    }
    let total = *length.last().expect("non-empty");
    (0..CURVE_SAMPLES)
        .map(|k| {
            let s = total * k as f64 / (CURVE_SAMPLES - 1) as f64;
            let i = length.partition_point(|&l| l < s).clamp(1, line.len() - 1);
            let span = length[i] - length[i - 1];
            let t = if span > 0.0 {
                (s - length[i - 1]) / span
            } else {
                0.0
            };
            line[i - 1] + (line[i] - line[i - 1]) * t
        })
        .collect()
}

const PANEL: usize = 420;
const RANGE: [f64; 2] = [-0.3, 0.3];

fn points(uv: &[C64]) -> Vec<[f64; 2]> {
    uv.iter().map(|z| [z.re, z.im]).collect()
}

fn on_patch(prepared: &Prepared, values: &[f64]) -> Vec<f64> {
    prepared.original.iter().map(|&v| values[v]).collect()
}

fn draw_curves(img: &mut Image, view: &View2, prepared: &Prepared, uv: &[C64], colour: [u8; 3]) {
    for c in &prepared.curves {
        let line: Vec<[f64; 2]> = c.vertices.iter().map(|&v| [uv[v].re, uv[v].im]).collect();
        draw_polyline(img, view, &line, colour, 2.0);
    }
}

/// The fixed hemisphere's disk coloured by `values` (per surface vertex), with its curves.
fn disk_panel(fixed: &Prepared, uv: &[C64], values: &[f64]) -> (Image, View2) {
    let p = points(uv);
    let view = View2::fit(&p, PANEL, PANEL, 0.02);
    let mut img = Image::new(PANEL, PANEL, WHITE);
    let values = on_patch(fixed, values);
    draw_scalar_field(
        &mut img,
        &view,
        &fixed.faces,
        &p,
        &values,
        RANGE,
        Colormap::CoolWarm,
    );
    draw_curves(&mut img, &view, fixed, uv, BLACK);
    (img, view)
}

fn panel_of_fixed(fixed: &Prepared, uv: &[C64], data: &[f64]) -> Image {
    let (img, _) = disk_panel(fixed, uv, data);
    titled(&img, "fixed: its curvature, its curves", BLACK, WHITE, 1)
}

fn panel(
    fixed: &Prepared,
    fixed_uv: &[C64],
    carried: &[f64],
    moving: &Prepared,
    moving_uv: &[C64],
    a: &Alignment,
) -> Image {
    let (mut img, view) = disk_panel(fixed, fixed_uv, carried);
    draw_curves(&mut img, &view, moving, moving_uv, [255, 200, 0]);
    titled(
        &img,
        &format!(
            "{} maps: moving curvature; r = {:.3}, curves {:.3} apart",
            a.maps, a.data_correlation, a.mean_curve_distance
        ),
        BLACK,
        WHITE,
        1,
    )
}

fn figure(reference: Image, panels: Vec<Image>) -> Image {
    let mut row = vec![reference];
    row.extend(panels);
    let bar = colorbar(
        3 * PANEL,
        60,
        RANGE,
        Colormap::CoolWarm,
        "mean curvature (1/mm)",
    );
    titled(
        &vstack(&[hstack(&row, 8, WHITE), bar], 8, WHITE),
        "moving hemisphere registered to the fixed one through the disk; black: fixed curves, yellow: moving",
        BLACK,
        WHITE,
        1,
    )
}
