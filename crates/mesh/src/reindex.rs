//! Some faces of a mesh as a mesh of their own.

/// The faces `kept` (indices into `faces`, F × 3 over `num_vertices` vertices) re-indexed
/// over the vertices they use, numbered in order of first use; returns those faces and, per
/// new vertex, its id in the original mesh.
///
/// ```
/// let faces = [[0, 1, 2], [1, 3, 2], [3, 4, 2]];
/// let (sub, original) = bhf_mesh::reindexed(&faces, &[2, 1], 5);
/// assert_eq!(sub, vec![[0, 1, 2], [3, 0, 2]]);
/// assert_eq!(original, vec![3, 4, 2, 1]);
/// ```
pub fn reindexed(
    faces: &[[usize; 3]],
    kept: &[usize],
    num_vertices: usize,
) -> (Vec<[usize; 3]>, Vec<usize>) {
    let mut local = vec![usize::MAX; num_vertices];
    let mut original = Vec::new();
    let sub = kept
        .iter()
        .map(|&t| {
            faces[t].map(|v| {
                if local[v] == usize::MAX {
                    local[v] = original.len();
                    original.push(v);
                }
                local[v]
            })
        })
        .collect();
    (sub, original)
}
