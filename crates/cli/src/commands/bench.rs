//! `bhf bench`: wall-clock time of one BHF direction (dense and fast) on regular grids and of
//! Algorithm 2 end to end, every row measured in the same run, so ratios can be read off; with
//! `--cortex`, the main job's stage table instead, per subdivision level and thread count.

use anyhow::{ensure, Context, Result};
use bhf_flow::{flow_direction_with, CauchyOptions, FastOptions, FixedPoints, Method};
use bhf_mesh::{grid, AnalyticMap, TriMesh, C64};
use bhf_refine::{refine, RefineOptions};
use bhf_render::{loglog_plot, Series};
use clap::Args;
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Grid sizes of the direction rows, in points per side (odd: 65 is a 64×64-cell grid).
    /// Without `--sizes` and `--refine`: 65,129,257,513 and the refinements 17:129,65:513;
    /// given one of them, only the rows it asks for.
    #[arg(long, value_delimiter = ',')]
    pub sizes: Option<Vec<usize>>,
    /// Largest size at which the dense direction runs in full; above it, dense runs on a
    /// sample of vertices only, to measure the fast one's error.
    #[arg(long, default_value_t = 129)]
    pub dense_max: usize,
    /// Vertices of that sample.
    #[arg(long, default_value_t = 1000)]
    pub sample: usize,
    /// Refinement rows (Algorithm 2 end to end), `coarse:fine` in points per side.
    #[arg(long, value_delimiter = ',')]
    pub refine: Option<Vec<String>>,
    /// Thread counts of every row, e.g. `1,2` for a side-by-side speed-up (default: one row at
    /// all available threads).
    #[arg(long, value_delimiter = ',')]
    pub thread_counts: Vec<usize>,
    /// Requested relative tolerance of the fast evaluation.
    #[arg(long, default_value_t = 1e-10)]
    pub tolerance: f64,
    /// Leaf size of the fast evaluation's quadtree.
    #[arg(long, default_value_t = FastOptions::default().leaf_size)]
    pub leaf_size: usize,
    /// Separation (convergence rate) of the fast evaluation's far interactions.
    #[arg(long, default_value_t = FastOptions::default().separation)]
    pub separation: f64,
    /// Each direction row is the best of as many runs as fit in this many seconds (at least
    /// one run).
    #[arg(long, default_value_t = 1.0)]
    pub min_seconds: f64,
    /// Also write a log-log figure (PNG) of the direction rows' seconds against vertices.
    #[arg(long)]
    pub figure: Option<PathBuf>,
    /// A main-job config (`job = "cortex"`): time its stages instead of the grid rows. Its
    /// outputs go to a scratch folder and are removed.
    #[arg(long)]
    pub cortex: Option<PathBuf>,
    /// Subdivision steps of the `--cortex` rows (default: the config's).
    #[arg(long, value_delimiter = ',')]
    pub subdivide: Vec<usize>,
    /// Disk maps of the `--cortex` rows, `conformal` and/or `balanced` (default: the
    /// config's): `--flatmap conformal,balanced` times what the area balance adds, side by
    /// side.
    #[arg(long, value_delimiter = ',')]
    pub flatmap: Vec<String>,
    /// Runs of every `--cortex` case, interleaved across the cases; each case shows its
    /// fastest run.
    #[arg(long, default_value_t = 1)]
    pub repeat: usize,
}

#[derive(Debug, Serialize)]
struct Row {
    case: String,
    vertices: usize,
    faces: usize,
    method: &'static str,
    threads: usize,
    seconds: f64,
    /// Largest difference from the dense result over `compared` vertices, relative to the
    /// dense result's largest value (0 for dense itself; null where dense did not run).
    max_rel_diff: Option<f64>,
    compared: usize,
    tolerance: Option<f64>,
}

pub fn run(args: &BenchArgs) -> Result<()> {
    if let Some(config) = &args.cortex {
        return cortex_rows(args, config);
    }
    let (sizes, refine) = grid_cases(args);
    ensure!(
        sizes.iter().all(|&s| s >= 3 && s % 2 == 1),
        "--sizes must be odd numbers ≥ 3"
    );
    ensure!(
        args.tolerance > 0.0 && args.tolerance < 1.0,
        "--tolerance must lie in (0, 1)"
    );
    let threads = if args.thread_counts.is_empty() {
        vec![rayon::current_num_threads()]
    } else {
        args.thread_counts.clone()
    };
    ensure!(
        threads
            .iter()
            .all(|&t| (1..=crate::MAX_THREADS).contains(&t)),
        "--thread-counts must be between 1 and {}",
        crate::MAX_THREADS
    );
    ensure!(args.leaf_size > 0, "--leaf-size must be ≥ 1");
    ensure!(
        args.separation > 0.0 && args.separation < 1.0,
        "--separation must lie in (0, 1)"
    );
    let refinements = refine
        .iter()
        .filter(|r| !r.trim().is_empty())
        .map(|r| parse_refinement(r))
        .collect::<Result<Vec<_>>>()?;
    let mut table = Table::new(crate::summary::json_on_stdout());
    for &size in &sizes {
        for &t in &threads {
            direction_rows(args, size, t, &mut table)?;
        }
    }
    for &(coarse, fine) in &refinements {
        for &t in &threads {
            refinement_rows(args, coarse, fine, t, &mut table)?;
        }
    }
    if let Some(path) = &args.figure {
        write_figure(path, &table.rows)?;
    }
    Ok(())
}

/// The direction sizes and refinements to time: both defaults when neither option is given,
/// else just what is asked for.
fn grid_cases(args: &BenchArgs) -> (Vec<usize>, Vec<String>) {
    match (&args.sizes, &args.refine) {
        (None, None) => (
            vec![65, 129, 257, 513],
            vec!["17:129".into(), "65:513".into()],
        ),
        (sizes, refine) => (
            sizes.clone().unwrap_or_default(),
            refine.clone().unwrap_or_default(),
        ),
    }
}

/// One line per method and thread count through the direction rows.
fn write_figure(path: &Path, rows: &[Row]) -> Result<()> {
    const COLORS: [[u8; 3]; 4] = [
        [40, 90, 200],
        [200, 50, 40],
        [120, 160, 240],
        [240, 140, 90],
    ];
    let mut series: Vec<Series> = Vec::new();
    for row in rows.iter().filter(|r| r.case.starts_with("direction")) {
        let plural = if row.threads == 1 { "" } else { "s" };
        let label = format!("{}, {} thread{plural}", row.method, row.threads);
        let point = [row.vertices as f64, row.seconds];
        match series.iter_mut().find(|s| s.label == label) {
            Some(s) => s.points.push(point),
            None => series.push(Series {
                color: COLORS[series.len() % COLORS.len()],
                label,
                points: vec![point],
            }),
        }
    }
    let plot = loglog_plot(&series, "vertices", "seconds per BHF direction", 720, 520);
    let mut outputs = bhf_io::OutputSet::new();
    bhf_io::write_atomic(&outputs.stage(path)?, &plot.to_png())
        .with_context(|| format!("writing the figure {}", path.display()))?;
    outputs.commit()?;
    Ok(())
}

fn parse_refinement(text: &str) -> Result<(usize, usize)> {
    let parsed = text.split_once(':').and_then(|(c, f)| {
        Some((
            c.trim().parse::<usize>().ok()?,
            f.trim().parse::<usize>().ok()?,
        ))
    });
    let (coarse, fine) = parsed.with_context(|| {
        format!("--refine {text:?}: expected coarse:fine in points per side, e.g. 17:129")
    })?;
    ensure!(
        coarse >= 3 && fine > coarse && (fine - 1) % (coarse - 1) == 0,
        "--refine {text:?}: the fine grid's cells must divide into the coarse grid's"
    );
    Ok((coarse, fine))
}

fn options(args: &BenchArgs, method: Method) -> CauchyOptions {
    CauchyOptions {
        method,
        fast: FastOptions {
            tolerance: args.tolerance,
            leaf_size: args.leaf_size,
            separation: args.separation,
        },
    }
}

/// The dense and the fast direction on one grid: dense in full up to `--dense-max`, on a
/// sample of vertices above it.
fn direction_rows(args: &BenchArgs, size: usize, threads: usize, table: &mut Table) -> Result<()> {
    let mesh = grid(size - 1);
    let case = format!("direction {size}x{size}");
    let row = |method, seconds, max_rel_diff, compared, tolerance| Row {
        case: case.clone(),
        vertices: mesh.num_vertices(),
        faces: mesh.num_faces(),
        method,
        threads,
        seconds,
        max_rel_diff,
        compared,
        tolerance,
    };
    let all = vec![true; mesh.num_vertices()];
    let (fast_seconds, fast) = time_direction(
        &mesh,
        &all,
        threads,
        options(args, Method::Fast),
        args.min_seconds,
    )?;
    let sample = if size <= args.dense_max {
        all
    } else {
        sample_mask(mesh.num_vertices(), args.sample)
    };
    // The sampled dense run only measures the fast one's error: it is not timed twice.
    let dense_min_seconds = if size <= args.dense_max {
        args.min_seconds
    } else {
        0.0
    };
    let (dense_seconds, dense) = time_direction(
        &mesh,
        &sample,
        threads,
        options(args, Method::Dense),
        dense_min_seconds,
    )?;
    let compared = sample.iter().filter(|&&m| m).count();
    let diff = max_rel_diff(&fast, &dense, &sample);
    if size <= args.dense_max {
        table.push(row("dense", dense_seconds, Some(0.0), compared, None))?;
    }
    table.push(row(
        "fast",
        fast_seconds,
        Some(diff),
        compared,
        Some(args.tolerance),
    ))
}

/// Algorithm 2 from a `coarse²` sample of the distorted map to `fine²`, with fast sums, and
/// with dense ones up to `--dense-max`.
fn refinement_rows(
    args: &BenchArgs,
    coarse: usize,
    fine: usize,
    threads: usize,
    table: &mut Table,
) -> Result<()> {
    let coarse_mesh = grid(coarse - 1);
    let f0 = AnalyticMap::Distorted.apply(&coarse_mesh.source_points());
    let fine_mesh = grid(fine - 1);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()?;
    let run = |method| -> Result<(f64, Vec<C64>)> {
        let mut options = RefineOptions::default();
        options.step.cauchy = self::options(args, method);
        let clock = Instant::now();
        let result = pool.install(|| refine(&coarse_mesh, &f0, &fine_mesh, &options, |_| {}))?;
        Ok((clock.elapsed().as_secs_f64(), result.map))
    };
    let (fast_seconds, fast) = run(Method::Fast)?;
    let dense = if fine <= args.dense_max {
        Some(run(Method::Dense)?)
    } else {
        None
    };
    let case = format!("refine {coarse}->{fine}");
    let row = |method, seconds, max_rel_diff, compared, tolerance| Row {
        case: case.clone(),
        vertices: fine_mesh.num_vertices(),
        faces: fine_mesh.num_faces(),
        method,
        threads,
        seconds,
        max_rel_diff,
        compared,
        tolerance,
    };
    let everywhere = vec![true; fine_mesh.num_vertices()];
    let diff = dense
        .as_ref()
        .map(|(_, d)| max_rel_diff(&fast, d, &everywhere));
    let compared = if dense.is_some() {
        fine_mesh.num_vertices()
    } else {
        0
    };
    if let Some((seconds, _)) = dense {
        table.push(row("dense", seconds, Some(0.0), compared, None))?;
    }
    table.push(row(
        "fast",
        fast_seconds,
        diff,
        compared,
        Some(args.tolerance),
    ))
}

/// Every `n/count`-th vertex.
fn sample_mask(n: usize, count: usize) -> Vec<bool> {
    let stride = (n / count.max(1)).max(1);
    (0..n).map(|v| v % stride == stride / 2).collect()
}

/// Seconds of one direction of the quadratic map toward a smooth ν on `threads` threads (best
/// of as many runs as fit in `min_seconds`, at least one), and the direction itself.
fn time_direction(
    mesh: &TriMesh,
    moving: &[bool],
    threads: usize,
    cauchy: CauchyOptions,
    min_seconds: f64,
) -> Result<(f64, Vec<C64>)> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()?;
    let f = AnalyticMap::Quadratic.apply(&mesh.source_points());
    let nu: Vec<C64> = (0..mesh.num_faces())
        .map(|t| {
            let c: C64 = mesh.source_triangle(t).iter().sum::<C64>() / 3.0;
            C64::new(0.1 + 0.05 * c.re, 0.05 * c.im.sin())
        })
        .collect();
    let fixed = FixedPoints::at_zero_and_one(mesh);
    let (mut best, mut spent, mut values) = (f64::INFINITY, 0.0, Vec::new());
    while spent < min_seconds || values.is_empty() {
        let clock = Instant::now();
        values = pool.install(|| flow_direction_with(mesh, &f, &nu, fixed, moving, &cauchy));
        let seconds = clock.elapsed().as_secs_f64();
        best = best.min(seconds);
        spent += seconds;
    }
    Ok((best, values))
}

/// `max |a − b| / max |b|` over the vertices in `mask` (the plain difference where `b` is 0
/// on all of them).
fn max_rel_diff(a: &[C64], b: &[C64], mask: &[bool]) -> f64 {
    let picked = || (0..b.len()).filter(|&v| mask[v]);
    let scale = picked().map(|v| b[v].norm()).fold(0.0, f64::max);
    let diff = picked().map(|v| (a[v] - b[v]).norm()).fold(0.0, f64::max);
    if scale > 0.0 {
        diff / scale
    } else {
        diff
    }
}

/// Rows as a table, with the fast/dense speed-up of each case, or as JSON lines.
struct Table {
    json: bool,
    dense_seconds: Option<(String, usize, f64)>,
    rows: Vec<Row>,
}

impl Table {
    fn new(json: bool) -> Self {
        if !json {
            println!(
                "{:<22} {:>8} {:>8} {:>6} {:>3} {:>10} {:>10} {:>8} {:>8}",
                "case",
                "vertices",
                "faces",
                "method",
                "thr",
                "seconds",
                "rel.diff",
                "compared",
                "speedup"
            );
        }
        Self {
            json,
            dense_seconds: None,
            rows: Vec::new(),
        }
    }

    fn push(&mut self, row: Row) -> Result<()> {
        if self.json {
            println!("{}", serde_json::to_string(&row)?);
        } else {
            self.print(&row);
        }
        self.rows.push(row);
        Ok(())
    }

    fn print(&mut self, row: &Row) {
        let key = (row.case.clone(), row.threads);
        let speedup = match (&self.dense_seconds, row.method) {
            (Some((case, threads, dense)), "fast") if (case.clone(), *threads) == key => {
                format!("{:.1}", dense / row.seconds)
            }
            _ => String::from("-"),
        };
        if row.method == "dense" {
            self.dense_seconds = Some((row.case.clone(), row.threads, row.seconds));
        }
        let diff = row
            .max_rel_diff
            .map_or(String::from("-"), |d| format!("{d:.2e}"));
        println!(
            "{:<22} {:>8} {:>8} {:>6} {:>3} {:>10.3} {:>10} {:>8} {:>8}",
            row.case,
            row.vertices,
            row.faces,
            row.method,
            row.threads,
            row.seconds,
            diff,
            row.compared,
            speedup
        );
    }
}

/// One stage of one `--cortex` case.
#[derive(Debug, Serialize)]
struct StageRow {
    case: String,
    threads: usize,
    stage: String,
    seconds: f64,
    peak_mb: Option<f64>,
}

/// The stage table of the main job in `config`, per subdivision level and thread count: the
/// fastest of `--repeat` runs, the runs of all cases interleaved so that a busy machine slows
/// them alike. Each run is a `bhf --threads T run` of its own (a copy of the config with its
/// `subdivide` and `output_dir` changed, outputs in a fresh scratch folder, removed after
/// the run), so that its peak memory is its own.
fn cortex_rows(args: &BenchArgs, config: &Path) -> Result<()> {
    let (job, _) = crate::config::read_job(config)?;
    let crate::config::Job::Cortex(job) = job else {
        anyhow::bail!(
            "{}: --cortex needs a main-job config (job = \"cortex\")",
            config.display()
        );
    };
    ensure!(args.repeat > 0, "--repeat must be ≥ 1");
    let levels = if args.subdivide.is_empty() {
        vec![job.subdivide]
    } else {
        args.subdivide.clone()
    };
    let threads = if args.thread_counts.is_empty() {
        vec![rayon::current_num_threads()]
    } else {
        args.thread_counts.clone()
    };
    ensure!(
        threads.iter().all(|&t| t > 0),
        "--thread-counts must be ≥ 1"
    );
    let text = std::fs::read_to_string(config)
        .with_context(|| format!("{}: cannot read the config", config.display()))?;
    let table: toml::Table = text
        .parse()
        .with_context(|| format!("{}: not TOML", config.display()))?;
    let scratch = std::env::temp_dir().join(format!("bhf-bench-cortex-{}", std::process::id()));
    std::fs::create_dir_all(&scratch)
        .with_context(|| format!("{}: cannot make the scratch folder", scratch.display()))?;
    let result = cortex_cases(args, &table, &levels, &threads, &scratch);
    let _ = std::fs::remove_dir_all(&scratch);
    result
}

/// The runs of [`cortex_rows`] in `scratch`, and their table.
fn cortex_cases(
    args: &BenchArgs,
    table: &toml::Table,
    levels: &[usize],
    threads: &[usize],
    scratch: &Path,
) -> Result<()> {
    let own = table
        .get("flatmap")
        .and_then(|v| v.as_str())
        .unwrap_or("conformal")
        .to_string();
    let flatmaps = if args.flatmap.is_empty() {
        vec![own]
    } else {
        args.flatmap.clone()
    };
    let cases: Vec<(usize, usize, &str)> = levels
        .iter()
        .flat_map(|&l| threads.iter().map(move |&t| (l, t)))
        .flat_map(|(l, t)| flatmaps.iter().map(move |m| (l, t, m.as_str())))
        .collect();
    let mut best: Vec<Option<(f64, serde_json::Value)>> = vec![None; cases.len()];
    for _ in 0..args.repeat {
        for (k, &(level, t, flatmap)) in cases.iter().enumerate() {
            let dir = scratch.join(format!("s{level}-t{t}-{flatmap}"));
            let mut case = table.clone();
            case.insert("subdivide".into(), toml::Value::Integer(level as i64));
            case.insert("flatmap".into(), toml::Value::String(flatmap.to_string()));
            case.insert(
                "output_dir".into(),
                toml::Value::String(dir.to_string_lossy().into_owned()),
            );
            let case_config = scratch.join(format!("s{level}-t{t}-{flatmap}.toml"));
            std::fs::write(&case_config, toml::to_string(&case)?)?;
            let clock = Instant::now();
            let status = std::process::Command::new(std::env::current_exe()?)
                .args(["--threads", &t.to_string(), "run"])
                .arg(&case_config)
                .stdout(std::process::Stdio::null())
                .status()?;
            let seconds = clock.elapsed().as_secs_f64();
            ensure!(
                status.success(),
                "the run of subdivide = {level}, flatmap = {flatmap} on {t} threads failed"
            );
            let summary: serde_json::Value =
                serde_json::from_slice(&std::fs::read(dir.join("summary.json"))?)?;
            // Every run writes into a fresh folder, as a batch job writes each subject's own:
            // replacing the last run's files would time their deletion (at 160k vertices,
            // 113 MB and 0.05 s, waiting on the disk) in every run after the first.
            std::fs::remove_dir_all(&dir)
                .with_context(|| format!("{}: cannot remove the run's outputs", dir.display()))?;
            if best[k].as_ref().is_none_or(|(s, _)| seconds < *s) {
                best[k] = Some((seconds, summary));
            }
        }
    }
    if !crate::summary::json_on_stdout() {
        println!(
            "{:<30} {:>3} {:<18} {:>9} {:>9}",
            "case", "thr", "stage", "seconds", "peak MB"
        );
    }
    for (&(level, t, flatmap), found) in cases.iter().zip(best) {
        let (total, summary) = found.expect("at least one run");
        let case = format!(
            "{flatmap} subdivide={level} ({} v)",
            summary["patch_vertices"].as_u64().unwrap_or(0)
        );
        let stages = summary["stages"].as_array().cloned().unwrap_or_default();
        let peak = stages
            .iter()
            .filter_map(|s| s["peak_mb"].as_f64())
            .reduce(f64::max);
        let rows = stages
            .iter()
            .map(|s| {
                (
                    s["name"].as_str().unwrap_or("?").to_string(),
                    s["seconds"].as_f64().unwrap_or(f64::NAN),
                    s["peak_mb"].as_f64(),
                )
            })
            .chain([("total (process)".to_string(), total, peak)]);
        for (stage, seconds, peak_mb) in rows {
            let row = StageRow {
                case: case.clone(),
                threads: t,
                stage,
                seconds,
                peak_mb,
            };
            if crate::summary::json_on_stdout() {
                println!("{}", serde_json::to_string(&row)?);
            } else {
                let peak = row.peak_mb.map_or("-".into(), |p| format!("{p:.0}"));
                println!(
                    "{:<30} {:>3} {:<18} {:>9.3} {:>9}",
                    row.case, row.threads, row.stage, row.seconds, peak
                );
            }
        }
    }
    Ok(())
}
