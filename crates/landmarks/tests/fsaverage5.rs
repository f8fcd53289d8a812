//! Flattening the shipped left fsaverage5 hemisphere, medial wall removed.

use bhf_landmarks::{cut_to_disk, flatten_to_disk, FLATTENING_MAX_ABS_MU, MIN_JACOBIAN_RATIO};
use std::path::Path;

fn data(name: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../data/fsaverage5")
        .join(name)
}

#[test]
fn the_cortex_disk_flattens_with_low_distortion_and_no_near_degenerate_face() {
    let thick = bhf_io::read_vertex_data(&data("thick_left.gii.gz")).unwrap();
    let medial: Vec<bool> = thick[0].values.iter().map(|&t| t == 0.0).collect();
    // The floor for any piecewise-linear map of each surface, free boundary included, is a
    // property of its triangles (least-squares conformal maps reach 0.035 on white, 0.016
    // on the inflated surface): the bounds sit just above what this flattening reaches.
    for (surface, bound) in [
        ("white_left.gii.gz", 0.042),
        ("pial_left.gii.gz", 0.045),
        ("infl_left.gii.gz", 0.023),
        ("sphere_left.gii.gz", 0.02),
    ] {
        let mesh = bhf_io::read_surface(&data(surface)).unwrap();
        let patch = cut_to_disk(&mesh.points, &mesh.triangles, &medial).unwrap();
        let flat = flatten_to_disk(&patch.mesh, None).unwrap();
        let q = flat.quality;
        eprintln!(
            "{surface}: {} vertices, {} faces, mean |mu| {:.4}, p90 {:.3}, max {:.3}, min J/median {:.2e}, {:?}, {:?}",
            patch.mesh.num_vertices(),
            patch.mesh.num_faces(),
            q.mean_abs_mu,
            q.p90_abs_mu,
            q.max_abs_mu,
            q.min_jacobian_ratio,
            patch.trimmed,
            flat.repair
        );
        assert_eq!(q.flipped_faces, 0);
        assert!(
            q.mean_abs_mu <= bound,
            "{surface}: mean |mu| {}",
            q.mean_abs_mu
        );
        assert!(q.max_abs_mu <= FLATTENING_MAX_ABS_MU, "{surface}: {q:?}");
        assert!(
            q.min_jacobian_ratio >= MIN_JACOBIAN_RATIO,
            "{surface}: {q:?}"
        );
    }
}
