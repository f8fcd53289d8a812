//! The conformal map of a disk-like surface onto the unit disk, from two sparse solves, with
//! the faces the discretization leaves nearly degenerate repaired locally.
//!
//! A conformal map φ of a disk onto the unit disk with φ(c) = 0 sends the boundary so that
//! the angle swept up to a boundary point is 2π times the harmonic measure, seen from c, of
//! the boundary arc before it; that measure is conformally invariant, so it can be read on
//! the surface itself from the flux of the Green's function with pole c. A harmonic map with
//! those boundary values is then φ (conformal maps are harmonic). Discretely: one Dirichlet
//! solve for the Green's function, one for the harmonic extension, both with cotangent weights.
//!
//! Away from the boundary this map is as conformal as a piecewise-linear map of the surface
//! can be (its mean `|μ|` there matches a least-squares conformal map with a free boundary).
//! Where the surface's boundary is jagged, the circle squeezes a few boundary faces into
//! slivers, and negative cotangent weights can fold a face. Those faces are repaired the way
//! quasi-conformal methods repair folds: their `|μ|` is lowered and the map rebuilt by the
//! linear Beltrami solver under the same boundary values; where a boundary face cannot be
//! mended so, the angles of the boundary vertices next to it are evened out.

use crate::convex_flatten::convex_flattening;
use crate::LandmarkError;
use bhf_mesh::{
    beltrami_weights_around, cotan_weights, count_flipped, differentials, map_quality,
    Differential, DirichletSolver, LinearBeltramiSolver, MapQuality, TriMesh, C64,
};
use rayon::prelude::*;
use std::f64::consts::PI;

/// The unit-disk map of a patch, its distortion and what the repair did.
#[derive(Debug, Clone)]
pub struct Flattening {
    /// Disk position of every vertex, `V`.
    pub uv: Vec<C64>,
    /// The vertex sent to 0.
    pub centre: usize,
    /// Of `uv` against the patch it flattens.
    pub quality: MapQuality,
    pub repair: FlatteningRepair,
}

/// What [`flatten_to_disk`] changed after the harmonic-measure map.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct FlatteningRepair {
    /// The cotangent map could not be mended and the convex-combination map (one-to-one by
    /// construction) replaced it; the counts below are then that map's.
    pub convex_fallback: bool,
    /// In the convex-combination map: vertices whose rows took mean-value weights (a
    /// cotangent weight there was not positive), and vertices whose rows were blended toward
    /// the plain mean of their neighbours around crushed faces.
    pub mean_value_vertices: usize,
    pub spread_vertices: usize,
    /// Boundary vertices whose Green's-function flux was not positive (negative cotangent
    /// weights) and got the floor share of the circle instead.
    pub floored_boundary_vertices: usize,
    /// Faces that were folded or nearly degenerate in the harmonic-measure map.
    pub bad_faces: usize,
    /// Linear Beltrami rebuilds of the map.
    pub rebuilds: usize,
    /// Boundary vertices whose angle was evened out with their neighbours'.
    pub respaced_boundary_vertices: usize,
}

/// Faces whose `|μ|` exceeds this are repaired (the program's outputs stay below 0.95).
pub const FLATTENING_MAX_ABS_MU: f64 = 0.95;
/// Faces whose Jacobian is below this fraction of the median are repaired.
pub const MIN_JACOBIAN_RATIO: f64 = 1e-6;
/// No boundary vertex gets less than this fraction of the mean share of the circle.
pub(crate) const MIN_BOUNDARY_SHARE: f64 = 1e-2;
/// A repaired face's `|μ|` is set to this before the rebuild.
const REPAIRED_ABS_MU: f64 = 0.5;
const REBUILDS_PER_ROUND: usize = 5;
/// A rebuild solves the vertices within this many edges of a bad face, the rest kept.
const REPAIR_RINGS: usize = 8;
const RESPACING_ROUNDS: usize = 10;
/// Rounds of local rebuilds (each up to [`REBUILDS_PER_ROUND`]) of the faces the
/// convex-combination map leaves just past the cap.
const MENDS_AFTER_FALLBACK: usize = 4;
/// Boundary vertices on either side of a bad face's that are respaced with it.
const RESPACING_REACH: usize = 2;

/// Maps a disk-topology mesh onto the unit disk, conformally up to discretization; no face
/// folded, none with `|μ|` above [`FLATTENING_MAX_ABS_MU`] or a Jacobian below
/// [`MIN_JACOBIAN_RATIO`] × the median. `anchors = [centre, axis]` sends `centre` to 0 and
/// `axis` onto the positive real axis (two maps of one anatomy normalized alike); without
/// them the vertex farthest from the boundary goes to 0.
/// Errors: not a disk, an anchor that is a boundary vertex, a singular solve, faces that the
/// repair cannot mend.
pub fn flatten_to_disk(
    mesh: &TriMesh,
    anchors: Option<[usize; 2]>,
) -> Result<Flattening, LandmarkError> {
    let topology = mesh.topology();
    let loops = topology.boundary_loops();
    if loops.len() != 1 || topology.euler_characteristic() != 1 {
        return Err(LandmarkError::NotADisk {
            loops: loops.len(),
            euler: topology.euler_characteristic(),
        });
    }
    let boundary = &loops[0];
    let on_boundary = topology.boundary_vertex_mask();
    if let Some(&v) = anchors
        .iter()
        .flatten()
        .find(|&&v| v >= mesh.num_vertices() || on_boundary[v])
    {
        return Err(LandmarkError::OnBoundary(
            "the disk's centre or axis".into(),
            v,
        ));
    }
    let mut fixed = vec![false; mesh.num_vertices()];
    for &v in boundary {
        fixed[v] = true;
    }
    // The linear Beltrami solver with μ = 0 is the cotangent-weight harmonic one: one
    // factorization serves the Green's function and every placement of the boundary. Its
    // setup needs neither the centre nor the neighbour lists, which are found meanwhile:
    // first on this thread, the solver's setup left to another. A thread that comes free
    // then takes the oldest task left, and the oldest should be the factorization's largest
    // (one half of a large block, tenths of a second), not this search.
    let conformal = vec![C64::new(0.0, 0.0); mesh.num_faces()];
    let ((centre, neighbours), solver) = rayon::join(
        || {
            let neighbours = vertex_neighbours(mesh);
            let centre = anchors.map_or_else(
                || farthest_from_boundary(mesh, &neighbours, boundary),
                |[c, _]| c,
            );
            (centre, neighbours)
        },
        || LinearBeltramiSolver::new(mesh, &conformal, &fixed),
    );
    let solver = solver?;
    let mut repair = FlatteningRepair::default();
    let (mut angles, floored) = boundary_angles(mesh, &solver, boundary, centre);
    repair.floored_boundary_vertices = floored;
    let place = |angles: &[f64]| {
        let mut values = vec![C64::new(0.0, 0.0); mesh.num_vertices()];
        for (&v, &theta) in boundary.iter().zip(angles) {
            values[v] = C64::from_polar(1.0, theta);
        }
        solver.solve(&values)
    };
    let mut uv = place(&angles);
    repair.bad_faces = bad_faces(mesh, &uv).len();
    let mend = |uv: &mut [C64], rebuilds: &mut usize| {
        rebuild_bad_faces(mesh, &neighbours, &on_boundary, uv, rebuilds)
    };
    // Folded faces come from negative cotangent weights (creases, obtuse slivers of a real
    // mesh), in clusters that local rebuilds rarely mend: those go straight to the
    // convex-combination map. Faces only nearly degenerate are mended here.
    let rounds = if count_flipped(mesh, &uv) > 0 {
        0
    } else {
        RESPACING_ROUNDS
    };
    for _ in 0..rounds {
        let bad = mend(&mut uv, &mut repair.rebuilds)?;
        if bad.is_empty() {
            if let Some([centre, axis]) = anchors {
                normalize(&mut uv, centre, axis);
                // The Möbius map moves the vertices a little: mend what it may have spoiled.
                if !mend(&mut uv, &mut repair.rebuilds)?.is_empty() {
                    break;
                }
            }
            let quality = map_quality(mesh, &uv);
            return Ok(Flattening {
                uv,
                centre,
                quality,
                repair,
            });
        }
        let respaced = respace_boundary(mesh, &neighbours, boundary, &bad, &uv, &mut angles);
        if respaced == 0 {
            break;
        }
        repair.respaced_boundary_vertices += respaced;
        uv = place(&angles);
    }
    // Folds, or faces that the local rebuilds cannot mend: the convex-combination map, which
    // cannot fold.
    // The faces it leaves just past the cap, isolated, take the local rebuilds above.
    drop(solver);
    let (mut uv, convex) = convex_flattening(mesh, boundary, &neighbours, centre)?;
    let mut rebuilds = convex.rebuilds;
    if let Some([centre, axis]) = anchors {
        normalize(&mut uv, centre, axis);
    }
    for _ in 0..MENDS_AFTER_FALLBACK {
        if mend(&mut uv, &mut rebuilds)?.is_empty() {
            break;
        }
    }
    let left = bad_faces(mesh, &uv).len();
    if left > 0 {
        return Err(LandmarkError::FlatteningDegenerate(left));
    }
    let quality = map_quality(mesh, &uv);
    Ok(Flattening {
        uv,
        centre,
        quality,
        repair: FlatteningRepair {
            convex_fallback: true,
            mean_value_vertices: convex.mean_value_vertices,
            spread_vertices: convex.spread_vertices,
            floored_boundary_vertices: convex.floored_boundary_vertices,
            bad_faces: convex.bad_faces,
            rebuilds,
            respaced_boundary_vertices: convex.respaced_boundary_vertices,
        },
    })
}

/// The disk's automorphism `z ↦ e^{iθ}(z − a)/(1 − ā z)`, `a = uv[centre]`, applied to every
/// vertex, with θ putting `axis` on the positive real axis: `centre` goes exactly to 0 (the
/// discrete harmonic map puts its pole only near 0), the boundary stays on the circle.
pub(crate) fn normalize(uv: &mut [C64], centre: usize, axis: usize) {
    let a = uv[centre];
    let mobius = |z: C64| (z - a) / (C64::new(1.0, 0.0) - a.conj() * z);
    uv.iter_mut().for_each(|z| *z = mobius(*z));
    let turn = C64::from_polar(1.0, -uv[axis].arg());
    uv.iter_mut().for_each(|z| *z *= turn);
}

/// Faces folded, above [`FLATTENING_MAX_ABS_MU`], or below [`MIN_JACOBIAN_RATIO`] × the
/// median Jacobian.
pub(crate) fn bad_faces(mesh: &TriMesh, f: &[C64]) -> Vec<usize> {
    bad_of(&differentials(mesh, f))
}

/// [`bad_faces`] of a map with the face differentials `d`.
fn bad_of(d: &[Differential]) -> Vec<usize> {
    // Run between the rebuilds of the whole mesh's map, when no other work is left to run
    // beside them: the per-face tests are split between threads.
    let jacobians: Vec<f64> = d
        .par_iter()
        .with_min_len(FACES_PER_TASK)
        .map(|x| x.jacobian())
        .collect();
    let floor = {
        let mut order = jacobians.clone();
        let middle = order.len() / 2;
        MIN_JACOBIAN_RATIO * *order.select_nth_unstable_by(middle, f64::total_cmp).1
    };
    (0..d.len())
        .into_par_iter()
        .with_min_len(FACES_PER_TASK)
        .filter(|&t| !(d[t].mu().norm() <= FLATTENING_MAX_ABS_MU && jacobians[t] > floor))
        .collect()
}

/// Faces of one task of the per-face tests.
const FACES_PER_TASK: usize = 1 << 14;

/// Repairs the faces of `f`, a map of `mesh` into the plane, that are folded, above
/// [`FLATTENING_MAX_ABS_MU`] or nearly degenerate, the way the flattening repairs its own
/// (their `|μ|` lowered, the vertices around them rebuilt by the linear Beltrami solver); the
/// vertices flagged `held` keep their values. Returns how many faces were bad.
/// Errors: faces that [`MENDS_AFTER_FALLBACK`] rounds of rebuilds leave bad.
pub fn mend_bad_faces(
    mesh: &TriMesh,
    f: &mut [C64],
    held: &[bool],
) -> Result<usize, LandmarkError> {
    let found = bad_faces(mesh, f).len();
    if found == 0 {
        return Ok(0);
    }
    let neighbours = vertex_neighbours(mesh);
    let mut rebuilds = 0;
    for _ in 0..MENDS_AFTER_FALLBACK {
        if rebuild_bad_faces(mesh, &neighbours, held, f, &mut rebuilds)?.is_empty() {
            return Ok(found);
        }
    }
    Err(LandmarkError::FlatteningDegenerate(
        bad_faces(mesh, f).len(),
    ))
}

/// Up to [`REBUILDS_PER_ROUND`] linear Beltrami rebuilds of `f` around its bad faces, each
/// with their `|μ|` lowered to [`REPAIRED_ABS_MU`]; returns the faces still bad.
fn rebuild_bad_faces(
    mesh: &TriMesh,
    neighbours: &[Vec<usize>],
    on_boundary: &[bool],
    f: &mut [C64],
    rebuilds: &mut usize,
) -> Result<Vec<usize>, LandmarkError> {
    for _ in 0..REBUILDS_PER_ROUND {
        let d = differentials(mesh, f);
        let bad = bad_of(&d);
        if bad.is_empty() {
            return Ok(bad);
        }
        let mut mu: Vec<C64> = d
            .par_iter()
            .with_min_len(FACES_PER_TASK)
            .map(|x| x.mu())
            .collect();
        for &t in &bad {
            mu[t] = lowered(mu[t]);
        }
        let free = around_faces(mesh, neighbours, &bad, REPAIR_RINGS, on_boundary);
        rebuild_region(mesh, &mu, &free, f)?;
        *rebuilds += 1;
    }
    Ok(bad_faces(mesh, f))
}

/// The map with coefficient `mu` on the vertices flagged in `free`, `f` kept on all others:
/// one linear Beltrami solve of those vertices' rows only. The rows are the whole mesh's (every
/// face around a free vertex keeps its weight), so on a free set that reaches a few rings past
/// the bad faces this is the global rebuild less the far field's tiny correction, at the cost
/// of a small factorization instead of a refactorization of the whole mesh.
fn rebuild_region(
    mesh: &TriMesh,
    mu: &[C64],
    free: &[bool],
    f: &mut [C64],
) -> Result<(), LandmarkError> {
    let mut node = vec![usize::MAX; mesh.num_vertices()];
    let mut vertices = Vec::new();
    let mut number = |v: usize, vertices: &mut Vec<usize>| {
        if node[v] == usize::MAX {
            node[v] = vertices.len();
            vertices.push(v);
        }
        node[v]
    };
    let edges: Vec<(usize, usize, f64)> = beltrami_weights_around(mesh, mu, free)
        .into_iter()
        .map(|(a, b, w)| (number(a, &mut vertices), number(b, &mut vertices), w))
        .collect();
    let fixed: Vec<bool> = vertices.iter().map(|&v| !free[v]).collect();
    let values: Vec<C64> = vertices.iter().map(|&v| f[v]).collect();
    let solved = DirichletSolver::new(&edges, &fixed)?.solve(&values);
    for (&v, z) in vertices.iter().zip(solved) {
        f[v] = z;
    }
    Ok(())
}

/// The vertices within `rings` edges of a vertex of `faces`, less those flagged `excluded`.
pub(crate) fn around_faces(
    mesh: &TriMesh,
    neighbours: &[Vec<usize>],
    faces: &[usize],
    rings: usize,
    excluded: &[bool],
) -> Vec<bool> {
    let mut reached = vec![false; mesh.num_vertices()];
    let mut front: Vec<usize> = faces.iter().flat_map(|&t| mesh.faces()[t]).collect();
    front.iter().for_each(|&v| reached[v] = true);
    for _ in 0..rings {
        let mut next = Vec::new();
        for &v in &front {
            for &u in &neighbours[v] {
                if !reached[u] {
                    reached[u] = true;
                    next.push(u);
                }
            }
        }
        front = next;
    }
    reached
        .iter()
        .zip(excluded)
        .map(|(&r, &x)| r && !x)
        .collect()
}

/// Each vertex's neighbours along the edges.
pub(crate) fn vertex_neighbours(mesh: &TriMesh) -> Vec<Vec<usize>> {
    let mut neighbours = vec![Vec::new(); mesh.num_vertices()];
    for &[a, b] in mesh.topology().edges() {
        neighbours[a].push(b);
        neighbours[b].push(a);
    }
    neighbours
}

/// `μ` with its modulus set to [`REPAIRED_ABS_MU`] (0 where its direction is undefined).
fn lowered(mu: C64) -> C64 {
    let r = mu.norm();
    if r.is_finite() && r > 0.0 {
        mu * (REPAIRED_ABS_MU / r)
    } else {
        C64::new(0.0, 0.0)
    }
}

/// Moves the boundary vertices of bad faces, and those within [`RESPACING_REACH`] of them,
/// to the angle of the mean of their neighbours' values in `f` (kept between the angles of
/// the vertices before and after them on the loop): where the boundary measure put a vertex
/// out of step with the inside of the map, it follows the inside. Returns how many moved.
pub(crate) fn respace_boundary(
    mesh: &TriMesh,
    neighbours: &[Vec<usize>],
    boundary: &[usize],
    bad: &[usize],
    f: &[C64],
    angles: &mut [f64],
) -> usize {
    let n = boundary.len();
    let mut position = vec![usize::MAX; mesh.num_vertices()];
    for (k, &v) in boundary.iter().enumerate() {
        position[v] = k;
    }
    let mut chosen = vec![false; n];
    for &t in bad {
        for &v in &mesh.faces()[t] {
            if position[v] != usize::MAX {
                for d in 0..=2 * RESPACING_REACH {
                    chosen[(position[v] + n + d - RESPACING_REACH) % n] = true;
                }
            }
        }
    }
    // Angles read along the loop, unwrapped by a turn across the seam.
    let unwrapped = |a: &[f64], k: isize| -> f64 {
        let wrapped = k.rem_euclid(n as isize) as usize;
        a[wrapped] + 2.0 * PI * (k - wrapped as isize).signum() as f64
    };
    let old = angles.to_vec();
    let mut moved = 0;
    for k in (0..n).filter(|&k| chosen[k]) {
        let v = boundary[k];
        let mean: C64 =
            neighbours[v].iter().map(|&u| f[u]).sum::<C64>() / neighbours[v].len() as f64;
        if !(mean.norm() > 0.0) {
            continue;
        }
        let (before, after) = (
            unwrapped(&old, k as isize - 1),
            unwrapped(&old, k as isize + 1),
        );
        // The neighbours' direction, as the turn nearest to the old angle.
        let mut theta = mean.arg();
        theta += 2.0 * PI * ((old[k] - theta) / (2.0 * PI)).round();
        let gap = 0.05 * (after - before);
        angles[k] = theta.clamp(before + gap, after - gap);
        moved += 1;
    }
    moved
}

/// Angles of the boundary vertices (in loop order) from the harmonic measure seen from
/// `centre`: the flux of the discrete Green's function out through each boundary vertex, at
/// least [`MIN_BOUNDARY_SHARE`] of the mean. Also returns how many vertices got that floor.
/// `harmonic` is the Dirichlet solver of the mesh's cotangent Laplacian with the boundary
/// fixed.
fn boundary_angles(
    mesh: &TriMesh,
    harmonic: &LinearBeltramiSolver,
    boundary: &[usize],
    centre: usize,
) -> (Vec<f64>, usize) {
    let n = mesh.num_vertices();
    // A unit source at the pole, 0 on the boundary: the Green's function itself (harmonic at
    // every other free vertex), from the harmonic map's own factorization.
    let mut source = vec![C64::new(0.0, 0.0); n];
    source[centre] = C64::new(1.0, 0.0);
    let green = harmonic.solve_with_sources(&vec![C64::new(0.0, 0.0); n], &source);
    let mut flux = vec![0.0; n];
    let edges = mesh.topology().edges().iter().zip(cotan_weights(mesh));
    for (&[a, b], w) in edges {
        flux[a] += w * (green[b].re - green[a].re);
        flux[b] += w * (green[a].re - green[b].re);
    }
    let raw: Vec<f64> = boundary.iter().map(|&v| flux[v]).collect();
    angles_of_measure(&raw)
}

/// Angles on the circle (in loop order) that give each boundary vertex its share of `raw` (a
/// harmonic measure), at least [`MIN_BOUNDARY_SHARE`] of the mean; and how many got that floor.
pub(crate) fn angles_of_measure(raw: &[f64]) -> (Vec<f64>, usize) {
    let mean = raw.iter().map(|m| m.max(0.0)).sum::<f64>() / raw.len() as f64;
    let floor = MIN_BOUNDARY_SHARE * mean;
    let floored = raw.iter().filter(|&&m| !(m > floor)).count();
    let measure: Vec<f64> = raw.iter().map(|&m| m.max(floor)).collect();
    let total: f64 = measure.iter().sum();
    let mut swept = 0.0;
    let angles = measure
        .iter()
        .map(|&m| {
            let theta = 2.0 * PI * (swept + 0.5 * m) / total;
            swept += m;
            theta
        })
        .collect();
    (angles, floored)
}

/// The vertex with the largest edge-path distance to the boundary (Dijkstra from it, over
/// the [`vertex_neighbours`] lists the flattening keeps anyway).
fn farthest_from_boundary(mesh: &TriMesh, neighbours: &[Vec<usize>], boundary: &[usize]) -> usize {
    use std::cmp::Reverse;
    use std::collections::BinaryHeap;
    let p = mesh.positions();
    let length = |a: usize, b: usize| {
        (0..3)
            .map(|k| (p[a][k] - p[b][k]).powi(2))
            .sum::<f64>()
            .sqrt()
    };
    let mut dist = vec![f64::INFINITY; mesh.num_vertices()];
    let mut heap = BinaryHeap::new();
    for &v in boundary {
        dist[v] = 0.0;
        heap.push((Reverse(OrdF64(0.0)), v));
    }
    while let Some((Reverse(OrdF64(d)), v)) = heap.pop() {
        if d > dist[v] {
            continue;
        }
        for &u in &neighbours[v] {
            let w = length(v, u);
            if d + w < dist[u] {
                dist[u] = d + w;
                heap.push((Reverse(OrdF64(d + w)), u));
            }
        }
    }
    (0..dist.len())
        .max_by(|&a, &b| dist[a].total_cmp(&dist[b]))
        .expect("vertices")
}

/// `f64` ordered by `total_cmp`, for the heap.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct OrdF64(pub f64);

impl Eq for OrdF64 {}

impl PartialOrd for OrdF64 {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for OrdF64 {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&other.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use bhf_mesh::grid;

    #[test]
    fn a_square_maps_conformally_onto_the_disk() {
        // Cut first: the grid's two ear corners would put three corners of a face on the circle.
        let square = grid(32);
        let patch = crate::cut_to_disk(
            square.positions(),
            square.faces(),
            &vec![false; square.num_vertices()],
        )
        .unwrap();
        let mesh = patch.mesh;
        let flat = flatten_to_disk(&mesh, None).unwrap();
        assert_eq!(flat.quality.flipped_faces, 0);
        assert!(flat.uv.iter().all(|z| z.norm() <= 1.0 + 1e-12));
        // Only the corners of the square are singular for the conformal map.
        assert!(
            flat.quality.mean_abs_mu < 0.03,
            "mean |mu| {}",
            flat.quality.mean_abs_mu
        );
        assert!(flat.uv[flat.centre].norm() < 1e-12);
        assert!(
            flat.quality.max_abs_mu <= FLATTENING_MAX_ABS_MU,
            "{:?}",
            flat.quality
        );
        assert!(flat.quality.min_jacobian_ratio >= MIN_JACOBIAN_RATIO);
        eprintln!("{:?}\n{:?}", flat.quality, flat.repair);
    }

    /// The defects of real meshes, made by code: a fin folded back on itself (a vertex pushed
    /// past its neighbours, its star overlapping: obtuse angles, negative cotangent weights, a
    /// folded cotangent map), a sliver next to it, and a vertex split three ways (valence 3).
    fn defective_patch() -> TriMesh {
        let square = grid(16);
        let mut points = square.positions().to_vec();
        let mut faces = square.faces().to_vec();
        let side = 17;
        let at = |i: usize, j: usize| j * side + i;
        points[at(8, 8)][0] += 0.3;
        points[at(8, 8)][2] += 0.02;
        points[at(4, 11)][1] += 0.118;
        // A vertex inside a face: three faces in its place, the new vertex of valence 3.
        let t = faces
            .iter()
            .position(|f| f.contains(&at(12, 4)) && f.contains(&at(13, 4)))
            .unwrap();
        let [a, b, c] = faces[t];
        let centre = points.len();
        points.push([0, 1, 2].map(|k| (points[a][k] + points[b][k] + points[c][k]) / 3.0));
        faces[t] = [a, b, centre];
        faces.push([b, c, centre]);
        faces.push([c, a, centre]);
        let mesh = TriMesh::new(points, faces).unwrap();
        let patch = crate::cut_to_disk(
            mesh.positions(),
            mesh.faces(),
            &vec![false; mesh.num_vertices()],
        )
        .unwrap();
        patch.mesh
    }

    #[test]
    fn a_folded_fin_a_sliver_and_a_valence_3_vertex_flatten_without_folds() {
        let mesh = defective_patch();
        let flat = flatten_to_disk(&mesh, None).unwrap();
        assert!(flat.repair.convex_fallback, "{:?}", flat.repair);
        assert!(flat.repair.mean_value_vertices > 0, "{:?}", flat.repair);
        assert_eq!(flat.quality.flipped_faces, 0);
        assert_eq!(count_flipped(&mesh, &flat.uv), 0);
        assert!(
            flat.quality.max_abs_mu <= FLATTENING_MAX_ABS_MU,
            "{:?}",
            flat.quality
        );
        assert!(
            flat.quality.min_jacobian_ratio >= MIN_JACOBIAN_RATIO,
            "{:?}",
            flat.quality
        );
        assert!(flat.uv.iter().all(|z| z.norm() <= 1.0 + 1e-12));
    }

    /// A grid whose vertex (8, 8) is the hub of 20 triangles (its four faces' corners and
    /// sixteen new vertices on a ring around it: valence 20), and whose edge next to vertex
    /// (4, 4) is split 1e-7 of its length from one end (two vertices nearly on top of each
    /// other, the two faces beside them slivers), on a bumpy height field.
    fn hub_and_near_duplicate_patch() -> TriMesh {
        let square = grid(16);
        let side = 17;
        let at = |i: usize, j: usize| j * side + i;
        let mut points = square.positions().to_vec();
        for p in &mut points {
            p[2] = 0.05 * (7.0 * p[0]).sin() * (5.0 * p[1]).cos();
        }
        let hub = at(8, 8);
        let mut faces: Vec<[usize; 3]> = square
            .faces()
            .iter()
            .copied()
            .filter(|f| !f.contains(&hub))
            .collect();
        // The hub's one-ring, in angular order, with a new vertex between consecutive ones.
        let ring = [
            (1, 0),
            (1, 1),
            (0, 1),
            (-1, 1),
            (-1, 0),
            (-1, -1),
            (0, -1),
            (1, -1),
        ];
        let ring: Vec<usize> = ring
            .iter()
            .map(|&(di, dj): &(i32, i32)| at((8 + di) as usize, (8 + dj) as usize))
            .filter(|v| {
                square
                    .faces()
                    .iter()
                    .any(|f| f.contains(v) && f.contains(&hub))
            })
            .collect();
        let mut fan = Vec::new();
        for k in 0..ring.len() {
            let (a, b) = (ring[k], ring[(k + 1) % ring.len()]);
            fan.push(a);
            // 20 fan vertices in all, the extra ones spread over the ring's edges.
            let extra =
                (20 - ring.len()) / ring.len() + usize::from(k < (20 - ring.len()) % ring.len());
            for e in 1..=extra {
                let t = e as f64 / (extra + 1) as f64;
                let p = [0, 1, 2].map(|c| (1.0 - t) * points[a][c] + t * points[b][c]);
                fan.push(points.len());
                points.push(p);
            }
        }
        for k in 0..fan.len() {
            faces.push([hub, fan[k], fan[(k + 1) % fan.len()]]);
        }
        // The new ring vertices sit on the edges between the old ring's vertices: split the
        // outer faces on those edges too, so the mesh stays conforming.
        let mut conforming = Vec::new();
        for f in faces {
            conforming.extend(split_on_edges(f, &points, &fan, hub));
        }
        let mut faces = conforming;
        // A near-duplicate vertex: edge (4,4)-(5,4) split 1e-7 of its length from (4,4).
        let (a, b) = (at(4, 4), at(5, 4));
        let near = points.len();
        points.push([0, 1, 2].map(|c| points[a][c] + 1e-7 * (points[b][c] - points[a][c])));
        faces = faces
            .into_iter()
            .flat_map(|f| split_edge(f, a, b, near))
            .collect();
        let mesh = TriMesh::new(points, faces).unwrap();
        let patch = crate::cut_to_disk(
            mesh.positions(),
            mesh.faces(),
            &vec![false; mesh.num_vertices()],
        )
        .unwrap();
        patch.mesh
    }

    /// Face `f`, split at every vertex of `fan` (not the hub) that lies on one of its edges.
    fn split_on_edges(
        f: [usize; 3],
        points: &[[f64; 3]],
        fan: &[usize],
        hub: usize,
    ) -> Vec<[usize; 3]> {
        if f.contains(&hub) {
            return vec![f];
        }
        for k in 0..3 {
            let (a, b) = (f[k], f[(k + 1) % 3]);
            let on = fan.iter().copied().find(|&v| {
                v != a && v != b && {
                    let d = |p: [f64; 3], q: [f64; 3]| {
                        ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2))
                            .sqrt()
                    };
                    (d(points[a], points[v]) + d(points[v], points[b]) - d(points[a], points[b]))
                        .abs()
                        < 1e-12
                }
            });
            if let Some(v) = on {
                return split_edge(f, a, b, v)
                    .into_iter()
                    .flat_map(|g| split_on_edges(g, points, fan, hub))
                    .collect();
            }
        }
        vec![f]
    }

    /// Face `f` as it is, or, if it has the edge `a`-`b` (either way), the two faces that
    /// the vertex `m` on that edge splits it into.
    fn split_edge(f: [usize; 3], a: usize, b: usize, m: usize) -> Vec<[usize; 3]> {
        for k in 0..3 {
            let (p, q, r) = (f[k], f[(k + 1) % 3], f[(k + 2) % 3]);
            if (p, q) == (a, b) || (p, q) == (b, a) {
                return vec![[p, m, r], [m, q, r]];
            }
        }
        vec![f]
    }

    #[test]
    fn a_valence_20_hub_and_a_near_duplicate_vertex_flatten_without_folds() {
        let mesh = hub_and_near_duplicate_patch();
        let valence = |v: usize| mesh.faces().iter().filter(|f| f.contains(&v)).count();
        assert!((0..mesh.num_vertices()).any(|v| valence(v) == 20));
        let shortest = mesh
            .faces()
            .iter()
            .flat_map(|f| (0..3).map(move |k| (f[k], f[(k + 1) % 3])))
            .map(|(a, b)| {
                let (p, q) = (mesh.positions()[a], mesh.positions()[b]);
                ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt()
            })
            .fold(f64::INFINITY, f64::min);
        assert!(shortest < 1e-7, "the shortest edge is {shortest}");
        let flat = flatten_to_disk(&mesh, None).unwrap();
        eprintln!("{:?}\n{:?}", flat.quality, flat.repair);
        assert_eq!(flat.quality.flipped_faces, 0);
        assert_eq!(count_flipped(&mesh, &flat.uv), 0);
        assert!(
            flat.quality.max_abs_mu <= FLATTENING_MAX_ABS_MU,
            "{:?}",
            flat.quality
        );
        assert!(
            flat.quality.min_jacobian_ratio >= MIN_JACOBIAN_RATIO,
            "{:?}",
            flat.quality
        );
    }

    #[test]
    fn the_conformal_map_of_a_disk_is_the_identity_up_to_discretization() {
        // A fine polar mesh of the unit disk: its own conformal map onto the disk, centred.
        let (rings, sectors) = (24, 96);
        let mut points = vec![[0.0, 0.0, 0.0]];
        for r in 1..=rings {
            for s in 0..sectors {
                let (radius, theta) = (
                    r as f64 / rings as f64,
                    2.0 * PI * s as f64 / sectors as f64,
                );
                points.push([radius * theta.cos(), radius * theta.sin(), 0.0]);
            }
        }
        let at = |r: usize, s: usize| {
            if r == 0 {
                0
            } else {
                1 + (r - 1) * sectors + s % sectors
            }
        };
        let mut faces = Vec::new();
        for s in 0..sectors {
            faces.push([0, at(1, s), at(1, s + 1)]);
        }
        for r in 1..rings {
            for s in 0..sectors {
                faces.push([at(r, s), at(r + 1, s), at(r + 1, s + 1)]);
                faces.push([at(r, s), at(r + 1, s + 1), at(r, s + 1)]);
            }
        }
        let mesh = TriMesh::new(points.clone(), faces).unwrap();
        let flat = flatten_to_disk(&mesh, None).unwrap();
        assert_eq!(flat.centre, 0);
        // Anchored at a vertex off the centre: it goes to 0, and the axis vertex onto +x.
        let (centre, axis) = (at(8, 10), at(20, 60));
        let anchored = flatten_to_disk(&mesh, Some([centre, axis])).unwrap();
        assert!(anchored.uv[centre].norm() < 1e-12);
        assert!(anchored.uv[axis].im.abs() < 1e-12 && anchored.uv[axis].re > 0.0);
        assert_eq!(anchored.quality.flipped_faces, 0);
        // Up to a rotation: compare moduli.
        let worst = points
            .iter()
            .zip(&flat.uv)
            .map(|(p, z)| (p[0].hypot(p[1]) - z.norm()).abs())
            .fold(0.0, f64::max);
        assert!(worst < 2e-2, "radius error {worst}");
        assert!(flat.quality.mean_abs_mu < 5e-3, "{:?}", flat.quality);
        assert_eq!(flat.repair, FlatteningRepair::default());
    }
}
