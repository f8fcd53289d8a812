//! Straightened targets on an area-balanced disk, made where the disk is still conformal.
//!
//! A curve by the medial wall lies, on the balanced disk, in the rim band that the balancing
//! squeezes radially several times over; the chord (or flatter arc) of its end points there is
//! a move the matching cannot make under its cap (fsaverage5's `fundus_07` of the 24-curve
//! config: stuck at 30 % of the way). Straightened on the conformal disk, where angles are the
//! surface's, and carried to the balanced disk by the balancing's own piecewise-linear map, the
//! target asks of the matching what the conformal job asks of it, seen through the balancing.
//! Inside the disk, where the balancing is milder, the chord on the balanced disk is often the
//! smaller move (the landmark set's five curves: mean |μ| 0.307 with it, 0.315 with the
//! carried targets alone): each curve takes the nearer of the two.

use crate::resample::{resample_each, DiskMap};
use anyhow::Result;
use bhf_landmarks::straightened;
use bhf_mesh::C64;

/// Points a straightened target is sampled at before it is carried: a chord carried point by
/// point becomes a curve.
const SAMPLES: usize = 64;

/// The straightened targets (`allowance`: the region radius) of the curves at patch vertices
/// `curves` on the disk `uv` (the patch's `faces`). On a balanced disk (`conformal`: the
/// conformal disk it was balanced from), each the nearer of the target made on it and the one
/// carried from the conformal disk.
pub(crate) fn straightened_targets(
    faces: &[[usize; 3]],
    conformal: Option<&[C64]>,
    uv: &[C64],
    curves: &[&[usize]],
    allowance: f64,
) -> Result<Vec<Vec<C64>>> {
    let here: Vec<Vec<C64>> = curves
        .iter()
        .map(|vertices| {
            let on_disk: Vec<C64> = vertices.iter().map(|&v| uv[v]).collect();
            straightened(&on_disk, allowance)
        })
        .collect();
    let Some(conformal) = conformal else {
        return Ok(here);
    };
    let carried = straightened_on_balanced(faces, conformal, uv, curves, allowance)?;
    Ok(here
        .into_iter()
        .zip(carried)
        .zip(curves)
        .map(|((here, carried), vertices)| {
            let on_disk: Vec<C64> = vertices.iter().map(|&v| uv[v]).collect();
            nearer(&on_disk, here, carried)
        })
        .collect())
}

/// The straightened targets (`allowance`: the region radius) of the curves at patch vertices
/// `curves`, made on the conformal disk `conformal` and carried to the balanced disk
/// `balanced` (both per patch vertex, on the patch's `faces`), their end points those of the
/// curves on the balanced disk. All curves are carried by one resampling: its search trees
/// over the patch are built once.
fn straightened_on_balanced(
    faces: &[[usize; 3]],
    conformal: &[C64],
    balanced: &[C64],
    curves: &[&[usize]],
    allowance: f64,
) -> Result<Vec<Vec<C64>>> {
    let targets: Vec<C64> = curves
        .iter()
        .flat_map(|vertices| {
            let on_conformal: Vec<C64> = vertices.iter().map(|&v| conformal[v]).collect();
            sampled(&straightened(&on_conformal, allowance), SAMPLES)
        })
        .collect();
    let n = conformal.len();
    let from = DiskMap {
        uv: conformal.to_vec(),
        faces: faces.to_vec(),
        surface_vertex: (0..n).collect(),
        surface_vertices: n,
    };
    let to = DiskMap {
        uv: targets.clone(),
        faces: Vec::new(),
        surface_vertex: (0..targets.len()).collect(),
        surface_vertices: targets.len(),
    };
    let re: Vec<f64> = balanced.iter().map(|z| z.re).collect();
    let im: Vec<f64> = balanced.iter().map(|z| z.im).collect();
    let xy = resample_each(&from, &to, &[&re, &im])?;
    Ok(curves
        .iter()
        .enumerate()
        .map(|(c, vertices)| {
            let span = c * SAMPLES..(c + 1) * SAMPLES;
            let mut carried: Vec<C64> = xy[0].values[span.clone()]
                .iter()
                .zip(&xy[1].values[span])
                .map(|(&x, &y)| C64::new(x, y))
                .collect();
            carried[0] = balanced[vertices[0]];
            carried[SAMPLES - 1] = balanced[vertices[vertices.len() - 1]];
            carried
        })
        .collect())
}

/// Of two targets of the curve at `points`, the one the curve is nearer to: the farthest of its
/// points from the polyline is nearer.
fn nearer(points: &[C64], a: Vec<C64>, b: Vec<C64>) -> Vec<C64> {
    if farthest_from(points, &b) < farthest_from(points, &a) {
        b
    } else {
        a
    }
}

/// The largest distance from a point of `points` to the polyline `line`.
fn farthest_from(points: &[C64], line: &[C64]) -> f64 {
    let to_segment = |z: C64, p: C64, q: C64| {
        let d = q - p;
        let t = if d.norm_sqr() > 0.0 {
            ((z - p) * d.conj()).re / d.norm_sqr()
        } else {
            0.0
        };
        (z - (p + d * t.clamp(0.0, 1.0))).norm()
    };
    points
        .iter()
        .map(|&z| {
            line.windows(2)
                .map(|w| to_segment(z, w[0], w[1]))
                .fold(f64::INFINITY, f64::min)
        })
        .fold(0.0, f64::max)
}

/// `count` points along `polyline`, evenly by length, its ends included.
fn sampled(polyline: &[C64], count: usize) -> Vec<C64> {
    let lengths: Vec<f64> = std::iter::once(0.0)
        .chain(polyline.windows(2).scan(0.0, |s, w| {
            *s += (w[1] - w[0]).norm();
            Some(*s)
        }))
        .collect();
    let total = lengths[lengths.len() - 1];
    (0..count)
        .map(|k| {
            let at = total * k as f64 / (count - 1) as f64;
            let i = lengths
                .partition_point(|&l| l <= at)
                .clamp(1, polyline.len() - 1);
            let span = lengths[i] - lengths[i - 1];
            let t = if span > 0.0 {
                (at - lengths[i - 1]) / span
            } else {
                0.0
            };
            polyline[i - 1] + (polyline[i] - polyline[i - 1]) * t
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_nearer_target_is_the_one_whose_farthest_curve_point_is_nearer() {
        let curve = [C64::new(0.0, 0.0), C64::new(0.5, 0.1), C64::new(1.0, 0.0)];
        let chord = vec![C64::new(0.0, 0.0), C64::new(1.0, 0.0)];
        let bent = vec![C64::new(0.0, 0.0), C64::new(0.5, 0.08), C64::new(1.0, 0.0)];
        assert_eq!(nearer(&curve, chord.clone(), bent.clone()), bent);
        assert_eq!(nearer(&curve, bent.clone(), chord), bent);
        assert!(
            (farthest_from(&curve, &[C64::new(0.0, 0.0), C64::new(1.0, 0.0)]) - 0.1).abs() < 1e-15
        );
    }

    #[test]
    fn a_chord_is_sampled_evenly_with_its_ends() {
        let points = sampled(
            &[C64::new(0.0, 0.0), C64::new(1.0, 0.0), C64::new(1.0, 1.0)],
            5,
        );
        let expected = [(0.0, 0.0), (0.5, 0.0), (1.0, 0.0), (1.0, 0.5), (1.0, 1.0)];
        for (p, (x, y)) in points.iter().zip(expected) {
            assert!((p - C64::new(x, y)).norm() < 1e-15, "{p} vs {x}, {y}");
        }
    }

    #[test]
    fn through_the_identity_a_target_is_the_conformal_one_and_through_a_linear_map_its_image() {
        // A square patch of two triangles; a straight curve along its diagonal.
        let conformal = vec![
            C64::new(0.0, 0.0),
            C64::new(1.0, 0.0),
            C64::new(1.0, 1.0),
            C64::new(0.0, 1.0),
            C64::new(0.5, 0.5),
        ];
        let faces = [[0, 1, 4], [1, 2, 4], [2, 3, 4], [3, 0, 4]];
        let curve = [0, 4, 2];
        let same = straightened_on_balanced(&faces, &conformal, &conformal, &[&curve], 0.1)
            .unwrap()
            .remove(0);
        assert_eq!(same.len(), SAMPLES);
        for (k, z) in same.iter().enumerate() {
            let t = k as f64 / (SAMPLES - 1) as f64;
            assert!((z - C64::new(t, t)).norm() < 1e-12, "{k}: {z}");
        }
        // A linear map (x, y) ↦ (2x, y / 2) carries the diagonal to the image's diagonal.
        let squeezed: Vec<C64> = conformal
            .iter()
            .map(|z| C64::new(2.0 * z.re, 0.5 * z.im))
            .collect();
        let carried = straightened_on_balanced(&faces, &conformal, &squeezed, &[&curve], 0.1)
            .unwrap()
            .remove(0);
        for (k, z) in carried.iter().enumerate() {
            let t = k as f64 / (SAMPLES - 1) as f64;
            assert!((z - C64::new(2.0 * t, 0.5 * t)).norm() < 1e-12, "{k}: {z}");
        }
    }
}
