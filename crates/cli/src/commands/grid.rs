//! `bhf grid`: the regular grid on [-1,1]², optionally carrying the μ of a known map.

use crate::map_file::complex_array;
use anyhow::Result;
use bhf_io::MeshData;
use bhf_mesh::{beltrami_coefficients, grid, AnalyticMap};
use clap::Args;
use std::path::PathBuf;

#[derive(Debug, Args)]
pub struct GridArgs {
    /// Cells per side: the grid has (N+1)² points and 2N² triangles.
    #[arg(long)]
    pub n: usize,
    /// Output mesh (.vtp or .vtk).
    #[arg(long)]
    pub output: PathBuf,
    /// Attach the cell array `mu` of a known diffeomorphism (bump | quadratic), and its values
    /// as the point array `f_true`: a ready input for `bhf reconstruct`.
    #[arg(long, value_name = "MAP")]
    pub mu_of: Option<AnalyticMap>,
}

pub fn run(args: &GridArgs) -> Result<()> {
    crate::config::check_grid("--n", args.n).map_err(anyhow::Error::msg)?;
    let mesh = grid(args.n);
    let mut data = MeshData {
        points: mesh.positions().to_vec(),
        triangles: mesh.faces().to_vec(),
        lines: Vec::new(),
        point_data: Vec::new(),
        cell_data: Vec::new(),
        tcoords: None,
    };
    if let Some(map) = args.mu_of {
        let truth = map.apply(&mesh.source_points());
        data.cell_data.push(complex_array(
            "mu",
            &beltrami_coefficients(&mesh, &truth),
            2,
        ));
        data.point_data.push(complex_array("f_true", &truth, 3));
    }
    let mut outputs = bhf_io::OutputSet::new();
    bhf_io::write_mesh(&outputs.stage(&args.output)?, &data)?;
    outputs.commit()?;
    tracing::info!(
        "wrote {}: {} points, {} triangles",
        args.output.display(),
        mesh.num_vertices(),
        mesh.num_faces()
    );
    Ok(())
}
