//! Placing the local maps into the global disk and BHF-inpainting the gaps between them.

use crate::LocalSolution;
use bhf_inpaint::{inpaint, InpaintError, InpaintOptions, Inpainting};
use bhf_mesh::{MeshError, TriMesh, C64};
use thiserror::Error;

/// Why the local maps cannot be joined.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum StitchError {
    #[error("the disk map is not a valid planar domain: {0}")]
    Domain(#[from] MeshError),
    #[error("inpainting the gaps failed: {0}")]
    Inpaint(#[from] InpaintError),
}

/// The global map and how it was made.
#[derive(Debug, Clone)]
pub struct Assembly {
    /// The global map on every patch vertex, `V`.
    pub map: Vec<C64>,
    /// Per vertex, the subproblem whose region holds it (`None` in the gaps).
    pub subproblem: Vec<Option<usize>>,
    /// The inpainting of the gaps (`None` when the regions cover everything).
    pub inpainting: Option<Inpainting>,
}

/// The disk map `uv` (`V`) of `patch_faces` (`F × 3`) with each local solution placed on its
/// region; the other vertices, except the disk's boundary, are unknown and inpainted by
/// Algorithm 1 on the disk as the domain.
pub fn assemble(
    uv: &[C64],
    patch_faces: &[[usize; 3]],
    solutions: &[LocalSolution],
    options: &InpaintOptions,
    progress: impl FnMut(&bhf_inpaint::InpaintRecord),
) -> Result<Assembly, StitchError> {
    let disk = TriMesh::new(
        uv.iter().map(|z| [z.re, z.im, 0.0]).collect(),
        patch_faces.to_vec(),
    )?;
    let mut f0 = uv.to_vec();
    let mut subproblem = vec![None; uv.len()];
    for solution in solutions {
        for &(v, [x, y]) in &solution.values {
            f0[v] = C64::new(x, y);
            subproblem[v] = Some(solution.id);
        }
    }
    let boundary = disk.topology().boundary_vertex_mask();
    let unknown: Vec<bool> = (0..uv.len())
        .map(|v| subproblem[v].is_none() && !boundary[v])
        .collect();
    if !unknown.iter().any(|&u| u) {
        return Ok(Assembly {
            map: f0,
            subproblem,
            inpainting: None,
        });
    }
    let result = inpaint(&disk, &f0, &unknown, options, progress)?;
    Ok(Assembly {
        map: result.map.clone(),
        subproblem,
        inpainting: Some(result),
    })
}
