//! The automorphism of the unit disk that brings a subject's curves closest to shared targets,
//! applied to its flattening before the landmark matching.
//!
//! Why: a flattening is conformal only up to the disk's automorphisms `z ↦ e^{iθ} (z − a) /
//! (1 − ā z)`; two subjects normalized by different anchors (or none) sit at different ones,
//! and the matching would be asked to undo that. An automorphism is conformal and one-to-one,
//! so it moves the curves toward their targets at no cost in angle distortion and without
//! folding a face; the matching then moves only the residual.

use bhf_mesh::C64;

/// A disk automorphism `z ↦ e^{iθ} (z − a) / (1 − ā z)`, `|a| < 1`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mobius {
    pub a: C64,
    pub theta: f64,
}

impl Mobius {
    pub const IDENTITY: Self = Self {
        a: C64::new(0.0, 0.0),
        theta: 0.0,
    };

    pub fn apply(&self, z: C64) -> C64 {
        C64::from_polar(1.0, self.theta) * (z - self.a) / (C64::new(1.0, 0.0) - self.a.conj() * z)
    }
}

/// The least-squares fit and how far the points are from their targets before and after.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Alignment {
    pub mobius: Mobius,
    /// Root mean square distance of the points from their targets.
    pub rms_before: f64,
    pub rms_after: f64,
}

/// Largest `|a|` the fit may reach: beyond it the map crushes most of the disk to a point.
const MAX_ABS_A: f64 = 0.9;
const MAX_ITERATIONS: usize = 100;

/// The automorphism minimizing `Σ |M(points[k]) − targets[k]|²` (Levenberg–Marquardt on
/// `(Re a, Im a, θ)` from the identity and from the best rotation alone, the better kept).
///
/// ```
/// use bhf_landmarks::{align_to_targets, Mobius};
/// use bhf_mesh::C64;
/// let m = Mobius { a: C64::new(0.2, -0.1), theta: 0.5 };
/// let points: Vec<C64> = (0..20).map(|k| C64::from_polar(0.5, k as f64)).collect();
/// let targets: Vec<C64> = points.iter().map(|&z| m.apply(z)).collect();
/// let fit = align_to_targets(&points, &targets);
/// assert!(fit.rms_after < 1e-9);
/// ```
pub fn align_to_targets(points: &[C64], targets: &[C64]) -> Alignment {
    let rms_before = rms(&Mobius::IDENTITY, points, targets);
    let rotation = best_rotation(points, targets);
    let fits = [Mobius::IDENTITY, rotation].map(|start| fit_from(start, points, targets));
    let best = if rms(&fits[0], points, targets) <= rms(&fits[1], points, targets) {
        fits[0]
    } else {
        fits[1]
    };
    let rms_after = rms(&best, points, targets);
    if rms_after < rms_before {
        Alignment {
            mobius: best,
            rms_before,
            rms_after,
        }
    } else {
        Alignment {
            mobius: Mobius::IDENTITY,
            rms_before,
            rms_after: rms_before,
        }
    }
}

fn rms(m: &Mobius, points: &[C64], targets: &[C64]) -> f64 {
    let sum: f64 = points
        .iter()
        .zip(targets)
        .map(|(&z, &t)| (m.apply(z) - t).norm_sqr())
        .sum();
    (sum / points.len().max(1) as f64).sqrt()
}

/// The rotation `z ↦ e^{iθ} z` closest in least squares: θ = arg Σ t · conj(z).
fn best_rotation(points: &[C64], targets: &[C64]) -> Mobius {
    let s: C64 = points
        .iter()
        .zip(targets)
        .map(|(&z, &t)| t * z.conj())
        .sum();
    Mobius {
        a: C64::new(0.0, 0.0),
        theta: if s.norm() > 0.0 { s.arg() } else { 0.0 },
    }
}

fn of(p: [f64; 3]) -> Mobius {
    Mobius {
        a: C64::new(p[0], p[1]),
        theta: p[2],
    }
}

/// Levenberg–Marquardt from `start`, the Jacobian by central differences (three unknowns).
fn fit_from(start: Mobius, points: &[C64], targets: &[C64]) -> Mobius {
    let cost = |p: [f64; 3]| -> f64 {
        if C64::new(p[0], p[1]).norm() > MAX_ABS_A {
            return f64::INFINITY;
        }
        let m = of(p);
        points
            .iter()
            .zip(targets)
            .map(|(&z, &t)| (m.apply(z) - t).norm_sqr())
            .sum()
    };
    let mut p = [start.a.re, start.a.im, start.theta];
    let mut current = cost(p);
    let mut lambda = 1e-3;
    for _ in 0..MAX_ITERATIONS {
        let (jtj, jtr) = normal_equations(p, points, targets);
        let mut improved = false;
        for _ in 0..20 {
            let mut a = jtj;
            for (k, row) in a.iter_mut().enumerate() {
                row[k] = row[k] * (1.0 + lambda) + 1e-12;
            }
            let Some(step) = solve3(a, jtr.map(|x| -x)) else {
                lambda *= 10.0;
                continue;
            };
            let trial = [p[0] + step[0], p[1] + step[1], p[2] + step[2]];
            let c = cost(trial);
            if c < current {
                let gain = current - c;
                p = trial;
                current = c;
                lambda = (lambda / 3.0).max(1e-12);
                improved = gain > 1e-15 * (1.0 + current);
                break;
            }
            lambda *= 10.0;
        }
        if !improved {
            break;
        }
    }
    of(p)
}

/// `JᵀJ` and `Jᵀr` of the residuals `M(z) − t` (real and imaginary parts) at `p`.
fn normal_equations(p: [f64; 3], points: &[C64], targets: &[C64]) -> ([[f64; 3]; 3], [f64; 3]) {
    let h = 1e-7;
    let mut jtj = [[0.0; 3]; 3];
    let mut jtr = [0.0; 3];
    let shifted = |k: usize, d: f64| {
        let mut q = p;
        q[k] += d;
        of(q)
    };
    let m = of(p);
    let plus = [0, 1, 2].map(|k| shifted(k, h));
    let minus = [0, 1, 2].map(|k| shifted(k, -h));
    for (&z, &t) in points.iter().zip(targets) {
        let r = m.apply(z) - t;
        let d: [C64; 3] = [0, 1, 2].map(|k| (plus[k].apply(z) - minus[k].apply(z)) / (2.0 * h));
        for i in 0..3 {
            jtr[i] += d[i].re * r.re + d[i].im * r.im;
            for j in 0..3 {
                jtj[i][j] += d[i].re * d[j].re + d[i].im * d[j].im;
            }
        }
    }
    (jtj, jtr)
}

/// `a x = b` for a 3 × 3 system, by Cramer's rule; `None` when singular.
fn solve3(a: [[f64; 3]; 3], b: [f64; 3]) -> Option<[f64; 3]> {
    let det = |m: [[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let d = det(a);
    if !(d.abs() > 0.0 && d.is_finite()) {
        return None;
    }
    Some([0, 1, 2].map(|k| {
        let mut m = a;
        for (row, &bi) in m.iter_mut().zip(&b) {
            row[k] = bi;
        }
        det(m) / d
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_automorphism_keeps_the_circle_and_is_found_from_its_images() {
        let m = Mobius {
            a: C64::new(-0.35, 0.2),
            theta: -2.4,
        };
        for k in 0..12 {
            let z = C64::from_polar(1.0, k as f64);
            assert!((m.apply(z).norm() - 1.0).abs() < 1e-12);
        }
        let points: Vec<C64> = (0..40)
            .map(|k| C64::from_polar(0.2 + 0.015 * k as f64, 0.7 * k as f64))
            .collect();
        let targets: Vec<C64> = points.iter().map(|&z| m.apply(z)).collect();
        let fit = align_to_targets(&points, &targets);
        assert!(fit.rms_before > 0.3, "{fit:?}");
        assert!(fit.rms_after < 1e-9, "{fit:?}");
        assert!((fit.mobius.a - m.a).norm() < 1e-7, "{fit:?}");
    }

    #[test]
    fn points_already_on_their_targets_keep_the_identity() {
        let points: Vec<C64> = (0..10).map(|k| C64::new(0.05 * k as f64, 0.02)).collect();
        let fit = align_to_targets(&points, &points);
        assert_eq!(fit.rms_after, 0.0);
        assert!(fit.mobius.a.norm() < 1e-9 && fit.mobius.theta.abs() < 1e-9);
    }
}
