//! Per-face derivatives of a piecewise-linear map, its Beltrami coefficient and Jacobian.

use crate::{TriMesh, C64};
use rayon::prelude::*;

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
/// `z` must have non-zero area. Exact formulas of `docs/method.md` §1.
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
    // On a large mesh the flows and checks call this often enough that its faces are worth
    // splitting between threads (in blocks large enough that the split costs nothing).
    mesh.faces()
        .par_iter()
        .with_min_len(FACES_PER_TASK)
        .enumerate()
        .map(|(t, face)| differential(mesh.source_triangle(t), &face.map(|v| f[v])))
        .collect()
}

/// Faces of one task of [`differentials`].
const FACES_PER_TASK: usize = 1 << 14;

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
    /// 90th percentile of `|μ|` over the faces that are not flipped (each face counts once).
    pub p90_abs_mu: f64,
    /// Area-weighted mean of `|ln r|`, `r` the face's image area over its source area with
    /// both normalized by their totals (0 for a map that scales every face alike).
    pub mean_abs_log_area_ratio: f64,
    /// Smallest Jacobian over the median one (0 when a face is flipped or degenerate).
    pub min_jacobian_ratio: f64,
}

/// Flipped faces and the distortion figures of [`MapQuality`] for `f` (`V`) against the
/// source triangles of `mesh`.
pub fn map_quality(mesh: &TriMesh, f: &[C64]) -> MapQuality {
    let differentials = differentials(mesh, f);
    let areas = mesh.face_areas();
    let jacobians: Vec<f64> = differentials.iter().map(Differential::jacobian).collect();
    let valid: Vec<usize> = (0..jacobians.len())
        .filter(|&t| jacobians[t] > 0.0 && jacobians[t].is_finite())
        .collect();
    let mut abs_mu: Vec<f64> = valid
        .iter()
        .map(|&t| differentials[t].mu().norm())
        .collect();
    let source_area: f64 = valid.iter().map(|&t| areas[t]).sum();
    let image_area: f64 = valid.iter().map(|&t| areas[t] * jacobians[t]).sum();
    let mut q = MapQuality {
        flipped_faces: jacobians.len() - valid.len(),
        max_abs_mu: abs_mu.iter().copied().fold(0.0, f64::max),
        mean_abs_mu: 0.0,
        p90_abs_mu: 0.0,
        mean_abs_log_area_ratio: 0.0,
        min_jacobian_ratio: 0.0,
    };
    if valid.is_empty() {
        return q;
    }
    let scale = source_area / image_area;
    for (&t, &m) in valid.iter().zip(&abs_mu) {
        q.mean_abs_mu += areas[t] * m / source_area;
        q.mean_abs_log_area_ratio += areas[t] * (jacobians[t] * scale).ln().abs() / source_area;
    }
    // Order statistics by selection, not sorting: the same values in linear time (a
    // native-resolution map has 300,000 faces, and every stage measures its maps).
    let at_p90 = (abs_mu.len() - 1) * 9 / 10;
    q.p90_abs_mu = *abs_mu.select_nth_unstable_by(at_p90, f64::total_cmp).1;
    if q.flipped_faces == 0 {
        let smallest = jacobians.iter().copied().fold(f64::INFINITY, f64::min);
        let mut order = jacobians;
        let middle = order.len() / 2;
        q.min_jacobian_ratio = smallest / *order.select_nth_unstable_by(middle, f64::total_cmp).1;
    }
    q
}

/// The first `t > 0` at which a face moving from the derivatives `at` with the rate `slope`
/// (those of `f + t·ḟ` are `at + t·slope`) reaches `|μ| = max_abs_mu` (`∞` if never, `0` if
/// it is there already). With `max_abs_mu = 1` that is the time the face folds.
///
/// `|b(t)|² = m²|a(t)|²` is a quadratic in `t`, `a = f_z`, `b = f_z̄`.
pub fn first_reach(at: Differential, slope: Differential, max_abs_mu: f64) -> f64 {
    let m2 = max_abs_mu * max_abs_mu;
    let (a0, a1, b0, b1) = (at.fz, slope.fz, at.fzbar, slope.fzbar);
    let c0 = m2 * a0.norm_sqr() - b0.norm_sqr();
    let c1 = 2.0 * (m2 * (a0 * a1.conj()).re - (b0 * b1.conj()).re);
    let c2 = m2 * a1.norm_sqr() - b1.norm_sqr();
    smallest_positive_root(c0, c1, c2)
}

/// The first `t > 0` at which some face of `f + t·direction` reaches `|μ| = max_abs_mu`
/// (`∞` if none): every smaller `t` keeps every face below it, and below 1 the map a
/// diffeomorphism. `f`, `direction`: `V` values.
pub fn distortion_threshold(mesh: &TriMesh, f: &[C64], direction: &[C64], max_abs_mu: f64) -> f64 {
    differentials(mesh, f)
        .into_iter()
        .zip(differentials(mesh, direction))
        .map(|(at, slope)| first_reach(at, slope, max_abs_mu))
        .fold(f64::INFINITY, f64::min)
}

/// Smallest positive root of `c0 + c1 t + c2 t²` (`0` if `c0 ≤ 0`, `∞` if there is none),
/// by the cancellation-free form of the quadratic formula.
fn smallest_positive_root(c0: f64, c1: f64, c2: f64) -> f64 {
    if !(c0 > 0.0) {
        return 0.0;
    }
    let positive = |t: f64| if t > 0.0 { t } else { f64::INFINITY };
    if c2 == 0.0 {
        return if c1 < 0.0 { -c0 / c1 } else { f64::INFINITY };
    }
    let disc = c1 * c1 - 4.0 * c2 * c0;
    if disc < 0.0 {
        return f64::INFINITY;
    }
    let h = -0.5 * (c1 + c1.signum() * disc.sqrt());
    if h == 0.0 {
        return f64::INFINITY;
    }
    positive(h / c2).min(positive(c0 / h))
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
    fn roots_of_the_jacobian_quadratic() {
        // (1 − t)(1 − t/3) = 1 − 4t/3 + t²/3: first root 1.
        assert!((smallest_positive_root(1.0, -4.0 / 3.0, 1.0 / 3.0) - 1.0).abs() < 1e-15);
        // 1 + t²: never zero.
        assert_eq!(smallest_positive_root(1.0, 0.0, 1.0), f64::INFINITY);
        // 1 − t²: root 1 (the other is negative).
        assert!((smallest_positive_root(1.0, 0.0, -1.0) - 1.0).abs() < 1e-15);
        // Linear 2 − t.
        assert_eq!(smallest_positive_root(2.0, -1.0, 0.0), 2.0);
        // Roots at −1 and −2: none positive.
        assert_eq!(smallest_positive_root(2.0, 3.0, 1.0), f64::INFINITY);
    }

    #[test]
    fn the_distortion_threshold_is_where_mu_reaches_the_cap() {
        // f = z, direction z̄: f + t·z̄ has μ = t on every face, so |μ| = 0.6 at t = 0.6 and
        // the map folds at t = 1.
        let mesh = grid(3);
        let f = mesh.source_points();
        let d: Vec<C64> = f.iter().map(|z| z.conj()).collect();
        assert!((distortion_threshold(&mesh, &f, &d, 0.6) - 0.6).abs() < 1e-12);
        assert!((distortion_threshold(&mesh, &f, &d, 1.0) - 1.0).abs() < 1e-12);
        // Already above the cap: no room at all.
        let g: Vec<C64> = f.iter().map(|&z| z + 0.7 * z.conj()).collect();
        assert_eq!(distortion_threshold(&mesh, &g, &d, 0.6), 0.0);
    }

    #[test]
    fn quality_figures_of_an_affine_map() {
        // z + 0.2 z̄ scales every face alike: |μ| = 0.2 everywhere, no area distortion.
        let mesh = grid(4);
        let f: Vec<C64> = mesh
            .source_points()
            .iter()
            .map(|&z| z + 0.2 * z.conj())
            .collect();
        let q = map_quality(&mesh, &f);
        for value in [q.mean_abs_mu, q.max_abs_mu, q.p90_abs_mu] {
            assert!((value - 0.2).abs() < 1e-12, "{q:?}");
        }
        assert!(q.mean_abs_log_area_ratio < 1e-12 && (q.min_jacobian_ratio - 1.0).abs() < 1e-12);
        // Doubling the left half's x: those faces have twice the normalized area of the rest.
        let g: Vec<C64> = mesh
            .source_points()
            .iter()
            .map(|&z| {
                if z.re < 0.0 {
                    C64::new(2.0 * z.re, z.im)
                } else {
                    z
                }
            })
            .collect();
        let q = map_quality(&mesh, &g);
        // Areas 2 and 1 over halves of equal source area: normalized ratios 4/3 and 2/3.
        let expected = 0.5 * ((4.0f64 / 3.0).ln().abs() + (2.0f64 / 3.0).ln().abs());
        assert!(
            (q.mean_abs_log_area_ratio - expected).abs() < 1e-12,
            "{q:?}"
        );
        assert!((q.min_jacobian_ratio - 0.5).abs() < 1e-12, "{q:?}");
    }

    #[test]
    fn reflection_is_counted_as_flipped() {
        let mesh = grid(2);
        let f: Vec<C64> = mesh.source_points().iter().map(|z| z.conj()).collect();
        assert_eq!(count_flipped(&mesh, &f), mesh.num_faces());
        assert_eq!(map_quality(&mesh, &f).flipped_faces, mesh.num_faces());
    }
}
