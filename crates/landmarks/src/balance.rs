//! An area-balanced map of the unit disk: the conformal flattening moved toward equal areas by
//! minimizing a mix of the Dirichlet energy (least for a conformal map) and the stretch energy
//! (least for an equal-area one), then rebuilt from its Beltrami coefficient with `|μ|` capped.
//!
//! With the surface scaled to the disk's area π, a face τ mapped to `f(τ)` has Dirichlet
//! energy `E_D(τ) ≥ |f(τ)|` (equality iff τ is mapped conformally) and stretch energy
//! `E_S(τ) = |f(τ)|² / |τ|`, whose sum over the faces is at least π, with equality iff every
//! face keeps its share of the area (Cauchy–Schwarz). Both are quadratic forms in the vertex
//! positions with cotangent weights: the surface's for `E_D`, the image's times `|f(τ)|/|τ|`
//! for `E_S`, whose gradient at `f` is the frozen form's (the cotangent formula is the gradient
//! of a triangle's area). Yueh, Lin, Wu and Yau minimize `E_S` alone by solving the frozen form
//! again and again; here each round solves `(1 − λ) E_D + λ E_S`, with λ rising toward the
//! rim, where the circle forces a tangential stretch that only anisotropy can pay for without
//! area, and lower inside, where angles are cheap to keep.
//!
//! - `E_D` is the Dirichlet energy of the surface's intrinsic Delaunay triangulation
//!   ([`intrinsic_delaunay_weights`]): the same metric, every weight ≥ 0. The mesh's own
//!   cotangent weights are negative on thousands of edges of a real subject (a sliver's reach
//!   ±10⁴ and fold its neighbours); clamped at 0 they keep the maximum principle but change the
//!   energy, and that cost angle everywhere (on fsaverage5, 0.269 / 0.294 against 0.250 / 0.291
//!   for mean |ln area ratio| / mean |μ|). A flat Delaunay disk keeps its own weights and stays
//!   the identity.
//! - The boundary slides along the circle each round: each vertex's arc scaled by the square
//!   root of the area its faces should have over the area they have.
//! - A round that would fold more than [`FLIP_LIMIT`] of the faces, or lose ground on the area,
//!   is not taken, and the rounds stop there.
//! - The faces the rounds leave folded or too anisotropic are dealt with the project's way:
//!   the map's Beltrami coefficient capped at [`REBUILD_ABS_MU`] and the map rebuilt from it by
//!   the linear Beltrami solver with the boundary held (Lui et al.), then the few faces the
//!   discretization leaves bad mended locally. The cap leaves the landmark matching room.

use crate::{mend_bad_faces, LandmarkError};
use bhf_mesh::{
    beltrami_coefficients, beltrami_pattern, intrinsic_delaunay_weights, map_quality,
    DirichletPattern, DirichletSolver, LinearBeltramiSolver, TriMesh, C64,
};
use std::collections::HashMap;
use std::f64::consts::TAU;
use std::sync::Arc;

/// Rounds of reweighting at most (each one sparse Cholesky on the same pattern). After 14,
/// fsaverage5 gains 0.003 in mean |μ| in six more rounds, at 10 ms each.
pub const BALANCE_ROUNDS: usize = 14;
/// The weight λ of the stretch energy inside the disk…
const INNER_LAMBDA: f64 = 0.28;
/// … and at the circle, reached by a linear ramp from [`RIM_FROM`] (the disk's radius is 1).
const RIM_LAMBDA: f64 = 0.95;
const RIM_FROM: f64 = 0.5;
/// The power of the area ratio a boundary arc is scaled by each round.
const BOUNDARY_RATE: f64 = 0.5;
/// A round that folds more than this fraction of the faces (and more than
/// [`MIN_FLIP_LIMIT`] faces) is not taken, nor one that raises the mean `|ln area ratio|`
/// above [`DIVERGENCE`] times the last: the rounds have stopped converging.
const FLIP_LIMIT: f64 = 1e-4;
const MIN_FLIP_LIMIT: usize = 10;
const DIVERGENCE: f64 = 1.1;
/// Below this mean `|ln area ratio|` the areas are even, and a round's rise is round-off.
const SETTLED: f64 = 1e-2;
/// Faces below this fraction of their share of the disk take the surface's cotangents in
/// their stretch term (their own would be those of a nearly flat triangle).
const MIN_AREA_FRACTION: f64 = 1e-3;
/// Rounds undone at a time when a round's map cannot be repaired.
const FALLBACK_STEP: usize = 2;
/// The caps tried in turn on the rebuilt map's `|μ|`. The first is just above the landmark
/// matching's own 0.9, which leaves a face that anisotropic headroom of its own (0.04) to move
/// a curve by the rim; a lower cap leaves the areas less even.
pub const REBUILD_ABS_MU: [f64; 3] = [0.91, 0.75, 0.6];

/// An area-balanced map and what the balancing did.
#[derive(Debug, Clone, PartialEq)]
pub struct Balanced {
    /// Disk position of every vertex, `V`.
    pub uv: Vec<C64>,
    pub report: BalanceReport,
}

/// What [`balance_areas`] did, for the summary.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BalanceReport {
    /// Rounds whose map was kept (each one sparse solve).
    pub rounds: usize,
    /// Rounds taken after those and undone: their map could not be repaired.
    pub rounds_undone: usize,
    /// Faces folded after the rounds.
    pub folded_after_rounds: usize,
    /// The `|μ|` cap of the rebuild that was kept, if the rounds left a face above the first
    /// cap, folded or nearly degenerate.
    pub rebuild_abs_mu: Option<f64>,
    /// Faces the rebuild left bad, then mended.
    pub mended_faces: usize,
}

/// Balances `uv` (`V`, a one-to-one map of `mesh` onto the unit disk with its one boundary
/// loop on the circle) as the module doc says. The result is one-to-one, on the disk, no face
/// above the flattening's `|μ|` cap or nearly degenerate. When no rebuild and mend repairs the
/// last round's map, the map of [`FALLBACK_STEP`] rounds earlier is tried, and so on down to
/// one round (a real subject's rounds can crush a sliver past repair in their last steps).
/// Errors: a singular system, faces that no rebuild and mend can repair after any round.
pub fn balance_areas(mesh: &TriMesh, uv: &[C64]) -> Result<Balanced, LandmarkError> {
    let on_boundary = mesh.topology().boundary_vertex_mask();
    // The rebuild's linear Beltrami pattern (its ordering and symbolic factorization) needs no
    // μ: it is analysed beside the rounds.
    let (history, pattern) = rayon::join(
        || balancing_rounds(mesh, uv),
        || beltrami_pattern(mesh, &on_boundary),
    );
    let (history, pattern) = (history?, pattern?);
    latest_repairable(
        &history,
        |f| repaired(mesh, f, &on_boundary, &pattern),
        |f| map_quality(mesh, f).flipped_faces,
    )
}

/// The repaired map of the last round of `history` (the maps after 0, 1, … rounds) that
/// `repair` repairs, trying every [`FALLBACK_STEP`]-th round back from the last down to the
/// first; `folded` counts a map's folded faces for the report.
fn latest_repairable(
    history: &[Vec<C64>],
    repair: impl Fn(&[C64]) -> Result<(Vec<C64>, Option<f64>, usize), LandmarkError>,
    folded: impl Fn(&[C64]) -> usize,
) -> Result<Balanced, LandmarkError> {
    let taken = history.len() - 1;
    let mut failure = None;
    for kept in (taken.min(1)..=taken).rev().step_by(FALLBACK_STEP) {
        let f = &history[kept];
        match repair(f) {
            Ok((uv, rebuild_abs_mu, mended_faces)) => {
                let report = BalanceReport {
                    rounds: kept,
                    rounds_undone: taken - kept,
                    folded_after_rounds: folded(f),
                    rebuild_abs_mu,
                    mended_faces,
                };
                return Ok(Balanced { uv, report });
            }
            Err(e) => failure = Some(e),
        }
    }
    Err(failure.expect("at least one round's map is tried"))
}

/// The maps after 0, 1, … rounds (the first `uv` itself), up to [`BALANCE_ROUNDS`] or the
/// round before one that folds or diverges.
fn balancing_rounds(mesh: &TriMesh, uv: &[C64]) -> Result<Vec<Vec<C64>>, LandmarkError> {
    let topology = mesh.topology();
    let on_boundary = topology.boundary_vertex_mask();
    let boundary = &topology.boundary_loops()[0];
    let total: f64 = mesh.face_areas().iter().sum();
    let surface = half_edge_cotangents(mesh);
    let dirichlet = DirichletTerm::of(mesh);
    let flip_limit = ((FLIP_LIMIT * mesh.num_faces() as f64) as usize).max(MIN_FLIP_LIMIT);
    let mut history = vec![uv.to_vec()];
    let mut last = map_quality(mesh, uv).mean_abs_log_area_ratio;
    let mut factored: Option<DirichletSolver> = None;
    while history.len() <= BALANCE_ROUNDS {
        let f = history.last().expect("the start is kept");
        // Each face's share of the map's area (the inscribed polygon's, a little under π).
        let image: f64 = mesh
            .faces()
            .iter()
            .map(|t| signed_area(&t.map(|v| f[v])))
            .sum();
        let shares: Vec<f64> = mesh
            .face_areas()
            .iter()
            .map(|a| image * a / total)
            .collect();
        let weighted = round_weights(mesh, f, &surface, &dirichlet, &shares);
        let mut next = f.clone();
        respace_boundary(mesh, &mut next, boundary, &shares);
        let step = match factored.take() {
            None => DirichletSolver::new(&weighted, &on_boundary)?,
            Some(s) => s.into_reweighted(&weighted)?,
        };
        let next = step.solve(&next);
        factored = Some(step);
        let q = map_quality(mesh, &next);
        if q.flipped_faces > flip_limit
            || q.mean_abs_log_area_ratio > (DIVERGENCE * last).max(SETTLED)
        {
            break;
        }
        last = q.mean_abs_log_area_ratio;
        history.push(next);
    }
    Ok(history)
}

/// `f` as it is if no face is above the first cap or bad; else rebuilt with its `|μ|` capped
/// (each cap of [`REBUILD_ABS_MU`] in turn) and mended: the map, the cap used, the faces
/// mended.
fn repaired(
    mesh: &TriMesh,
    f: &[C64],
    on_boundary: &[bool],
    pattern: &Arc<DirichletPattern>,
) -> Result<(Vec<C64>, Option<f64>, usize), LandmarkError> {
    let anisotropy = map_quality(mesh, f).max_abs_mu;
    if anisotropy <= REBUILD_ABS_MU[0] && crate::flatten::bad_faces(mesh, f).is_empty() {
        return Ok((f.to_vec(), None, 0));
    }
    let mut failure = None;
    for cap in REBUILD_ABS_MU {
        let mut rebuilt = rebuilt_with_capped_mu(mesh, f, pattern, cap)?;
        match mend_bad_faces(mesh, &mut rebuilt, on_boundary) {
            Ok(mended) => return Ok((rebuilt, Some(cap), mended)),
            Err(e) => failure = Some(e),
        }
    }
    Err(failure.expect("at least one cap is tried"))
}

/// The weights of `E_D`, the intrinsic Delaunay triangulation's: on the mesh's edges (`E`,
/// 0 where an edge was flipped away), and on the vertex pairs the flips joined.
struct DirichletTerm {
    on_edges: Vec<f64>,
    flipped: Vec<(usize, usize, f64)>,
}

impl DirichletTerm {
    fn of(mesh: &TriMesh) -> Self {
        let edges = mesh.topology().edges();
        let index: HashMap<[usize; 2], usize> = edges
            .iter()
            .enumerate()
            .map(|(e, &[a, b])| ([a.min(b), a.max(b)], e))
            .collect();
        let mut on_edges = vec![0.0; edges.len()];
        let mut flipped = Vec::new();
        for (a, b, w) in intrinsic_delaunay_weights(mesh) {
            // A boundary edge is not flipped and may keep a negative weight; both its ends
            // are held, so its weight is never used: it enters at 0.
            let w = w.max(0.0);
            match index.get(&[a.min(b), a.max(b)]) {
                Some(&e) => on_edges[e] += w,
                None => flipped.push((a, b, w)),
            }
        }
        Self { on_edges, flipped }
    }
}

/// The edge weights `(a, b, w)` of one round: `(1 − λ)` times `dirichlet`'s plus, per face,
/// `λ` times the image's cotangents times `|f(τ)| / |τ|`; the mesh's edges first, then the
/// pairs the intrinsic flips joined (the same list, in the same order, every round).
fn round_weights(
    mesh: &TriMesh,
    f: &[C64],
    surface: &[[f64; 3]],
    dirichlet: &DirichletTerm,
    shares: &[f64],
) -> Vec<(usize, usize, f64)> {
    let topology = mesh.topology();
    let mut stretched = vec![0.0; topology.edges().len()];
    for (t, sides) in topology.face_edges().iter().enumerate() {
        let corners = mesh.faces()[t].map(|v| f[v]);
        let area = signed_area(&corners);
        let stretch = area.max(0.0) / shares[t];
        // A crushed or folded face's own cotangents are those of a nearly flat triangle: its
        // stretch term takes the surface's instead, which lets it open up all the same (the
        // term's weight is its area ratio, nearly 0).
        let image = if area > MIN_AREA_FRACTION * shares[t] {
            triangle_cotangents(&corners)
        } else {
            surface[t].map(|w| w.max(0.0))
        };
        for k in 0..3 {
            stretched[sides[k]] += stretch * image[k];
        }
    }
    // λ by edge, not by face: where both energies weigh an edge alike (a flat disk's
    // identity), their mix does too, whatever λ.
    let lambda = |a: usize, b: usize| stretch_weight((0.5 * (f[a] + f[b])).norm());
    let on_edges = topology
        .edges()
        .iter()
        .zip(dirichlet.on_edges.iter().zip(&stretched))
        .map(|(&[a, b], (d, s))| {
            let l = lambda(a, b);
            (a, b, (1.0 - l) * d + l * s)
        });
    let flipped = dirichlet
        .flipped
        .iter()
        .map(|&(a, b, d)| (a, b, (1.0 - lambda(a, b)) * d));
    on_edges.chain(flipped).collect()
}

/// λ at disk radius `r`: [`INNER_LAMBDA`] up to [`RIM_FROM`], then linearly up to
/// [`RIM_LAMBDA`] at the circle.
fn stretch_weight(r: f64) -> f64 {
    let ramp = ((r - RIM_FROM) / (1.0 - RIM_FROM)).clamp(0.0, 1.0);
    INNER_LAMBDA + (RIM_LAMBDA - INNER_LAMBDA) * ramp
}

/// The map of `mesh` with `f`'s Beltrami coefficient, `|μ|` capped at `cap` (folded faces
/// included), and `f`'s values on the vertices `pattern` (a [`beltrami_pattern`]) holds.
fn rebuilt_with_capped_mu(
    mesh: &TriMesh,
    f: &[C64],
    pattern: &Arc<DirichletPattern>,
    cap: f64,
) -> Result<Vec<C64>, LandmarkError> {
    let mu: Vec<C64> = beltrami_coefficients(mesh, f)
        .into_iter()
        .map(|m| {
            if m.norm() > cap {
                m * (cap / m.norm())
            } else {
                m
            }
        })
        .collect();
    Ok(LinearBeltramiSolver::with_pattern(pattern, mesh, &mu)?.solve(f))
}

/// `½ cot` of the angle opposite each side `k` (corners `k`, `k+1`) of every source triangle.
fn half_edge_cotangents(mesh: &TriMesh) -> Vec<[f64; 3]> {
    (0..mesh.num_faces())
        .map(|t| triangle_cotangents(mesh.source_triangle(t)))
        .collect()
}

/// `½ cot` of the angle opposite each side `k` (corners `k`, `k+1`) of a planar triangle.
fn triangle_cotangents(z: &[C64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|k| {
        let apex = z[(k + 2) % 3];
        let (a, b) = (z[k] - apex, z[(k + 1) % 3] - apex);
        0.5 * (a.re * b.re + a.im * b.im) / (a.re * b.im - a.im * b.re)
    })
}

fn signed_area(z: &[C64; 3]) -> f64 {
    let (u, v) = (z[1] - z[0], z[2] - z[0]);
    0.5 * (u.re * v.im - u.im * v.re)
}

/// Spaces the boundary vertices of `f` anew along the circle: the arc between two neighbours
/// on the loop scaled by the [`BOUNDARY_RATE`] power of the area their faces should have
/// (`shares`) over the area they have; the loop's first vertex kept.
fn respace_boundary(mesh: &TriMesh, f: &mut [C64], boundary: &[usize], shares: &[f64]) {
    let n = f.len();
    let (mut wanted, mut has) = (vec![0.0; n], vec![0.0; n]);
    for (t, face) in mesh.faces().iter().enumerate() {
        let area = signed_area(&face.map(|v| f[v]));
        for &v in face {
            wanted[v] += shares[t];
            has[v] += area;
        }
    }
    let m = boundary.len();
    let turn = |k: usize| (f[boundary[(k + 1) % m]] / f[boundary[k]]).arg();
    // The loop may run either way round the circle.
    let sense = (0..m).map(turn).sum::<f64>().signum();
    let arcs: Vec<f64> = (0..m)
        .map(|k| {
            let (a, b) = (boundary[k], boundary[(k + 1) % m]);
            let wanted = wanted[a] + wanted[b];
            let density = wanted / (has[a] + has[b]).max(MIN_AREA_FRACTION * wanted);
            sense * turn(k) * density.powf(BOUNDARY_RATE)
        })
        .collect();
    let sum: f64 = arcs.iter().sum();
    let mut at = f[boundary[0]].arg();
    for (k, arc) in arcs.iter().enumerate() {
        f[boundary[k]] = C64::from_polar(1.0, at);
        at += sense * TAU * arc / sum;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::flatten_to_disk;

    /// A polar mesh of `rings` × `sectors` around a centre vertex, each point given by its
    /// ring fraction `ρ ∈ [0, 1]` and angle φ.
    fn polar_mesh(rings: usize, sectors: usize, place: impl Fn(f64, f64) -> [f64; 3]) -> TriMesh {
        let mut points = vec![place(0.0, 0.0)];
        for r in 1..=rings {
            for s in 0..sectors {
                points.push(place(
                    r as f64 / rings as f64,
                    TAU * s as f64 / sectors as f64,
                ));
            }
        }
        let at = |r: usize, s: usize| {
            if r == 0 {
                0
            } else {
                1 + (r - 1) * sectors + s % sectors
            }
        };
        let mut faces: Vec<[usize; 3]> =
            (0..sectors).map(|s| [0, at(1, s), at(1, s + 1)]).collect();
        for r in 1..rings {
            for s in 0..sectors {
                faces.push([at(r, s), at(r + 1, s), at(r + 1, s + 1)]);
                faces.push([at(r, s), at(r + 1, s + 1), at(r, s + 1)]);
            }
        }
        TriMesh::new(points, faces).unwrap()
    }

    /// When the last rounds' maps cannot be repaired, the map of an earlier round is kept and
    /// the rounds undone are reported; when none can, the repair's error is returned.
    #[test]
    fn a_map_beyond_repair_falls_back_to_an_earlier_round() {
        // Seven rounds' maps, each one vertex at the round's number.
        let history: Vec<Vec<C64>> = (0..8).map(|k| vec![C64::new(k as f64, 0.0)]).collect();
        let repair_up_to = |last: f64| {
            move |f: &[C64]| {
                if f[0].re <= last {
                    Ok((f.to_vec(), Some(0.9), 1))
                } else {
                    Err(LandmarkError::Triangulation("beyond repair".into()))
                }
            }
        };
        let kept = latest_repairable(&history, repair_up_to(4.0), |_| 0).unwrap();
        // Rounds 7 and 5 fail, 3 is the first repaired on the way back.
        assert_eq!(kept.uv, history[3]);
        assert_eq!((kept.report.rounds, kept.report.rounds_undone), (3, 4));
        let all = latest_repairable(&history, repair_up_to(7.0), |_| 0).unwrap();
        assert_eq!((all.report.rounds, all.report.rounds_undone), (7, 0));
        let none = latest_repairable(&history, repair_up_to(0.5), |_| 0);
        assert!(matches!(none, Err(LandmarkError::Triangulation(_))));
        let unbalanced = latest_repairable(&history[..1], repair_up_to(0.5), |_| 0).unwrap();
        assert_eq!(unbalanced.report.rounds, 0);
    }

    /// The identity of a flat disk is conformal and keeps every face's share of the area: the
    /// minimizer of both energies, so every round gives it back.
    #[test]
    fn a_flat_disk_is_left_as_it_is() {
        let mesh = polar_mesh(12, 48, |r, phi| [r * phi.cos(), r * phi.sin(), 0.0]);
        let identity = mesh.source_points();
        let balanced = balance_areas(&mesh, &identity).unwrap();
        assert_eq!(balanced.report.rounds, BALANCE_ROUNDS);
        assert_eq!(balanced.report.rebuild_abs_mu, None);
        let moved = balanced
            .uv
            .iter()
            .zip(&identity)
            .map(|(a, b)| (a - b).norm())
            .fold(0.0, f64::max);
        assert!(moved < 1e-9, "moved {moved}");
    }

    /// A spherical cap of 110° around its pole (more than a hemisphere, as the cortex is more
    /// than half a sphere once the medial wall is cut out): its conformal disk is the
    /// stereographic one, its faces by the rim several times too large. The balanced map
    /// evens them out, with less angle distortion than the equal-area map of the cap, whose
    /// mean `|μ|` the closed form gives: `r² = (1 − cos θ)/(1 − cos θ₀)` stretches the
    /// parallels by `r / sin θ` and the meridians by `r′ = sin θ / (2 r (1 − cos θ₀))`.
    #[test]
    fn a_spherical_cap_is_balanced_without_folds_and_with_less_angle_than_equal_area() {
        let cap = 110f64.to_radians();
        let mesh = polar_mesh(24, 96, |r, phi| {
            let theta = r * cap;
            [
                theta.sin() * phi.cos(),
                theta.sin() * phi.sin(),
                theta.cos(),
            ]
        });
        let conformal = flatten_to_disk(&mesh, Some([0, 1 + 19 * 96])).unwrap();
        let balanced = balance_areas(&mesh, &conformal.uv).unwrap();
        let before = conformal.quality;
        let after = map_quality(&mesh, &balanced.uv);
        assert_eq!(after.flipped_faces, 0, "{after:?}");
        assert!(after.max_abs_mu <= 0.95, "{after:?}");
        let on_circle = mesh.topology().boundary_loops()[0]
            .iter()
            .map(|&v| (balanced.uv[v].norm() - 1.0).abs())
            .fold(0.0, f64::max);
        assert!(on_circle < 1e-12, "{on_circle}");
        let equal_area_mu = {
            let steps = 100_000;
            let (mut mu, mut weight) = (0.0, 0.0);
            for k in 0..steps {
                let theta = cap * (k as f64 + 0.5) / steps as f64;
                let r = ((1.0 - theta.cos()) / (1.0 - cap.cos())).sqrt();
                let (along, across) =
                    (theta.sin() / (2.0 * r * (1.0 - cap.cos())), r / theta.sin());
                mu += theta.sin() * (along - across).abs() / (along + across);
                weight += theta.sin();
            }
            mu / weight
        };
        eprintln!("conformal {before:?}\nbalanced {after:?}\nequal-area mean |mu| {equal_area_mu}");
        assert!(
            after.mean_abs_log_area_ratio <= 0.3 * before.mean_abs_log_area_ratio,
            "{before:?} {after:?}"
        );
        assert!(
            after.mean_abs_mu < equal_area_mu,
            "{after:?} vs {equal_area_mu}"
        );
    }
}
