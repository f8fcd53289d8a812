//! Algorithm 2 on analytic maps: coarse nodes exact, no fold, better than bilinear.

use bhf_mesh::{count_flipped, grid, AnalyticMap, C64};
use bhf_refine::{interpolate_grid_map, refine, GridInterpolation, RefineError, RefineOptions};

fn max_error(a: &[C64], b: &[C64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).norm())
        .fold(0.0, f64::max)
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
        for j in 0..=l {
            for i in 0..=l {
                assert_eq!(
                    result.map[(j * k) * (l * k + 1) + i * k],
                    f0[j * (l + 1) + i]
                );
            }
        }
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
