//! The regular triangulated grid on `[-1,1]²` used by the paper's experiments.

use crate::TriMesh;

/// The `n × n`-cell grid on `[-1,1]²`: `(n+1)²` points, vertex `(i, j)` at index
/// `j (n+1) + i` with position `(-1 + 2i/n, -1 + 2j/n, 0)`, two counter-clockwise triangles
/// per cell split along the diagonal `(i,j)–(i+1,j+1)`. For even `n`, the points 0 and 1 of
/// the plane are vertices.
///
/// Panics if `n == 0`.
pub fn grid(n: usize) -> TriMesh {
    assert!(n > 0, "a grid needs at least one cell");
    let side = n + 1;
    let coord = |i: usize| -1.0 + 2.0 * i as f64 / n as f64;
    let positions = (0..side * side)
        .map(|k| [coord(k % side), coord(k / side), 0.0])
        .collect();
    let mut faces = Vec::with_capacity(2 * n * n);
    for j in 0..n {
        for i in 0..n {
            let v00 = j * side + i;
            let (v10, v01, v11) = (v00 + 1, v00 + side, v00 + side + 1);
            faces.push([v00, v10, v11]);
            faces.push([v00, v11, v01]);
        }
    }
    TriMesh::new(positions, faces).expect("the regular grid is a valid mesh")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::C64;

    #[test]
    fn grid_is_a_disk_with_the_expected_counts() {
        let m = grid(4);
        assert_eq!(m.num_vertices(), 25);
        assert_eq!(m.num_faces(), 32);
        assert_eq!(m.topology().euler_characteristic(), 1);
        assert_eq!(m.topology().boundary_loops().len(), 1);
        assert_eq!(m.topology().boundary_loops()[0].len(), 16);
        let total: f64 = m.face_areas().iter().sum();
        assert!((total - 4.0).abs() < 1e-13);
    }

    #[test]
    fn zero_and_one_are_vertices_of_an_even_grid() {
        let m = grid(8);
        let p = m.source_points();
        assert_eq!(p[m.nearest_vertex(C64::new(0.0, 0.0))], C64::new(0.0, 0.0));
        assert_eq!(p[m.nearest_vertex(C64::new(1.0, 0.0))], C64::new(1.0, 0.0));
    }
}
