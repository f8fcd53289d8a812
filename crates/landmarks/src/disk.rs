//! Cutting a surface down to the disk the pipeline parameterizes.

use crate::LandmarkError;
use bhf_mesh::{reindexed, TriMesh};

/// A disk cut from a larger surface, with the map between their vertex ids.
#[derive(Debug, Clone)]
pub struct Patch {
    pub mesh: TriMesh,
    /// For each patch vertex, its id on the original surface.
    pub original: Vec<usize>,
    /// For each original vertex, its id on the patch (`None` if cut away).
    pub local: Vec<Option<usize>>,
    /// For each patch face, its index among the original faces.
    pub faces: Vec<usize>,
    /// Faces the cut dropped besides the removed region's: at pinched vertices, and ears.
    pub trimmed: Trimmed,
}

/// What [`cut_to_disk`] dropped to leave a disk every face of which can be mapped well.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Trimmed {
    /// Faces of smaller components.
    pub component_faces: usize,
    /// Faces at vertices where the rest would not be manifold.
    pub pinch_faces: usize,
    /// Faces with two or three sides on the boundary: on the disk all their corners would lie
    /// on the circle, a sliver of `|μ|` near 1 whatever the map.
    pub ear_faces: usize,
    /// Faces of small peninsulas: the smaller side (at most [`PENINSULA_FRACTION`] of the
    /// faces) of an inner edge whose ends are both on the boundary. On the disk such an edge is
    /// a chord of the circle, and the peninsula beyond it is squeezed into the thin cap.
    pub peninsula_faces: usize,
}

/// The largest share of the faces a cut-off peninsula may have.
pub const PENINSULA_FRACTION: f64 = 0.01;

/// Removes the largest connected region of the vertices where `remove` is set (e.g. the
/// medial wall; stray masked vertices elsewhere are kept so that they do not punch holes),
/// keeps the largest connected component of the rest, and checks that the result is a disk
/// (one boundary loop, Euler characteristic 1). Faces at vertices that the cut leaves
/// non-manifold are dropped too, and ears (faces with two sides on the boundary), until none
/// is left; [`Patch::trimmed`] counts them.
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
    let mut trimmed = Trimmed::default();
    loop {
        let before = kept.len();
        kept = largest_component(&kept, positions.len());
        trimmed.component_faces += before - kept.len();
        let pinched = pinched_vertices(&kept, positions.len());
        if pinched.iter().any(|&p| p) {
            let before = kept.len();
            kept.retain(|f| !f.iter().any(|&v| pinched[v]));
            trimmed.pinch_faces += before - kept.len();
            continue;
        }
        let ears = ear_faces(&kept);
        if ears.is_empty() {
            let peninsula = smallest_peninsula(&kept);
            if peninsula.is_empty() {
                break;
            }
            trimmed.peninsula_faces += peninsula.len();
            let mut cut = vec![false; kept.len()];
            for &t in &peninsula {
                cut[t] = true;
            }
            kept = (0..kept.len())
                .filter(|&t| !cut[t])
                .map(|t| kept[t])
                .collect();
            continue;
        }
        trimmed.ear_faces += ears.len();
        let mut is_ear = vec![false; kept.len()];
        for &t in &ears {
            is_ear[t] = true;
        }
        kept = (0..kept.len())
            .filter(|&t| !is_ear[t])
            .map(|t| kept[t])
            .collect();
    }
    let index: std::collections::HashMap<[usize; 3], usize> =
        faces.iter().enumerate().map(|(t, &f)| (f, t)).collect();
    let kept: Vec<usize> = kept.iter().map(|f| index[f]).collect();
    let mut patch = patch_of_faces(positions, faces, &kept)?;
    patch.trimmed = trimmed;
    Ok(patch)
}

/// The patch made of the faces `kept` (indices into `faces`), checked to be a disk (one
/// boundary loop, Euler characteristic 1); nothing is trimmed. For a subdivided surface whose
/// coarse cut is known: the children of the coarse patch's faces.
pub fn patch_of_faces(
    positions: &[[f64; 3]],
    faces: &[[usize; 3]],
    kept: &[usize],
) -> Result<Patch, LandmarkError> {
    if kept.is_empty() {
        return Err(LandmarkError::NothingLeft);
    }
    let (patch_faces, original) = reindexed(faces, kept, positions.len());
    let mut local = vec![None; positions.len()];
    for (i, &v) in original.iter().enumerate() {
        local[v] = Some(i);
    }
    let mesh = TriMesh::new(
        original.iter().map(|&v| positions[v]).collect(),
        patch_faces,
    )?;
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
        faces: kept.to_vec(),
        trimmed: Trimmed::default(),
    })
}

/// Faces with at least two sides on the boundary of `faces`.
fn ear_faces(faces: &[[usize; 3]]) -> Vec<usize> {
    let counts = edge_counts(faces);
    let on_boundary = |a: usize, b: usize| counts[&[a.min(b), a.max(b)]] == 1;
    (0..faces.len())
        .filter(|&t| {
            let f = faces[t];
            (0..3)
                .filter(|&k| on_boundary(f[k], f[(k + 1) % 3]))
                .count()
                >= 2
        })
        .collect()
}

/// The faces on the smaller side of an inner edge joining two boundary vertices, if that side
/// has at most [`PENINSULA_FRACTION`] of the faces (the first such edge in edge order).
fn smallest_peninsula(faces: &[[usize; 3]]) -> Vec<usize> {
    let counts = edge_counts(faces);
    let mut on_boundary = std::collections::HashSet::new();
    for (&[a, b], &n) in &counts {
        if n == 1 {
            on_boundary.insert(a);
            on_boundary.insert(b);
        }
    }
    let mut chords: Vec<[usize; 2]> = counts
        .iter()
        .filter(|&(&[a, b], &n)| n == 2 && on_boundary.contains(&a) && on_boundary.contains(&b))
        .map(|(&e, _)| e)
        .collect();
    chords.sort_unstable();
    let limit = (PENINSULA_FRACTION * faces.len() as f64) as usize;
    for chord in chords {
        let sides = sides_of(faces, chord);
        if let Some(small) = sides
            .into_iter()
            .filter(|s| s.len() <= limit)
            .min_by_key(Vec::len)
        {
            return small;
        }
    }
    Vec::new()
}

/// The face components of `faces` when they may not be crossed at the edge `cut`; empty if
/// the edge does not split them.
fn sides_of(faces: &[[usize; 3]], cut: [usize; 2]) -> Vec<Vec<usize>> {
    let mut by_edge: std::collections::HashMap<[usize; 2], Vec<usize>> =
        std::collections::HashMap::new();
    for (t, f) in faces.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (f[k], f[(k + 1) % 3]);
            by_edge.entry([a.min(b), a.max(b)]).or_default().push(t);
        }
    }
    let mut component = vec![usize::MAX; faces.len()];
    let mut sides = Vec::new();
    for seed in 0..faces.len() {
        if component[seed] != usize::MAX {
            continue;
        }
        let id = sides.len();
        let mut members = vec![seed];
        component[seed] = id;
        let mut k = 0;
        while k < members.len() {
            let f = faces[members[k]];
            k += 1;
            for j in 0..3 {
                let (a, b) = (f[j], f[(j + 1) % 3]);
                let e = [a.min(b), a.max(b)];
                if e == cut {
                    continue;
                }
                for &u in &by_edge[&e] {
                    if component[u] == usize::MAX {
                        component[u] = id;
                        members.push(u);
                    }
                }
            }
        }
        sides.push(members);
    }
    if sides.len() < 2 {
        Vec::new()
    } else {
        sides
    }
}

/// How many faces use each undirected edge `[lo, hi]`.
fn edge_counts(faces: &[[usize; 3]]) -> std::collections::HashMap<[usize; 2], usize> {
    let mut counts = std::collections::HashMap::new();
    for f in faces {
        for k in 0..3 {
            let (a, b) = (f[k], f[(k + 1) % 3]);
            *counts.entry([a.min(b), a.max(b)]).or_default() += 1;
        }
    }
    counts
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
    let edge_count = edge_counts(faces);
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
        // The grid's diagonals leave one triangle alone at two of its corners: those ears go.
        assert_eq!(patch.trimmed.ear_faces, 2);
        assert_eq!(patch.mesh.num_vertices(), p.len() - 2);
        assert!(ear_faces(patch.mesh.faces()).is_empty());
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
        assert_eq!(
            patch.mesh.num_vertices(),
            p.len() - 3 - patch.trimmed.ear_faces
        );
        assert!(patch.local[3 * 7 + 3].is_some());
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
        assert_eq!(patch.trimmed.component_faces, 1);
        assert_eq!(patch.mesh.num_vertices(), n - patch.trimmed.ear_faces);
        assert_eq!(patch.local[n], None);
    }
}
