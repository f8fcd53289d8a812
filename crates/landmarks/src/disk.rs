//! Cutting a surface down to the disk the pipeline parameterizes.

use crate::LandmarkError;
use bhf_mesh::TriMesh;

/// A disk cut from a larger surface, with the map between their vertex ids.
#[derive(Debug, Clone)]
pub struct Patch {
    pub mesh: TriMesh,
    /// For each patch vertex, its id on the original surface.
    pub original: Vec<usize>,
    /// For each original vertex, its id on the patch (`None` if cut away).
    pub local: Vec<Option<usize>>,
}

/// Removes the largest connected region of the vertices where `remove` is set (e.g. the
/// medial wall; stray masked vertices elsewhere are kept so that they do not punch holes),
/// keeps the largest connected component of the rest, and checks that the result is a disk
/// (one boundary loop, Euler characteristic 1). Faces at vertices that the cut leaves
/// non-manifold are dropped too.
pub fn cut_to_disk(
    positions: &[[f64; 3]],
    faces: &[[usize; 3]],
    remove: &[bool],
) -> Result<Patch, LandmarkError> {
    let remove = largest_masked_region(faces, remove);
    let mut kept: Vec<[usize; 3]> = faces
        .iter()
        .filter(|f| f.iter().all(|&v| !remove[v]))
        .copied()
        .collect();
    loop {
        kept = largest_component(&kept, positions.len());
        let pinched = pinched_vertices(&kept, positions.len());
        if !pinched.iter().any(|&p| p) {
            break;
        }
        kept.retain(|f| !f.iter().any(|&v| pinched[v]));
    }
    if kept.is_empty() {
        return Err(LandmarkError::NothingLeft);
    }
    let mut local = vec![None; positions.len()];
    let mut original = Vec::new();
    for &v in kept.iter().flatten() {
        if local[v].is_none() {
            local[v] = Some(original.len());
            original.push(v);
        }
    }
    let faces = kept
        .iter()
        .map(|f| f.map(|v| local[v].expect("kept")))
        .collect();
    let mesh = TriMesh::new(original.iter().map(|&v| positions[v]).collect(), faces)?;
    let topology = mesh.topology();
    let (loops, euler) = (
        topology.boundary_loops().len(),
        topology.euler_characteristic(),
    );
    if loops != 1 || euler != 1 {
        return Err(LandmarkError::NotADisk { loops, euler });
    }
    Ok(Patch {
        mesh,
        original,
        local,
    })
}

/// The largest edge-connected region of the masked vertices, as a mask.
fn largest_masked_region(faces: &[[usize; 3]], mask: &[bool]) -> Vec<bool> {
    let mut parent: Vec<usize> = (0..mask.len()).collect();
    for f in faces {
        for k in 0..3 {
            let (a, b) = (f[k], f[(k + 1) % 3]);
            if mask[a] && mask[b] {
                let (ra, rb) = (find(&mut parent, a), find(&mut parent, b));
                parent[ra.max(rb)] = ra.min(rb);
            }
        }
    }
    let mut size = vec![0usize; mask.len()];
    for v in (0..mask.len()).filter(|&v| mask[v]) {
        size[find(&mut parent, v)] += 1;
    }
    let Some(best) = (0..mask.len())
        .filter(|&v| mask[v])
        .max_by_key(|&r| (size[r], usize::MAX - r))
    else {
        return mask.to_vec();
    };
    let best = find(&mut parent, best);
    (0..mask.len())
        .map(|v| mask[v] && find(&mut parent, v) == best)
        .collect()
}

fn find(parent: &mut [usize], mut x: usize) -> usize {
    while parent[x] != x {
        parent[x] = parent[parent[x]];
        x = parent[x];
    }
    x
}

/// The faces of the largest edge-connected component.
fn largest_component(faces: &[[usize; 3]], num_vertices: usize) -> Vec<[usize; 3]> {
    let mut parent: Vec<usize> = (0..num_vertices).collect();
    for f in faces {
        for k in 0..3 {
            let (a, b) = (find(&mut parent, f[k]), find(&mut parent, f[(k + 1) % 3]));
            parent[a.max(b)] = a.min(b);
        }
    }
    let mut count = vec![0usize; num_vertices];
    for f in faces {
        count[find(&mut parent, f[0])] += 1;
    }
    let Some(best) = (0..num_vertices).max_by_key(|&r| (count[r], usize::MAX - r)) else {
        return Vec::new();
    };
    faces
        .iter()
        .filter(|f| find(&mut parent, f[0]) == best)
        .copied()
        .collect()
}

/// Vertices whose faces form more than one fan (or that sit on more than two boundary edges).
fn pinched_vertices(faces: &[[usize; 3]], num_vertices: usize) -> Vec<bool> {
    use std::collections::HashMap;
    let mut edge_count: HashMap<[usize; 2], usize> = HashMap::new();
    for f in faces {
        for k in 0..3 {
            let (a, b) = (f[k], f[(k + 1) % 3]);
            *edge_count.entry([a.min(b), a.max(b)]).or_default() += 1;
        }
    }
    let mut boundary_degree = vec![0usize; num_vertices];
    let mut pinched = vec![false; num_vertices];
    for (&[a, b], &n) in &edge_count {
        if n == 1 {
            boundary_degree[a] += 1;
            boundary_degree[b] += 1;
        } else if n > 2 {
            pinched[a] = true;
            pinched[b] = true;
        }
    }
    for v in 0..num_vertices {
        if boundary_degree[v] > 2 {
            pinched[v] = true;
        }
    }
    pinched
}

#[cfg(test)]
mod tests {
    use super::*;
    use bhf_mesh::grid;

    fn lifted(n: usize) -> (Vec<[f64; 3]>, Vec<[usize; 3]>) {
        let g = grid(n);
        (g.positions().to_vec(), g.faces().to_vec())
    }

    #[test]
    fn a_grid_is_a_disk_and_a_holed_grid_is_not() {
        let (p, f) = lifted(6);
        let patch = cut_to_disk(&p, &f, &vec![false; p.len()]).unwrap();
        assert_eq!(patch.mesh.num_vertices(), p.len());
        // Removing one interior vertex punches a hole: two boundary loops.
        let mut remove = vec![false; p.len()];
        remove[3 * 7 + 3] = true;
        assert_eq!(
            cut_to_disk(&p, &f, &remove).unwrap_err(),
            LandmarkError::NotADisk { loops: 2, euler: 0 }
        );
        // Removing a corner region and a stray vertex: the stray one is kept, a disk remains.
        remove[3 * 7 + 3] = true;
        remove[0] = true;
        remove[1] = true;
        remove[7] = true;
        let patch = cut_to_disk(&p, &f, &remove).unwrap();
        assert_eq!(patch.mesh.num_vertices(), p.len() - 3);
    }

    #[test]
    fn a_closed_sphere_is_not_a_disk() {
        let p = vec![
            [0.0, 0.0, 1.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [-1.0, 0.0, 0.0],
            [0.0, -1.0, 0.0],
            [0.0, 0.0, -1.0],
        ];
        let f = vec![
            [0, 1, 2],
            [0, 2, 3],
            [0, 3, 4],
            [0, 4, 1],
            [5, 2, 1],
            [5, 3, 2],
            [5, 4, 3],
            [5, 1, 4],
        ];
        assert_eq!(
            cut_to_disk(&p, &f, &[false; 6]).unwrap_err(),
            LandmarkError::NotADisk { loops: 0, euler: 2 }
        );
    }

    #[test]
    fn the_largest_component_is_kept() {
        let (mut p, mut f) = lifted(4);
        let n = p.len();
        p.extend([[5.0, 5.0, 0.0], [6.0, 5.0, 0.0], [5.0, 6.0, 0.0]]);
        f.push([n, n + 1, n + 2]);
        let patch = cut_to_disk(&p, &f, &vec![false; p.len()]).unwrap();
        assert_eq!(patch.mesh.num_vertices(), n);
        assert_eq!(patch.local[n], None);
    }
}
