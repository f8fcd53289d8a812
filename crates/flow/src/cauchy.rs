//! The closed-form Cauchy transform of a triangle, `C_T(c) = ∬_T dA(u) / (u − c)`.

use bhf_mesh::C64;

/// `∬_T dA(u) / (u − c)` over the triangle `t` (counter-clockwise; a clockwise triangle gives
/// the negated integral), exactly (`docs/method.md` §2):
/// `Σ_{edges p→q} cross(p−c, q−c) / (q−p) · (ln|q−c| − ln|p−c| + i arg((q−c)/(p−c)))`.
///
/// Valid for `c` anywhere: outside, inside, on an edge or at a vertex (an edge whose line
/// holds `c` contributes nothing).
pub fn triangle_cauchy(t: &[C64; 3], c: C64) -> C64 {
    (0..3).map(|k| edge_term(t[k], t[(k + 1) % 3], c)).sum()
}

/// One edge's share of [`triangle_cauchy`]. The product `cross · L` tends to 0 as `c`
/// approaches the edge's line, so only an exactly zero cross (which includes `c` at an end
/// point, where the logarithm is infinite) needs skipping.
fn edge_term(p: C64, q: C64, c: C64) -> C64 {
    let (a, b) = (p - c, q - c);
    let cross = a.re * b.im - a.im * b.re;
    if cross == 0.0 {
        return C64::new(0.0, 0.0);
    }
    let log_ratio = C64::new(0.5 * (b.norm_sqr() / a.norm_sqr()).ln(), (b / a).arg());
    cross / (q - p) * log_ratio
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// Gauss–Legendre nodes and weights on [0, 1] (Newton on the Legendre recurrence).
    fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
        (0..n)
            .map(|i| {
                let mut x = (PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
                let mut dp = 0.0;
                for _ in 0..100 {
                    let (mut p0, mut p1) = (1.0, x);
                    for k in 2..=n {
                        let p2 = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
                        p0 = p1;
                        p1 = p2;
                    }
                    dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
                    let dx = p1 / dp;
                    x -= dx;
                    if dx.abs() < 1e-16 {
                        break;
                    }
                }
                (0.5 * (1.0 - x), 1.0 / ((1.0 - x * x) * dp * dp))
            })
            .collect()
    }

    /// Collapsed (Duffy) tensor Gauss rule on the triangle: for smooth integrands.
    fn quadrature_smooth(t: &[C64; 3], c: C64, n: usize) -> C64 {
        let rule = gauss_legendre(n);
        let jac = ((t[1] - t[0]).conj() * (t[2] - t[0])).im;
        let mut sum = C64::new(0.0, 0.0);
        for &(s, ws) in &rule {
            for &(r, wr) in &rule {
                let u = t[0] + (t[1] - t[0]) * s + (t[2] - t[0]) * (1.0 - s) * r;
                sum += ws * wr * (1.0 - s) / (u - c);
            }
        }
        sum * jac
    }

    /// Polar quadrature around `c`, a vertex of the triangle (c, p, q): the 1/r singularity
    /// cancels with the area element, leaving `∫ e^{-iθ} R(θ) dθ` over the wedge.
    fn quadrature_wedge(c: C64, p: C64, q: C64, n: usize) -> C64 {
        let (theta0, theta1) = ((p - c).arg(), (p - c).arg() + ((q - c) / (p - c)).arg());
        let normal = C64::new(0.0, -1.0) * (q - p);
        let mut sum = C64::new(0.0, 0.0);
        for (x, w) in gauss_legendre(n) {
            let theta = theta0 + (theta1 - theta0) * x;
            let dir = C64::from_polar(1.0, theta);
            // Distance from c to the segment p–q along `dir`.
            let radius = ((p - c).conj() * normal).re / (dir.conj() * normal).re;
            sum += w * (theta1 - theta0) * radius * dir.conj();
        }
        sum
    }

    fn triangle() -> [C64; 3] {
        [C64::new(0.2, -0.1), C64::new(1.3, 0.4), C64::new(0.1, 0.9)]
    }

    fn assert_close(exact: C64, quad: C64, tol: f64) {
        let err = (exact - quad).norm() / quad.norm();
        assert!(
            err < tol,
            "closed form {exact} vs quadrature {quad}: rel. error {err:e}"
        );
    }

    #[test]
    fn closed_form_matches_quadrature_outside() {
        let t = triangle();
        for c in [C64::new(2.0, 1.5), C64::new(-0.4, 0.3), C64::new(0.7, -0.6)] {
            assert_close(triangle_cauchy(&t, c), quadrature_smooth(&t, c, 80), 1e-12);
        }
    }

    #[test]
    fn closed_form_matches_quadrature_inside_on_an_edge_and_at_a_vertex() {
        let t = triangle();
        let wedges = |c: C64| -> C64 {
            (0..3)
                .map(|k| (t[k], t[(k + 1) % 3]))
                .filter(|&(p, q)| p != c && q != c)
                .map(|(p, q)| quadrature_wedge(c, p, q, 60))
                .sum()
        };
        let inside = (t[0] + t[1] + t[2]) / 3.0 + C64::new(0.05, -0.02);
        let on_edge = t[1] + (t[2] - t[1]) * 0.37;
        for c in [inside, on_edge, t[0], t[2]] {
            // Wedges with c on their far side have zero angle and contribute nothing.
            assert_close(triangle_cauchy(&t, c), wedges(c), 1e-13);
        }
    }

    #[test]
    fn far_field_is_minus_area_over_c() {
        let t = triangle();
        let area = 0.5 * ((t[1] - t[0]).conj() * (t[2] - t[0])).im;
        let c = C64::new(1e4, -3e3);
        assert_close(triangle_cauchy(&t, c), -area / c, 1e-3);
    }

    #[test]
    fn clockwise_triangle_negates() {
        let t = triangle();
        let c = C64::new(0.5, 0.2);
        let flipped = [t[0], t[2], t[1]];
        assert!((triangle_cauchy(&t, c) + triangle_cauchy(&flipped, c)).norm() < 1e-15);
    }
}
