//! `bhf bench`: wall-clock time of one dense BHF direction on regular grids, on one thread
//! and on all threads, measured side by side in the same run.

use anyhow::{ensure, Result};
use bhf_flow::{flow_direction, FixedPoints};
use bhf_mesh::{grid, AnalyticMap, TriMesh, C64};
use clap::Args;
use serde::Serialize;
use std::time::Instant;

#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Grid sizes in points per side (odd: 33 is a 32×32-cell grid).
    #[arg(long, value_delimiter = ',', default_values_t = vec![33, 65, 129])]
    pub sizes: Vec<usize>,
    /// Print one JSON object per row instead of a table.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Serialize)]
struct Row {
    case: String,
    vertices: usize,
    faces: usize,
    method: &'static str,
    threads: usize,
    seconds: f64,
    /// Largest |ḟ_threads − ḟ_1 thread| / max |ḟ|: 0 means bit-identical.
    max_rel_diff: f64,
}

pub fn run(args: &BenchArgs) -> Result<()> {
    ensure!(
        args.sizes.iter().all(|&s| s >= 3 && s % 2 == 1),
        "--sizes must be odd numbers ≥ 3"
    );
    let all = rayon::current_num_threads();
    if !args.json {
        println!("one dense BHF direction, all faces active ({all} threads available)");
        println!(
            "{:<16} {:>8} {:>8} {:>8} {:>10} {:>10}",
            "case", "vertices", "faces", "threads", "seconds", "speedup"
        );
    }
    for &size in &args.sizes {
        let mesh = grid(size - 1);
        let case = format!("direction {size}x{size}");
        let (single, reference) = time_direction(&mesh, 1)?;
        let (parallel, values) = time_direction(&mesh, all)?;
        let rows = [
            Row {
                case: case.clone(),
                vertices: mesh.num_vertices(),
                faces: mesh.num_faces(),
                method: "dense",
                threads: 1,
                seconds: single,
                max_rel_diff: 0.0,
            },
            Row {
                case,
                vertices: mesh.num_vertices(),
                faces: mesh.num_faces(),
                method: "dense",
                threads: all,
                seconds: parallel,
                max_rel_diff: max_rel_diff(&values, &reference),
            },
        ];
        for row in &rows {
            if args.json {
                println!("{}", serde_json::to_string(row)?);
            } else {
                println!(
                    "{:<16} {:>8} {:>8} {:>8} {:>10.3} {:>10}",
                    row.case,
                    row.vertices,
                    row.faces,
                    row.threads,
                    row.seconds,
                    if row.threads == 1 {
                        String::from("1.00")
                    } else {
                        format!("{:.2}", single / row.seconds)
                    }
                );
            }
        }
    }
    Ok(())
}

/// Seconds of one direction on `threads` threads (best of as many runs as fit in ~1 s, at
/// least one), and the direction itself.
fn time_direction(mesh: &TriMesh, threads: usize) -> Result<(f64, Vec<C64>)> {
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
    let moving = vec![true; mesh.num_vertices()];
    let (mut best, mut spent, mut values) = (f64::INFINITY, 0.0, Vec::new());
    while spent < 1.0 || values.is_empty() {
        let clock = Instant::now();
        values = pool.install(|| flow_direction(mesh, &f, &nu, fixed, &moving));
        let seconds = clock.elapsed().as_secs_f64();
        best = best.min(seconds);
        spent += seconds;
    }
    Ok((best, values))
}

fn max_rel_diff(a: &[C64], b: &[C64]) -> f64 {
    let scale = b.iter().map(|v| v.norm()).fold(0.0, f64::max);
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).norm())
        .fold(0.0, f64::max)
        / scale
}
