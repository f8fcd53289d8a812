//! Per-face derivatives of a piecewise-linear map, its Beltrami coefficient and Jacobian.

use crate::{TriMesh, C64};

/// The constant derivatives of a PL map on one face: `f(z) = fz·z + fzbar·z̄ + c`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Differential {
    pub fz: C64,
    pub fzbar: C64,
}

impl Differential {
    /// Beltrami coefficient `μ = f_z̄ / f_z` (non-finite where `f_z = 0`).
    pub fn mu(&self) -> C64 {
        self.fzbar / self.fz
    }

    /// `J = |f_z|² − |f_z̄|²`: image area over source area, `≤ 0` for a flipped face.
    pub fn jacobian(&self) -> f64 {
        self.fz.norm_sqr() - self.fzbar.norm_sqr()
    }
}

/// Derivatives of the affine map sending the source triangle `z` to the image triangle `w`.
///
/// `z` must have non-zero area. Exact formulas of `shared/math/bhf.md` §1.
pub fn differential(z: &[C64; 3], w: &[C64; 3]) -> Differential {
    let (e2, e3) = (z[1] - z[0], z[2] - z[0]);
    let (d2, d3) = (w[1] - w[0], w[2] - w[0]);
    let delta = e2 * e3.conj() - e3 * e2.conj();
    Differential {
        fz: (d2 * e3.conj() - d3 * e2.conj()) / delta,
        fzbar: (e2 * d3 - e3 * d2) / delta,
    }
}

/// Derivatives of the PL map `f` (`V` values) on every face, `F`.
pub fn differentials(mesh: &TriMesh, f: &[C64]) -> Vec<Differential> {
    assert_eq!(f.len(), mesh.num_vertices(), "one map value per vertex");
    mesh.faces()
        .iter()
        .enumerate()
        .map(|(t, face)| differential(mesh.source_triangle(t), &face.map(|v| f[v])))
        .collect()
}

/// Beltrami coefficient of `f` on every face, `F`.
pub fn beltrami_coefficients(mesh: &TriMesh, f: &[C64]) -> Vec<C64> {
    differentials(mesh, f)
        .iter()
        .map(Differential::mu)
        .collect()
}

/// Jacobian `J` of `f` on every face, `F`.
pub fn jacobians(mesh: &TriMesh, f: &[C64]) -> Vec<f64> {
    differentials(mesh, f)
        .iter()
        .map(Differential::jacobian)
        .collect()
}

/// Number of faces where `f` is flipped or degenerate (`J ≤ 0`, or not finite).
pub fn count_flipped(mesh: &TriMesh, f: &[C64]) -> usize {
    jacobians(mesh, f).iter().filter(|&&j| !(j > 0.0)).count()
}

/// The distortion summary every command reports.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MapQuality {
    /// Faces with `J ≤ 0`.
    pub flipped_faces: usize,
    /// Largest `|μ|` over faces that are not flipped.
    pub max_abs_mu: f64,
    /// Area-weighted mean `|μ|` over faces that are not flipped.
    pub mean_abs_mu: f64,
}

/// Flipped faces, max and mean `|μ|` of `f`.
pub fn map_quality(mesh: &TriMesh, f: &[C64]) -> MapQuality {
    let mut q = MapQuality {
        flipped_faces: 0,
        max_abs_mu: 0.0,
        mean_abs_mu: 0.0,
    };
    let mut area = 0.0;
    for (d, &a) in differentials(mesh, f).iter().zip(mesh.face_areas()) {
        if !(d.jacobian() > 0.0) {
            q.flipped_faces += 1;
            continue;
        }
        let m = d.mu().norm();
        q.max_abs_mu = q.max_abs_mu.max(m);
        q.mean_abs_mu += a * m;
        area += a;
    }
    if area > 0.0 {
        q.mean_abs_mu /= area;
    }
    q
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid;

    #[test]
    fn affine_map_has_its_coefficients_on_every_face() {
        let mesh = grid(3);
        let (a, b, c) = (C64::new(1.2, 0.4), C64::new(0.3, -0.2), C64::new(0.5, 0.1));
        let f: Vec<C64> = mesh
            .source_points()
            .iter()
            .map(|&z| a * z + b * z.conj() + c)
            .collect();
        for d in differentials(&mesh, &f) {
            assert!((d.fz - a).norm() < 1e-14 && (d.fzbar - b).norm() < 1e-14);
            assert!((d.jacobian() - (a.norm_sqr() - b.norm_sqr())).abs() < 1e-13);
        }
        assert_eq!(count_flipped(&mesh, &f), 0);
    }

    #[test]
    fn jacobian_is_the_area_ratio() {
        let z = [C64::new(0.0, 0.0), C64::new(2.0, 0.0), C64::new(0.0, 1.0)];
        let w = [C64::new(1.0, 1.0), C64::new(1.5, 2.0), C64::new(0.0, 3.0)];
        let area = |t: &[C64; 3]| crate::frames::signed_double_area(t) / 2.0;
        assert!((differential(&z, &w).jacobian() - area(&w) / area(&z)).abs() < 1e-14);
    }

    #[test]
    fn reflection_is_counted_as_flipped() {
        let mesh = grid(2);
        let f: Vec<C64> = mesh.source_points().iter().map(|z| z.conj()).collect();
        assert_eq!(count_flipped(&mesh, &f), mesh.num_faces());
        assert_eq!(map_quality(&mesh, &f).flipped_faces, mesh.num_faces());
    }
}
