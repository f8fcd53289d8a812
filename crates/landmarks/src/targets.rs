//! The checks a curve's target in the disk must pass before any solve: a landmark matching
//! toward a target outside the disk, crossing another, or of one point can only fail late
//! ("still folds … after 30 rounds") or not at all.

use crate::LandmarkError;
use bhf_mesh::C64;

/// Checks every curve's target polyline (`(name, points)`): at least two points, all finite,
/// inside the open unit disk, of positive length, not crossing itself or another target.
pub fn check_targets(targets: &[(&str, &[C64])]) -> Result<(), LandmarkError> {
    for &(name, points) in targets {
        check_one(name, points)?;
    }
    for (a, &(name_a, pa)) in targets.iter().enumerate() {
        for &(name_b, pb) in &targets[a..] {
            let same = std::ptr::eq(pa, pb);
            if polylines_meet(pa, pb, same) {
                return Err(if same {
                    LandmarkError::TargetCrossesItself(name_a.into())
                } else {
                    LandmarkError::TargetsCross(name_a.into(), name_b.into())
                });
            }
        }
    }
    Ok(())
}

fn check_one(name: &str, points: &[C64]) -> Result<(), LandmarkError> {
    let bad = |problem: String| LandmarkError::BadTarget {
        curve: name.into(),
        problem,
    };
    if points.len() < 2 {
        return Err(bad(format!(
            "it has {} point(s); a target needs at least two",
            points.len()
        )));
    }
    if let Some(k) = points
        .iter()
        .position(|z| !(z.re.is_finite() && z.im.is_finite()))
    {
        return Err(bad(format!("its point {k} is not finite")));
    }
    if let Some(k) = points.iter().position(|z| !(z.norm() < 1.0)) {
        let r = points[k].norm();
        return Err(bad(format!(
            "its point {k} is at radius {r:.4}, outside the open unit disk"
        )));
    }
    if points.windows(2).all(|p| p[0] == p[1]) {
        return Err(bad("it has length 0".into()));
    }
    Ok(())
}

/// Whether two polylines share a point; for one polyline (`same`), whether two of its
/// segments that are not neighbours do.
fn polylines_meet(a: &[C64], b: &[C64], same: bool) -> bool {
    for (i, sa) in a.windows(2).enumerate() {
        for (j, sb) in b.windows(2).enumerate() {
            if same && j <= i + 1 {
                continue;
            }
            if segments_meet(sa[0], sa[1], sb[0], sb[1]) {
                return true;
            }
        }
    }
    false
}

fn cross(o: C64, a: C64, b: C64) -> f64 {
    (a - o).re * (b - o).im - (a - o).im * (b - o).re
}

/// Closed segments `pq` and `rs` intersect (touching counts).
fn segments_meet(p: C64, q: C64, r: C64, s: C64) -> bool {
    let (d1, d2) = (cross(r, s, p), cross(r, s, q));
    let (d3, d4) = (cross(p, q, r), cross(p, q, s));
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
        && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
    {
        return true;
    }
    let on = |a: C64, b: C64, x: C64| {
        cross(a, b, x) == 0.0
            && x.re >= a.re.min(b.re)
            && x.re <= a.re.max(b.re)
            && x.im >= a.im.min(b.im)
            && x.im <= a.im.max(b.im)
    };
    on(r, s, p) || on(r, s, q) || on(p, q, r) || on(p, q, s)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn c(x: f64, y: f64) -> C64 {
        C64::new(x, y)
    }

    #[test]
    fn good_targets_pass() {
        let a = [c(-0.5, 0.0), c(0.0, 0.1), c(0.5, 0.0)];
        let b = [c(-0.5, 0.5), c(0.5, 0.5)];
        assert_eq!(check_targets(&[("a", &a), ("b", &b)]), Ok(()));
    }

    #[test]
    fn each_bad_target_is_named_with_its_problem() {
        let cases: [(&[C64], &str); 5] = [
            (&[c(0.1, 0.2)], "1 point"),
            (&[c(0.1, f64::NAN), c(0.2, 0.2)], "point 0 is not finite"),
            (&[c(0.1, 0.2), c(1.2, 0.0)], "point 1 is at radius 1.2000"),
            (&[c(0.3, 0.2), c(0.3, 0.2)], "length 0"),
            (
                &[c(-0.5, 0.0), c(0.5, 0.0), c(0.5, 0.3), c(0.0, -0.3)],
                "crosses itself",
            ),
        ];
        for (points, expect) in cases {
            let err = check_targets(&[("sulcus_a", points)])
                .unwrap_err()
                .to_string();
            assert!(err.contains("sulcus_a") && err.contains(expect), "{err}");
        }
    }

    #[test]
    fn crossing_or_touching_targets_are_refused() {
        let a = [c(-0.5, 0.0), c(0.5, 0.0)];
        let b = [c(0.0, -0.5), c(0.0, 0.5)];
        let touching = [c(0.5, 0.0), c(0.5, 0.5)];
        let apart = [c(0.6, 0.0), c(0.6, 0.5)];
        for (other, meets) in [(&b, true), (&touching, true), (&apart, false)] {
            let r = check_targets(&[("a", &a), ("b", other)]);
            assert_eq!(r.is_err(), meets, "{other:?}");
            if meets {
                assert_eq!(
                    r.unwrap_err(),
                    LandmarkError::TargetsCross("a".into(), "b".into())
                );
            }
        }
    }
}
