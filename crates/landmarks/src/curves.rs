//! Landmark curves: vertex paths on the patch, traced along sulcal fundi or given, checked
//! against each other, and their target positions in the global domain.

use crate::flatten::OrdF64;
use crate::LandmarkError;
use bhf_mesh::{TriMesh, C64};
use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashSet};

/// An ordered path of patch vertices, consecutive ones joined by an edge.
#[derive(Debug, Clone, PartialEq)]
pub struct Curve {
    pub name: String,
    pub vertices: Vec<usize>,
}

/// How much cheaper the deepest edges are than the shallowest when tracing a fundus.
const DEPTH_PREFERENCE: f64 = 8.0;

/// The path from `a` to `b` that follows the sulcal fundus: shortest in edge length weighted
/// by `1 + DEPTH_PREFERENCE · (1 − d)`, `d` the edge's mean depth scaled to [0, 1] over the
/// patch (deep = large `depth`, as FreeSurfer's `sulc`). `depth`: `V` values. To trace
/// several curves on one patch, build a [`FundusTracer`] once.
pub fn trace_curve(
    mesh: &TriMesh,
    depth: &[f64],
    a: usize,
    b: usize,
    name: &str,
) -> Result<Curve, LandmarkError> {
    FundusTracer::new(mesh, depth).trace(a, b, name)
}

/// The patch's edges weighted as [`trace_curve`] weighs them, and the faces around each vertex:
/// what every curve traced on one patch shares (on a native-resolution patch, building it
/// costs more than a trace).
pub struct FundusTracer<'a> {
    mesh: &'a TriMesh,
    /// Vertex `v`'s arcs `(neighbour, cost)` are `arcs[arc_start[v]..arc_start[v + 1]]`.
    arc_start: Vec<usize>,
    arcs: Vec<(usize, f64)>,
    /// Vertex `v`'s faces are `faces[face_start[v]..face_start[v + 1]]`.
    face_start: Vec<usize>,
    faces: Vec<usize>,
}

impl<'a> FundusTracer<'a> {
    /// `depth`: `V` values, deep = large.
    pub fn new(mesh: &'a TriMesh, depth: &[f64]) -> Self {
        let (lo, hi) = depth
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &d| {
                (l.min(d), h.max(d))
            });
        let scale = if hi > lo { hi - lo } else { 1.0 };
        let p = mesh.positions();
        let edges = mesh.topology().edges();
        let arc_start = starts(mesh.num_vertices(), edges.iter().flatten().copied());
        let mut arcs = vec![(0, 0.0); arc_start[mesh.num_vertices()]];
        let mut next = arc_start.clone();
        for &[u, v] in edges {
            let length = (0..3)
                .map(|k| (p[u][k] - p[v][k]).powi(2))
                .sum::<f64>()
                .sqrt();
            let deep = (0.5 * (depth[u] + depth[v]) - lo) / scale;
            let cost = length * (1.0 + DEPTH_PREFERENCE * (1.0 - deep));
            for (from, to) in [(u, v), (v, u)] {
                arcs[next[from]] = (to, cost);
                next[from] += 1;
            }
        }
        let face_start = starts(mesh.num_vertices(), mesh.faces().iter().flatten().copied());
        let mut faces = vec![0; face_start[mesh.num_vertices()]];
        let mut next = face_start.clone();
        for (t, face) in mesh.faces().iter().enumerate() {
            for &v in face {
                faces[next[v]] = t;
                next[v] += 1;
            }
        }
        Self {
            mesh,
            arc_start,
            arcs,
            face_start,
            faces,
        }
    }

    /// [`trace_curve`] from `a` to `b`.
    pub fn trace(&self, a: usize, b: usize, name: &str) -> Result<Curve, LandmarkError> {
        let n = self.mesh.num_vertices();
        for v in [a, b] {
            if v >= n {
                return Err(LandmarkError::VertexOutOfRange {
                    curve: name.into(),
                    vertex: v,
                    count: n,
                });
            }
        }
        let mut dist = vec![f64::INFINITY; n];
        let mut previous = vec![usize::MAX; n];
        let mut heap = BinaryHeap::from([(Reverse(OrdF64(0.0)), a)]);
        dist[a] = 0.0;
        while let Some((Reverse(OrdF64(d)), v)) = heap.pop() {
            if v == b {
                break;
            }
            if d > dist[v] {
                continue;
            }
            for &(u, w) in &self.arcs[self.arc_start[v]..self.arc_start[v + 1]] {
                if d + w < dist[u] {
                    dist[u] = d + w;
                    previous[u] = v;
                    heap.push((Reverse(OrdF64(d + w)), u));
                }
            }
        }
        if !dist[b].is_finite() {
            return Err(LandmarkError::NoPath(name.into()));
        }
        let mut vertices = vec![b];
        while *vertices.last().expect("non-empty") != a {
            vertices.push(previous[*vertices.last().expect("non-empty")]);
        }
        vertices.reverse();
        Ok(Curve {
            name: name.into(),
            vertices: self.without_corner_cuts(vertices),
        })
    }

    /// The path with every vertex `b` of a run `a → b → c` around one triangle left out (the
    /// edge `a → c` is shorter on the surface, and a straight target could not keep the
    /// triangle).
    fn without_corner_cuts(&self, mut path: Vec<usize>) -> Vec<usize> {
        let mut k = 1;
        while k + 1 < path.len() {
            if self.on_one_face(path[k - 1], path[k], path[k + 1]) {
                path.remove(k);
                k = k.saturating_sub(1).max(1);
            } else {
                k += 1;
            }
        }
        path
    }

    fn on_one_face(&self, a: usize, b: usize, c: usize) -> bool {
        self.faces[self.face_start[b]..self.face_start[b + 1]]
            .iter()
            .any(|&t| {
                let face = self.mesh.faces()[t];
                face.contains(&a) && face.contains(&c)
            })
    }
}

/// Offsets of a compressed table with one row per vertex: row `v` holds as many entries as
/// `v` occurs in `items`.
fn starts(n: usize, items: impl Iterator<Item = usize>) -> Vec<usize> {
    let mut start = vec![0; n + 1];
    for v in items {
        start[v + 1] += 1;
    }
    for v in 0..n {
        start[v + 1] += start[v];
    }
    start
}

fn sorted<const N: usize>(mut f: [usize; N]) -> [usize; N] {
    f.sort_unstable();
    f
}

/// Checks every curve: at least two vertices, in range, joined by edges, no three consecutive
/// ones on one triangle, off the patch boundary, and no two curves sharing a vertex (on a
/// triangulated surface, curves along edges can only cross or touch at a vertex).
pub fn check_curves(mesh: &TriMesh, curves: &[Curve]) -> Result<(), LandmarkError> {
    let n = mesh.num_vertices();
    // Only the pairs and triples the curves have are looked up among the mesh's.
    let in_range = |run: &&[usize]| run.iter().all(|&v| v < n);
    let runs = |k: usize| {
        curves
            .iter()
            .flat_map(move |c| c.vertices.windows(k))
            .filter(in_range)
    };
    let pairs: HashSet<[usize; 2]> = runs(2).map(|r| sorted([r[0], r[1]])).collect();
    let edges: HashSet<[usize; 2]> = mesh
        .topology()
        .edges()
        .iter()
        .filter(|e| pairs.contains(*e))
        .copied()
        .collect();
    let triples: HashSet<[usize; 3]> = runs(3).map(|r| sorted([r[0], r[1], r[2]])).collect();
    let faces: HashSet<[usize; 3]> = mesh
        .faces()
        .iter()
        .map(|&f| sorted(f))
        .filter(|f| triples.contains(f))
        .collect();
    let boundary = mesh.topology().boundary_vertex_mask();
    let mut owner: Vec<Option<usize>> = vec![None; n];
    for (c, curve) in curves.iter().enumerate() {
        if curve.vertices.len() < 2 {
            return Err(LandmarkError::TooShort(curve.name.clone()));
        }
        if let Some(&vertex) = curve.vertices.iter().find(|&&v| v >= n) {
            return Err(LandmarkError::VertexOutOfRange {
                curve: curve.name.clone(),
                vertex,
                count: n,
            });
        }
        for pair in curve.vertices.windows(2) {
            if !edges.contains(&[pair[0].min(pair[1]), pair[0].max(pair[1])]) {
                return Err(LandmarkError::NotAPath {
                    curve: curve.name.clone(),
                    a: pair[0],
                    b: pair[1],
                });
            }
        }
        if let Some(run) = curve
            .vertices
            .windows(3)
            .find(|run| faces.contains(&sorted([run[0], run[1], run[2]])))
        {
            return Err(LandmarkError::TriangleOnCurve {
                curve: curve.name.clone(),
                a: run[0],
                b: run[1],
                c: run[2],
            });
        }
        for &v in &curve.vertices {
            if boundary[v] {
                return Err(LandmarkError::OnBoundary(curve.name.clone(), v));
            }
            match owner[v] {
                Some(other) if other != c => {
                    return Err(LandmarkError::Crossing(
                        curves[other].name.clone(),
                        curve.name.clone(),
                        v,
                    ))
                }
                Some(_) => return Err(LandmarkError::RevisitsVertex(curve.name.clone(), v)),
                None => owner[v] = Some(c),
            }
        }
    }
    Ok(())
}

/// Where each vertex of `curve` goes: along the polyline `target` at the same fraction of
/// arc length (measured on the surface) as it has along the curve.
pub fn target_positions(mesh: &TriMesh, curve: &Curve, target: &[C64]) -> Vec<C64> {
    let knots = cumulative(target.windows(2).map(|pair| (pair[1] - pair[0]).norm()));
    at_fractions(&surface_lengths(mesh, curve), target, &knots)
}

/// Where each vertex of `curve` goes when `target[k]` is where the point at the fraction
/// `fractions[k]` of the curve's surface arc length goes (`fractions` increasing from 0 to
/// 1, one per target point; linear between them): shared targets, which carry the
/// template curve's own spacing.
pub fn target_positions_at(
    mesh: &TriMesh,
    curve: &Curve,
    target: &[C64],
    fractions: &[f64],
) -> Vec<C64> {
    at_fractions(&surface_lengths(mesh, curve), target, fractions)
}

/// As [`target_positions`], with the curve's arc length measured in the disk (`uv`, the
/// flattening): a straightened curve keeps the spacing the flattening gave it, so its
/// landmarks move across it, not along it. (On a native mesh a sulcus crosses parts of the
/// conformal disk scaled thousands of times differently: spaced by surface length, its
/// landmarks would slide along it by a good part of its length.)
pub fn target_positions_in_disk(uv: &[C64], curve: &Curve, target: &[C64]) -> Vec<C64> {
    let steps = curve
        .vertices
        .windows(2)
        .map(|pair| (uv[pair[1]] - uv[pair[0]]).norm());
    let knots = cumulative(target.windows(2).map(|pair| (pair[1] - pair[0]).norm()));
    at_fractions(&cumulative(steps), target, &knots)
}

/// The fraction of `curve`'s arc length on the surface (`mesh`) at each of its vertices.
pub fn surface_fractions(mesh: &TriMesh, curve: &Curve) -> Vec<f64> {
    let along = surface_lengths(mesh, curve);
    let total = along[along.len() - 1];
    along.iter().map(|&s| s / total).collect()
}

/// 0 and the running arc length of `curve` on the surface at each further vertex.
fn surface_lengths(mesh: &TriMesh, curve: &Curve) -> Vec<f64> {
    let p = mesh.positions();
    cumulative(curve.vertices.windows(2).map(|pair| {
        (0..3)
            .map(|k| (p[pair[0]][k] - p[pair[1]][k]).powi(2))
            .sum::<f64>()
            .sqrt()
    }))
}

/// 0 and the running sums of `steps`.
fn cumulative(steps: impl Iterator<Item = f64>) -> Vec<f64> {
    let mut along = vec![0.0];
    for d in steps {
        along.push(along.last().expect("non-empty") + d);
    }
    along
}

/// The points at the fractions `along / along.last()` of the piecewise-linear curve through
/// `target`, whose point `k` sits at the fraction `knots[k] / knots.last()` (its arc length,
/// or the fractions of shared targets).
fn at_fractions(along: &[f64], target: &[C64], knots: &[f64]) -> Vec<C64> {
    let total = *along.last().expect("non-empty");
    let knot_total = *knots.last().expect("non-empty");
    along
        .iter()
        .map(|&s| {
            let goal = s / total * knot_total;
            let k = knots
                .partition_point(|&l| l < goal)
                .clamp(1, target.len() - 1);
            let span = knots[k] - knots[k - 1];
            let t = if span > 0.0 {
                (goal - knots[k - 1]) / span
            } else {
                0.0
            };
            target[k - 1] + (target[k] - target[k - 1]) * t
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use bhf_mesh::grid;

    #[test]
    fn the_trace_follows_the_deep_valley() {
        // Depth is large along the row y = 0 only: the path from (-0.5, 0) to (0.5, 0) stays
        // on it rather than cutting a corner.
        let mesh = grid(10);
        let depth: Vec<f64> = mesh
            .positions()
            .iter()
            .map(|p| if p[1].abs() < 1e-9 { 1.0 } else { 0.0 })
            .collect();
        let (a, b) = (
            mesh.nearest_vertex(C64::new(-0.6, 0.0)),
            mesh.nearest_vertex(C64::new(0.6, 0.0)),
        );
        let curve = trace_curve(&mesh, &depth, a, b, "valley").unwrap();
        assert!(curve
            .vertices
            .iter()
            .all(|&v| mesh.positions()[v][1].abs() < 1e-9));
        assert_eq!((curve.vertices[0], *curve.vertices.last().unwrap()), (a, b));
    }

    #[test]
    fn crossing_touching_and_bad_curves_are_refused() {
        let mesh = grid(10);
        let flat = vec![0.0; mesh.num_vertices()];
        let v = |x: f64, y: f64| mesh.nearest_vertex(C64::new(x, y));
        let horizontal = trace_curve(&mesh, &flat, v(-0.6, 0.0), v(0.6, 0.0), "h").unwrap();
        let vertical = trace_curve(&mesh, &flat, v(0.0, -0.6), v(0.0, 0.6), "v").unwrap();
        assert!(matches!(
            check_curves(&mesh, &[horizontal.clone(), vertical]),
            Err(LandmarkError::Crossing(..))
        ));
        let apart = trace_curve(&mesh, &flat, v(-0.6, 0.4), v(0.6, 0.4), "apart").unwrap();
        assert_eq!(check_curves(&mesh, &[horizontal.clone(), apart]), Ok(()));
        let jump = Curve {
            name: "jump".into(),
            vertices: vec![v(0.0, 0.0), v(0.6, 0.6)],
        };
        assert!(matches!(
            check_curves(&mesh, &[jump]),
            Err(LandmarkError::NotAPath { .. })
        ));
        let outside = Curve {
            name: "far".into(),
            vertices: vec![0, 99_999],
        };
        assert!(matches!(
            check_curves(&mesh, &[outside]),
            Err(LandmarkError::VertexOutOfRange { vertex: 99_999, .. })
        ));
        // (−0.2, 0) → (0, 0) → (0, 0.2)... on the grid, (i,j), (i+1,j), (i+1,j+1) is a face.
        let (a, b, c) = (v(0.0, 0.0), v(0.2, 0.0), v(0.2, 0.2));
        let corner = Curve {
            name: "corner".into(),
            vertices: vec![a, b, c],
        };
        assert_eq!(
            check_curves(&mesh, &[corner]),
            Err(LandmarkError::TriangleOnCurve {
                curve: "corner".into(),
                a,
                b,
                c
            })
        );
        let edge = trace_curve(&mesh, &flat, v(-1.0, -1.0), v(1.0, -1.0), "edge").unwrap();
        assert!(matches!(
            check_curves(&mesh, &[edge]),
            Err(LandmarkError::OnBoundary(..))
        ));
    }

    #[test]
    fn a_traced_path_never_turns_around_a_triangle() {
        // Deep only at the corner (0.2, 0) of the triangle (0,0), (0.2,0), (0.2,0.2): the
        // weighted shortest path from (0,0) to (0.2,0.2) runs through it (cost 2.0 against
        // 2.55 for the diagonal); the trace takes the diagonal.
        let mesh = grid(10);
        let v = |x: f64, y: f64| mesh.nearest_vertex(C64::new(x, y));
        let legs = [v(0.0, 0.0), v(0.2, 0.0), v(0.2, 0.2)];
        let depth: Vec<f64> = (0..mesh.num_vertices())
            .map(|u| if u == legs[1] { 1.0 } else { 0.0 })
            .collect();
        let curve = trace_curve(&mesh, &depth, legs[0], legs[2], "leg").unwrap();
        assert_eq!(curve.vertices, vec![legs[0], legs[2]]);
        assert_eq!(check_curves(&mesh, &[curve]), Ok(()));
    }

    #[test]
    fn targets_are_spread_by_arc_length() {
        let mesh = grid(10);
        let flat = vec![0.0; mesh.num_vertices()];
        let curve = trace_curve(
            &mesh,
            &flat,
            mesh.nearest_vertex(C64::new(-0.6, 0.0)),
            mesh.nearest_vertex(C64::new(0.6, 0.0)),
            "c",
        )
        .unwrap();
        let t = target_positions(&mesh, &curve, &[C64::new(0.0, -0.5), C64::new(0.0, 0.5)]);
        assert_eq!(t.len(), curve.vertices.len());
        assert!(
            (t[0] - C64::new(0.0, -0.5)).norm() < 1e-12
                && (t[t.len() - 1] - C64::new(0.0, 0.5)).norm() < 1e-12
        );
        assert!(t
            .windows(2)
            .all(|w| ((w[1] - w[0]).norm() - 1.0 / (t.len() - 1) as f64).abs() < 1e-12));
    }
}
