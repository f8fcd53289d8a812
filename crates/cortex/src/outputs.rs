//! The main job's files: the map on the surface and on the disk (VTK, GIFTI), the curves and
//! their targets, a figure, and the summary.

use crate::assemble::Outcome;
use crate::inputs::shown;
use crate::prepare::Prepared;
use anyhow::{Context, Result};
use bhf_io::{DataArray, MeshData, OutputSet};
use bhf_mesh::{differentials, C64};
use bhf_render::{draw_polyline, draw_scalar_field, titled, Colormap, Image, View2, BLACK, WHITE};
use std::path::Path;

/// The files [`write_outputs`] writes into the output folder, the summary last.
pub const OUTPUTS: [&str; 6] = [
    "surface.vtp",
    "flat.vtp",
    "landmarks.vtp",
    "flat.gii",
    "flat.png",
    "summary.json",
];

/// Stages every output but the summary for `dir` in `outputs`; returns the final paths of all
/// of them.
pub fn write_outputs(
    outputs: &mut OutputSet,
    dir: &Path,
    prepared: &Prepared,
    outcome: &Outcome,
) -> Result<Vec<String>> {
    let mut put = |name: &str| outputs.stage(&dir.join(name));
    let map = &outcome.map;
    let mesh = prepared.mesh()?;
    let d = differentials(&mesh, map);
    let subproblem: Vec<f64> = outcome
        .subproblem
        .iter()
        .map(|s| s.map_or(-1.0, |id| id as f64))
        .collect();
    let mut landmark = vec![-1.0; map.len()];
    for (c, curve) in prepared.curves.iter().enumerate() {
        for &v in &curve.vertices {
            landmark[v] = c as f64;
        }
    }
    let uv_flat: Vec<f64> = map.iter().flat_map(|z| [z.re, z.im]).collect();
    let flattening: Vec<f64> = prepared.uv.iter().flatten().copied().collect();
    let point_data = vec![
        DataArray::new("uv", 2, uv_flat),
        DataArray::new("flattening", 2, flattening),
        DataArray::new("subproblem", 1, subproblem),
        DataArray::new("landmark", 1, landmark),
        DataArray::new("sulc", 1, prepared.sulc.clone()),
        DataArray::new(
            "surface_vertex",
            1,
            prepared.original.iter().map(|&v| v as f64).collect(),
        ),
    ];
    let cell_data = vec![
        DataArray::new("abs_mu", 1, d.iter().map(|x| x.mu().norm()).collect()),
        DataArray::new("jacobian", 1, d.iter().map(|x| x.jacobian()).collect()),
    ];
    let display = prepared
        .surface(prepared.display)
        .context("the display surface")?;
    let surface = MeshData {
        points: display.to_vec(),
        triangles: prepared.faces.clone(),
        point_data: point_data.clone(),
        cell_data: cell_data.clone(),
        tcoords: Some("uv".into()),
        ..Default::default()
    };
    bhf_io::write_mesh(&put("surface.vtp")?, &surface)?;
    let flat_points: Vec<[f64; 3]> = map.iter().map(|z| [z.re, z.im, 0.0]).collect();
    let flat = MeshData {
        points: flat_points.clone(),
        point_data,
        cell_data,
        tcoords: Some("uv".into()),
        ..surface.clone()
    };
    bhf_io::write_mesh(&put("flat.vtp")?, &flat)?;
    bhf_io::write_gifti_surface(
        &put("flat.gii")?,
        &flat_points,
        &prepared.faces,
        &[DataArray::new("sulc", 1, prepared.sulc.clone())],
    )?;
    bhf_io::write_mesh(&put("landmarks.vtp")?, &landmarks(prepared, map))?;
    bhf_io::write_atomic(&put("flat.png")?, &figure(prepared, map).to_png())?;
    Ok(OUTPUTS.iter().map(|f| shown(&dir.join(f))).collect())
}

/// The curves where the map sends them, and their targets, as polylines of the flat domain.
fn landmarks(prepared: &Prepared, map: &[C64]) -> MeshData {
    let mut points = Vec::new();
    let mut lines = Vec::new();
    let mut kind = Vec::new();
    for curve in &prepared.curves {
        let placed: Vec<[f64; 3]> = curve
            .vertices
            .iter()
            .map(|&v| [map[v].re, map[v].im, 0.0])
            .collect();
        let targets: Vec<[f64; 3]> = curve.targets.iter().map(|&[x, y]| [x, y, 0.0]).collect();
        for (line, is_target) in [(placed, 0.0), (targets, 1.0)] {
            let start = points.len();
            points.extend(line.iter().copied());
            kind.extend(std::iter::repeat_n(is_target, line.len()));
            lines.push((start..points.len()).collect());
        }
    }
    MeshData {
        points,
        lines,
        point_data: vec![DataArray::new("is_target", 1, kind)],
        ..Default::default()
    }
}

/// The flat map coloured by sulcal depth, each curve (black) and its target (yellow).
fn figure(prepared: &Prepared, map: &[C64]) -> Image {
    let points: Vec<[f64; 2]> = map.iter().map(|z| [z.re, z.im]).collect();
    let view = View2::fit(&points, 900, 900, 0.02);
    let mut img = Image::new(900, 900, WHITE);
    draw_scalar_field(
        &mut img,
        &view,
        &prepared.faces,
        &points,
        &prepared.sulc,
        [-1.5, 1.5],
        Colormap::CoolWarm,
    );
    for curve in &prepared.curves {
        draw_polyline(&mut img, &view, &curve.targets, [255, 220, 0], 4.0);
        let c: Vec<[f64; 2]> = curve.vertices.iter().map(|&v| points[v]).collect();
        draw_polyline(&mut img, &view, &c, BLACK, 1.5);
    }
    titled(
        &img,
        "flat map, sulcal depth (red deep); landmark curves (black) on their targets (yellow)",
        BLACK,
        WHITE,
        2,
    )
}
