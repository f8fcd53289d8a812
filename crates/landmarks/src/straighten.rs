//! Where a curve goes when it is straightened: the chord between its end points, or, for a
//! curve bent far from its chord, a circular arc through its end points bent less than it.
//!
//! Why not always the chord: a long bent sulcus (a superior temporal sulcus traced over 200
//! vertices of a native mesh) lies up to a quarter of the disk from its chord; the region that
//! move needs (a reach of twice the largest displacement) is then most of the patch, and its
//! subproblem alone takes most of the job's time. The arc keeps the move within `allowance`
//! of the curve's own bend, so its region stays local.

use bhf_mesh::C64;

/// Points of the arc polyline, when the target is an arc.
const ARC_POINTS: usize = 64;

/// The target polyline of a curve whose disk positions are `points` (in order, at least two):
/// the chord `[first, last]` when the curve's bend (the sagitta of the parabola through its
/// end points that fits it best, least squares) is at most `allowance`; else the circular arc
/// through its end points whose sagitta is the bend less `allowance` (at most half the chord),
/// on the curve's side, as [`ARC_POINTS`] points.
///
/// ```
/// use bhf_landmarks::straightened;
/// use bhf_mesh::C64;
/// let straight = [C64::new(-0.5, 0.0), C64::new(0.0, 0.01), C64::new(0.5, 0.0)];
/// assert_eq!(straightened(&straight, 0.08).len(), 2);
/// ```
pub fn straightened(points: &[C64], allowance: f64) -> Vec<C64> {
    let (a, b) = (points[0], points[points.len() - 1]);
    let chord = b - a;
    let length = chord.norm();
    if length == 0.0 {
        return vec![a, b];
    }
    let bend = fitted_sagitta(points, a, chord);
    let half = 0.5 * length;
    let sagitta = bend.signum() * (bend.abs() - allowance).clamp(0.0, half);
    if sagitta == 0.0 {
        return vec![a, b];
    }
    arc(a, b, sagitta)
}

/// The sagitta `s` of the parabola `4 s t (1 − t)` (offset left of the chord at chord
/// parameter `t`) closest to `points` in least squares.
fn fitted_sagitta(points: &[C64], a: C64, chord: C64) -> f64 {
    let length2 = chord.norm_sqr();
    let (mut num, mut den) = (0.0, 0.0);
    for &z in points {
        let d = z - a;
        let t = ((d * chord.conj()).re / length2).clamp(0.0, 1.0);
        let offset = (chord.conj() * d).im / chord.norm();
        let phi = 4.0 * t * (1.0 - t);
        num += phi * offset;
        den += phi * phi;
    }
    if den > 0.0 {
        num / den
    } else {
        0.0
    }
}

/// [`ARC_POINTS`] points of the circular arc from `a` to `b` whose midpoint lies `sagitta`
/// to the left of the chord (to the right when negative); `0 < |sagitta| ≤ |b − a| / 2`.
fn arc(a: C64, b: C64, sagitta: f64) -> Vec<C64> {
    let chord = b - a;
    let half = 0.5 * chord.norm();
    let normal = chord / chord.norm() * C64::i();
    let s = sagitta.abs();
    let radius = (half * half + s * s) / (2.0 * s);
    let side = normal * sagitta.signum();
    let centre = 0.5 * (a + b) + side * (s - radius);
    // The arc sweeps from a to b through its midpoint: twice the angle from a to the midpoint.
    let start = (a - centre).arg();
    let mid = (centre + side * radius - centre).arg();
    let mut half_sweep = mid - start;
    while half_sweep > std::f64::consts::PI {
        half_sweep -= 2.0 * std::f64::consts::PI;
    }
    while half_sweep < -std::f64::consts::PI {
        half_sweep += 2.0 * std::f64::consts::PI;
    }
    (0..ARC_POINTS)
        .map(|k| {
            if k == 0 {
                return a;
            }
            if k == ARC_POINTS - 1 {
                return b;
            }
            let t = k as f64 / (ARC_POINTS - 1) as f64;
            centre + C64::from_polar(radius, start + 2.0 * half_sweep * t)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `n` points of the parabola of sagitta `s` over the chord from -0.3 to 0.3 (real axis).
    fn parabola(s: f64, n: usize) -> Vec<C64> {
        (0..n)
            .map(|k| {
                let t = k as f64 / (n - 1) as f64;
                C64::new(-0.3 + 0.6 * t, 4.0 * s * t * (1.0 - t))
            })
            .collect()
    }

    /// The largest distance from a point of `curve` to its place on `target` at the same
    /// fraction of arc length (as the matching places landmarks).
    fn largest_move(curve: &[C64], target: &[C64]) -> f64 {
        let along = |p: &[C64]| -> Vec<f64> {
            let mut s = vec![0.0];
            for w in p.windows(2) {
                s.push(s.last().unwrap() + (w[1] - w[0]).norm());
            }
            s
        };
        let (sc, st) = (along(curve), along(target));
        curve
            .iter()
            .zip(&sc)
            .map(|(z, &s)| {
                let goal = s / sc[sc.len() - 1] * st[st.len() - 1];
                let k = st.partition_point(|&l| l < goal).clamp(1, st.len() - 1);
                let t = (goal - st[k - 1]) / (st[k] - st[k - 1]);
                (target[k - 1] + (target[k] - target[k - 1]) * t - z).norm()
            })
            .fold(0.0, f64::max)
    }

    #[test]
    fn a_curve_bent_less_than_the_allowance_goes_to_its_chord() {
        let curve = parabola(0.07, 40);
        assert_eq!(straightened(&curve, 0.08), vec![curve[0], curve[39]]);
    }

    #[test]
    fn a_bent_curve_goes_to_the_arc_bent_by_the_allowance_less_on_its_side() {
        for s in [0.2, -0.2] {
            let curve = parabola(s, 40);
            let target = straightened(&curve, 0.08);
            assert_eq!(target.len(), ARC_POINTS);
            assert_eq!((target[0], target[ARC_POINTS - 1]), (curve[0], curve[39]));
            // The arc's midpoint is its sagitta off the chord; every point on one circle.
            let mid = target[ARC_POINTS / 2]
                .im
                .abs()
                .max(target[ARC_POINTS / 2 - 1].im.abs());
            assert!((mid - 0.12).abs() < 2e-3, "sagitta {mid}");
            assert!(target.iter().all(|z| z.im * s >= -1e-15));
            let centre = C64::new(0.0, s.signum() * (0.12 - (0.09 + 0.0144) / 0.24));
            let r = (target[0] - centre).norm();
            assert!(target
                .iter()
                .all(|z| ((z - centre).norm() - r).abs() < 1e-12));
            // The move to the target is at most the allowance plus the fit's error.
            let worst = largest_move(&curve, &target);
            assert!(worst < 0.08 + 0.02, "moved {worst}");
        }
    }

    #[test]
    fn the_sagitta_is_at_most_half_the_chord() {
        let curve = parabola(2.0, 40);
        let target = straightened(&curve, 0.08);
        let highest = target.iter().map(|z| z.im).fold(0.0, f64::max);
        assert!((highest - 0.3).abs() < 1e-3, "{highest}");
    }
}
