//! Sulcal depth computed from the inflated surface, for a subject given without `?h.sulc`.
//!
//! FreeSurfer's `sulc` is what each vertex travelled along the surface normal while
//! `mris_inflate` smoothed the white surface into the inflated one: positive in sulci (pushed
//! out), negative on gyral crowns (pulled in). Its net value is read here from the two
//! surfaces: the inflated one centred on the white one's centroid and scaled to its area (as
//! FreeSurfer keeps it; pycortex and others ship it at other scales), then each vertex's
//! displacement from white to inflated along the inflated surface's normal, less its mean.

/// Per vertex, the sulcal depth (deep = large, mm) of `white` given its `inflated` surface on
/// the same `triangles`.
pub fn sulcal_depth(
    white: &[[f64; 3]],
    inflated: &[[f64; 3]],
    triangles: &[[usize; 3]],
) -> Vec<f64> {
    let (white_centre, white_area) = centroid_and_area(white, triangles);
    let (inflated_centre, inflated_area) = centroid_and_area(inflated, triangles);
    let scale = if inflated_area > 0.0 {
        (white_area / inflated_area).sqrt()
    } else {
        1.0
    };
    let placed: Vec<[f64; 3]> = inflated
        .iter()
        .map(|p| [0, 1, 2].map(|k| white_centre[k] + scale * (p[k] - inflated_centre[k])))
        .collect();
    let mut normals = vec![[0.0; 3]; placed.len()];
    for t in triangles {
        let n = cross(
            sub(placed[t[1]], placed[t[0]]),
            sub(placed[t[2]], placed[t[0]]),
        );
        for &v in t {
            (0..3).for_each(|k| normals[v][k] += n[k]);
        }
    }
    let mut depth: Vec<f64> = (0..placed.len())
        .map(|v| {
            let n = normals[v];
            let length = dot(n, n).sqrt();
            if length > 0.0 {
                dot(sub(placed[v], white[v]), n) / length
            } else {
                0.0
            }
        })
        .collect();
    let mean = depth.iter().sum::<f64>() / depth.len().max(1) as f64;
    depth.iter_mut().for_each(|d| *d -= mean);
    depth
}

/// The area-weighted centroid of a mesh's triangles and their total area.
fn centroid_and_area(points: &[[f64; 3]], triangles: &[[usize; 3]]) -> ([f64; 3], f64) {
    let mut centre = [0.0; 3];
    let mut total = 0.0;
    for t in triangles {
        let [a, b, c] = t.map(|v| points[v]);
        let area = 0.5 * dot(cross(sub(b, a), sub(c, a)), cross(sub(b, a), sub(c, a))).sqrt();
        (0..3).for_each(|k| centre[k] += area * (a[k] + b[k] + c[k]) / 3.0);
        total += area;
    }
    if total > 0.0 {
        centre.iter_mut().for_each(|x| *x /= total);
    }
    (centre, total)
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An octahedron inflated into a sphere of twice its size, one vertex dented inward on
    /// the white surface: the dent is the deepest point, and the scale does not matter.
    #[test]
    fn a_dent_is_deep_and_the_inflated_scale_does_not_matter() {
        let sphere: Vec<[f64; 3]> = vec![
            [1.0, 0.0, 0.0],
            [-1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, -1.0, 0.0],
            [0.0, 0.0, 1.0],
            [0.0, 0.0, -1.0],
        ];
        let triangles = vec![
            [0, 2, 4],
            [2, 1, 4],
            [1, 3, 4],
            [3, 0, 4],
            [2, 0, 5],
            [1, 2, 5],
            [3, 1, 5],
            [0, 3, 5],
        ];
        let mut white = sphere.clone();
        white[4][2] = 0.4;
        let big: Vec<[f64; 3]> = sphere.iter().map(|p| p.map(|x| 7.0 * x + 3.0)).collect();
        let depth = sulcal_depth(&white, &big, &triangles);
        let same = sulcal_depth(&white, &sphere, &triangles);
        let deepest = (0..6)
            .max_by(|&a, &b| depth[a].total_cmp(&depth[b]))
            .unwrap();
        assert_eq!(deepest, 4);
        // The four equator vertices are alike (the dent is symmetric about them) and shallow.
        assert!(
            depth[..4]
                .iter()
                .all(|&d| (d - depth[0]).abs() < 1e-12 && d < 0.0),
            "{depth:?}"
        );
        assert!(depth.iter().sum::<f64>().abs() < 1e-12);
        for (a, b) in depth.iter().zip(&same) {
            assert!((a - b).abs() < 0.2, "{depth:?} vs {same:?}");
        }
    }
}
