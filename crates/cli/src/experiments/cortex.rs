//! The main job (paper §5.4): a cortical hemisphere and its landmark curves in, a global
//! landmark-matching parameterization of the disk out, by stitching local solutions.

use super::subdivision::Subdivision;
use crate::config::{CortexJob, CurveSource, CurveTarget, MedialWall, Mode};
use crate::{progress, shown, summary};
use anyhow::{bail, Context, Result};
use bhf_io::{DataArray, MeshData};
use bhf_landmarks::{
    check_curves, cut_to_disk, flatten_to_disk, target_positions, trace_curve, Curve, Patch,
};
use bhf_mesh::{differentials, map_quality, C64};
use bhf_render::{draw_polyline, draw_scalar_field, titled, Colormap, Image, View2, BLACK, WHITE};
use bhf_stitch::{assemble, plan, solve_units, Subproblem, Unit};
use serde::Serialize;
use std::path::Path;
use std::time::Instant;

#[derive(Debug, Serialize)]
struct Quality {
    mean_abs_mu: f64,
    max_abs_mu: f64,
    flipped_faces: usize,
}

#[derive(Debug, Serialize)]
struct SubproblemSummary {
    id: usize,
    curves: Vec<String>,
    region_faces: usize,
    landmark_max_error: f64,
    /// Of the local map on its region, relative to the surface.
    mean_abs_mu: f64,
    max_abs_mu: f64,
    flipped_faces: usize,
    repair_rounds: usize,
    seconds: f64,
}

#[derive(Debug, Serialize)]
struct Summary {
    job: &'static str,
    mode: Mode,
    surface: String,
    vertices: usize,
    faces: usize,
    medial_wall_vertices: usize,
    flattening: Quality,
    flattening_seconds: f64,
    curves: usize,
    landmark_vertices: usize,
    subproblems: Vec<SubproblemSummary>,
    inpaint_iterations: usize,
    gap_vertices: usize,
    landmark_max_error: f64,
    flipped_faces: usize,
    mean_abs_mu: f64,
    max_abs_mu: f64,
    seconds: f64,
    outputs: Vec<String>,
}

pub fn run(job: &CortexJob) -> Result<()> {
    let clock = Instant::now();
    let mut surface = bhf_io::read_surface(&job.surface)?;
    let coarse_count = surface.points.len();
    let subdivision = Subdivision::apply(job.subdivide, &job.surface, &mut surface)?;
    let remove = subdivision.flags(medial_wall(job, coarse_count)?);
    let patch = cut_to_disk(&surface.points, &surface.triangles, &remove)
        .with_context(|| format!("{}: cannot cut the surface to a disk", shown(&job.surface)))?;
    let flat_clock = Instant::now();
    let flat = flatten_to_disk(&patch.mesh)
        .with_context(|| format!("{}: cannot flatten", shown(&job.surface)))?;
    let flattening_seconds = flat_clock.elapsed().as_secs_f64();
    tracing::info!(
        "flattened {} vertices onto the disk: mean |mu| {:.4}, max |mu| {:.3}, {} flipped, {:.3} s",
        patch.mesh.num_vertices(),
        flat.quality.mean_abs_mu,
        flat.quality.max_abs_mu,
        flat.quality.flipped_faces,
        flattening_seconds
    );
    let uv = flat.uv.clone();
    let sulc = subdivision.values(read_array(&job.sulc, coarse_count)?);
    let depth = patch_values(&patch, &sulc);
    let curves = read_curves(job, &patch, &depth)?;
    check_curves(&patch.mesh, &curves).with_context(|| "the landmark curves".to_string())?;
    let targets: Vec<Vec<C64>> = job
        .curves
        .iter()
        .zip(&curves)
        .map(|(spec, curve)| {
            let polyline = match &spec.target {
                CurveTarget::Straighten => vec![
                    uv[curve.vertices[0]],
                    uv[*curve.vertices.last().expect("≥ 2")],
                ],
                CurveTarget::Polyline(points) => {
                    points.iter().map(|&[x, y]| C64::new(x, y)).collect()
                }
            };
            target_positions(&patch.mesh, curve, &polyline)
        })
        .collect();
    let subproblems = match job.mode {
        Mode::Single => vec![Subproblem {
            id: 0,
            curves: (0..curves.len()).collect(),
            region_faces: (0..patch.mesh.num_faces()).collect(),
        }],
        Mode::Stitched => {
            plan(
                &patch.mesh,
                &uv,
                &curves,
                job.groups.as_deref(),
                job.region_radius,
            )?
            .subproblems
        }
    };
    let units: Vec<Unit> = subproblems
        .iter()
        .map(|s| Unit {
            id: s.id,
            region_faces: s.region_faces.clone(),
            landmarks: s
                .curves
                .iter()
                .flat_map(|&c| {
                    curves[c]
                        .vertices
                        .iter()
                        .zip(&targets[c])
                        .map(|(&v, z)| (v, [z.re, z.im]))
                })
                .collect(),
        })
        .collect();
    let bar = progress::iteration_bar(units.len(), "subproblems");
    let solutions = solve_units(&patch.mesh, &uv, &units, |s| {
        bar.inc(1);
        bar.set_message(format!("subproblem {} done in {:.2} s", s.id, s.seconds));
    })?;
    bar.finish_and_clear();
    let assembly = assemble(&uv, patch.mesh.faces(), &solutions, &job.options, |_| {})?;
    let map = assembly.map;
    let quality = map_quality(&patch.mesh, &map);
    if quality.flipped_faces > 0 {
        bail!(
            "internal error: the global map folds {} faces; nothing written",
            quality.flipped_faces
        );
    }
    let landmark_max_error = units
        .iter()
        .flat_map(|u| u.landmarks.iter())
        .map(|&(v, [x, y])| (map[v] - C64::new(x, y)).norm())
        .fold(0.0, f64::max);

    let dir = &job.output_dir;
    std::fs::create_dir_all(dir)
        .with_context(|| format!("{}: cannot create the output folder", shown(dir)))?;
    let subproblem_of: Vec<f64> = assembly
        .subproblem
        .iter()
        .map(|s| s.map_or(-1.0, |id| id as f64))
        .collect();
    let mut landmark_of = vec![-1.0; map.len()];
    for (c, curve) in curves.iter().enumerate() {
        for &v in &curve.vertices {
            landmark_of[v] = c as f64;
        }
    }
    let shown_positions = display_positions(job, &patch, coarse_count, &subdivision)?;
    let outputs = write_outputs(
        dir,
        &patch,
        &shown_positions,
        &map,
        &depth,
        &subproblem_of,
        &landmark_of,
        &curves,
        &targets,
    )?;
    let s = Summary {
        job: "cortex",
        mode: job.mode,
        surface: shown(&job.surface),
        vertices: patch.mesh.num_vertices(),
        faces: patch.mesh.num_faces(),
        medial_wall_vertices: surface.points.len() - patch.mesh.num_vertices(),
        flattening: Quality {
            mean_abs_mu: flat.quality.mean_abs_mu,
            max_abs_mu: flat.quality.max_abs_mu,
            flipped_faces: flat.quality.flipped_faces,
        },
        flattening_seconds,
        curves: curves.len(),
        landmark_vertices: units.iter().map(|u| u.landmarks.len()).sum(),
        subproblems: solutions
            .iter()
            .zip(&subproblems)
            .map(|(sol, sub)| {
                let [mean_abs_mu, max_abs_mu] = region_mu(&patch, &uv, sol, &sub.region_faces);
                SubproblemSummary {
                    id: sol.id,
                    curves: sub.curves.iter().map(|&c| curves[c].name.clone()).collect(),
                    region_faces: sub.region_faces.len(),
                    landmark_max_error: sol.landmark_max_error,
                    mean_abs_mu,
                    max_abs_mu,
                    flipped_faces: sol.flipped_faces,
                    repair_rounds: sol.repair_rounds,
                    seconds: sol.seconds,
                }
            })
            .collect(),
        inpaint_iterations: assembly.inpainting.as_ref().map_or(0, |r| r.history.len()),
        gap_vertices: assembly.subproblem.iter().filter(|s| s.is_none()).count(),
        landmark_max_error,
        flipped_faces: quality.flipped_faces,
        mean_abs_mu: quality.mean_abs_mu,
        max_abs_mu: quality.max_abs_mu,
        seconds: clock.elapsed().as_secs_f64(),
        outputs,
    };
    summary::emit(&s, Some(&dir.join("summary.json")))
}

/// Area-weighted mean and max `|μ|` of a local solution over its region's faces.
fn region_mu(
    patch: &Patch,
    uv: &[C64],
    solution: &bhf_stitch::LocalSolution,
    faces: &[usize],
) -> [f64; 2] {
    let mut map = uv.to_vec();
    for &(v, [x, y]) in &solution.values {
        map[v] = C64::new(x, y);
    }
    let d = differentials(&patch.mesh, &map);
    let (mut sum, mut area, mut max) = (0.0, 0.0, 0.0f64);
    for &t in faces {
        let (m, a) = (d[t].mu().norm(), patch.mesh.face_areas()[t]);
        sum += a * m;
        area += a;
        max = max.max(m);
    }
    [sum / area, max]
}

/// The 3D positions `surface.vtp` shows: the display surface's, or the computation surface's.
fn display_positions(
    job: &CortexJob,
    patch: &Patch,
    count: usize,
    subdivision: &Subdivision,
) -> Result<Vec<[f64; 3]>> {
    let Some(path) = &job.display_surface else {
        return Ok(patch.mesh.positions().to_vec());
    };
    let display = bhf_io::read_surface(path)?;
    if display.points.len() != count {
        bail!(
            "{}: {} vertices, but the surface has {count}; it must be the same hemisphere",
            shown(path),
            display.points.len()
        );
    }
    let points = subdivision.points(display.points);
    Ok(patch.original.iter().map(|&v| points[v]).collect())
}

/// The one per-vertex array of `path`, which must have `count` values.
fn read_array(path: &Path, count: usize) -> Result<Vec<f64>> {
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
fn medial_wall(job: &CortexJob, count: usize) -> Result<Vec<bool>> {
    let (path, is_wall): (&Path, fn(f64) -> bool) = match &job.medial_wall {
        MedialWall::Thickness(path) => (path, |t| t == 0.0),
        MedialWall::Mask(path) => (path, |m| m != 0.0),
    };
    Ok(read_array(path, count)?.into_iter().map(is_wall).collect())
}

/// Surface values (`V_surface`) on the patch's vertices.
fn patch_values(patch: &Patch, values: &[f64]) -> Vec<f64> {
    patch.original.iter().map(|&v| values[v]).collect()
}

/// The curves as patch vertex paths, from surface vertex ids.
fn read_curves(job: &CortexJob, patch: &Patch, depth: &[f64]) -> Result<Vec<Curve>> {
    if job.curves.is_empty() {
        bail!("the config lists no landmark curves");
    }
    job.curves
        .iter()
        .map(|spec| {
            let to_patch = |v: usize| -> Result<usize> {
                match patch.local.get(v) {
                    None => bail!(
                        "curve {}: vertex id {v} is out of range (the surface has {} vertices)",
                        spec.name,
                        patch.local.len()
                    ),
                    Some(None) => bail!(
                        "curve {}: vertex {v} was cut away with the medial wall",
                        spec.name
                    ),
                    Some(Some(local)) => Ok(*local),
                }
            };
            match &spec.source {
                CurveSource::Trace([a, b]) => Ok(trace_curve(
                    &patch.mesh,
                    depth,
                    to_patch(*a)?,
                    to_patch(*b)?,
                    &spec.name,
                )?),
                CurveSource::Vertices(ids) => Ok(Curve {
                    name: spec.name.clone(),
                    vertices: ids.iter().map(|&v| to_patch(v)).collect::<Result<_>>()?,
                }),
                CurveSource::File(path) => {
                    let ids = read_curve_file(path)?;
                    Ok(Curve {
                        name: spec.name.clone(),
                        vertices: ids.iter().map(|&v| to_patch(v)).collect::<Result<_>>()?,
                    })
                }
            }
        })
        .collect()
}

/// Ordered vertex ids from a FreeSurfer `.label`, a `.json` array or a `.csv`/text list.
fn read_curve_file(path: &Path) -> Result<Vec<usize>> {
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

#[allow(clippy::too_many_arguments)]
fn write_outputs(
    dir: &Path,
    patch: &Patch,
    positions: &[[f64; 3]],
    map: &[C64],
    depth: &[f64],
    subproblem: &[f64],
    landmark: &[f64],
    curves: &[Curve],
    targets: &[Vec<C64>],
) -> Result<Vec<String>> {
    let mesh = &patch.mesh;
    let d = differentials(mesh, map);
    let uv_flat: Vec<f64> = map.iter().flat_map(|z| [z.re, z.im]).collect();
    let point_data = vec![
        DataArray::new("uv", 2, uv_flat),
        DataArray::new("subproblem", 1, subproblem.to_vec()),
        DataArray::new("landmark", 1, landmark.to_vec()),
        DataArray::new("sulc", 1, depth.to_vec()),
        DataArray::new(
            "surface_vertex",
            1,
            patch.original.iter().map(|&v| v as f64).collect(),
        ),
    ];
    let cell_data = vec![
        DataArray::new("abs_mu", 1, d.iter().map(|x| x.mu().norm()).collect()),
        DataArray::new("jacobian", 1, d.iter().map(|x| x.jacobian()).collect()),
    ];
    let surface = MeshData {
        points: positions.to_vec(),
        triangles: mesh.faces().to_vec(),
        point_data: point_data.clone(),
        cell_data: cell_data.clone(),
        tcoords: Some("uv".into()),
        ..Default::default()
    };
    bhf_io::write_mesh(&dir.join("surface.vtp"), &surface)?;
    let flat_points: Vec<[f64; 3]> = map.iter().map(|z| [z.re, z.im, 0.0]).collect();
    let flat = MeshData {
        points: flat_points.clone(),
        point_data,
        cell_data,
        tcoords: Some("uv".into()),
        ..surface.clone()
    };
    bhf_io::write_mesh(&dir.join("flat.vtp"), &flat)?;
    bhf_io::write_gifti_surface(
        &dir.join("flat.gii"),
        &flat_points,
        mesh.faces(),
        &[DataArray::new("sulc", 1, depth.to_vec())],
    )?;
    // The curves where the map sends them, and their targets, as polylines of the flat domain.
    let mut points = Vec::new();
    let mut lines = Vec::new();
    let mut kind = Vec::new();
    for (curve, target) in curves.iter().zip(targets) {
        for (line, is_target) in [
            (
                curve.vertices.iter().map(|&v| map[v]).collect::<Vec<_>>(),
                0.0,
            ),
            (target.clone(), 1.0),
        ] {
            let start = points.len();
            points.extend(line.iter().map(|z| [z.re, z.im, 0.0]));
            kind.extend(std::iter::repeat_n(is_target, line.len()));
            lines.push((start..points.len()).collect());
        }
    }
    let landmarks = MeshData {
        points,
        lines,
        point_data: vec![DataArray::new("is_target", 1, kind)],
        ..Default::default()
    };
    bhf_io::write_mesh(&dir.join("landmarks.vtp"), &landmarks)?;
    bhf_io::write_atomic(
        &dir.join("flat.png"),
        &figure(mesh.faces(), map, depth, curves, targets).to_png(),
    )?;
    Ok([
        "surface.vtp",
        "flat.vtp",
        "landmarks.vtp",
        "flat.gii",
        "flat.png",
        "summary.json",
    ]
    .iter()
    .map(|f| shown(&dir.join(f)))
    .collect())
}

/// The flat map coloured by sulcal depth, each curve (black) and its target (yellow).
fn figure(
    faces: &[[usize; 3]],
    map: &[C64],
    depth: &[f64],
    curves: &[Curve],
    targets: &[Vec<C64>],
) -> Image {
    let points: Vec<[f64; 2]> = map.iter().map(|z| [z.re, z.im]).collect();
    let view = View2::fit(&points, 900, 900, 0.02);
    let mut img = Image::new(900, 900, WHITE);
    draw_scalar_field(
        &mut img,
        &view,
        faces,
        &points,
        depth,
        [-1.5, 1.5],
        Colormap::CoolWarm,
    );
    for (curve, target) in curves.iter().zip(targets) {
        let t: Vec<[f64; 2]> = target.iter().map(|z| [z.re, z.im]).collect();
        draw_polyline(&mut img, &view, &t, [255, 220, 0], 4.0);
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

#[cfg(test)]
mod tests {
    use super::read_curve_file;

    #[test]
    fn curve_files_in_every_format_give_the_ordered_ids() {
        let dir = tempfile::tempdir().unwrap();
        let write = |name: &str, text: &str| {
            let path = dir.path().join(name);
            std::fs::write(&path, text).unwrap();
            path
        };
        let expected = vec![12, 7, 30];
        assert_eq!(
            read_curve_file(&write("c.json", "[12, 7, 30]")).unwrap(),
            expected
        );
        assert_eq!(
            read_curve_file(&write("c.csv", "12,7\n30\n")).unwrap(),
            expected
        );
        let label = "#!ascii label\n3\n12 0.0 0.0 0.0 0.0\n7 1.0 0.0 0.0 0.0\n30 2.0 0.0 0.0 0.0\n";
        assert_eq!(read_curve_file(&write("c.label", label)).unwrap(), expected);
        let err = read_curve_file(&write("bad.csv", "12, x"))
            .unwrap_err()
            .to_string();
        assert!(err.contains("bad.csv") && err.contains("'x'"), "{err}");
    }
}
