//! Algorithm 2 on analytic maps: coarse nodes exact, no fold, better than bilinear; and the
//! linear Beltrami alternative.

use bhf_flow::Solver;
use bhf_mesh::{count_flipped, grid, AnalyticMap, C64};
use bhf_refine::{
    interpolate_grid_map, linear_beltrami_refinement, refine, GridInterpolation, RefineError,
    RefineOptions,
};

fn max_error(a: &[C64], b: &[C64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).norm())
        .fold(0.0, f64::max)
}

/// The fine map equals `f0` bit for bit at every coarse node (`l` coarse cells, `k` fine
/// cells per coarse cell).
fn assert_coarse_nodes_kept(map: &[C64], f0: &[C64], l: usize, k: usize) {
    for j in 0..=l {
        for i in 0..=l {
            assert_eq!(map[(j * k) * (l * k + 1) + i * k], f0[j * (l + 1) + i]);
        }
    }
}

#[test]
fn refining_17_to_65_reproduces_the_nodes_and_beats_bilinear() {
    let (l, k) = (16, 4);
    let (coarse, fine) = (grid(l), grid(l * k));
    for map in [AnalyticMap::Distorted, AnalyticMap::Quadratic] {
        let f0 = map.apply(&coarse.source_points());
        let truth = map.apply(&fine.source_points());
        let result = refine(&coarse, &f0, &fine, &RefineOptions::default(), |r| {
            eprintln!(
                "  {map:?} it {:2} residual {:.3e} t {:.3} restore {:.3} dev {:.1e}",
                r.iteration, r.mu_residual_l2, r.t, r.restore_fraction, r.coarse_max_deviation
            )
        })
        .unwrap();
        assert_eq!(count_flipped(&fine, &result.map), 0);
        assert_coarse_nodes_kept(&result.map, &f0, l, k);
        let ours = max_error(&result.map, &truth);
        let bilinear_map = interpolate_grid_map(&f0, l, k, GridInterpolation::Bilinear);
        let bilinear = max_error(&bilinear_map, &truth);
        let rms = |a: &[C64]| {
            (a.iter()
                .zip(&truth)
                .map(|(x, y)| (x - y).norm_sqr())
                .sum::<f64>()
                / a.len() as f64)
                .sqrt()
        };
        eprintln!(
            "{map:?}: rms ours {:.3e} bilinear {:.3e} bicubic {:.3e}",
            rms(&result.map),
            rms(&bilinear_map),
            rms(&interpolate_grid_map(&f0, l, k, GridInterpolation::Bicubic))
        );
        eprintln!(
            "{map:?}: {} iterations, max error {ours:.3e} (bilinear {bilinear:.3e})",
            result.history.len()
        );
        assert!(
            rms(&result.map) < rms(&bilinear_map),
            "{map:?}: RMS error not below bilinear"
        );
        if map == AnalyticMap::Distorted {
            assert!(ours < bilinear, "{map:?}: {ours} vs bilinear {bilinear}");
        }
    }
}

#[test]
fn a_factor_that_does_not_divide_is_an_error() {
    let err = refine(
        &grid(6),
        &grid(6).source_points(),
        &grid(16),
        &RefineOptions::default(),
        |_| {},
    )
    .unwrap_err();
    assert_eq!(
        err,
        RefineError::NotDivisible {
            fine: 16,
            coarse: 6
        }
    );
}

#[test]
fn a_grid_too_coarse_for_the_bicubic_is_an_error() {
    for solver in [Solver::Bhf, Solver::Lbs] {
        let options = RefineOptions {
            solver,
            ..Default::default()
        };
        let err = refine(
            &grid(2),
            &grid(2).source_points(),
            &grid(8),
            &options,
            |_| {},
        );
        assert_eq!(err.unwrap_err(), RefineError::TooCoarse(2));
    }
}

fn lbs_options() -> RefineOptions {
    RefineOptions {
        solver: Solver::Lbs,
        ..Default::default()
    }
}

#[test]
fn lbs_refinement_keeps_the_coarse_nodes_and_converges_on_the_distorted_map() {
    let map = AnalyticMap::Distorted;
    let rms_error = |l: usize, k: usize| {
        let (coarse, fine) = (grid(l), grid(l * k));
        let f0 = map.apply(&coarse.source_points());
        let result = refine(&coarse, &f0, &fine, &lbs_options(), |_| {}).unwrap();
        assert_eq!(result.solver, Solver::Lbs);
        assert!(result.history.is_empty(), "no flow steps");
        assert_eq!(count_flipped(&fine, &result.map), 0);
        assert_coarse_nodes_kept(&result.map, &f0, l, k);
        let truth = map.apply(&fine.source_points());
        let max = max_error(&result.map, &truth);
        let rms = (result
            .map
            .iter()
            .zip(&truth)
            .map(|(x, y)| (x - y).norm_sqr())
            .sum::<f64>()
            / truth.len() as f64)
            .sqrt();
        eprintln!("LBS {l}x{k}: max error {max:.3e}, RMS {rms:.3e}");
        assert!(max < 0.2, "{l}x{k}: max error {max}");
        rms
    };
    let (coarse8, coarse16) = (rms_error(8, 4), rms_error(16, 4));
    assert!(coarse16 < 0.02, "RMS error {coarse16}");
    assert!(
        coarse16 < 0.5 * coarse8,
        "RMS error {coarse8} -> {coarse16} as the coarse grid doubles"
    );
}

#[test]
fn a_folding_lbs_refinement_is_refused() {
    // With values at the coarse nodes only, nothing holds the fine boundary between them: on
    // the quadratic map faces along the top edge fold.
    let (coarse, fine) = (grid(16), grid(64));
    let f0 = AnalyticMap::Quadratic.apply(&coarse.source_points());
    let raw = linear_beltrami_refinement(&coarse, &f0, &fine).unwrap();
    assert!(raw.flipped_faces > 0);
    assert_eq!(raw.flipped_faces, count_flipped(&fine, &raw.map));
    let err = refine(&coarse, &f0, &fine, &lbs_options(), |_| {}).unwrap_err();
    assert_eq!(err, RefineError::LinearBeltramiFolds(raw.flipped_faces));
    assert!(err.to_string().contains("use solver = \"bhf\""), "{err}");
}
