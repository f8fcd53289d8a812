//! The hierarchical Cauchy sum against the exact dense one, on meshes chosen to be hard for it:
//! random unstructured meshes with random densities, and folded maps with slivers.

use bhf_flow::{fast_cauchy_sum, CauchyScratch, CauchySum, FastOptions};
use bhf_mesh::{TriMesh, C64};

/// A deterministic uniform generator in [0, 1).
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }

    fn complex(&mut self) -> C64 {
        C64::new(2.0 * self.next() - 1.0, 2.0 * self.next() - 1.0)
    }
}

/// `n × n` cells of `[-1, 1]²`, interior vertices jittered by up to `jitter` cells, each cell
/// cut along a random diagonal.
fn random_mesh(n: usize, jitter: f64, rng: &mut Lcg) -> TriMesh {
    let h = 2.0 / n as f64;
    let mut positions = Vec::new();
    for j in 0..=n {
        for i in 0..=n {
            let interior = i > 0 && i < n && j > 0 && j < n;
            let (dx, dy) = if interior {
                (jitter * (rng.next() - 0.5), jitter * (rng.next() - 0.5))
            } else {
                (0.0, 0.0)
            };
            positions.push([-1.0 + h * (i as f64 + dx), -1.0 + h * (j as f64 + dy), 0.0]);
        }
    }
    let mut faces = Vec::new();
    for j in 0..n {
        for i in 0..n {
            let v = |a: usize, b: usize| (j + b) * (n + 1) + i + a;
            if rng.next() < 0.5 {
                faces.push([v(0, 0), v(1, 0), v(1, 1)]);
                faces.push([v(0, 0), v(1, 1), v(0, 1)]);
            } else {
                faces.push([v(0, 0), v(1, 0), v(0, 1)]);
                faces.push([v(1, 0), v(1, 1), v(0, 1)]);
            }
        }
    }
    TriMesh::new(positions, faces).expect("a valid mesh")
}

/// `max |fast − dense| / max |dense|` over `targets`.
fn max_relative_difference(
    mesh: &TriMesh,
    f: &[C64],
    q: &[C64],
    targets: &[C64],
    options: &FastOptions,
) -> f64 {
    let dense = CauchySum::new(mesh, f, q);
    let mut scratch = CauchyScratch::default();
    let exact: Vec<C64> = targets
        .iter()
        .map(|&c| dense.eval(c, &mut scratch))
        .collect();
    let (fast, stats) = fast_cauchy_sum(mesh, f, q, targets, options);
    assert!(
        stats.far_pairs > 0,
        "the case must use expansions: {stats:?}"
    );
    let scale = exact.iter().map(|v| v.norm()).fold(0.0, f64::max);
    let diff = fast
        .iter()
        .zip(&exact)
        .map(|(a, b)| (a - b).norm())
        .fold(0.0, f64::max);
    diff / scale
}

fn with_tolerance(tolerance: f64, leaf_size: usize) -> FastOptions {
    FastOptions {
        tolerance,
        leaf_size,
        ..FastOptions::default()
    }
}

/// The image vertices and as many points scattered over the image.
fn targets_of(f: &[C64], rng: &mut Lcg) -> Vec<C64> {
    let mut targets = f.to_vec();
    targets.extend((0..f.len()).map(|_| 1.2 * rng.complex()));
    targets
}

#[test]
fn random_mesh_random_density() {
    let mut rng = Lcg(11);
    let mesh = random_mesh(48, 0.6, &mut rng);
    let f: Vec<C64> = mesh
        .source_points()
        .iter()
        .map(|&z| z + 0.15 * z * z + 0.05 * z.conj() * z)
        .collect();
    let q: Vec<C64> = (0..mesh.num_faces()).map(|_| rng.complex()).collect();
    let targets = targets_of(&f, &mut rng);
    for tolerance in [1e-3, 1e-6, 1e-10, 1e-12] {
        for leaf_size in [8, 40] {
            let diff = max_relative_difference(
                &mesh,
                &f,
                &q,
                &targets,
                &with_tolerance(tolerance, leaf_size),
            );
            println!("random: tol {tolerance:e} leaf {leaf_size}: {diff:.2e}");
            assert!(
                diff <= tolerance,
                "tol {tolerance:e}, leaf {leaf_size}: {diff:e}"
            );
        }
    }
}

#[test]
fn folded_map_with_slivers() {
    let mut rng = Lcg(5);
    let mesh = random_mesh(40, 0.2, &mut rng);
    // A fold: the map overlaps itself along a band, so image triangles overlap and some are
    // clockwise; then squash every 7th vertex almost onto a neighbour to make slivers.
    let mut f: Vec<C64> = mesh
        .source_points()
        .iter()
        .map(|&z| {
            z + C64::new(0.6 * (2.5 * z.im).sin(), 0.0) + 0.3 * C64::new(0.0, (3.0 * z.re).cos())
        })
        .collect();
    for v in (0..f.len() - 1).step_by(7) {
        f[v] = f[v + 1] + 1e-9 * rng.complex();
    }
    let flipped = mesh
        .faces()
        .iter()
        .filter(|t| {
            let (a, b, c) = (f[t[0]], f[t[1]], f[t[2]]);
            ((b - a).conj() * (c - a)).im < 0.0
        })
        .count();
    assert!(flipped > 50, "the map folds: {flipped} clockwise faces");
    let q: Vec<C64> = (0..mesh.num_faces())
        .map(|t| {
            if t % 3 == 0 {
                C64::new(0.0, 0.0)
            } else {
                rng.complex()
            }
        })
        .collect();
    let targets = targets_of(&f, &mut rng);
    for tolerance in [1e-3, 1e-6, 1e-10] {
        for leaf_size in [8, 40] {
            let diff = max_relative_difference(
                &mesh,
                &f,
                &q,
                &targets,
                &with_tolerance(tolerance, leaf_size),
            );
            println!("folded: tol {tolerance:e} leaf {leaf_size}: {diff:.2e}");
            assert!(
                diff <= tolerance,
                "tol {tolerance:e}, leaf {leaf_size}: {diff:e}"
            );
        }
    }
}

#[test]
fn the_same_bytes_on_one_thread_and_on_four() {
    let mut rng = Lcg(23);
    let mesh = random_mesh(40, 0.5, &mut rng);
    let f = mesh.source_points();
    let q: Vec<C64> = (0..mesh.num_faces()).map(|_| rng.complex()).collect();
    let targets = targets_of(&f, &mut rng);
    let run = |threads| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| fast_cauchy_sum(&mesh, &f, &q, &targets, &FastOptions::default()).0)
    };
    assert_eq!(run(1), run(4));
}

#[test]
fn fast_direction_matches_the_dense_direction() {
    use bhf_flow::{flow_direction_with, CauchyOptions, FixedPoints};
    let mut rng = Lcg(31);
    let mesh = random_mesh(40, 0.5, &mut rng);
    let f: Vec<C64> = mesh
        .source_points()
        .iter()
        .map(|&z| z + 0.1 * z * z * z.conj())
        .collect();
    let nu: Vec<C64> = (0..mesh.num_faces()).map(|_| 0.2 * rng.complex()).collect();
    let fixed = FixedPoints::at_zero_and_one(&mesh);
    let moving = vec![true; mesh.num_vertices()];
    let dense = flow_direction_with(&mesh, &f, &nu, fixed, &moving, &CauchyOptions::dense());
    let fast = flow_direction_with(&mesh, &f, &nu, fixed, &moving, &CauchyOptions::fast());
    let scale = dense.iter().map(|v| v.norm()).fold(0.0, f64::max);
    let diff = fast
        .iter()
        .zip(&dense)
        .map(|(a, b)| (a - b).norm())
        .fold(0.0, f64::max);
    assert!(diff <= 1e-10 * scale, "{:e}", diff / scale);
    assert_eq!(fast[fixed.p], C64::new(0.0, 0.0));
    assert_eq!(fast[fixed.q], C64::new(0.0, 0.0));
}

#[test]
fn strongly_graded_image() {
    // Triangles near 0 shrink ~100 times more than those at the rim (as on a flattened
    // cortex), so the quadtree is deep in the middle and shallow outside.
    let mut rng = Lcg(41);
    let mesh = random_mesh(48, 0.4, &mut rng);
    let f: Vec<C64> = mesh
        .source_points()
        .iter()
        .map(|&z| z * (0.01 + z.norm_sqr()))
        .collect();
    let q: Vec<C64> = (0..mesh.num_faces()).map(|_| rng.complex()).collect();
    let targets = targets_of(&f, &mut rng);
    for tolerance in [1e-6, 1e-10] {
        let diff = max_relative_difference(&mesh, &f, &q, &targets, &with_tolerance(tolerance, 64));
        assert!(diff <= tolerance, "tol {tolerance:e}: {diff:e}");
    }
}

#[test]
fn a_sliver_reaching_far_beyond_its_deep_cell() {
    // All of the image within 1e-4 of 0 but one vertex at 1: the triangles around that vertex
    // are slivers whose centroids lie near 1/3, where a cluster of targets 1e-9 wide makes the
    // quadtree deep, so their cells are about 1e9 times smaller than they are. (Narrower
    // slivers make the closed form itself lose digits: at width 1e-9 the dense sum and the
    // per-triangle closed form already differ by 1e-6.)
    let mut rng = Lcg(43);
    let mesh = random_mesh(16, 0.3, &mut rng);
    let far = mesh.num_vertices() / 2 + 3;
    let f: Vec<C64> = mesh
        .source_points()
        .iter()
        .enumerate()
        .map(|(v, &z)| {
            if v == far {
                C64::new(1.0, 0.0)
            } else {
                1e-4 * z
            }
        })
        .collect();
    let q: Vec<C64> = (0..mesh.num_faces()).map(|_| rng.complex()).collect();
    let centroid = (0..mesh.num_faces())
        .find(|&t| mesh.faces()[t].contains(&far))
        .map(|t| mesh.faces()[t].iter().map(|&v| f[v]).sum::<C64>() / 3.0)
        .unwrap();
    let mut targets = f.clone();
    targets.extend((0..2000).map(|_| centroid + 1e-9 * rng.complex()));
    let diff = max_relative_difference(&mesh, &f, &q, &targets, &with_tolerance(1e-10, 16));
    assert!(diff <= 1e-10, "{diff:e}");
}
