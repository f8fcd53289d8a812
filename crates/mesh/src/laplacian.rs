//! Edge weights of the two graphs the pipeline solves Laplace problems on: the vertex graph
//! (cotangent weights) and the face graph (dual edges).

use crate::TriMesh;

/// Cotangent weight of every edge, `½ (cot α + cot β)` over the angles opposite it in its one
/// or two faces, from the source geometry; `E` values in `mesh.topology().edges()` order.
/// Negative on edges of non-Delaunay pairs.
pub fn cotan_weights(mesh: &TriMesh) -> Vec<f64> {
    let topology = mesh.topology();
    let mut weights = vec![0.0; topology.edges().len()];
    for (f, sides) in topology.face_edges().iter().enumerate() {
        let t = mesh.source_triangle(f);
        for (k, &e) in sides.iter().enumerate() {
            // Side k joins corners k and k+1; the angle opposite it sits at corner k+2.
            let apex = t[(k + 2) % 3];
            let (a, b) = (t[k] - apex, t[(k + 1) % 3] - apex);
            let cot = (a.re * b.re + a.im * b.im) / (a.re * b.im - a.im * b.re);
            weights[e] += 0.5 * cot;
        }
    }
    weights
}

/// The face graph's edges `(face a, face b, weight)`, one per interior mesh edge, weight =
/// length of the shared edge / distance between the two centroids (3D lengths for a surface).
pub fn dual_edges(mesh: &TriMesh) -> Vec<(usize, usize, f64)> {
    let p = mesh.positions();
    let centroid = |f: usize| {
        let [a, b, c] = mesh.faces()[f].map(|v| p[v]);
        [0, 1, 2].map(|k| (a[k] + b[k] + c[k]) / 3.0)
    };
    let distance =
        |a: [f64; 3], b: [f64; 3]| (0..3).map(|k| (a[k] - b[k]).powi(2)).sum::<f64>().sqrt();
    let topology = mesh.topology();
    topology
        .edges()
        .iter()
        .zip(topology.edge_faces())
        .filter_map(|(&[lo, hi], faces)| match *faces {
            [Some(a), Some(b)] => Some((
                a,
                b,
                distance(p[lo], p[hi]) / distance(centroid(a), centroid(b)),
            )),
            _ => None,
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid;

    #[test]
    fn cotan_weights_of_the_regular_grid() {
        // Right isosceles triangles: axis edges get ½(cot 45° + cot 45°) = 1 inside, ½ on the
        // boundary; diagonals are opposite right angles: 0.
        let mesh = grid(2);
        let w = cotan_weights(&mesh);
        for (&[a, b], &weight) in mesh.topology().edges().iter().zip(&w) {
            let (pa, pb) = (mesh.positions()[a], mesh.positions()[b]);
            let diagonal = pa[0] != pb[0] && pa[1] != pb[1];
            let boundary =
                (pa[0] == pb[0] && pa[0].abs() == 1.0) || (pa[1] == pb[1] && pa[1].abs() == 1.0);
            let expected = if diagonal {
                0.0
            } else if boundary {
                0.5
            } else {
                1.0
            };
            assert!((weight - expected).abs() < 1e-14, "edge {a}-{b}: {weight}");
        }
    }

    #[test]
    fn dual_edges_join_neighbouring_faces() {
        let mesh = grid(3);
        let d = dual_edges(&mesh);
        let interior = mesh.topology().edges().len() - mesh.topology().boundary_loops()[0].len();
        assert_eq!(d.len(), interior);
        assert!(d.iter().all(|&(_, _, w)| w > 0.0 && w.is_finite()));
    }
}
