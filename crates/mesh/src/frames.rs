//! Each face's source triangle as three complex numbers in the face's own plane.

use crate::C64;
use nalgebra::Vector3;

/// The source triangle of a planar face: its points' `x + iy`, as given.
pub fn planar_triangle(p: [[f64; 3]; 3]) -> [C64; 3] {
    p.map(|q| C64::new(q[0], q[1]))
}

/// The source triangle of a face in 3D, in an orthonormal frame of its plane, counter-clockwise
/// seen from its normal `(p1-p0) × (p2-p0)`, with the first vertex at 0.
///
/// The frame's real axis is the global x axis projected onto the face's plane (the y axis
/// where x is nearly normal to the face), so neighbouring faces of a smooth surface get nearly
/// the same frame and a Beltrami coefficient, which turns with the frame (`μ e^{-2iθ}`), varies
/// smoothly from face to face. A degenerate (zero-area) face gives non-finite coordinates;
/// callers reject those first.
pub fn local_triangle(p: [[f64; 3]; 3]) -> [C64; 3] {
    let [p0, p1, p2] = p.map(Vector3::from);
    let (e1, e2) = (p1 - p0, p2 - p0);
    let normal = e1.cross(&e2).normalize();
    let reference = if normal.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let x = (reference - normal * normal.dot(&reference)).normalize();
    let y = normal.cross(&x);
    let local = |e: Vector3<f64>| C64::new(e.dot(&x), e.dot(&y));
    [C64::new(0.0, 0.0), local(e1), local(e2)]
}

/// Twice the signed area of a triangle in the plane.
pub fn signed_double_area(t: &[C64; 3]) -> f64 {
    cross(t[1] - t[0], t[2] - t[0])
}

/// `Im(conj(a) b)`, the 2D cross product.
pub fn cross(a: C64, b: C64) -> f64 {
    a.re * b.im - a.im * b.re
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn local_frame_keeps_lengths_and_area() {
        let p = [[1.0, 2.0, 3.0], [2.0, 2.5, 3.5], [0.5, 3.0, 4.0]];
        let t = local_triangle(p);
        let d = |a: [f64; 3], b: [f64; 3]| (Vector3::from(a) - Vector3::from(b)).norm();
        assert!(((t[1] - t[0]).norm() - d(p[1], p[0])).abs() < 1e-14);
        assert!(((t[2] - t[0]).norm() - d(p[2], p[0])).abs() < 1e-14);
        assert!(((t[2] - t[1]).norm() - d(p[2], p[1])).abs() < 1e-14);
        let area3 = (Vector3::from(p[1]) - Vector3::from(p[0]))
            .cross(&(Vector3::from(p[2]) - Vector3::from(p[0])))
            .norm();
        assert!((signed_double_area(&t) - area3).abs() < 1e-14);
    }

    #[test]
    fn tilted_faces_of_a_plane_share_one_frame() {
        // Two faces of the plane z = 0.5 x: the same frame, so their μ agree for one affine map.
        let lift = |x: f64, y: f64| [x, y, 0.5 * x];
        let a = local_triangle([lift(0.0, 0.0), lift(1.0, 0.0), lift(0.0, 1.0)]);
        let b = local_triangle([lift(1.0, 1.0), lift(0.0, 1.0), lift(1.0, 0.0)]);
        // Edge (1,0)→(0,1) appears in both: same local vector up to sign.
        let ea = a[2] - a[1];
        let eb = b[2] - b[1];
        assert!((ea + eb).norm() < 1e-14, "{ea} vs {eb}");
    }

    #[test]
    fn planar_face_in_the_xy_plane_matches_its_local_frame_up_to_rotation() {
        let p = [[0.0, 0.0, 0.0], [1.0, 1.0, 0.0], [-1.0, 1.0, 0.0]];
        let a = planar_triangle(p);
        let b = local_triangle(p);
        assert!((signed_double_area(&a) - signed_double_area(&b)).abs() < 1e-14);
    }
}
