//! The first-order property of the exact BHF: `(μ(f + tḟ) − μ(f)) / t → ν` on every face as
//! `t → 0`, up to a discretization error that shrinks as the grid is refined.

use bhf_flow::{flow_direction, FixedPoints};
use bhf_mesh::{beltrami_coefficients, grid, AnalyticMap, TriMesh, C64};

/// A smooth ν that vanishes to second order on the boundary of the square.
fn smooth_nu(z: C64) -> C64 {
    let envelope = ((1.0 - z.re * z.re) * (1.0 - z.im * z.im)).powi(2);
    envelope * C64::new(0.3 * (1.5 * z.re + 0.5).cos(), 0.2 * (2.0 * z.im).sin())
}

fn centroid(mesh: &TriMesh, t: usize) -> C64 {
    mesh.source_triangle(t).iter().sum::<C64>() / 3.0
}

/// Area-weighted relative L2 error of the finite-difference μ change against ν.
fn first_order_error(mesh: &TriMesh, t: f64) -> f64 {
    let f = AnalyticMap::Quadratic.apply(&mesh.source_points());
    let nu: Vec<C64> = (0..mesh.num_faces())
        .map(|k| smooth_nu(centroid(mesh, k)))
        .collect();
    let moving = vec![true; mesh.num_vertices()];
    let fdot = flow_direction(mesh, &f, &nu, FixedPoints::at_zero_and_one(mesh), &moving);
    let moved: Vec<C64> = f.iter().zip(&fdot).map(|(&v, &d)| v + t * d).collect();
    let (before, after) = (
        beltrami_coefficients(mesh, &f),
        beltrami_coefficients(mesh, &moved),
    );
    let (mut err, mut norm) = (0.0, 0.0);
    for k in 0..mesh.num_faces() {
        let a = mesh.face_areas()[k];
        err += a * ((after[k] - before[k]) / t - nu[k]).norm_sqr();
        norm += a * nu[k].norm_sqr();
    }
    (err / norm).sqrt()
}

#[test]
fn finite_difference_of_mu_tends_to_nu_and_the_error_shrinks_with_h() {
    let steps = [1e-2, 1e-3, 1e-4, 1e-5];
    let sizes = [8, 16, 32, 64];
    eprintln!("relative L2 error of (mu(f + t fdot) - mu(f))/t against nu");
    eprintln!(
        "{:>8} {}",
        "grid",
        steps
            .map(|t| format!("{:>12}", format!("t={t:.0e}")))
            .join("")
    );
    let mut limits = Vec::new();
    for n in sizes {
        let mesh = grid(n);
        let row: Vec<f64> = steps.iter().map(|&t| first_order_error(&mesh, t)).collect();
        eprintln!(
            "{:>8} {}",
            format!("{0}x{0}", n + 1),
            row.iter()
                .map(|e| format!("{e:>12.3e}"))
                .collect::<String>()
        );
        // As t → 0 the finite difference settles: the last two columns agree closely.
        assert!((row[2] - row[3]).abs() < 0.02 * row[3] + 1e-6, "{row:?}");
        limits.push(row[3]);
    }
    for pair in limits.windows(2) {
        assert!(
            pair[1] < 0.75 * pair[0],
            "error does not shrink with h: {limits:?}"
        );
    }
    assert!(limits[3] < 0.05, "{limits:?}");
}
