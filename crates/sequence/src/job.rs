//! The `sequence` job: read and check the inputs, triangulate frame 2's domain, register the
//! visible part, inpaint the map over the occlusion, fill, compare, write.

use crate::example::{gingerbread, ExampleOptions, Twist, EXAMPLE_FILES};
use crate::figure::{figure, Fill, MapPanel};
use crate::fill::{fill_naive, fill_through, pixel_errors, rms};
use crate::grid::ImageGrid;
use crate::inputs::{load, Inputs, Source, Sources};
use crate::register::{register, Registration, Start};
use anyhow::{bail, ensure, Context, Result};
use bhf_flow::Solver;
use bhf_inpaint::{
    inpaint, interpolate_grid_coordinates, linear_beltrami_inpainting, CoordinateInterpolation,
    Initialization, InpaintOptions, Inpainting,
};
use bhf_io::{DataArray, MeshData, OutputSet};
use bhf_mesh::{differentials, map_quality, TriMesh, C64};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The config of `job = "sequence"`: the input files, or an `[example]` table instead of them.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SequenceJob {
    pub output_dir: PathBuf,
    pub frame1: Option<PathBuf>,
    /// Frame 2 with its occluded part (whatever it shows there is ignored).
    pub frame2: Option<PathBuf>,
    /// Bright pixels are occluded in frame 2.
    pub mask: Option<PathBuf>,
    /// CSV lines `x1,y1,x2,y2`: a point of frame 1 and where it is in frame 2, in pixels.
    pub correspondences: Option<PathBuf>,
    /// The true frame 2, when known: the fills are then measured against it.
    pub truth: Option<PathBuf>,
    /// Generate the worked example into `output_dir` and run on it.
    pub example: Option<ExampleOptions>,
    /// Side of the triangulation's cells, in pixels.
    #[serde(default = "default_cell_pixels")]
    pub cell_pixels: f64,
    #[serde(default)]
    pub options: InpaintOptions,
}

fn default_cell_pixels() -> f64 {
    4.0
}

/// Files written into the output folder besides the summary (and the example's inputs).
pub const OUTPUTS: [&str; 3] = ["map.vtp", "filled.png", "comparison.png"];

/// One way of completing the map over the occlusion, and its fill.
#[derive(Debug, Clone, Serialize)]
pub struct Row {
    pub method: &'static str,
    /// RMS over the occluded pixels (and R, G, B) of the fill against the true frame 2, in
    /// grey levels (0–255); without a true frame 2, absent.
    pub rms_error: Option<f64>,
    pub max_error: Option<f64>,
    /// For the worked example, whose motion is known: the RMS distance in pixels between the
    /// map and the known motion over the inpainted vertices.
    pub map_rms_error_pixels: Option<f64>,
    /// Faces of the map with `J ≤ 0` (the naive fill has no map: 0).
    pub flipped_faces: usize,
    pub max_abs_mu: f64,
    /// Largest distance, in pixels, between the map and the registration on the visible
    /// vertices.
    pub visible_max_deviation_pixels: f64,
    pub seconds: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct RegistrationSummary {
    pub correspondences: usize,
    pub start: Start,
    /// Correspondences whose vertex is in a cell touching the occlusion: they shape the
    /// registration but their values are inpainted over.
    pub correspondences_next_to_occlusion: usize,
    pub solves: usize,
    pub stages: usize,
    pub flipped_faces: usize,
    pub seconds: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct InpaintingSummary {
    pub initialization: Initialization,
    pub iterations: usize,
    pub mu_residual_l2_initial: f64,
    pub mu_residual_l2: f64,
    pub flipped_faces: usize,
    pub max_abs_mu: f64,
    /// `max |f − f0|` over the visible vertices, in the plane's units (checked ≤ 1e-9).
    pub visible_max_deviation: f64,
    pub seconds: f64,
}

/// The job's JSON summary.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    pub job: &'static str,
    pub width: usize,
    pub height: usize,
    pub occluded_pixels: usize,
    pub cells: [usize; 2],
    pub vertices: usize,
    pub faces: usize,
    pub inpainted_vertices: usize,
    pub registration: RegistrationSummary,
    pub inpainting: InpaintingSummary,
    /// The BHF fill, then the others it is compared with.
    pub rows: Vec<Row>,
    pub seconds: f64,
    pub outputs: Vec<String>,
}

/// Runs the job and stages its outputs in `outputs` (committed by the caller with the summary,
/// all or none).
pub fn run(job: &SequenceJob, outputs: &mut OutputSet) -> Result<Summary> {
    let clock = Instant::now();
    let sources = sources(job)?;
    let inputs = load(&sources)?;
    check_options(job, &inputs)?;
    let grid = ImageGrid::new(inputs.frame1.width, inputs.frame1.height, job.cell_pixels);
    let unknown = inpainted_vertices(&grid, &inputs.occluded);
    let (registration, bhf) = complete(job, &grid, &inputs, &unknown, &sources.mask.name)?;
    let f0 = &registration.value.map;
    let maps = compared_maps(&grid, f0, &unknown, &job.options, &bhf)?;
    let fills = fills(&grid, &inputs, &maps);
    let known_motion = job.example.map(|e| known_motion(&grid, &Twist::of(&e)));
    let rows: Vec<Row> = fills
        .iter()
        .zip(&maps)
        .map(|(fill, m)| Row {
            map_rms_error_pixels: known_motion
                .as_ref()
                .map(|truth| map_rms_error_pixels(&grid, m, truth, &unknown)),
            ..row(&grid, m, fill, f0, &unknown)
        })
        .collect();
    let map_panel = MapPanel {
        grid: &grid,
        map: &bhf.value.map,
        unknown: &unknown,
    };
    let mut files: Vec<(PathBuf, Vec<u8>)> = vec![
        (job.output_dir.join(OUTPUTS[1]), fills[0].image.to_png()),
        (
            job.output_dir.join(OUTPUTS[2]),
            figure(&inputs, &fills, &map_panel).to_png(),
        ),
    ];
    if job.example.is_some() {
        files.extend(example_files(job, &sources));
    }
    let summary = Summary {
        job: "sequence (paper §5.2)",
        width: grid.width,
        height: grid.height,
        occluded_pixels: inputs.occluded.iter().filter(|&&o| o).count(),
        cells: [grid.columns, grid.rows],
        vertices: grid.mesh.num_vertices(),
        faces: grid.mesh.num_faces(),
        inpainted_vertices: unknown.iter().filter(|&&u| u).count(),
        registration: registration_summary(&grid, &registration, &unknown),
        inpainting: inpainting_summary(&grid, &bhf, f0, &unknown),
        rows,
        seconds: clock.elapsed().as_secs_f64(),
        outputs: Vec::new(),
    };
    let outputs = write_all(
        outputs,
        &job.output_dir,
        &grid,
        &bhf.value,
        &unknown,
        &files,
    )?;
    Ok(Summary { outputs, ..summary })
}

/// A result and the seconds it took.
struct Timed<T> {
    value: T,
    seconds: f64,
}

fn timed<T>(work: impl FnOnce() -> Result<T>) -> Result<Timed<T>> {
    let clock = Instant::now();
    let value = work()?;
    Ok(Timed {
        value,
        seconds: clock.elapsed().as_secs_f64(),
    })
}

/// The registration of the visible part and its inpainting over the occlusion, checked:
/// no face folded, the visible vertices unmoved (to 1e-9).
fn complete(
    job: &SequenceJob,
    grid: &ImageGrid,
    inputs: &Inputs,
    unknown: &[bool],
    mask_name: &str,
) -> Result<(Timed<Registration>, Timed<Inpainting>)> {
    let registration =
        timed(|| register(grid, &inputs.correspondences, &inputs.correspondences_name))?;
    let f0 = &registration.value.map;
    let bhf = timed(|| {
        inpaint(&grid.mesh, f0, unknown, &job.options, |_| {}).with_context(|| {
            format!("{mask_name}: cannot inpaint the registration over the occlusion")
        })
    })?;
    let flipped = map_quality(&grid.mesh, &bhf.value.map).flipped_faces;
    ensure!(flipped == 0, "the inpainted map folds {flipped} faces");
    let deviation = max_deviation(&bhf.value.map, f0, unknown);
    ensure!(
        deviation <= 1e-9,
        "the inpainted map moved the visible part by {deviation:e}"
    );
    Ok((registration, bhf))
}

/// The input files, or the example's inputs made in memory.
fn sources(job: &SequenceJob) -> Result<Sources> {
    let given = [
        ("frame1", &job.frame1),
        ("frame2", &job.frame2),
        ("mask", &job.mask),
        ("correspondences", &job.correspondences),
    ];
    match &job.example {
        Some(example) => {
            if let Some((key, _)) = given
                .iter()
                .chain(&[("truth", &job.truth)])
                .find(|(_, p)| p.is_some())
            {
                bail!(
                    "`{key}` and `[example]` exclude each other: the example makes its own inputs"
                );
            }
            ensure!(
                (32..=1024).contains(&example.size),
                "`example.size` must be between 32 and 1024 pixels, got {}",
                example.size
            );
            ensure!(
                example.twist_degrees.abs() <= 60.0,
                "`example.twist_degrees` must be at most 60 in size, got {}",
                example.twist_degrees
            );
            Ok(gingerbread(example, &job.output_dir))
        }
        None => {
            if let Some((key, _)) = given.iter().find(|(_, p)| p.is_none()) {
                bail!("missing key `{key}` (or give an `[example]` table instead of the inputs)");
            }
            let read = |k: usize| Source::read(given[k].1.as_deref().expect("checked above"));
            Ok(Sources {
                frame1: read(0)?,
                frame2: read(1)?,
                mask: read(2)?,
                correspondences: read(3)?,
                truth: job.truth.as_deref().map(Source::read).transpose()?,
            })
        }
    }
}

fn check_options(job: &SequenceJob, inputs: &Inputs) -> Result<()> {
    let side = inputs.frame1.width.min(inputs.frame1.height) as f64;
    ensure!(
        job.cell_pixels >= 1.0 && job.cell_pixels <= side / 4.0,
        "`cell_pixels` must be between 1 and a quarter of the shorter side ({}), got {}",
        side / 4.0,
        job.cell_pixels
    );
    ensure!(
        job.options.solver == Solver::Bhf,
        "`options.solver`: the job runs both solvers (rows bhf and lbs); leave the key out"
    );
    Ok(())
}

/// The corners of every cell that holds an occluded pixel's centre: the map is unknown there,
/// so that each occluded pixel is filled from inpainted values only.
fn inpainted_vertices(grid: &ImageGrid, occluded: &[bool]) -> Vec<bool> {
    let mut unknown = vec![false; grid.mesh.num_vertices()];
    for (k, _) in occluded.iter().enumerate().filter(|(_, &o)| o) {
        let p = [(k % grid.width) as f64, (k / grid.width) as f64];
        for v in grid.cell_corners(p) {
            unknown[v] = true;
        }
    }
    unknown
}

fn max_deviation(map: &[C64], f0: &[C64], unknown: &[bool]) -> f64 {
    (0..map.len())
        .filter(|&v| !unknown[v])
        .map(|v| (map[v] - f0[v]).norm())
        .fold(0.0, f64::max)
}

/// A map completing the registration (or none, for the naive fill).
struct Completed {
    pub method: &'static str,
    pub label: &'static str,
    pub map: Option<Vec<C64>>,
    pub seconds: f64,
}

/// The BHF map first, then the naive fill, the coordinate interpolations and the linear
/// Beltrami solve toward the same μ.
fn compared_maps(
    grid: &ImageGrid,
    f0: &[C64],
    unknown: &[bool],
    options: &InpaintOptions,
    bhf: &Timed<Inpainting>,
) -> Result<Vec<Completed>> {
    let mut maps = vec![
        Completed {
            method: "bhf",
            label: "BHF inpainting",
            map: Some(bhf.value.map.clone()),
            seconds: bhf.seconds,
        },
        Completed {
            method: "naive",
            label: "naive (no map)",
            map: None,
            seconds: 0.0,
        },
    ];
    for (method, label, how) in [
        (
            "linear",
            "linear interpolation",
            CoordinateInterpolation::Linear,
        ),
        (
            "cubic",
            "cubic interpolation",
            CoordinateInterpolation::Cubic,
        ),
    ] {
        let timer = Instant::now();
        let map = interpolate_grid_coordinates(
            grid.vertex_columns(),
            grid.vertex_rows(),
            f0,
            unknown,
            how,
        );
        maps.push(Completed {
            method,
            label,
            map: Some(map),
            seconds: timer.elapsed().as_secs_f64(),
        });
    }
    let timer = Instant::now();
    let lbs = linear_beltrami_inpainting(&grid.mesh, f0, unknown, options)?;
    maps.push(Completed {
        method: "lbs",
        label: "linear Beltrami solver",
        map: Some(lbs.map),
        seconds: timer.elapsed().as_secs_f64(),
    });
    Ok(maps)
}

fn fills(grid: &ImageGrid, inputs: &Inputs, maps: &[Completed]) -> Vec<Fill> {
    maps.iter()
        .map(|m| {
            let image = match &m.map {
                Some(map) => {
                    fill_through(grid, map, &inputs.frame1, &inputs.frame2, &inputs.occluded)
                }
                None => fill_naive(&inputs.frame1, &inputs.frame2, &inputs.occluded),
            };
            let errors = inputs
                .truth
                .as_ref()
                .map(|truth| pixel_errors(&image, truth, &inputs.occluded));
            let flipped = m
                .map
                .as_ref()
                .map_or(0, |f| map_quality(&grid.mesh, f).flipped_faces);
            Fill {
                label: m.label,
                image,
                errors,
                flipped_faces: flipped,
            }
        })
        .collect()
}

fn row(grid: &ImageGrid, m: &Completed, fill: &Fill, f0: &[C64], unknown: &[bool]) -> Row {
    let identity = grid.mesh.source_points();
    let map = m.map.as_deref().unwrap_or(&identity);
    let errors = fill.errors.as_deref();
    Row {
        method: m.method,
        rms_error: errors.map(rms),
        max_error: errors.map(|e| e.iter().flatten().copied().fold(0.0, f64::max)),
        map_rms_error_pixels: None,
        flipped_faces: fill.flipped_faces,
        max_abs_mu: map_quality(&grid.mesh, map).max_abs_mu,
        visible_max_deviation_pixels: max_deviation(map, f0, unknown) * plane_unit(grid),
        seconds: m.seconds,
    }
}

/// The example's known map at every vertex, in the plane.
fn known_motion(grid: &ImageGrid, twist: &Twist) -> Vec<C64> {
    (0..grid.mesh.num_vertices())
        .map(|v| grid.to_plane(twist.frame2_to_frame1(grid.vertex_pixel(v))))
        .collect()
}

fn map_rms_error_pixels(grid: &ImageGrid, m: &Completed, truth: &[C64], unknown: &[bool]) -> f64 {
    let identity = grid.mesh.source_points();
    let map = m.map.as_deref().unwrap_or(&identity);
    let (sum, n) = (0..map.len())
        .filter(|&v| unknown[v])
        .fold((0.0, 0usize), |(s, n), v| {
            (s + (map[v] - truth[v]).norm_sqr(), n + 1)
        });
    (sum / n.max(1) as f64).sqrt() * plane_unit(grid)
}

/// Pixels per unit of the plane.
fn plane_unit(grid: &ImageGrid) -> f64 {
    0.5 * grid.width.max(grid.height) as f64
}

fn registration_summary(
    grid: &ImageGrid,
    timed: &Timed<Registration>,
    unknown: &[bool],
) -> RegistrationSummary {
    let (r, seconds) = (&timed.value, timed.seconds);
    RegistrationSummary {
        correspondences: r.landmarks.len(),
        start: r.start,
        correspondences_next_to_occlusion: r.landmarks.iter().filter(|(v, _)| unknown[*v]).count(),
        solves: r.solves,
        stages: r.stages,
        flipped_faces: map_quality(&grid.mesh, &r.map).flipped_faces,
        seconds,
    }
}

fn inpainting_summary(
    grid: &ImageGrid,
    timed: &Timed<Inpainting>,
    f0: &[C64],
    unknown: &[bool],
) -> InpaintingSummary {
    let bhf = &timed.value;
    let q = map_quality(&grid.mesh, &bhf.map);
    InpaintingSummary {
        initialization: bhf.initialization,
        iterations: bhf.history.len(),
        mu_residual_l2_initial: bhf.initial_mu_residual_l2,
        mu_residual_l2: bhf.mu_residual_l2(),
        flipped_faces: q.flipped_faces,
        max_abs_mu: q.max_abs_mu,
        visible_max_deviation: max_deviation(&bhf.map, f0, unknown),
        seconds: timed.seconds,
    }
}

/// The completed map as a mesh file in pixel units, y up (`Y = H − 1 − row`), so that μ and
/// the Jacobian read in the file's own coordinates equal the solver's: points are frame 2's
/// domain, `f` where each point comes from in frame 1.
pub fn map_file(grid: &ImageGrid, bhf: &Inpainting, unknown: &[bool]) -> MeshData {
    let y_up = |z: C64| {
        let [x, y] = grid.to_pixel(z);
        [x, grid.height as f64 - 1.0 - y, 0.0]
    };
    let points: Vec<[f64; 3]> = grid.mesh.source_points().into_iter().map(y_up).collect();
    let f: Vec<[f64; 3]> = bhf.map.iter().map(|&z| y_up(z)).collect();
    let pixel_mesh = TriMesh::new(points.clone(), grid.mesh.faces().to_vec())
        .expect("a similarity of a valid planar mesh is valid");
    let fz: Vec<C64> = f.iter().map(|p| C64::new(p[0], p[1])).collect();
    let d = differentials(&pixel_mesh, &fz);
    let complex = |name: &str, values: &[C64]| {
        DataArray::new(name, 2, values.iter().flat_map(|m| [m.re, m.im]).collect())
    };
    let mu: Vec<C64> = d.iter().map(|x| x.mu()).collect();
    MeshData {
        points,
        triangles: grid.mesh.faces().to_vec(),
        point_data: vec![
            DataArray::new("f", 3, f.into_iter().flatten().collect()),
            DataArray::new(
                "occluded",
                1,
                unknown.iter().map(|&u| f64::from(u8::from(u))).collect(),
            ),
        ],
        cell_data: vec![
            complex("mu", &mu),
            DataArray::new("abs_mu", 1, mu.iter().map(|m| m.norm()).collect()),
            DataArray::new("jacobian", 1, d.iter().map(|x| x.jacobian()).collect()),
            complex("mu_target", &bhf.target_mu),
        ],
        ..Default::default()
    }
}

/// The example's inputs, to be written beside the outputs.
fn example_files(job: &SequenceJob, sources: &Sources) -> Vec<(PathBuf, Vec<u8>)> {
    let truth = sources
        .truth
        .as_ref()
        .expect("the example knows its true frame 2");
    [
        &sources.frame1,
        &sources.frame2,
        &sources.mask,
        &sources.correspondences,
        truth,
    ]
    .into_iter()
    .zip(EXAMPLE_FILES)
    .map(|(s, name)| (job.output_dir.join(name), s.bytes.clone()))
    .collect()
}

/// Stages the map file and `files` for `dir` in `outputs`; returns their final paths.
fn write_all(
    outputs: &mut OutputSet,
    dir: &Path,
    grid: &ImageGrid,
    bhf: &Inpainting,
    unknown: &[bool],
    files: &[(PathBuf, Vec<u8>)],
) -> Result<Vec<String>> {
    let map_path = dir.join(OUTPUTS[0]);
    bhf_io::write_mesh(&outputs.stage(&map_path)?, &map_file(grid, bhf, unknown))?;
    for (path, bytes) in files {
        bhf_io::write_atomic(&outputs.stage(path)?, bytes)?;
    }
    Ok(std::iter::once(&map_path)
        .chain(files.iter().map(|(p, _)| p))
        .map(|p| p.display().to_string())
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn example_job(dir: &Path) -> SequenceJob {
        SequenceJob {
            output_dir: dir.to_path_buf(),
            frame1: None,
            frame2: None,
            mask: None,
            correspondences: None,
            truth: None,
            example: Some(ExampleOptions::default()),
            cell_pixels: 4.0,
            // As configs/sequence_gingerbread.toml has it.
            options: InpaintOptions {
                mu_fill: bhf_inpaint::MuFill::Harmonic,
                ..InpaintOptions::default()
            },
        }
    }

    /// RMS distance in pixels between `map` and the known twist over the inpainted vertices.
    fn distance_to_twist(grid: &ImageGrid, map: &[C64], unknown: &[bool]) -> f64 {
        let twist = Twist::of(&ExampleOptions::default());
        let (sum, n) = (0..map.len())
            .filter(|&v| unknown[v])
            .fold((0.0, 0), |(s, n), v| {
                let [x, y] = twist.frame2_to_frame1(grid.vertex_pixel(v));
                let [a, b] = grid.to_pixel(map[v]);
                (s + (x - a).powi(2) + (y - b).powi(2), n + 1)
            });
        (sum / n as f64).sqrt()
    }

    #[test]
    fn the_example_map_follows_the_known_twist_into_the_bar_and_keeps_the_visible_part() {
        let dir = tempfile::tempdir().unwrap();
        let job = example_job(dir.path());
        let inputs = load(&sources(&job).unwrap()).unwrap();
        let grid = ImageGrid::new(192, 192, 4.0);
        let unknown = inpainted_vertices(&grid, &inputs.occluded);
        let registration = register(&grid, &inputs.correspondences, "c.csv").unwrap();
        let bhf = inpaint(
            &grid.mesh,
            &registration.map,
            &unknown,
            &job.options,
            |_| {},
        )
        .unwrap();
        assert_eq!(map_quality(&grid.mesh, &bhf.map).flipped_faces, 0);
        for v in (0..unknown.len()).filter(|&v| !unknown[v]) {
            assert_eq!(bhf.map[v], registration.map[v]);
        }
        // Inside the bar, the completed map is far closer to the true motion than no motion.
        let identity = grid.mesh.source_points();
        let (moved, still) = (
            distance_to_twist(&grid, &bhf.map, &unknown),
            distance_to_twist(&grid, &identity, &unknown),
        );
        assert!(moved < 0.6 * still, "{moved} px vs {still} px");
    }

    #[test]
    fn given_the_exact_twist_outside_the_bar_the_inpainted_map_follows_it_inside() {
        let options = ExampleOptions::default();
        let dir = tempfile::tempdir().unwrap();
        let inputs = load(&gingerbread(&options, dir.path())).unwrap();
        let grid = ImageGrid::new(192, 192, 4.0);
        let unknown = inpainted_vertices(&grid, &inputs.occluded);
        let truth = known_motion(&grid, &Twist::of(&options));
        let job = example_job(dir.path());
        let bhf = inpaint(&grid.mesh, &truth, &unknown, &job.options, |_| {}).unwrap();
        assert_eq!(map_quality(&grid.mesh, &bhf.map).flipped_faces, 0);
        let identity = grid.mesh.source_points();
        let (moved, still) = (
            distance_to_twist(&grid, &bhf.map, &unknown),
            distance_to_twist(&grid, &identity, &unknown),
        );
        assert!(moved < 0.5 * still, "{moved} px vs {still} px");
    }

    #[test]
    fn the_example_run_writes_every_output_and_beats_the_naive_fill() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("out");
        let mut outputs = OutputSet::new();
        let summary = run(&example_job(&out), &mut outputs).unwrap();
        outputs.commit().unwrap();
        let rms = |m: &str| {
            let r = summary.rows.iter().find(|r| r.method == m).unwrap();
            r.rms_error.unwrap()
        };
        assert!(rms("bhf") < rms("naive"), "{summary:?}");
        let map_error = |m: &str| {
            let r = summary.rows.iter().find(|r| r.method == m).unwrap();
            r.map_rms_error_pixels.unwrap()
        };
        assert!(map_error("bhf") < 0.6 * map_error("naive"), "{summary:?}");
        assert_eq!(summary.rows[0].flipped_faces, 0);
        assert_eq!(summary.inpainting.visible_max_deviation, 0.0);
        assert_eq!(summary.rows.len(), 5);
        for name in OUTPUTS.iter().chain(&EXAMPLE_FILES) {
            assert!(out.join(name).is_file(), "{name}");
        }
        assert_eq!(summary.outputs.len(), OUTPUTS.len() + EXAMPLE_FILES.len());
        let map = bhf_io::read_mesh(&out.join("map.vtp")).unwrap();
        assert_eq!(map.points.len(), 49 * 49);
        assert_eq!(map.point_array("f").unwrap().components, 3);
        assert_eq!(map.cell_array("mu").unwrap().components, 2);
        assert!(map
            .cell_array("jacobian")
            .unwrap()
            .values
            .iter()
            .all(|&j| j > 0.0));
        assert!(map
            .cell_array("abs_mu")
            .unwrap()
            .values
            .iter()
            .all(|&m| m < 1.0));
    }

    #[test]
    fn the_map_file_is_in_pixels_and_its_mu_and_jacobian_match_the_solver() {
        let grid = ImageGrid::new(20, 12, 4.0);
        let affine = |z: C64| 1.1 * z + C64::new(0.1, 0.2) * z.conj() + C64::new(0.05, 0.0);
        let map: Vec<C64> = grid.mesh.source_points().into_iter().map(affine).collect();
        let bhf = Inpainting {
            map: map.clone(),
            target_mu: vec![C64::new(0.0, 0.0); grid.mesh.num_faces()],
            initialization: Initialization::Harmonic,
            fixed: bhf_flow::FixedPoints { p: 0, q: 1 },
            initial_mu_residual_l2: 0.0,
            history: Vec::new(),
            solver: Solver::Bhf,
        };
        let unknown = vec![false; map.len()];
        let file = map_file(&grid, &bhf, &unknown);
        // Vertex (0, 0) is the top-left corner, (-0.5, -0.5) in pixels: y up puts it at H - 0.5.
        assert_eq!(file.points[0], [-0.5, 11.5, 0.0]);
        let mu = file.cell_array("mu").unwrap();
        let d = differentials(&grid.mesh, &map);
        let jacobian = &file.cell_array("jacobian").unwrap().values;
        for (t, (dt, &j)) in d.iter().zip(jacobian).enumerate() {
            let (m, expect) = (mu.tuple(t), dt.mu());
            assert!((m[0] - expect.re).abs() < 1e-12 && (m[1] - expect.im).abs() < 1e-12);
            assert!((j - dt.jacobian()).abs() < 1e-9 * j.abs());
        }
    }

    /// Files for a `w × h` sequence whose frame 2 is frame 1 moved by `shift` pixels, hidden
    /// under a vertical bar, with correspondences on a lattice of visible points.
    fn shifted_sequence(dir: &Path, (w, h): (usize, usize), shift: [f64; 2]) -> SequenceJob {
        let pattern = |x: f64, y: f64| {
            let v = |a: f64| (127.5 + 127.0 * a.sin()).round() as u8;
            [v(x / 5.0), v(y / 7.0), v((x + y) / 9.0)]
        };
        let mut frame1 = bhf_render::Image::new(w, h, [0; 3]);
        let mut truth = frame1.clone();
        let mut mask = frame1.clone();
        for y in 0..h {
            for x in 0..w {
                let (fx, fy) = (x as f64, y as f64);
                frame1.set(x, y, pattern(fx, fy));
                truth.set(x, y, pattern(fx - shift[0], fy - shift[1]));
            }
        }
        // Away from the border, so that frame 1 is sampled inside itself.
        let bar = (w / 3, h / 6, w / 4, 2 * h / 3);
        mask.fill_rect(bar.0, bar.1, bar.2, bar.3, [255; 3]);
        let mut occluded = truth.clone();
        occluded.fill_rect(bar.0, bar.1, bar.2, bar.3, [0; 3]);
        let mut csv = String::from("x1,y1,x2,y2\n");
        for j in 1..6 {
            for i in 1..8 {
                let (x2, y2) = (i as f64 * w as f64 / 8.0, j as f64 * h as f64 / 6.0);
                if x2 < bar.0 as f64 - 6.0 || x2 > (bar.0 + bar.2) as f64 + 6.0 {
                    csv += &format!("{},{},{x2},{y2}\n", x2 - shift[0], y2 - shift[1]);
                }
            }
        }
        let write = |name: &str, bytes: &[u8]| {
            let path = dir.join(name);
            std::fs::write(&path, bytes).unwrap();
            Some(path)
        };
        SequenceJob {
            output_dir: dir.join("out"),
            frame1: write("f1.png", &frame1.to_png()),
            frame2: write("f2.png", &occluded.to_png()),
            mask: write("mask.png", &mask.to_png()),
            correspondences: write("c.csv", csv.as_bytes()),
            truth: write("truth.png", &truth.to_png()),
            example: None,
            cell_pixels: 4.0,
            options: InpaintOptions::default(),
        }
    }

    #[test]
    fn a_translated_rectangular_sequence_is_filled_exactly_through_the_map() {
        let dir = tempfile::tempdir().unwrap();
        let job = shifted_sequence(dir.path(), (96, 60), [3.0, -2.0]);
        let mut outputs = OutputSet::new();
        let summary = run(&job, &mut outputs).unwrap();
        outputs.commit().unwrap();
        assert_eq!(summary.cells, [24, 15]);
        let rms = |m: &str| {
            let r = summary.rows.iter().find(|r| r.method == m).unwrap();
            (r.rms_error.unwrap(), r.flipped_faces)
        };
        // A translation has μ = 0 everywhere: BHF, the interpolations and the linear Beltrami
        // solve all rebuild it, so their fills are frame 1 moved back, up to rounding.
        for m in ["bhf", "linear", "cubic", "lbs"] {
            let (e, flipped) = rms(m);
            assert!(
                e < 0.5 && flipped == 0,
                "{m}: {e} grey levels, {flipped} flipped"
            );
        }
        assert!(rms("naive").0 > 20.0, "{:?}", rms("naive"));
        assert!(summary
            .rows
            .iter()
            .all(|r| r.map_rms_error_pixels.is_none()));
        assert!(job.output_dir.join("map.vtp").is_file());
        assert!(
            !job.output_dir.join("frame1.png").exists(),
            "only the example writes inputs"
        );
    }
}
