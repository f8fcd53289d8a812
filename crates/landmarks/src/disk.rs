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
    let (kept, trimmed) = disk_faces(faces, remove, positions.len());
    let mut patch = patch_of_faces(positions, faces, &kept)?;
    patch.trimmed = trimmed;
    Ok(patch)
}

/// The faces [`cut_to_disk`] keeps (indices into `faces`, in their order) and what it trims,
/// before the patch is built or checked: what the disk will hold is known while its mesh is
/// made. `num_vertices`: the vertex count of `faces` (and of `remove`'s flags).
pub fn disk_faces(
    faces: &[[usize; 3]],
    remove: &[bool],
    num_vertices: usize,
) -> (Vec<usize>, Trimmed) {
    let remove = largest_masked_region(faces, remove);
    // The faces left, as ids into `faces` and as their vertices (what the tests read).
    let mut ids: Vec<usize> = (0..faces.len())
        .filter(|&t| faces[t].iter().all(|&v| !remove[v]))
        .collect();
    let mut kept: Vec<[usize; 3]> = ids.iter().map(|&t| faces[t]).collect();
    let mut trimmed = Trimmed::default();
    loop {
        let largest = largest_component(&kept, num_vertices);
        trimmed.component_faces += retain_faces(&mut ids, &mut kept, |t| largest[t]);
        // One count of the edges serves every test of this round.
        let counts = EdgeCounts::new(&kept);
        let pinched = pinched_vertices(&counts, num_vertices);
        if pinched.iter().any(|&p| p) {
            let at_pinch: Vec<bool> = kept.iter().map(|f| f.iter().any(|&v| pinched[v])).collect();
            trimmed.pinch_faces += retain_faces(&mut ids, &mut kept, |t| !at_pinch[t]);
            continue;
        }
        let ears = ear_faces(&kept, &counts);
        let (cut, count) = if ears.is_empty() {
            let peninsula = smallest_peninsula(&kept, &counts);
            if peninsula.is_empty() {
                break;
            }
            (peninsula, &mut trimmed.peninsula_faces)
        } else {
            (ears, &mut trimmed.ear_faces)
        };
        let mut is_cut = vec![false; kept.len()];
        for &t in &cut {
            is_cut[t] = true;
        }
        *count += retain_faces(&mut ids, &mut kept, |t| !is_cut[t]);
    }
    (ids, trimmed)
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
/// `counts`: the [`EdgeCounts`] of `faces`.
fn ear_faces(faces: &[[usize; 3]], counts: &EdgeCounts) -> Vec<usize> {
    let on_boundary = |a: usize, b: usize| counts.count(a, b) == 1;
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
/// `counts`: the [`EdgeCounts`] of `faces`.
fn smallest_peninsula(faces: &[[usize; 3]], counts: &EdgeCounts) -> Vec<usize> {
    let num_vertices = faces.iter().flatten().max().map_or(0, |&v| v + 1);
    let mut on_boundary = vec![false; num_vertices];
    for ([a, b], n) in counts.iter() {
        if n == 1 {
            on_boundary[a] = true;
            on_boundary[b] = true;
        }
    }
    // In edge order, which is sorted.
    let chords: Vec<[usize; 2]> = counts
        .iter()
        .filter(|&([a, b], n)| n == 2 && on_boundary[a] && on_boundary[b])
        .map(|(e, _)| e)
        .collect();
    let limit = (PENINSULA_FRACTION * faces.len() as f64) as usize;
    for chord in chords {
        let sides = sides_of(faces, counts, chord);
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
/// `counts`: the [`EdgeCounts`] of `faces`.
fn sides_of(faces: &[[usize; 3]], counts: &EdgeCounts, cut: [usize; 2]) -> Vec<Vec<usize>> {
    let edge = |f: &[usize; 3], k: usize| {
        counts
            .index(f[k], f[(k + 1) % 3])
            .expect("every side of a face is counted")
    };
    // The faces of each edge, at the edge's position: two at most where this runs (no vertex
    // is pinched by then), but any number is kept.
    let mut first = vec![0; counts.edges.len() + 1];
    for f in faces {
        for k in 0..3 {
            first[edge(f, k) + 1] += 1;
        }
    }
    for e in 0..counts.edges.len() {
        first[e + 1] += first[e];
    }
    let mut of_edge = vec![0; first[counts.edges.len()]];
    let mut fill = first.clone();
    for (t, f) in faces.iter().enumerate() {
        for k in 0..3 {
            let e = edge(f, k);
            of_edge[fill[e]] = t;
            fill[e] += 1;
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
                if [a.min(b), a.max(b)] == cut {
                    continue;
                }
                let e = edge(&f, j);
                for &u in &of_edge[first[e]..first[e + 1]] {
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

/// How many faces use each undirected edge `[lo, hi]`, in edge order (by `lo`, then `hi`).
/// The sides are bucketed at their lower vertex and counted by sorting each bucket: no
/// hashing, which on a native-resolution hemisphere (a million sides, counted in every round
/// of the cut) took most of the cut's time.
struct EdgeCounts {
    /// Per vertex `lo`, where its edges start in `edges`; its edges end at `end[lo]`.
    start: Vec<usize>,
    end: Vec<usize>,
    /// `(hi, faces)` per edge.
    edges: Vec<(usize, usize)>,
}

impl EdgeCounts {
    fn new(faces: &[[usize; 3]]) -> Self {
        let sides = |&f: &[usize; 3]| (0..3).map(move |k| (f[k], f[(k + 1) % 3]));
        let num_vertices = faces.iter().flatten().max().map_or(0, |&v| v + 1);
        let mut start = vec![0; num_vertices + 1];
        for (a, b) in faces.iter().flat_map(sides) {
            start[a.min(b) + 1] += 1;
        }
        for v in 0..num_vertices {
            start[v + 1] += start[v];
        }
        let mut his = vec![0; start[num_vertices]];
        let mut fill = start.clone();
        for (a, b) in faces.iter().flat_map(sides) {
            let lo = a.min(b);
            his[fill[lo]] = a.max(b);
            fill[lo] += 1;
        }
        let mut edges = Vec::with_capacity(his.len() / 2 + 1);
        let mut end = vec![0; num_vertices];
        for lo in 0..num_vertices {
            let bucket = &mut his[start[lo]..start[lo + 1]];
            bucket.sort_unstable();
            // Buckets only shrink when counted, so each one's edges fit where its sides were.
            let first = edges.len();
            for &hi in bucket.iter() {
                match edges[first..].last_mut() {
                    Some((last, count)) if *last == hi => *count += 1,
                    _ => edges.push((hi, 1)),
                }
            }
            start[lo] = first;
            end[lo] = edges.len();
        }
        Self { start, end, edges }
    }

    /// The position of the edge `{a, b}` in edge order, if a face uses it.
    fn index(&self, a: usize, b: usize) -> Option<usize> {
        let (lo, hi) = (a.min(b), a.max(b));
        let range = *self.start.get(lo)?..*self.end.get(lo)?;
        let at = self.edges[range.clone()]
            .binary_search_by_key(&hi, |e| e.0)
            .ok()?;
        Some(range.start + at)
    }

    /// How many faces use the edge `{a, b}`.
    fn count(&self, a: usize, b: usize) -> usize {
        self.index(a, b).map_or(0, |e| self.edges[e].1)
    }

    /// Every edge `[lo, hi]` with its count, in edge order.
    fn iter(&self) -> impl Iterator<Item = ([usize; 2], usize)> + '_ {
        (0..self.end.len()).flat_map(move |lo| {
            self.edges[self.start[lo]..self.end[lo]]
                .iter()
                .map(move |&(hi, n)| ([lo, hi], n))
        })
    }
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

/// Per face, whether it is in the largest edge-connected component.
fn largest_component(faces: &[[usize; 3]], num_vertices: usize) -> Vec<bool> {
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
        return vec![false; faces.len()];
    };
    faces
        .iter()
        .map(|f| find(&mut parent, f[0]) == best)
        .collect()
}

/// Keeps the faces `t` (positions in `kept`, whose ids into the surface are `ids`) for which
/// `keep(t)`; returns how many were dropped.
fn retain_faces(
    ids: &mut Vec<usize>,
    kept: &mut Vec<[usize; 3]>,
    keep: impl Fn(usize) -> bool,
) -> usize {
    let before = kept.len();
    let mut t = 0;
    ids.retain(|_| {
        t += 1;
        keep(t - 1)
    });
    let mut t = 0;
    kept.retain(|_| {
        t += 1;
        keep(t - 1)
    });
    before - kept.len()
}

/// Vertices whose faces form more than one fan (or that sit on more than two boundary edges).
/// `counts`: the [`EdgeCounts`] of the faces.
fn pinched_vertices(counts: &EdgeCounts, num_vertices: usize) -> Vec<bool> {
    let mut boundary_degree = vec![0usize; num_vertices];
    let mut pinched = vec![false; num_vertices];
    for ([a, b], n) in counts.iter() {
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
        assert!(ear_faces(patch.mesh.faces(), &EdgeCounts::new(patch.mesh.faces())).is_empty());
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
