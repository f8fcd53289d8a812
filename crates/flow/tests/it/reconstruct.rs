//! Reconstruction of maps from the Beltrami coefficients of known smooth diffeomorphisms.

use bhf_flow::{mu_residual_l2, reconstruct, FixedPoints, ReconstructOptions, Reconstruction};
use bhf_mesh::{beltrami_coefficients, count_flipped, grid, AnalyticMap, TriMesh, C64};

fn run(mesh: &TriMesh, truth: &[C64]) -> (Vec<C64>, Reconstruction) {
    let target = beltrami_coefficients(mesh, truth);
    let fixed = FixedPoints::at_zero_and_one(mesh);
    let result = reconstruct(
        mesh,
        mesh.source_points(),
        &target,
        fixed,
        &ReconstructOptions::default(),
        |r| {
            eprintln!(
                "  iteration {:3}  residual {:.3e}  t {:.3}",
                r.iteration, r.mu_residual_l2, r.t
            )
        },
    );
    assert!((mu_residual_l2(mesh, &result.map, &target) - result.mu_residual_l2()).abs() < 1e-12);
    assert_eq!(count_flipped(mesh, &result.map), 0);
    assert_eq!(
        result.map[fixed.p],
        C64::new(0.0, 0.0),
        "fixed point p moved"
    );
    assert_eq!(
        result.map[fixed.q],
        C64::new(1.0, 0.0),
        "fixed point q moved"
    );
    (target, result)
}

#[test]
fn reconstruct_65_recovers_a_known_diffeomorphism() {
    let mesh = grid(64);
    let truth: Vec<C64> = AnalyticMap::Bump.apply(&mesh.source_points());
    assert_eq!(count_flipped(&mesh, &truth), 0);
    let (target, result) = run(&mesh, &truth);
    let max_mu = target.iter().map(|m| m.norm()).fold(0.0, f64::max);
    assert!(
        max_mu > 0.4,
        "the test map must be distorted: max |μ| = {max_mu}"
    );
    let (start, end) = (result.initial_mu_residual_l2, result.mu_residual_l2());
    let map_error = result
        .map
        .iter()
        .zip(&truth)
        .map(|(f, g)| (f - g).norm())
        .fold(0.0, f64::max);
    eprintln!(
        "65x65 bump map: residual {start:.3e} -> {end:.3e} in {} iterations, max |f - truth| {map_error:.3e}",
        result.history.len()
    );
    assert!(end < start / 100.0, "residual {start:e} -> {end:e}");
    assert!(map_error < 1e-4, "max |f - truth| = {map_error:e}");
    assert!(
        result.history.len() <= 25,
        "{} iterations",
        result.history.len()
    );
}

/// On D alone, μ fixes a map only up to a conformal map of its image; the flow picks the one
/// that is conformal outside D, which differs from the truth, and the PL interpolation of that
/// map leaves an O(h) residual between the two triangles of each cell. The residual still
/// falls well below its start, the map never folds, and the floor falls with h.
#[test]
fn reconstruct_of_a_map_not_conformal_outside_the_square_stalls_at_an_o_h_floor() {
    let mut floors = Vec::new();
    for n in [16, 32] {
        let mesh = grid(n);
        let truth: Vec<C64> = AnalyticMap::Quadratic.apply(&mesh.source_points());
        let (_, result) = run(&mesh, &truth);
        let ratio = result.mu_residual_l2() / result.initial_mu_residual_l2;
        eprintln!("{0}x{0} global map: residual ratio {ratio:.3e}", n + 1);
        floors.push(ratio);
    }
    assert!(floors[0] < 0.1 && floors[1] < floors[0], "{floors:?}");
}
