//! Combinatorics of a triangle mesh: edges, face adjacency, boundary loops.

use crate::MeshError;

/// The combinatorial structure of a manifold, consistently oriented triangle mesh.
///
/// Edge `e` joins `edges[e] = [lo, hi]` with `lo < hi`. Face `f` has directed edges
/// `v[k] → v[(k+1)%3]` for `k = 0, 1, 2`, which are `face_edges[f][k]`.
#[derive(Debug, Clone)]
pub struct Topology {
    edges: Vec<[usize; 2]>,
    face_edges: Vec<[usize; 3]>,
    /// `[face traversing lo → hi, face traversing hi → lo]`.
    edge_faces: Vec<[Option<usize>; 2]>,
    boundary_loops: Vec<Vec<usize>>,
    num_vertices: usize,
}

impl Topology {
    /// Builds the topology of `faces` over `num_vertices` vertices, rejecting non-manifold
    /// edges and vertices, inconsistent orientation and unreferenced vertices.
    ///
    /// Faces must already have in-range, distinct vertex ids.
    pub fn new(num_vertices: usize, faces: &[[usize; 3]]) -> Result<Self, MeshError> {
        let (edges, face_edges, edge_faces) = collect_edges(num_vertices, faces)?;
        check_vertices_used(num_vertices, faces)?;
        check_vertex_fans(num_vertices, faces, &face_edges, &edge_faces)?;
        let boundary_loops = trace_boundary_loops(faces, &face_edges, &edge_faces, num_vertices);
        Ok(Self {
            edges,
            face_edges,
            edge_faces,
            boundary_loops,
            num_vertices,
        })
    }

    /// Undirected edges `[lo, hi]`, `lo < hi`; shape `E × 2`.
    pub fn edges(&self) -> &[[usize; 2]] {
        &self.edges
    }

    /// For each face, the edge index of each directed side `v[k] → v[k+1]`; shape `F × 3`.
    pub fn face_edges(&self) -> &[[usize; 3]] {
        &self.face_edges
    }

    /// For each edge, the face that traverses it `lo → hi` and the one that traverses it
    /// `hi → lo` (one of them is `None` on the boundary); shape `E × 2`.
    pub fn edge_faces(&self) -> &[[Option<usize>; 2]] {
        &self.edge_faces
    }

    /// The faces across each side of face `f` (`None` on the boundary), side `k` being
    /// `v[k] → v[k+1]`.
    pub fn face_neighbors(&self, f: usize) -> [Option<usize>; 3] {
        self.face_edges[f].map(|e| {
            let [a, b] = self.edge_faces[e];
            if a == Some(f) {
                b
            } else {
                a
            }
        })
    }

    /// Whether edge `e` has a face on one side only.
    pub fn is_boundary_edge(&self, e: usize) -> bool {
        self.edge_faces[e].iter().any(Option::is_none)
    }

    /// Closed boundary loops as vertex lists, each following the faces' orientation (for a
    /// counter-clockwise planar disk, the outer loop runs counter-clockwise).
    pub fn boundary_loops(&self) -> &[Vec<usize>] {
        &self.boundary_loops
    }

    /// Vertices on some boundary loop, as a per-vertex flag.
    pub fn boundary_vertex_mask(&self) -> Vec<bool> {
        let mut mask = vec![false; self.num_vertices];
        for &v in self.boundary_loops.iter().flatten() {
            mask[v] = true;
        }
        mask
    }

    /// `V - E + F`: 2 for a sphere, 1 for a disk, `2 - 2g - b` in general.
    pub fn euler_characteristic(&self) -> i64 {
        self.num_vertices as i64 - self.edges.len() as i64 + self.face_edges.len() as i64
    }
}

type EdgeTables = (Vec<[usize; 2]>, Vec<[usize; 3]>, Vec<[Option<usize>; 2]>);

/// Edges numbered in the order the faces first meet them. Each side is looked up among the
/// edges already met at its lower vertex: a vertex has a handful, so scanning them is several
/// times faster than hashing every side (this runs for every mesh the job builds).
fn collect_edges(num_vertices: usize, faces: &[[usize; 3]]) -> Result<EdgeTables, MeshError> {
    let sides = |face: [usize; 3]| (0..3).map(move |k| (face[k], face[(k + 1) % 3]));
    // Room for every side at its lower vertex; the edges met there fill it from the start.
    let mut start = vec![0; num_vertices + 1];
    for (a, b) in faces.iter().flat_map(|&face| sides(face)) {
        start[a.min(b) + 1] += 1;
    }
    for v in 0..num_vertices {
        start[v + 1] += start[v];
    }
    let mut met: Vec<(usize, usize)> = vec![(usize::MAX, usize::MAX); start[num_vertices]];
    let mut met_count = vec![0; num_vertices];
    let mut edges = Vec::with_capacity(faces.len() * 3 / 2 + 2);
    let mut edge_faces: Vec<[Option<usize>; 2]> = Vec::with_capacity(edges.capacity());
    let mut face_edges = Vec::with_capacity(faces.len());
    for (f, face) in faces.iter().enumerate() {
        let mut face_sides = [0; 3];
        for (k, (a, b)) in sides(*face).enumerate() {
            let key = [a.min(b), a.max(b)];
            let at = &mut met[start[key[0]]..start[key[0]] + met_count[key[0]]];
            let e = match at.iter().find(|&&(hi, _)| hi == key[1]) {
                Some(&(_, e)) => e,
                None => {
                    edges.push(key);
                    edge_faces.push([None, None]);
                    met[start[key[0]] + met_count[key[0]]] = (key[1], edges.len() - 1);
                    met_count[key[0]] += 1;
                    edges.len() - 1
                }
            };
            let slot = usize::from(a > b);
            match edge_faces[e][slot] {
                None => edge_faces[e][slot] = Some(f),
                Some(other) => {
                    return Err(if edge_faces[e][1 - slot].is_some() {
                        MeshError::NonManifoldEdge(key[0], key[1])
                    } else {
                        MeshError::InconsistentOrientation(other, f, a, b)
                    })
                }
            }
            face_sides[k] = e;
        }
        face_edges.push(face_sides);
    }
    Ok((edges, face_edges, edge_faces))
}

fn check_vertices_used(num_vertices: usize, faces: &[[usize; 3]]) -> Result<(), MeshError> {
    let mut used = vec![false; num_vertices];
    for &v in faces.iter().flatten() {
        used[v] = true;
    }
    match used.iter().position(|&u| !u) {
        Some(v) => Err(MeshError::IsolatedVertex(v)),
        None => Ok(()),
    }
}

/// A manifold vertex has one fan of faces around it: the corners at the vertex, joined across
/// the interior edges that contain it, form one connected class.
fn check_vertex_fans(
    num_vertices: usize,
    faces: &[[usize; 3]],
    face_edges: &[[usize; 3]],
    edge_faces: &[[Option<usize>; 2]],
) -> Result<(), MeshError> {
    let mut classes = UnionFind::new(faces.len() * 3);
    let corner = |f: usize, v: usize| 3 * f + faces[f].iter().position(|&x| x == v).unwrap();
    for (f, sides) in face_edges.iter().enumerate() {
        for (k, &e) in sides.iter().enumerate() {
            if let [Some(g), Some(h)] = edge_faces[e] {
                let other = if g == f { h } else { g };
                if other > f {
                    for v in [faces[f][k], faces[f][(k + 1) % 3]] {
                        classes.union(corner(f, v), corner(other, v));
                    }
                }
            }
        }
    }
    let mut root_of_vertex = vec![usize::MAX; num_vertices];
    for (f, face) in faces.iter().enumerate() {
        for (k, &v) in face.iter().enumerate() {
            let root = classes.find(3 * f + k);
            if root_of_vertex[v] == usize::MAX {
                root_of_vertex[v] = root;
            } else if root_of_vertex[v] != root {
                return Err(MeshError::NonManifoldVertex(v));
            }
        }
    }
    Ok(())
}

fn trace_boundary_loops(
    faces: &[[usize; 3]],
    face_edges: &[[usize; 3]],
    edge_faces: &[[Option<usize>; 2]],
    num_vertices: usize,
) -> Vec<Vec<usize>> {
    // Each boundary edge, directed as its one face traverses it; manifold vertices have at
    // most one outgoing boundary edge, so `next` is a function (a table by vertex: hashing
    // them was most of the cost on a large mesh).
    let mut next = vec![usize::MAX; num_vertices];
    let mut starts = Vec::new();
    for (f, sides) in face_edges.iter().enumerate() {
        for (k, &e) in sides.iter().enumerate() {
            if edge_faces[e].iter().any(Option::is_none) {
                let a = faces[f][k];
                next[a] = faces[f][(k + 1) % 3];
                starts.push(a);
            }
        }
    }
    starts.sort_unstable();
    let mut visited = vec![false; num_vertices];
    let mut loops = Vec::new();
    for start in starts {
        if visited[start] {
            continue;
        }
        let mut boundary_loop = vec![start];
        visited[start] = true;
        let mut v = next[start];
        while v != start {
            boundary_loop.push(v);
            visited[v] = true;
            v = next[v];
        }
        loops.push(boundary_loop);
    }
    loops
}

struct UnionFind {
    parent: Vec<usize>,
}

impl UnionFind {
    fn new(n: usize) -> Self {
        Self {
            parent: (0..n).collect(),
        }
    }

    fn find(&mut self, mut x: usize) -> usize {
        while self.parent[x] != x {
            self.parent[x] = self.parent[self.parent[x]];
            x = self.parent[x];
        }
        x
    }

    fn union(&mut self, a: usize, b: usize) {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra != rb {
            self.parent[ra.max(rb)] = ra.min(rb);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two triangles sharing the diagonal of the unit square.
    fn square() -> Vec<[usize; 3]> {
        vec![[0, 1, 2], [0, 2, 3]]
    }

    #[test]
    fn square_has_one_loop_and_euler_one() {
        let t = Topology::new(4, &square()).unwrap();
        assert_eq!(t.edges().len(), 5);
        assert_eq!(t.euler_characteristic(), 1);
        assert_eq!(t.boundary_loops(), &[vec![0, 1, 2, 3]]);
        assert_eq!(t.face_neighbors(0), [None, None, Some(1)]);
    }

    #[test]
    fn tetrahedron_is_closed_with_euler_two() {
        let faces = vec![[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]];
        let t = Topology::new(4, &faces).unwrap();
        assert!(t.boundary_loops().is_empty());
        assert_eq!(t.euler_characteristic(), 2);
    }

    #[test]
    fn flipped_face_is_inconsistent() {
        let faces = vec![[0, 1, 2], [0, 3, 2]];
        assert!(matches!(
            Topology::new(4, &faces),
            Err(MeshError::InconsistentOrientation(0, 1, _, _))
        ));
    }

    #[test]
    fn three_faces_on_an_edge_are_non_manifold() {
        let faces = vec![[0, 1, 2], [1, 0, 3], [0, 1, 4]];
        assert_eq!(
            Topology::new(5, &faces).unwrap_err(),
            MeshError::NonManifoldEdge(0, 1)
        );
    }

    #[test]
    fn bowtie_vertex_is_non_manifold() {
        let faces = vec![[0, 1, 2], [0, 3, 4]];
        assert_eq!(
            Topology::new(5, &faces).unwrap_err(),
            MeshError::NonManifoldVertex(0)
        );
    }

    #[test]
    fn the_pinched_vertex_reported_is_the_first_met_outside_its_fan() {
        // Vertex 0 is pinched between faces 0 and 3, vertex 5 between faces 1 and 2: in face
        // order, 5 leaves its first fan first.
        let faces = vec![[0, 1, 2], [5, 6, 7], [5, 8, 9], [0, 3, 4]];
        assert_eq!(
            Topology::new(10, &faces).unwrap_err(),
            MeshError::NonManifoldVertex(5)
        );
    }

    #[test]
    fn a_closed_fan_and_an_open_one_at_a_vertex_are_pinched() {
        // The tetrahedron's vertex 0 also carries a loose triangle.
        let faces = vec![[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2], [0, 4, 5]];
        assert_eq!(
            Topology::new(6, &faces).unwrap_err(),
            MeshError::NonManifoldVertex(0)
        );
    }

    #[test]
    fn unused_vertex_is_reported() {
        assert_eq!(
            Topology::new(5, &square()).unwrap_err(),
            MeshError::IsolatedVertex(4)
        );
    }
}
