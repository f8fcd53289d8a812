//! The flattening's fallback where the cotangent map folds: a convex-combination map of the
//! disk, one-to-one by construction.
//!
//! On real meshes (creases, obtuse slivers) cotangent weights go negative and the harmonic
//! map folds faces, sometimes in clusters that no local rebuild mends. Here each row is a
//! convex combination instead: cotangent where all of a vertex's cotangent weights are
//! positive (there the map is the conformal one), Floater's mean-value weights elsewhere.
//! Every inner vertex is a positive weighted mean of its neighbours and the boundary lies on
//! the circle, so the map is one-to-one (Tutte; Floater, "One-to-one piecewise linear mappings
//! over triangulations", 2003). The boundary goes to the harmonic measure of the same rows
//! (the exit distribution of their random walk, one solve with the transposed system).
//!
//! What is left to repair is faces nearly degenerate, never folded: around a sharp cone of
//! the surface (a vertex whose angles sum far below 2π) the conformal map crushes the faces;
//! there the rows are blended toward the plain mean of the neighbours, still positive, and
//! next to the boundary the angles of the boundary vertices are evened out.

use crate::flatten::{angles_of_measure, around_faces, bad_faces, respace_boundary};
use crate::LandmarkError;
use bhf_mesh::{convex_weights, count_flipped, ConvexMapSolver, ConvexWeights, TriMesh, C64};

/// Rounds of repair: each spreads the weights around the bad faces, and respaces the
/// boundary next to those on it.
const REPAIR_ROUNDS: usize = 12;
/// How far around a bad face the weights are spread in the first round (one ring more each
/// round after).
const SPREAD_RINGS: usize = 2;
/// Boundary vertices within this many rings of a bad face are respaced.
const NEAR_BOUNDARY_RINGS: usize = 3;
/// A local solve of spread rows frees the vertices this many rings past them.
const LOCAL_RINGS: usize = 4;
/// How much of a spread row's weight moves to the plain mean per round.
const SPREAD_STEP: f64 = 0.5;

/// What the convex-combination map did.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub(crate) struct ConvexRepair {
    pub mean_value_vertices: usize,
    pub floored_boundary_vertices: usize,
    pub bad_faces: usize,
    pub rebuilds: usize,
    pub spread_vertices: usize,
    pub respaced_boundary_vertices: usize,
}

/// The convex-combination map of `mesh` (a disk whose boundary loop is `boundary`) with the
/// harmonic measure seen from `centre` on the circle, and its repair. No face is folded; a few
/// may be left just past the `|μ|` cap or the Jacobian floor (the caller mends those locally).
pub(crate) fn convex_flattening(
    mesh: &TriMesh,
    boundary: &[usize],
    neighbours: &[Vec<usize>],
    centre: usize,
) -> Result<(Vec<C64>, ConvexRepair), LandmarkError> {
    let on_boundary = mesh.topology().boundary_vertex_mask();
    let edges = mesh.topology().edges();
    let weights = convex_weights(mesh);
    let mut solver = ConvexMapSolver::new(edges, &weights, &on_boundary)?;
    let mut repair = ConvexRepair {
        mean_value_vertices: weights.mean_value.iter().filter(|&&m| m).count(),
        ..ConvexRepair::default()
    };
    let (mut angles, floored) = exit_angles(&solver, boundary, centre);
    repair.floored_boundary_vertices = floored;
    let place = |solver: &ConvexMapSolver, angles: &[f64]| {
        let mut values = vec![C64::new(0.0, 0.0); mesh.num_vertices()];
        for (&v, &theta) in boundary.iter().zip(angles) {
            values[v] = C64::from_polar(1.0, theta);
        }
        solver.solve(&values)
    };
    let mut uv = place(&solver, &angles);
    let mut spread = vec![0.0; mesh.num_vertices()];
    let nowhere = vec![false; mesh.num_vertices()];
    // The spread rows are newer than the factored ones (solved locally so far).
    let mut stale = false;
    for round in 0..REPAIR_ROUNDS {
        let bad = bad_faces(mesh, &uv);
        if round == 0 {
            repair.bad_faces = bad.len();
        }
        if bad.is_empty() {
            return Ok((uv, repair));
        }
        // Faces a ring or two inside the boundary are squeezed by its crowded angles too: the
        // boundary vertices within a few rings of any bad face are respaced.
        let near = around_faces(mesh, neighbours, &bad, NEAR_BOUNDARY_RINGS, &nowhere);
        let outer: Vec<usize> = (0..mesh.num_faces())
            .filter(|&t| mesh.faces()[t].iter().any(|&v| on_boundary[v] && near[v]))
            .collect();
        let rings = SPREAD_RINGS + round;
        let reach = around_faces(mesh, neighbours, &bad, rings, &on_boundary);
        let spread_more = widen(&mut spread, &reach);
        let respaced = respace_boundary(mesh, neighbours, boundary, &outer, &uv, &mut angles);
        repair.respaced_boundary_vertices += respaced;
        if !spread_more && respaced == 0 {
            break;
        }
        repair.rebuilds += 1;
        if spread_more {
            repair.spread_vertices = spread.iter().filter(|&&s| s > 0.0).count();
            // With the boundary unchanged, the new rows are solved where they are, the rest
            // of the map kept: no refactorization of the whole mesh, unless that folds.
            if respaced == 0 {
                let free = around_faces(mesh, neighbours, &bad, rings + LOCAL_RINGS, &on_boundary);
                let blended = spread_weights(&weights, edges, &spread);
                let local = solved_around(edges, &blended, &free, &uv)?;
                if count_flipped(mesh, &local) == 0 {
                    uv = local;
                    stale = true;
                    continue;
                }
            }
            stale = true;
        }
        if stale {
            let blended = spread_weights(&weights, edges, &spread);
            solver = solver.reweighted(edges, &blended, &on_boundary)?;
            stale = false;
        }
        uv = place(&solver, &angles);
    }
    Ok((uv, repair))
}

/// `f` with the vertices flagged `free` re-solved with `weights` (each a weighted mean of
/// its neighbours), every other vertex kept: a small system of those vertices' rows.
fn solved_around(
    edges: &[[usize; 2]],
    weights: &ConvexWeights,
    free: &[bool],
    f: &[C64],
) -> Result<Vec<C64>, LandmarkError> {
    let mut node = vec![usize::MAX; f.len()];
    let mut vertices = Vec::new();
    let mut number = |v: usize, vertices: &mut Vec<usize>| {
        if node[v] == usize::MAX {
            node[v] = vertices.len();
            vertices.push(v);
        }
        node[v]
    };
    let mut local = ConvexWeights {
        forward: Vec::new(),
        backward: Vec::new(),
        mean_value: Vec::new(),
    };
    let mut local_edges = Vec::new();
    for (e, &[a, b]) in edges.iter().enumerate() {
        if free[a] || free[b] {
            local_edges.push([number(a, &mut vertices), number(b, &mut vertices)]);
            local.forward.push(weights.forward[e]);
            local.backward.push(weights.backward[e]);
        }
    }
    let fixed: Vec<bool> = vertices.iter().map(|&v| !free[v]).collect();
    let values: Vec<C64> = vertices.iter().map(|&v| f[v]).collect();
    let solved = ConvexMapSolver::new(&local_edges, &local, &fixed)?.solve(&values);
    let mut out = f.to_vec();
    for (&v, z) in vertices.iter().zip(solved) {
        out[v] = z;
    }
    Ok(out)
}

/// Raises by [`SPREAD_STEP`] (to at most 1) the spread of the vertices flagged in `reach`;
/// whether any rose.
fn widen(spread: &mut [f64], reach: &[bool]) -> bool {
    let mut rose = false;
    for (s, _) in spread
        .iter_mut()
        .zip(reach)
        .filter(|(s, &r)| r && **s < 1.0)
    {
        *s = (*s + SPREAD_STEP).min(1.0);
        rose = true;
    }
    rose
}

/// `weights` with each row `v` blended, by `spread[v]`, toward the plain mean of its
/// neighbours: `(1 − s) w_vj / Σ_j w_vj + s / deg v`, still positive.
fn spread_weights(weights: &ConvexWeights, edges: &[[usize; 2]], spread: &[f64]) -> ConvexWeights {
    let mut sum = vec![0.0; spread.len()];
    let mut degree = vec![0.0; spread.len()];
    for (e, &[a, b]) in edges.iter().enumerate() {
        sum[a] += weights.forward[e];
        sum[b] += weights.backward[e];
        degree[a] += 1.0;
        degree[b] += 1.0;
    }
    let blend = |v: usize, w: f64| {
        if spread[v] > 0.0 {
            (1.0 - spread[v]) * w / sum[v] + spread[v] / degree[v]
        } else {
            w
        }
    };
    let mut out = weights.clone();
    for (e, &[a, b]) in edges.iter().enumerate() {
        out.forward[e] = blend(a, weights.forward[e]);
        out.backward[e] = blend(b, weights.backward[e]);
    }
    out
}

/// Angles of the boundary vertices (in loop order) from the probability that the rows'
/// random walk from `centre` leaves through each ([`angles_of_measure`]).
fn exit_angles(solver: &ConvexMapSolver, boundary: &[usize], centre: usize) -> (Vec<f64>, usize) {
    let exits = solver.exit_probabilities(centre);
    let raw: Vec<f64> = boundary.iter().map(|&v| exits[v]).collect();
    angles_of_measure(&raw)
}
