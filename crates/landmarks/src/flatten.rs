//! The conformal map of a disk-like surface onto the unit disk, from two sparse solves.
//!
//! A conformal map φ of a disk onto the unit disk with φ(c) = 0 sends the boundary so that
//! the angle swept up to a boundary point is 2π times the harmonic measure, seen from c, of
//! the boundary arc before it; that measure is conformally invariant, so it can be read on
//! the surface itself from the flux of the Green's function with pole c. A harmonic map with
//! those boundary values is then φ (conformal maps are harmonic). Discretely: one Dirichlet
//! solve for the Green's function, one for the harmonic extension, both with cotangent weights.

use crate::LandmarkError;
use bhf_mesh::{cotan_weights, map_quality, DirichletSolver, MapQuality, TriMesh, C64};
use std::f64::consts::PI;

/// The unit-disk map of a patch and its distortion.
#[derive(Debug, Clone)]
pub struct Flattening {
    /// Disk position of every vertex, `V`.
    pub uv: Vec<C64>,
    /// The vertex sent to 0.
    pub centre: usize,
    pub quality: MapQuality,
    /// Whether the cotangent weights had to be clamped positive to avoid folds.
    pub clamped_weights: bool,
}

/// Maps a disk-topology mesh onto the unit disk, conformally up to discretization, with the
/// vertex farthest from the boundary at 0. Falls back to positive (clamped) weights, which
/// guarantee a fold-free map onto the convex disk (Tutte), if the cotangent map folds.
pub fn flatten_to_disk(mesh: &TriMesh) -> Result<Flattening, LandmarkError> {
    let topology = mesh.topology();
    let loops = topology.boundary_loops();
    if loops.len() != 1 || topology.euler_characteristic() != 1 {
        return Err(LandmarkError::NotADisk {
            loops: loops.len(),
            euler: topology.euler_characteristic(),
        });
    }
    let boundary = &loops[0];
    let centre = farthest_from_boundary(mesh, boundary);
    let weights = cotan_weights(mesh);
    let attempt = |clamp: bool| -> Result<Vec<C64>, LandmarkError> {
        let edges: Vec<(usize, usize, f64)> = topology
            .edges()
            .iter()
            .zip(&weights)
            .map(|(&[a, b], &w)| (a, b, if clamp { w.max(1e-3) } else { w }))
            .collect();
        let angles = boundary_angles(mesh.num_vertices(), &edges, boundary, centre)?;
        let mut fixed = vec![false; mesh.num_vertices()];
        for &v in boundary {
            fixed[v] = true;
        }
        let solver = DirichletSolver::new(&edges, &fixed)?;
        let place = |angles: &[f64]| {
            let mut values = vec![C64::new(0.0, 0.0); mesh.num_vertices()];
            for (&v, &theta) in boundary.iter().zip(angles) {
                values[v] = C64::from_polar(1.0, theta);
            }
            solver.solve(&values)
        };
        Ok(place(&angles))
    };
    let uv = attempt(false)?;
    let quality = map_quality(mesh, &uv);
    if quality.flipped_faces == 0 {
        return Ok(Flattening {
            uv,
            centre,
            quality,
            clamped_weights: false,
        });
    }
    let uv = attempt(true)?;
    let quality = map_quality(mesh, &uv);
    Ok(Flattening {
        uv,
        centre,
        quality,
        clamped_weights: true,
    })
}

/// Angles of the boundary vertices (in loop order) from the harmonic measure seen from
/// `centre`: the flux of the discrete Green's function out through each boundary vertex.
fn boundary_angles(
    n: usize,
    edges: &[(usize, usize, f64)],
    boundary: &[usize],
    centre: usize,
) -> Result<Vec<f64>, LandmarkError> {
    let mut fixed = vec![false; n];
    let mut values = vec![C64::new(0.0, 0.0); n];
    for &v in boundary {
        fixed[v] = true;
    }
    // Holding the pole at 1 makes the solution harmonic everywhere else: a multiple of the
    // Green's function, which is all the normalized measure needs.
    fixed[centre] = true;
    values[centre] = C64::new(1.0, 0.0);
    let green = DirichletSolver::new(edges, &fixed)?.solve(&values);
    let mut flux = vec![0.0; n];
    for &(a, b, w) in edges {
        flux[a] += w * (green[b].re - green[a].re);
        flux[b] += w * (green[a].re - green[b].re);
    }
    let measure: Vec<f64> = boundary.iter().map(|&v| flux[v].max(0.0)).collect();
    let total: f64 = measure.iter().sum();
    let mut swept = 0.0;
    Ok(measure
        .iter()
        .map(|&m| {
            let theta = 2.0 * PI * (swept + 0.5 * m) / total;
            swept += m;
            theta
        })
        .collect())
}

/// The vertex with the largest edge-path distance to the boundary (Dijkstra from it).
fn farthest_from_boundary(mesh: &TriMesh, boundary: &[usize]) -> usize {
    use std::cmp::Reverse;
    use std::collections::BinaryHeap;
    let p = mesh.positions();
    let mut neighbours = vec![Vec::new(); mesh.num_vertices()];
    for &[a, b] in mesh.topology().edges() {
        let d = (0..3)
            .map(|k| (p[a][k] - p[b][k]).powi(2))
            .sum::<f64>()
            .sqrt();
        neighbours[a].push((b, d));
        neighbours[b].push((a, d));
    }
    let mut dist = vec![f64::INFINITY; mesh.num_vertices()];
    let mut heap = BinaryHeap::new();
    for &v in boundary {
        dist[v] = 0.0;
        heap.push((Reverse(OrdF64(0.0)), v));
    }
    while let Some((Reverse(OrdF64(d)), v)) = heap.pop() {
        if d > dist[v] {
            continue;
        }
        for &(u, w) in &neighbours[v] {
            if d + w < dist[u] {
                dist[u] = d + w;
                heap.push((Reverse(OrdF64(d + w)), u));
            }
        }
    }
    (0..dist.len())
        .max_by(|&a, &b| dist[a].total_cmp(&dist[b]))
        .expect("vertices")
}

/// `f64` ordered by `total_cmp`, for the heap.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct OrdF64(pub f64);

impl Eq for OrdF64 {}

impl PartialOrd for OrdF64 {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for OrdF64 {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&other.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use bhf_mesh::grid;

    #[test]
    fn a_square_maps_conformally_onto_the_disk() {
        let mesh = grid(32);
        let flat = flatten_to_disk(&mesh).unwrap();
        assert_eq!(flat.quality.flipped_faces, 0);
        assert!(flat.uv.iter().all(|z| z.norm() <= 1.0 + 1e-12));
        // Only the corners of the square are singular for the conformal map.
        assert!(
            flat.quality.mean_abs_mu < 0.03,
            "mean |mu| {}",
            flat.quality.mean_abs_mu
        );
        assert!(flat.uv[flat.centre].norm() < 1e-12);
    }
}
