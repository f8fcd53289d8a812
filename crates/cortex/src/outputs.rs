//! The main job's files: the map on the surface and on the disk (VTK), the curves and their
//! targets in the disk and on the surface (VTK), the map on the full hemisphere (GIFTI), two
//! figures, and the summary.

use crate::assemble::{Distortion, Outcome};
use crate::inputs::shown;
use crate::job::{Hemi, SurfaceKind};
use crate::prepare::Prepared;
use crate::qa::{flat_figure, qa_figure};
use crate::resample::{resample_each, DiskMap};
use crate::targets::{seen_as, TemplateDisk};
use anyhow::{Context, Result};
use bhf_io::{DataArray, MeshData, OutputSet, StringArray};
use bhf_mesh::{differentials, Differential, TriMesh, C64};
use rayon::prelude::*;
use std::path::{Path, PathBuf};

/// The files [`write_outputs`] writes into the output folder, the summary last.
pub const OUTPUTS: [&str; 14] = [
    "surface.vtp",
    "flat.vtp",
    "landmarks.vtp",
    "landmarks_3d.vtp",
    "flat.surf.gii",
    "flat_u.func.gii",
    "flat_v.func.gii",
    "flat_abs_mu.func.gii",
    "cortex.shape.gii",
    "subproblems.label.gii",
    "curves.label.gii",
    "flat.png",
    "qa.png",
    "summary.json",
];

/// The file name of the output `file` (one of [`OUTPUTS`]): as it is, or, for a BIDS
/// participant `label`, its BIDS-derivatives name (`sub-01_hemi-L_space-disk_flat.surf.gii`;
/// `space-disk` on the files in disk coordinates; `hemi` is the subject's, mirrored or not).
pub fn output_name(file: &str, participant: Option<&str>, hemi: Option<Hemi>) -> String {
    let Some(label) = participant else {
        return file.to_string();
    };
    let side = match hemi {
        Some(Hemi::Rh) => "_hemi-R",
        Some(Hemi::Lh) => "_hemi-L",
        None => "",
    };
    let rest = match file {
        "surface.vtp" => "surface.vtp",
        "flat.vtp" => "space-disk_flat.vtp",
        "landmarks.vtp" => "space-disk_landmarks.vtp",
        "landmarks_3d.vtp" => "landmarks.vtp",
        "flat.surf.gii" => "space-disk_flat.surf.gii",
        "flat_u.func.gii" => "space-disk_desc-u_flat.func.gii",
        "flat_v.func.gii" => "space-disk_desc-v_flat.func.gii",
        "flat_abs_mu.func.gii" => "space-disk_desc-absmu_flat.func.gii",
        "cortex.shape.gii" => "desc-cortex_mask.shape.gii",
        "subproblems.label.gii" => "desc-subproblems_dseg.label.gii",
        "curves.label.gii" => "desc-curves_dseg.label.gii",
        "flat.png" => "space-disk_flat.png",
        other => other,
    };
    format!("sub-{label}{side}_{rest}")
}

/// The files a job writes: [`OUTPUTS`], and with a template disk of shared targets named
/// `space`, the sulcal depth and each of `measures` at the template's vertices
/// (`space-<space>_sulc.shape.gii`, `space-<space>_<measure>.shape.gii`) and each of
/// `surfaces` on the template's vertices and triangles (`space-<space>_white.surf.gii`, …),
/// before the summary.
pub fn output_files(
    space: Option<&str>,
    measures: &[String],
    surfaces: &[SurfaceKind],
) -> Vec<String> {
    let mut files: Vec<String> = OUTPUTS.iter().map(|f| f.to_string()).collect();
    if let Some(space) = space {
        let summary = files.pop().expect("the summary is an output");
        files.extend(
            std::iter::once("sulc")
                .chain(measures.iter().map(String::as_str))
                .map(|name| format!("space-{space}_{name}.shape.gii")),
        );
        files.extend(
            surfaces
                .iter()
                .map(|kind| format!("space-{space}_{}.surf.gii", kind.name())),
        );
        files.push(summary);
    }
    files
}

/// The final paths of the outputs of `prepared` in `dir`, in the order of [`output_files`]
/// (the summary last).
pub fn output_paths(dir: &Path, prepared: &Prepared) -> Vec<PathBuf> {
    let participant = prepared.provenance.participant.as_deref();
    output_files(
        prepared.template.as_ref().map(|t| t.space.as_str()),
        &measure_names(prepared),
        &prepared.template_surfaces,
    )
    .iter()
    .map(|f| dir.join(output_name(f, participant, prepared.hemi)))
    .collect()
}

fn measure_names(prepared: &Prepared) -> Vec<String> {
    prepared.measures.iter().map(|(n, _)| n.clone()).collect()
}

/// Stages every output but the summary for `dir` in `outputs`; returns the final paths of all
/// of them. `mesh` is [`Prepared::mesh`].
pub fn write_outputs(
    outputs: &mut OutputSet,
    dir: &Path,
    prepared: &Prepared,
    mesh: &TriMesh,
    outcome: &Outcome,
    distortion: &Distortion,
) -> Result<Vec<String>> {
    let finals = output_paths(dir, prepared);
    let mut put = |k: usize| outputs.stage(&finals[k]);
    let paths = Staged {
        surface: put(0)?,
        flat: put(1)?,
        landmarks: put(2)?,
        landmarks_3d: put(3)?,
        gifti_surface: put(4)?,
        gifti_data: [put(5)?, put(6)?, put(7)?, put(8)?],
        subproblem_labels: put(9)?,
        curve_labels: put(10)?,
        flat_png: put(11)?,
        qa_png: put(12)?,
        template_maps: match prepared.template {
            Some(_) => (13..13 + 1 + prepared.measures.len())
                .map(&mut put)
                .collect::<Result<_, _>>()?,
            None => Vec::new(),
        },
        template_surfaces: match prepared.template {
            Some(_) => {
                let first = 14 + prepared.measures.len();
                prepared
                    .template_surfaces
                    .iter()
                    .enumerate()
                    .map(|(k, &kind)| Ok((kind, put(first + k)?)))
                    .collect::<Result<_>>()?
            }
            None => Vec::new(),
        },
    };
    let map = &outcome.map;
    let d = differentials(mesh, map);
    let fields = Fields::new(prepared, outcome, &d, mesh.face_areas());
    // The QA page and the other outputs are independent: drawn and encoded side by side (the
    // page takes about as long as all the rest).
    let (files, page) = rayon::join(
        || -> Result<()> {
            let (meshes, figure) = rayon::join(
                || write_mesh_files(&paths, prepared, map, &d, &fields),
                || {
                    bhf_io::write_atomic(
                        &paths.flat_png,
                        &flat_figure(prepared, mesh, map).to_png(),
                    )
                },
            );
            meshes?;
            figure?;
            match &prepared.template {
                Some(template) => write_template_maps(&paths, prepared, map, template),
                None => Ok(()),
            }
        },
        || -> Result<()> {
            let qa = qa_figure(
                prepared,
                mesh,
                outcome,
                distortion,
                &fields.abs_mu,
                &fields.log_area,
            );
            bhf_io::write_atomic(&paths.qa_png, &qa.to_png())?;
            Ok(())
        },
    );
    files?;
    page?;
    Ok(finals.iter().map(|p| shown(p)).collect())
}

/// Where each output is staged.
struct Staged {
    surface: PathBuf,
    flat: PathBuf,
    landmarks: PathBuf,
    landmarks_3d: PathBuf,
    gifti_surface: PathBuf,
    /// `u`, `v`, `abs_mu`, the cortex mask: one measure a file.
    gifti_data: [PathBuf; 4],
    subproblem_labels: PathBuf,
    curve_labels: PathBuf,
    flat_png: PathBuf,
    qa_png: PathBuf,
    /// With a template disk: the sulcal depth and each measure at the template's vertices…
    template_maps: Vec<PathBuf>,
    /// … and the anatomical surfaces on the template's vertices and triangles.
    template_surfaces: Vec<(SurfaceKind, PathBuf)>,
}

/// The VTK and GIFTI files of the map and its curves.
fn write_mesh_files(
    paths: &Staged,
    prepared: &Prepared,
    map: &[C64],
    d: &[Differential],
    fields: &Fields,
) -> Result<()> {
    let display = prepared
        .surface(prepared.display)
        .context("the display surface")?;
    let surface = MeshData {
        points: display.to_vec(),
        triangles: prepared.faces.clone(),
        point_data: fields.point_data(prepared, map),
        cell_data: fields.cell_data(d),
        tcoords: Some("tcoords".into()),
        ..Default::default()
    };
    // The two meshes are encoded side by side (each takes a tenth of a second at native
    // size), at the cost of a copy of the arrays they share.
    let flat = MeshData {
        points: map.iter().map(|z| [z.re, z.im, 0.0]).collect(),
        triangles: surface.triangles.clone(),
        point_data: surface.point_data.clone(),
        cell_data: surface.cell_data.clone(),
        tcoords: surface.tcoords.clone(),
        ..Default::default()
    };
    let names = [StringArray {
        name: "curve_names".into(),
        values: prepared.curves.iter().map(|c| c.name.clone()).collect(),
    }];
    let (meshes, (curves, full)) = rayon::join(
        || {
            let (surface, flat) = rayon::join(
                || bhf_io::write_mesh(&paths.surface, &surface),
                || bhf_io::write_mesh(&paths.flat, &flat),
            );
            surface.and(flat)
        },
        || {
            rayon::join(
                || {
                    bhf_io::write_mesh_with_field_data(
                        &paths.landmarks,
                        &flat_landmarks(prepared, map),
                        &names,
                    )?;
                    bhf_io::write_mesh_with_field_data(
                        &paths.landmarks_3d,
                        &surface_landmarks(prepared, display),
                        &names,
                    )
                },
                || {
                    write_full_surface(
                        &paths.gifti_surface,
                        &paths.gifti_data,
                        prepared,
                        map,
                        fields,
                    )?;
                    write_labels(paths, prepared, fields)
                },
            )
        },
    );
    meshes?;
    curves?;
    full
}

/// The per-vertex and per-face quantities every output shares.
struct Fields {
    /// Subproblem region of each vertex and curve of each curve vertex, -1 for none.
    subproblem: Vec<i32>,
    landmark: Vec<i32>,
    abs_mu: Vec<f64>,
    /// ln of the face's area ratio over the whole map's (0 where the map keeps relative area).
    log_area: Vec<f64>,
}

impl Fields {
    fn new(prepared: &Prepared, outcome: &Outcome, d: &[Differential], areas: &[f64]) -> Self {
        let subproblem = outcome
            .subproblem
            .iter()
            .map(|s| s.map_or(-1, |id| id as i32))
            .collect();
        let mut landmark = vec![-1; outcome.map.len()];
        for (c, curve) in prepared.curves.iter().enumerate() {
            for &v in &curve.vertices {
                landmark[v] = c as i32;
            }
        }
        // A value per face for each of the 300,000 faces of a native-resolution map: split
        // between threads, as everything after them waits on them.
        let (abs_mu, log_area) = rayon::join(
            || d.par_iter().map(|x| x.mu().norm()).collect(),
            || log_area_ratios(d, areas),
        );
        Fields {
            subproblem,
            landmark,
            abs_mu,
            log_area,
        }
    }

    /// The README's conventions: `f` the map's values, `uv` the disk coordinates and
    /// `tcoords` the same in [0, 1]² (what VTK textures expect), ids as Int32.
    fn point_data(&self, prepared: &Prepared, map: &[C64]) -> Vec<DataArray> {
        let flat = |f: &dyn Fn(&C64) -> [f64; 2]| map.iter().flat_map(f).collect::<Vec<f64>>();
        let surface_vertex: Vec<i32> = prepared.original.iter().map(|&v| v as i32).collect();
        vec![
            DataArray::new("f", 3, map.iter().flat_map(|z| [z.re, z.im, 0.0]).collect()),
            DataArray::new("uv", 2, flat(&|z| [z.re, z.im])),
            DataArray::new(
                "tcoords",
                2,
                flat(&|z| [0.5 * (z.re + 1.0), 0.5 * (z.im + 1.0)]),
            ),
            DataArray::new(
                "flattening",
                2,
                prepared.uv.iter().flatten().copied().collect(),
            ),
            DataArray::int32("subproblem", 1, &self.subproblem),
            DataArray::int32("landmark", 1, &self.landmark),
            DataArray::new("sulc", 1, prepared.sulc.clone()),
            DataArray::int32("surface_vertex", 1, &surface_vertex),
        ]
    }

    fn cell_data(&self, d: &[Differential]) -> Vec<DataArray> {
        vec![
            DataArray::new(
                "mu",
                2,
                d.iter().flat_map(|x| [x.mu().re, x.mu().im]).collect(),
            ),
            DataArray::new("abs_mu", 1, self.abs_mu.clone()),
            DataArray::new("jacobian", 1, d.iter().map(|x| x.jacobian()).collect()),
            DataArray::new("log_area_ratio", 1, self.log_area.clone()),
        ]
    }
}

/// ln(J / (disk area / surface area)) per face: the area distortion the summary's
/// `mean_abs_log_area_ratio` averages.
fn log_area_ratios(d: &[Differential], areas: &[f64]) -> Vec<f64> {
    let source: f64 = areas.iter().sum();
    let image: f64 = areas.iter().zip(d).map(|(a, x)| a * x.jacobian()).sum();
    // The sums above stay serial: their rounding must not depend on the thread count.
    d.par_iter()
        .map(|x| (x.jacobian() * source / image).ln())
        .collect()
}

/// The curves where the map sends them and their targets, as polylines of the disk: the cell
/// array `curve_id` (index into the `curve_names` field data), the point array `is_target`.
fn flat_landmarks(prepared: &Prepared, map: &[C64]) -> MeshData {
    let lines = prepared.curves.iter().enumerate().flat_map(|(c, curve)| {
        let placed: Vec<[f64; 3]> = curve
            .vertices
            .iter()
            .map(|&v| [map[v].re, map[v].im, 0.0])
            .collect();
        let targets = curve.targets.iter().map(|&[x, y]| [x, y, 0.0]).collect();
        [(c, placed, 0), (c, targets, 1)]
    });
    polylines(lines)
}

/// Each curve on the display surface (where it lies on the brain), one polyline per curve.
fn surface_landmarks(prepared: &Prepared, display: &[[f64; 3]]) -> MeshData {
    let lines = prepared
        .curves
        .iter()
        .enumerate()
        .map(|(c, curve)| (c, curve.vertices.iter().map(|&v| display[v]).collect(), 0));
    let mut mesh = polylines(lines);
    mesh.point_data.clear();
    mesh
}

/// One polyline per `(curve, points, is_target)`.
fn polylines(lines: impl Iterator<Item = (usize, Vec<[f64; 3]>, i32)>) -> MeshData {
    let mut mesh = MeshData::default();
    let (mut curve_id, mut is_target) = (Vec::new(), Vec::new());
    for (curve, points, target) in lines {
        let start = mesh.points.len();
        is_target.extend(std::iter::repeat_n(target, points.len()));
        mesh.points.extend(points);
        mesh.lines.push((start..mesh.points.len()).collect());
        curve_id.push(curve as i32);
    }
    mesh.point_data = vec![DataArray::int32("is_target", 1, &is_target)];
    mesh.cell_data = vec![DataArray::int32("curve_id", 1, &curve_id)];
    mesh
}

/// `subproblems.label.gii` and `curves.label.gii` on every vertex of the surface the job ran
/// on: each subproblem's region (`subproblem K: its curves`) and each curve (by name, in the
/// figures' colours) keyed 1, 2, … in plan and config order, 0 elsewhere (`flattening`,
/// `none`) — what Workbench and nilearn show by name.
fn write_labels(paths: &Staged, prepared: &Prepared, fields: &Fields) -> Result<()> {
    let regions: Vec<String> = prepared
        .plan
        .subproblems
        .iter()
        .map(|s| {
            let names: Vec<&str> = s
                .curves
                .iter()
                .map(|&c| prepared.curves[c].name.as_str())
                .collect();
            format!("subproblem {}: {}", s.id, names.join(", "))
        })
        .collect();
    let curves: Vec<String> = prepared.curves.iter().map(|c| c.name.clone()).collect();
    write_label_file(
        &paths.subproblem_labels,
        prepared,
        "subproblems",
        &fields.subproblem,
        ("flattening", &regions),
    )?;
    write_label_file(
        &paths.curve_labels,
        prepared,
        "curves",
        &fields.landmark,
        ("none", &curves),
    )
}

/// One `.label.gii`: `ids` (per patch vertex, −1 for none) keyed one up, `names` for the keys
/// from 1, `none` for key 0 (also on the cut's vertices).
fn write_label_file(
    path: &Path,
    prepared: &Prepared,
    name: &str,
    ids: &[i32],
    (none, names): (&str, &[String]),
) -> Result<()> {
    let mut keys = vec![0; prepared.surface_vertices];
    for (i, &v) in prepared.original.iter().enumerate() {
        keys[v] = ids[i] + 1;
    }
    let mut labels = vec![bhf_io::GiftiLabel {
        key: 0,
        name: none.into(),
        rgba: [1.0, 1.0, 1.0, 0.0],
    }];
    for (k, label) in names.iter().enumerate() {
        let [r, g, b] = bhf_render::category_color(k).map(|x| f32::from(x) / 255.0);
        labels.push(bhf_io::GiftiLabel {
            key: k as i32 + 1,
            name: label.clone(),
            rgba: [r, g, b, 1.0],
        });
    }
    let meta = structure_meta(prepared);
    bhf_io::write_gifti_labels(path, name, &keys, &labels, &meta)?;
    Ok(())
}

/// The sulcal depth and each measure at the template's vertices, one file each (NaN off the
/// template's disk, on its medial wall), and each anatomical surface on the template's
/// vertices and triangles: each value taken where the template vertex's disk position falls
/// in this map's triangles. FreeSurfer users know this as resampling to the template through
/// `sphere.reg`, here through the landmark-consistent disk. The template's hemisphere is the
/// one this disk shows (a mirrored right one shows a left one).
fn write_template_maps(
    paths: &Staged,
    prepared: &Prepared,
    map: &[C64],
    template: &TemplateDisk,
) -> Result<()> {
    let from = DiskMap {
        uv: map.to_vec(),
        faces: prepared.faces.clone(),
        surface_vertex: prepared.original.clone(),
        surface_vertices: prepared.surface_vertices,
    };
    let to = DiskMap {
        uv: template.uv.iter().map(|&[x, y]| C64::new(x, y)).collect(),
        faces: template.faces.clone(),
        surface_vertex: template.surface_vertex.clone(),
        surface_vertices: template.surface_vertices,
    };
    let side = seen_as(prepared.hemi, prepared.mirror);
    let meta: Vec<(&str, &str)> = side
        .map(|h| ("AnatomicalStructurePrimary", structure_name(h)))
        .into_iter()
        .collect();
    let measures: Vec<(&str, &Vec<f64>)> = std::iter::once(("sulc", &prepared.sulc))
        .chain(prepared.measures.iter().map(|(n, v)| (n.as_str(), v)))
        .collect();
    let mut data: Vec<Vec<f64>> = measures
        .iter()
        .map(|(_, on_patch)| on_every_vertex(prepared, on_patch.iter().copied()))
        .collect();
    for (kind, _) in &paths.template_surfaces {
        let points = prepared
            .surface(*kind)
            .with_context(|| format!("the {} surface", kind.name()))?;
        data.extend((0..3).map(|k| on_every_vertex(prepared, points.iter().map(|p| p[k]))));
    }
    let data: Vec<&[f64]> = data.iter().map(Vec::as_slice).collect();
    let mut sampled = resample_each(&from, &to, &data)?;
    let coordinates: Vec<Vec<f64>> = sampled
        .split_off(measures.len())
        .into_iter()
        .map(|r| r.values)
        .collect();
    let surfaces = paths
        .template_surfaces
        .par_iter()
        .zip(coordinates.par_chunks(3));
    surfaces.try_for_each(|(&(kind, ref path), xyz)| {
        write_template_surface(path, kind, prepared, template, xyz)
    })?;
    paths
        .template_maps
        .par_iter()
        .zip(measures.par_iter().zip(sampled))
        .try_for_each(|(path, ((name, _), sampled))| -> Result<()> {
            bhf_io::write_gifti_data_with_metadata(
                path,
                &[DataArray::new(*name, 1, sampled.values)],
                template.surface_vertices,
                &meta,
            )?;
            Ok(())
        })
}

/// Values on the patch vertices placed on every surface vertex, NaN off the patch.
fn on_every_vertex(prepared: &Prepared, on_patch: impl Iterator<Item = f64>) -> Vec<f64> {
    let mut values = vec![f64::NAN; prepared.surface_vertices];
    for (&v, x) in prepared.original.iter().zip(on_patch) {
        values[v] = x;
    }
    values
}

/// A surface sampled at the template's vertices (`xyz`: x, y, z per template vertex) on the
/// template's triangles: the subject's own geometry (a mirrored right hemisphere mirrored
/// back, its triangles turned to face out) with the template's vertex ids. The template's
/// medial-wall vertices, in no triangle, sit at the centroid of the rest.
fn write_template_surface(
    path: &Path,
    kind: SurfaceKind,
    prepared: &Prepared,
    template: &TemplateDisk,
    xyz: &[Vec<f64>],
) -> Result<()> {
    let sign = if prepared.mirror { -1.0 } else { 1.0 };
    let mut points: Vec<[f64; 3]> = (0..template.surface_vertices)
        .map(|v| [sign * xyz[0][v], xyz[1][v], xyz[2][v]])
        .collect();
    let cortex = &template.surface_vertex;
    let centroid = cortex.iter().fold([0.0; 3], |c, &v| {
        [0, 1, 2].map(|k| c[k] + points[v][k] / cortex.len() as f64)
    });
    let mut on_cortex = vec![false; template.surface_vertices];
    cortex.iter().for_each(|&v| on_cortex[v] = true);
    for (v, p) in points.iter_mut().enumerate() {
        if !on_cortex[v] || p.iter().any(|x| !x.is_finite()) {
            *p = centroid;
        }
    }
    let faces: Vec<[usize; 3]> = template
        .faces
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| template.surface_vertex[i]);
            if prepared.mirror {
                [a, c, b]
            } else {
                [a, b, c]
            }
        })
        .collect();
    // Workbench's names for the layers (it lists a surface by them).
    let layer = match kind {
        SurfaceKind::White => "GrayWhite",
        SurfaceKind::Pial => "Pial",
        SurfaceKind::Midthickness => "MidThickness",
        SurfaceKind::Inflated => "Inflated",
    };
    let mut meta = vec![
        ("GeometricType", "Anatomical"),
        ("AnatomicalStructureSecondary", layer),
    ];
    meta.extend(structure_meta(prepared));
    bhf_io::write_gifti_surface_with_metadata(path, &points, &faces, &[], &meta)?;
    Ok(())
}

fn structure_name(hemi: Hemi) -> &'static str {
    match hemi {
        Hemi::Lh => "CortexLeft",
        Hemi::Rh => "CortexRight",
    }
}

/// The file metadata Workbench reads the hemisphere from, when the job knows it.
fn structure_meta(prepared: &Prepared) -> Vec<(&'static str, &'static str)> {
    prepared
        .hemi
        .map(structure_name)
        .map(|s| ("AnatomicalStructurePrimary", s))
        .into_iter()
        .collect()
}

/// `flat.surf.gii` and one measure a file on every vertex of the surface the job ran on, so
/// they overlay on the subject's own surfaces and every viewer takes them as they are: the
/// cut's vertices sit on the rim at the angle of their nearest kept vertex, with no triangle,
/// `u` and `v` there (finite, so statistics over the file are), `abs_mu` 0, and 0 in the cortex
/// mask (1 on the map's vertices: the ROI for Workbench's `-roi` options).
fn write_full_surface(
    surface_path: &Path,
    data_paths: &[PathBuf; 4],
    prepared: &Prepared,
    map: &[C64],
    fields: &Fields,
) -> Result<()> {
    let n = prepared.surface_vertices;
    let mut points = vec![[0.0; 3]; n];
    for (i, &v) in prepared.original.iter().enumerate() {
        points[v] = [map[i].re, map[i].im, 0.0];
    }
    for &[v, nearest] in &prepared.dropped {
        let z = map[nearest];
        let rim = if z.norm() > 0.0 {
            z / z.norm()
        } else {
            C64::new(1.0, 0.0)
        };
        points[v] = [rim.re, rim.im, 0.0];
    }
    let faces: Vec<[usize; 3]> = prepared
        .faces
        .iter()
        .map(|t| t.map(|i| prepared.original[i]))
        .collect();
    let meta = structure_meta(prepared);
    let mut surface_meta = vec![("GeometricType", "Flat")];
    surface_meta.extend(meta.iter().copied());
    bhf_io::write_gifti_surface_with_metadata(surface_path, &points, &faces, &[], &surface_meta)?;
    let mut abs_mu = vec![0.0; n];
    let mut cortex = vec![0.0; n];
    let vertex_abs_mu = vertex_average(&prepared.faces, &fields.abs_mu, map.len());
    for (i, &v) in prepared.original.iter().enumerate() {
        abs_mu[v] = vertex_abs_mu[i];
        cortex[v] = 1.0;
    }
    let measures = [
        DataArray::new("u", 1, points.iter().map(|p| p[0]).collect()),
        DataArray::new("v", 1, points.iter().map(|p| p[1]).collect()),
        DataArray::new("abs_mu", 1, abs_mu),
        DataArray::new("cortex", 1, cortex),
    ];
    for (path, measure) in data_paths.iter().zip(measures) {
        bhf_io::write_gifti_data_with_metadata(path, &[measure], n, &meta)?;
    }
    Ok(())
}

/// The mean of each vertex's faces' values.
fn vertex_average(faces: &[[usize; 3]], values: &[f64], vertices: usize) -> Vec<f64> {
    let mut sum = vec![0.0; vertices];
    let mut count = vec![0usize; vertices];
    for (t, &x) in faces.iter().zip(values) {
        for &v in t {
            sum[v] += x;
            count[v] += 1;
        }
    }
    sum.iter()
        .zip(&count)
        .map(|(&s, &c)| if c > 0 { s / c as f64 } else { f64::NAN })
        .collect()
}
