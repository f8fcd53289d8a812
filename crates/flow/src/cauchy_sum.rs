//! `Σ_T q_T C_T(c)` over the image triangles of a PL map, summed per edge with each vertex's
//! logarithm computed once per target point (`docs/method.md` §2).

use crate::atan2::atan2;
use bhf_mesh::{TriMesh, C64};
use std::f64::consts::PI;

/// The Cauchy transform of a piecewise-constant density `q` (one value per face) on the image
/// of a PL map, ready to be evaluated at many points.
///
/// Each triangle's closed form is a sum over its edges; an edge shared by two faces appears
/// twice with opposite orientation, so it is kept once with the difference of the two faces'
/// densities, and edges where that difference is 0 are dropped.
#[derive(Debug, Clone)]
pub struct CauchySum {
    /// Image positions of the vertices that touch a kept edge.
    points: Vec<C64>,
    /// Kept edges as `[from, to]` indices into `points`.
    edges: Vec<[u32; 2]>,
    /// Per kept edge: its density difference divided by `to − from`.
    weights: Vec<C64>,
}

/// Per-target work space for [`CauchySum::eval`]: one entry per active vertex `v` in each of
/// `Re(v−c)`, `Im(v−c)`, `ln|v−c|`, `arg(v−c)`, kept apart so that the passes that fill them
/// run as vector loops.
#[derive(Debug, Clone, Default)]
pub struct CauchyScratch {
    dx: Vec<f64>,
    dy: Vec<f64>,
    log: Vec<f64>,
    arg: Vec<f64>,
}

impl CauchyScratch {
    fn fill(&mut self, points: &[C64], c: C64) {
        self.dx.clear();
        self.dx.extend(points.iter().map(|p| p.re - c.re));
        self.dy.clear();
        self.dy.extend(points.iter().map(|p| p.im - c.im));
        self.log.clear();
        self.log.extend(
            self.dx
                .iter()
                .zip(&self.dy)
                .map(|(x, y)| 0.5 * (x * x + y * y).ln()),
        );
        self.arg.clear();
        self.arg
            .extend(self.dx.iter().zip(&self.dy).map(|(&x, &y)| atan2(y, x)));
    }
}

impl CauchySum {
    /// Prepares the sum for the map `f` (`V` values) and the face density `q` (`F` values).
    pub fn new(mesh: &TriMesh, f: &[C64], q: &[C64]) -> Self {
        assert_eq!(f.len(), mesh.num_vertices(), "one map value per vertex");
        assert_eq!(q.len(), mesh.num_faces(), "one density value per face");
        let topology = mesh.topology();
        let mut local = vec![u32::MAX; mesh.num_vertices()];
        let mut touched = Vec::new();
        let mut sum = Self::empty();
        for (e, &edge) in topology.edges().iter().enumerate() {
            let [forward, backward] = topology.edge_faces()[e];
            let density = forward.map_or(C64::new(0.0, 0.0), |t| q[t])
                - backward.map_or(C64::new(0.0, 0.0), |t| q[t]);
            sum.push_edge(edge, density, f, &mut local, &mut touched);
        }
        sum
    }

    pub(crate) fn empty() -> Self {
        Self {
            points: Vec::new(),
            edges: Vec::new(),
            weights: Vec::new(),
        }
    }

    pub(crate) fn clear(&mut self) {
        self.points.clear();
        self.edges.clear();
        self.weights.clear();
    }

    /// Keeps the mesh edge `lo → hi` with the density difference `density` (left face minus
    /// right face) unless it is 0. `local` maps mesh vertices to `points` (`u32::MAX`: not
    /// yet there); each vertex added to it is listed in `touched`, so the caller can reset it.
    pub(crate) fn push_edge(
        &mut self,
        [lo, hi]: [usize; 2],
        density: C64,
        f: &[C64],
        local: &mut [u32],
        touched: &mut Vec<u32>,
    ) {
        if density == C64::new(0.0, 0.0) {
            return;
        }
        let mut index = |v: usize| {
            if local[v] == u32::MAX {
                local[v] = self.points.len() as u32;
                self.points.push(f[v]);
                touched.push(v as u32);
            }
            local[v]
        };
        let ends = [index(lo), index(hi)];
        self.edges.push(ends);
        self.weights.push(density / (f[hi] - f[lo]));
    }

    /// Number of edges that contribute.
    pub fn num_edges(&self) -> usize {
        self.edges.len()
    }

    /// `Σ_T q_T ∬_{f(T)} dA(u) / (u − c)`, exactly, for any point `c`.
    pub fn eval(&self, c: C64, scratch: &mut CauchyScratch) -> C64 {
        scratch.fill(&self.points, c);
        let CauchyScratch { dx, dy, log, arg } = scratch;
        let (mut re, mut im) = (0.0, 0.0);
        for (&[a, b], w) in self.edges.iter().zip(&self.weights) {
            let (a, b) = (a as usize, b as usize);
            let (ax, ay, bx, by) = (dx[a], dy[a], dx[b], dy[b]);
            let cross = ax * by - ay * bx;
            // cross · L → 0 as c nears the edge's line; an exact 0 covers c at an end point,
            // where the logarithm is −∞.
            if cross == 0.0 {
                continue;
            }
            let mut angle = arg[b] - arg[a];
            if angle > PI {
                angle -= 2.0 * PI;
            } else if angle <= -PI {
                angle += 2.0 * PI;
            }
            let (lr, li) = (cross * (log[b] - log[a]), cross * angle);
            re += w.re * lr - w.im * li;
            im += w.re * li + w.im * lr;
        }
        C64::new(re, im)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::triangle_cauchy;
    use bhf_mesh::grid;

    #[test]
    fn edge_sum_equals_the_sum_of_triangle_closed_forms() {
        let mesh = grid(6);
        let f: Vec<C64> = mesh
            .source_points()
            .iter()
            .map(|&z| z + 0.1 * z * z + 0.05 * z.conj())
            .collect();
        let q: Vec<C64> = (0..mesh.num_faces())
            .map(|t| C64::new((t as f64 * 0.7).sin(), (t as f64 * 0.3).cos()))
            .collect();
        let sum = CauchySum::new(&mesh, &f, &q);
        let mut scratch = CauchyScratch::default();
        let targets = [
            f[0],
            f[17],
            f[24],
            C64::new(0.13, -0.41),
            C64::new(3.0, 2.0),
        ];
        for c in targets {
            let direct: C64 = mesh
                .faces()
                .iter()
                .zip(&q)
                .map(|(face, &qt)| qt * triangle_cauchy(&face.map(|v| f[v]), c))
                .sum();
            let fast = sum.eval(c, &mut scratch);
            assert!(
                (fast - direct).norm() < 1e-13 * direct.norm().max(1.0),
                "{fast} vs {direct}"
            );
        }
    }

    #[test]
    fn uniform_density_keeps_only_boundary_edges() {
        let mesh = grid(4);
        let q = vec![C64::new(1.0, 0.0); mesh.num_faces()];
        let sum = CauchySum::new(&mesh, &mesh.source_points(), &q);
        assert_eq!(sum.num_edges(), 16);
    }
}
