//! The exact BHF direction `ḟ` of a PL map for a piecewise-constant change `ν` of its
//! Beltrami coefficient (`docs/method.md` §2, paper §4.1).

use crate::evaluation::sums_at;
use crate::{CauchyOptions, CauchyScratch, CauchySum};
use bhf_mesh::{differentials, TriMesh, C64};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// The two vertices whose values the flow keeps (`ḟ = 0` there): the normalization that the
/// paper's "fixes 0, 1 and ∞" makes at the points 0 and 1.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct FixedPoints {
    pub p: usize,
    pub q: usize,
}

impl FixedPoints {
    /// The vertices nearest to the points 0 and 1 of the plane (exactly those points on an
    /// even grid of `[-1,1]²`).
    pub fn at_zero_and_one(mesh: &TriMesh) -> Self {
        Self {
            p: mesh.nearest_vertex(C64::new(0.0, 0.0)),
            q: mesh.nearest_vertex(C64::new(1.0, 0.0)),
        }
    }
}

/// `ḟ(w) = −(1/π) Σ_T q_T [C_T(W) − (W−Q)/(P−Q) C_T(P) + (W−P)/(P−Q) C_T(Q)]` with
/// `q_T = ν_T f_z² / J`, `W = f(w)`, `P = f(p)`, `Q = f(q)`, with the Cauchy sums evaluated as
/// [`CauchyOptions::default`] picks (exact below a size, to 1e-10 above it).
///
/// Inputs: `f` (`V`), a diffeomorphism (every `J > 0`); `nu` (`F`); `fixed`; `moving` (`V`
/// flags, the vertices whose `ḟ` is wanted). Output: `ḟ` (`V`), zero at the fixed points and
/// at vertices not moving. Faces with `ν = 0` cost nothing. Parallel over moving vertices;
/// each value is summed in a fixed order, so the result does not depend on the thread count.
pub fn flow_direction(
    mesh: &TriMesh,
    f: &[C64],
    nu: &[C64],
    fixed: FixedPoints,
    moving: &[bool],
) -> Vec<C64> {
    flow_direction_with(mesh, f, nu, fixed, moving, &CauchyOptions::default())
}

/// [`flow_direction`] with the Cauchy sums evaluated as `cauchy` says. The sums at the fixed
/// points are always exact: every `ḟ(w)` uses them.
pub fn flow_direction_with(
    mesh: &TriMesh,
    f: &[C64],
    nu: &[C64],
    fixed: FixedPoints,
    moving: &[bool],
    cauchy: &CauchyOptions,
) -> Vec<C64> {
    assert_eq!(nu.len(), mesh.num_faces(), "one ν per face");
    assert_eq!(
        moving.len(),
        mesh.num_vertices(),
        "one moving flag per vertex"
    );
    let density: Vec<C64> = differentials(mesh, f)
        .iter()
        .zip(nu)
        .map(|(d, &n)| {
            if n == C64::new(0.0, 0.0) {
                n
            } else {
                n * d.fz * d.fz / d.jacobian()
            }
        })
        .collect();
    let sum = CauchySum::new(mesh, f, &density);
    let (p, q) = (f[fixed.p], f[fixed.q]);
    let mut scratch = CauchyScratch::default();
    let (sum_p, sum_q) = (sum.eval(p, &mut scratch), sum.eval(q, &mut scratch));
    let targets: Vec<usize> = (0..mesh.num_vertices())
        .filter(|&v| moving[v] && v != fixed.p && v != fixed.q)
        .collect();
    let points: Vec<C64> = targets.iter().map(|&v| f[v]).collect();
    let sums = sums_at(mesh, f, &density, &sum, &points, cauchy);
    let mut fdot = vec![C64::new(0.0, 0.0); mesh.num_vertices()];
    for ((&v, &w), s) in targets.iter().zip(&points).zip(sums) {
        let s = s - (w - q) / (p - q) * sum_p + (w - p) / (p - q) * sum_q;
        fdot[v] = -s / PI;
    }
    fdot
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::triangle_cauchy;
    use bhf_mesh::grid;

    fn smooth_map(z: C64) -> C64 {
        z + 0.08 * z * z + 0.05 * z.conj() * z
    }

    fn wavy_nu(mesh: &TriMesh) -> Vec<C64> {
        (0..mesh.num_faces())
            .map(|t| {
                let c: C64 = mesh.source_triangle(t).iter().sum::<C64>() / 3.0;
                C64::new(0.1 * (2.0 * c.re).sin(), 0.07 * (3.0 * c.im).cos())
            })
            .collect()
    }

    #[test]
    fn direction_vanishes_at_the_fixed_points_when_they_move_too() {
        let mesh = grid(8);
        let f: Vec<C64> = mesh.source_points().into_iter().map(smooth_map).collect();
        let fixed = FixedPoints { p: 10, q: 50 };
        let all = vec![true; mesh.num_vertices()];
        let fdot = flow_direction(&mesh, &f, &wavy_nu(&mesh), fixed, &all);
        assert_eq!(fdot[10], C64::new(0.0, 0.0));
        assert_eq!(fdot[50], C64::new(0.0, 0.0));
        // The formula itself vanishes there, not only the masking: evaluate it at p and q.
        let nu = wavy_nu(&mesh);
        let d = differentials(&mesh, &f);
        let term = |w: C64| -> C64 {
            let (p, q) = (f[10], f[50]);
            mesh.faces()
                .iter()
                .enumerate()
                .map(|(t, face)| {
                    let tri = face.map(|v| f[v]);
                    let qt = nu[t] * d[t].fz * d[t].fz / d[t].jacobian();
                    qt * (triangle_cauchy(&tri, w) - (w - q) / (p - q) * triangle_cauchy(&tri, p)
                        + (w - p) / (p - q) * triangle_cauchy(&tri, q))
                })
                .sum()
        };
        let scale = fdot.iter().map(|v| v.norm()).fold(0.0, f64::max);
        assert!(scale > 1e-3);
        assert!(term(f[10]).norm() < 1e-14 * scale && term(f[50]).norm() < 1e-14 * scale);
        // And it agrees with the per-triangle closed form at a moving vertex.
        assert!((fdot[33] - (-term(f[33]) / PI)).norm() < 1e-13 * scale);
    }

    #[test]
    fn direction_is_the_same_with_one_thread_and_many() {
        let mesh = grid(8);
        let f: Vec<C64> = mesh.source_points().into_iter().map(smooth_map).collect();
        let fixed = FixedPoints::at_zero_and_one(&mesh);
        let all = vec![true; mesh.num_vertices()];
        let nu = wavy_nu(&mesh);
        let one = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        let four = rayon::ThreadPoolBuilder::new()
            .num_threads(4)
            .build()
            .unwrap();
        let a = one.install(|| flow_direction(&mesh, &f, &nu, fixed, &all));
        let b = four.install(|| flow_direction(&mesh, &f, &nu, fixed, &all));
        assert_eq!(a, b);
    }
}
