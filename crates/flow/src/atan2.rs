//! `atan2` without branches, for the per-vertex angles of the Cauchy sums.
//!
//! The angles of the vertices around a target point fall in every octant in turn, so the
//! branches of the C library's `atan2` mispredict about half the time and it dominated the
//! flow's cost. This one selects instead of branching: Cephes' rational approximation of
//! `atan` on `|z| ≤ 0.66` (S. L. Moshier, *Methods and Programs for Mathematical Functions*,
//! 1989) after reducing by the octant.

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

const P: [f64; 5] = [
    -8.750_608_600_031_904e-1,
    -1.615_753_718_733_365e1,
    -7.500_855_792_314_705e1,
    -1.228_866_684_490_136_2e2,
    -6.485_021_904_942_025e1,
];
const Q: [f64; 5] = [
    2.485_846_490_142_306_3e1,
    1.650_270_098_316_988_6e2,
    4.328_810_604_912_903e2,
    4.853_903_996_359_137e2,
    1.945_506_571_482_614e2,
];

/// The angle of `(x, y)` in `(−π, π]`, within a few units in the last place of
/// `f64::atan2` (0 at the origin).
#[inline(always)]
pub(crate) fn atan2(y: f64, x: f64) -> f64 {
    let (ax, ay) = (x.abs(), y.abs());
    let (lo, hi) = (ax.min(ay), ax.max(ay));
    let t = if hi > 0.0 { lo / hi } else { 0.0 };
    // atan t = π/4 + atan((t − 1)/(t + 1)) brings t ∈ (0.66, 1] into (−0.21, 0].
    let reduce = t > 0.66;
    let z = if reduce { (t - 1.0) / (t + 1.0) } else { t };
    let zz = z * z;
    let p = (((P[0] * zz + P[1]) * zz + P[2]) * zz + P[3]) * zz + P[4];
    let q = ((((zz + Q[0]) * zz + Q[1]) * zz + Q[2]) * zz + Q[3]) * zz + Q[4];
    let base = if reduce { FRAC_PI_4 } else { 0.0 };
    let angle = base + (z + z * zz * p / q);
    let angle = if ay > ax { FRAC_PI_2 - angle } else { angle };
    let angle = if x < 0.0 { PI - angle } else { angle };
    if y < 0.0 {
        -angle
    } else {
        angle
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn agrees_with_the_library_atan2_in_every_octant() {
        let mut state = 17u64;
        let mut next = move || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        let mut worst: f64 = 0.0;
        for _ in 0..200_000 {
            let scale = 10f64.powf(8.0 * next());
            let (x, y) = (scale * next(), scale * next());
            worst = worst.max((atan2(y, x) - y.atan2(x)).abs());
        }
        let edges = [
            (1.0, 0.0),
            (0.0, 1.0),
            (-1.0, 0.0),
            (0.0, -1.0),
            (1.0, 1.0),
            (-1.0, -1.0),
        ];
        for (x, y) in edges {
            worst = worst.max((atan2(y, x) - f64::atan2(y, x)).abs());
        }
        assert!(worst < 4.0 * f64::EPSILON, "{worst:e}");
        assert_eq!(atan2(0.0, 0.0), 0.0);
        assert_eq!(atan2(0.0, -1.0), PI);
    }
}
