//! Grouping landmark curves into subproblems and giving each a region of the disk.

use bhf_landmarks::Curve;
use bhf_mesh::{TriMesh, C64};
use rayon::prelude::*;
use rstar::primitives::GeomWithData;
use rstar::RTree;
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Why curves cannot be split into subproblems.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum PlanError {
    #[error("curve {0} is in groups {1} and {2}: groups must not overlap")]
    OverlappingGroups(String, usize, usize),
    #[error("curve {0} is in no group")]
    Ungrouped(String),
    #[error("group {group} names curve index {index}, but there are {count} curves")]
    CurveOutOfRange {
        group: usize,
        index: usize,
        count: usize,
    },
    #[error("curve {0} has a vertex on the edge of its subproblem's region (curve {1}, of another group, is as near): group the two curves together or lower the region radius")]
    CurveOnRegionEdge(String, String),
    #[error("the region radius must be a positive number, not {0}")]
    BadRadius(f64),
    #[error("there are no landmark curves")]
    NoCurves,
}

/// One subproblem: some curves and the faces of their neighbourhood.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Subproblem {
    pub id: usize,
    /// Indices into the curve list.
    pub curves: Vec<usize>,
    /// Faces of the patch the subproblem solves on; together a manifold mesh with every
    /// landmark vertex inside.
    pub region_faces: Vec<usize>,
    /// Vertices inside the region but farther than the core radius from its curves: the gap
    /// between the local solution and the flattening, BHF-inpainted at assembly.
    pub band_vertices: Vec<usize>,
}

/// The split of the landmark problem.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Plan {
    pub subproblems: Vec<Subproblem>,
}

/// How far a subproblem's local solution is kept as it is: this fraction of the region radius
/// from its curves. Between there and the region's edge the map is inpainted.
pub const CORE_FRACTION: f64 = 0.5;

/// How much room a curve's region gives its straightening: the region reaches this many
/// times the curve's largest displacement (target − flattening) beyond it, at least.
pub const REACH_PER_DISPLACEMENT: f64 = 2.0;

/// Groups `curves` (as given by `groups`, curve indices per group, or else by proximity in
/// the disk: curves closer than `2 · radius` share a subproblem) and gives each
/// group the faces that have a vertex within its reach (disk distance) of its curves and no
/// relatively nearer vertex of another group's; regions that would touch themselves at a
/// vertex get the faces around it, or lose the smaller fans there. A curve's reach is
/// `radius`, or [`REACH_PER_DISPLACEMENT`] × its largest displacement (`displacements`, one
/// per curve) if more; a group's is its curves' largest. `mesh`: the patch; `uv`: disk
/// position of every vertex.
pub fn plan(
    mesh: &TriMesh,
    uv: &[C64],
    curves: &[Curve],
    displacements: &[f64],
    groups: Option<&[Vec<usize>]>,
    radius: f64,
) -> Result<Plan, PlanError> {
    if curves.is_empty() {
        return Err(PlanError::NoCurves);
    }
    if !(radius > 0.0 && radius.is_finite()) {
        return Err(PlanError::BadRadius(radius));
    }
    let reach: Vec<f64> = displacements
        .iter()
        .map(|&d| radius.max(REACH_PER_DISPLACEMENT * d))
        .collect();
    let groups = match groups {
        Some(g) => check_groups(curves, g)?,
        None => group_by_proximity(uv, curves, 2.0 * radius),
    };
    let nearest = NearestCurve::new(uv, curves, &groups, &reach);
    // One nearest-curve query per vertex, and the stars: independent, and on a large patch
    // the plan's largest costs.
    let (relative, stars): (Vec<Option<(usize, f64)>>, _) = rayon::join(
        || uv.par_iter().map(|&z| nearest.owner(z)).collect(),
        || vertex_stars(mesh),
    );
    let mut owner: Vec<Option<usize>> = (0..mesh.num_faces())
        .into_par_iter()
        .with_min_len(VERTICES_PER_TASK)
        .map(|t| {
            mesh.faces()[t]
                .iter()
                .filter_map(|&v| relative[v])
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .map(|(g, _)| g)
        })
        .collect();
    let on_boundary = mesh.topology().boundary_vertex_mask();
    groups
        .into_iter()
        .enumerate()
        .map(|(id, group)| {
            let region_faces = manifold_region(mesh, &stars, &mut owner, id);
            let mut inside = vec![false; mesh.num_faces()];
            for &t in &region_faces {
                inside[t] = true;
            }
            check_inside(&stars, uv, curves, id, &group, &inside, &nearest)?;
            let band_vertices = band(&stars, &on_boundary, uv, &inside, &nearest, id);
            Ok(Subproblem {
                id,
                curves: group,
                region_faces,
                band_vertices,
            })
        })
        .collect::<Result<_, _>>()
        .map(|subproblems| Plan { subproblems })
}

/// Disk positions of curve vertices, each with its curve.
type CurveTree = RTree<GeomWithData<[f64; 2], usize>>;

/// Each group's curve vertices in an R-tree of its own, and the group's reach.
struct NearestCurve {
    groups: Vec<(CurveTree, f64)>,
}

impl NearestCurve {
    fn new(uv: &[C64], curves: &[Curve], groups: &[Vec<usize>], reach: &[f64]) -> Self {
        Self {
            groups: groups
                .iter()
                .map(|group| {
                    let points = group
                        .iter()
                        .flat_map(|&c| {
                            curves[c]
                                .vertices
                                .iter()
                                .map(move |&v| GeomWithData::new([uv[v].re, uv[v].im], c))
                        })
                        .collect();
                    let r = group.iter().map(|&c| reach[c]).fold(0.0, f64::max);
                    (RTree::bulk_load(points), r)
                })
                .collect(),
        }
    }

    /// The group whose curves are relatively nearest to `z` (distance over the group's
    /// reach), and that ratio, if it is below 1.
    fn owner(&self, z: C64) -> Option<(usize, f64)> {
        (0..self.groups.len())
            .map(|g| (g, self.to_group(z, g) / self.groups[g].1))
            .filter(|&(_, r)| r < 1.0)
            .min_by(|a, b| a.1.total_cmp(&b.1))
    }

    /// The curve of another group than `g` relatively nearest to `z`.
    fn nearest_of_other_group(&self, z: C64, g: usize) -> Option<usize> {
        (0..self.groups.len())
            .filter(|&h| h != g)
            .filter_map(|h| {
                let (tree, r) = &self.groups[h];
                let p = tree.nearest_neighbor([z.re, z.im])?;
                let d = (C64::new(p.geom()[0], p.geom()[1]) - z).norm() / r;
                Some((p.data, d))
            })
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(c, _)| c)
    }

    /// Distance from `z` to the nearest vertex of group `g`'s curves.
    fn to_group(&self, z: C64, g: usize) -> f64 {
        self.groups[g]
            .0
            .nearest_neighbor([z.re, z.im])
            .map_or(f64::INFINITY, |p| {
                (C64::new(p.geom()[0], p.geom()[1]) - z).norm()
            })
    }

    fn reach(&self, g: usize) -> f64 {
        self.groups[g].1
    }
}

/// Group `id`'s faces, made a manifold: at a vertex where they form several fans, the faces
/// around it that no group owns join the region; if that is not enough, the fans other than
/// the largest leave it. `owner` is updated.
fn manifold_region(
    mesh: &TriMesh,
    stars: &[Vec<usize>],
    owner: &mut [Option<usize>],
    id: usize,
) -> Vec<usize> {
    for _ in 0..2 * mesh.num_faces() {
        let inside: Vec<bool> = owner.iter().map(|&g| g == Some(id)).collect();
        let Some(v) = first_pinched(mesh, stars, &inside) else {
            return (0..owner.len()).filter(|&t| inside[t]).collect();
        };
        let free: Vec<usize> = stars[v]
            .iter()
            .copied()
            .filter(|&t| owner[t].is_none())
            .collect();
        let mut filled = inside;
        for &t in &free {
            filled[t] = true;
        }
        if !free.is_empty() && !is_pinched(mesh, &stars[v], &filled, v) {
            for &t in &free {
                owner[t] = Some(id);
            }
            continue;
        }
        let mine: Vec<usize> = stars[v]
            .iter()
            .copied()
            .filter(|&t| owner[t] == Some(id))
            .collect();
        let fans = fans_at(mesh, &mine, v);
        let largest = fans.iter().map(Vec::len).max().unwrap_or(0);
        let keep = fans.iter().position(|f| f.len() == largest).unwrap_or(0);
        for (k, fan) in fans.iter().enumerate() {
            if k != keep {
                for &t in fan {
                    owner[t] = None;
                }
            }
        }
    }
    unreachable!("every round removes or adds faces around a pinched vertex")
}

/// Faces around each vertex.
fn vertex_stars(mesh: &TriMesh) -> Vec<Vec<usize>> {
    let mut stars = vec![Vec::new(); mesh.num_vertices()];
    for (t, f) in mesh.faces().iter().enumerate() {
        for &v in f {
            stars[v].push(t);
        }
    }
    stars
}

/// The lowest vertex where the faces flagged `inside` meet in more than one fan, if any.
/// `stars` are [`vertex_stars`]. Each vertex looks only at its own star, so the vertices are
/// tested in parallel blocks (the plan repeats this once per mended pinch).
fn first_pinched(mesh: &TriMesh, stars: &[Vec<usize>], inside: &[bool]) -> Option<usize> {
    (0..mesh.num_vertices())
        .into_par_iter()
        .with_min_len(VERTICES_PER_TASK)
        .find_first(|&v| is_pinched(mesh, &stars[v], inside, v))
}

/// Vertices (or faces) per task of the plan's parallel loops: a few thousand star tests or
/// lookups outweigh a task's cost.
const VERTICES_PER_TASK: usize = 1 << 12;

/// Stars up to this many faces are tested for a pinch on the stack, each face a bit.
const STACK_STAR: usize = 64;

/// Whether the faces of `star` (vertex `v`'s) flagged `inside` form more than one fan. Every
/// vertex is tested in every round of the plan, side by side: the test allocates nothing, as
/// the threads would queue on the one heap.
fn is_pinched(mesh: &TriMesh, star: &[usize], inside: &[bool], v: usize) -> bool {
    let mut around = [[0; 2]; STACK_STAR];
    let mut count = 0;
    for &t in star.iter().filter(|&&t| inside[t]) {
        if count == STACK_STAR {
            let around: Vec<usize> = star.iter().copied().filter(|&t| inside[t]).collect();
            return fans_at(mesh, &around, v).len() > 1;
        }
        around[count] = others_at(mesh, t, v);
        count += 1;
    }
    if count < 2 {
        return false;
    }
    // The fan of the first face, grown one face at a time; a pinch leaves faces out.
    let (mut reached, mut frontier) = (1u64, 1u64);
    while frontier != 0 {
        let i = frontier.trailing_zeros() as usize;
        frontier &= frontier - 1;
        for (j, &side) in around[..count].iter().enumerate() {
            if reached & (1 << j) == 0 && share_an_edge(around[i], side) {
                reached |= 1 << j;
                frontier |= 1 << j;
            }
        }
    }
    reached.count_ones() as usize != count
}

/// The other two corners of face `t`, which holds `v`, in the face's order after `v`.
fn others_at(mesh: &TriMesh, t: usize, v: usize) -> [usize; 2] {
    let f = mesh.faces()[t];
    let k = f.iter().position(|&u| u == v).expect("the face holds v");
    [f[(k + 1) % 3], f[(k + 2) % 3]]
}

/// Whether two faces at one vertex, given by [`others_at`], share an edge there.
fn share_an_edge([a, b]: [usize; 2], [c, d]: [usize; 2]) -> bool {
    a == d || b == c || a == c || b == d
}

/// The faces `around` (all containing `v`) split into fans: runs joined across edges at `v`.
fn fans_at(mesh: &TriMesh, around: &[usize], v: usize) -> Vec<Vec<usize>> {
    let others = |t: usize| others_at(mesh, t, v);
    let mut fan_of = vec![usize::MAX; around.len()];
    let mut fans: Vec<Vec<usize>> = Vec::new();
    for start in 0..around.len() {
        if fan_of[start] != usize::MAX {
            continue;
        }
        let id = fans.len();
        let mut stack = vec![start];
        fan_of[start] = id;
        let mut members = Vec::new();
        while let Some(i) = stack.pop() {
            members.push(around[i]);
            let sides = others(around[i]);
            for j in 0..around.len() {
                if fan_of[j] == usize::MAX && share_an_edge(sides, others(around[j])) {
                    fan_of[j] = id;
                    stack.push(j);
                }
            }
        }
        fans.push(members);
    }
    fans
}

/// Every landmark vertex of group `id` must be inside `region_faces` (all its faces in it);
/// the error names the curve and the other group's curve nearest to the offending vertex.
fn check_inside(
    stars: &[Vec<usize>],
    uv: &[C64],
    curves: &[Curve],
    id: usize,
    group: &[usize],
    inside: &[bool],
    nearest: &NearestCurve,
) -> Result<(), PlanError> {
    for &c in group {
        if let Some(&v) = curves[c]
            .vertices
            .iter()
            .find(|&&v| !stars[v].iter().all(|&t| inside[t]))
        {
            let rival = nearest
                .nearest_of_other_group(uv[v], id)
                .map_or_else(|| "none".into(), |r| curves[r].name.clone());
            return Err(PlanError::CurveOnRegionEdge(curves[c].name.clone(), rival));
        }
    }
    Ok(())
}

/// The region's inside vertices farther than [`CORE_FRACTION`] × its reach from group `id`'s
/// curves.
fn band(
    stars: &[Vec<usize>],
    on_boundary: &[bool],
    uv: &[C64],
    inside: &[bool],
    nearest: &NearestCurve,
    id: usize,
) -> Vec<usize> {
    let core = CORE_FRACTION * nearest.reach(id);
    // A nearest-curve query per vertex of the region: split between threads.
    (0..stars.len())
        .into_par_iter()
        .with_min_len(VERTICES_PER_TASK)
        .filter(|&v| !on_boundary[v] && stars[v].iter().all(|&t| inside[t]))
        .filter(|&v| nearest.to_group(uv[v], id) > core)
        .collect()
}

fn check_groups(curves: &[Curve], groups: &[Vec<usize>]) -> Result<Vec<Vec<usize>>, PlanError> {
    let mut group_of: Vec<Option<usize>> = vec![None; curves.len()];
    for (g, group) in groups.iter().enumerate() {
        for &c in group {
            if c >= curves.len() {
                return Err(PlanError::CurveOutOfRange {
                    group: g,
                    index: c,
                    count: curves.len(),
                });
            }
            if let Some(other) = group_of[c] {
                return Err(PlanError::OverlappingGroups(
                    curves[c].name.clone(),
                    other,
                    g,
                ));
            }
            group_of[c] = Some(g);
        }
    }
    if let Some(c) = group_of.iter().position(Option::is_none) {
        return Err(PlanError::Ungrouped(curves[c].name.clone()));
    }
    Ok(groups.to_vec())
}

/// Single-linkage clusters of curves whose closest vertices are nearer than `gap`.
fn group_by_proximity(uv: &[C64], curves: &[Curve], gap: f64) -> Vec<Vec<usize>> {
    let distance = |a: &Curve, b: &Curve| {
        a.vertices
            .iter()
            .flat_map(|&u| b.vertices.iter().map(move |&v| (uv[u] - uv[v]).norm()))
            .fold(f64::INFINITY, f64::min)
    };
    let mut label: Vec<usize> = (0..curves.len()).collect();
    for i in 0..curves.len() {
        for j in i + 1..curves.len() {
            if distance(&curves[i], &curves[j]) < gap {
                let (a, b) = (label[i], label[j]);
                for l in label.iter_mut() {
                    if *l == b {
                        *l = a;
                    }
                }
            }
        }
    }
    let mut groups: Vec<Vec<usize>> = Vec::new();
    let mut seen: Vec<usize> = Vec::new();
    for (c, &l) in label.iter().enumerate() {
        match seen.iter().position(|&s| s == l) {
            Some(g) => groups[g].push(c),
            None => {
                seen.push(l);
                groups.push(vec![c]);
            }
        }
    }
    groups
}

#[cfg(test)]
mod tests {
    use super::*;
    use bhf_landmarks::trace_curve;
    use bhf_mesh::grid;

    fn setup() -> (TriMesh, Vec<Curve>) {
        let mesh = grid(20);
        let flat = vec![0.0; mesh.num_vertices()];
        let v = |x: f64, y: f64| mesh.nearest_vertex(C64::new(x, y));
        let curves = vec![
            trace_curve(&mesh, &flat, v(-0.6, 0.5), v(-0.2, 0.5), "a").unwrap(),
            trace_curve(&mesh, &flat, v(-0.6, 0.3), v(-0.2, 0.3), "b").unwrap(),
            trace_curve(&mesh, &flat, v(0.3, -0.5), v(0.6, -0.5), "c").unwrap(),
        ];
        (mesh, curves)
    }

    /// [`first_pinched`] of the faces listed in `region`.
    fn pinched(mesh: &TriMesh, region: &[usize]) -> Option<usize> {
        let mut inside = vec![false; mesh.num_faces()];
        for &t in region {
            inside[t] = true;
        }
        first_pinched(mesh, &vertex_stars(mesh), &inside)
    }

    fn owners(mesh: &TriMesh, p: &Plan) -> Vec<Option<usize>> {
        let mut owner = vec![None; mesh.num_faces()];
        for s in &p.subproblems {
            for &t in &s.region_faces {
                assert_eq!(owner[t], None, "face {t} in two regions");
                owner[t] = Some(s.id);
            }
        }
        owner
    }

    #[test]
    fn proximity_groups_near_curves_into_disjoint_manifold_regions_with_bands() {
        let (mesh, curves) = setup();
        let uv = mesh.source_points();
        let p = plan(&mesh, &uv, &curves, &[0.0; 3], None, 0.15).unwrap();
        assert_eq!(
            p.subproblems
                .iter()
                .map(|s| s.curves.clone())
                .collect::<Vec<_>>(),
            vec![vec![0, 1], vec![2]]
        );
        owners(&mesh, &p);
        for s in &p.subproblems {
            let faces: Vec<[usize; 3]> = s.region_faces.iter().map(|&t| mesh.faces()[t]).collect();
            assert_eq!(pinched(&mesh, &s.region_faces), None);
            assert!(!faces.is_empty() && !s.band_vertices.is_empty());
            // Band vertices are away from the curves, inside the region.
            for &v in &s.band_vertices {
                let d = s
                    .curves
                    .iter()
                    .flat_map(|&c| curves[c].vertices.iter())
                    .map(|&u| (uv[u] - uv[v]).norm())
                    .fold(f64::INFINITY, f64::min);
                assert!(d > CORE_FRACTION * 0.15, "band vertex {v} at {d}");
            }
        }
    }

    #[test]
    fn given_groups_close_together_split_their_faces_by_nearness() {
        // Curves a and b, 0.2 apart, in separate groups with radius 0.15: the faces between
        // go to the nearer curve, no face is in both regions, and each curve stays inside.
        let (mesh, curves) = setup();
        let uv = mesh.source_points();
        let split = vec![vec![0], vec![1], vec![2]];
        let p = plan(&mesh, &uv, &curves, &[0.0; 3], Some(&split), 0.15).unwrap();
        owners(&mesh, &p);
        // Too close for their own regions: a vertex of `a` would sit on the edge of its region.
        let touching = vec![
            curves[0].clone(),
            Curve {
                name: "beside".into(),
                vertices: curves[0].vertices.iter().map(|&v| v - 21).collect(),
            },
        ];
        assert_eq!(
            plan(
                &mesh,
                &uv,
                &touching,
                &[0.0; 2],
                Some(&[vec![0], vec![1]]),
                0.15
            )
            .unwrap_err(),
            PlanError::CurveOnRegionEdge("a".into(), "beside".into())
        );
    }

    #[test]
    fn a_region_that_would_touch_itself_at_a_vertex_is_mended() {
        // With a radius under the grid step, a region is the union of its curve vertices'
        // stars; those of (−0.4, 0) and (0, 0) share only the vertex (−0.2, 0).
        let mesh = grid(10);
        let uv = mesh.source_points();
        let v = |x: f64, y: f64| mesh.nearest_vertex(C64::new(x, y));
        let curves = vec![
            Curve {
                name: "p".into(),
                vertices: vec![v(-0.6, 0.0), v(-0.4, 0.0)],
            },
            Curve {
                name: "q".into(),
                vertices: vec![v(0.0, 0.0), v(0.2, 0.0)],
            },
        ];
        let groups = [vec![0, 1]];
        let raw: Vec<usize> = (0..mesh.num_faces())
            .filter(|&t| {
                mesh.faces()[t]
                    .iter()
                    .any(|u| curves.iter().any(|c| c.vertices.contains(u)))
            })
            .collect();
        assert_eq!(pinched(&mesh, &raw), Some(v(-0.2, 0.0)));
        let p = plan(&mesh, &uv, &curves, &[0.0; 2], Some(&groups), 0.1).unwrap();
        let region = &p.subproblems[0].region_faces;
        assert_eq!(pinched(&mesh, region), None);
        assert!(
            region.len() > raw.len(),
            "the faces around the pinch joined"
        );
    }

    #[test]
    fn two_stars_that_share_one_vertex_are_two_fans_there() {
        // On grid(4), the stars of (1,2) and (3,2) share only the vertex (2,2).
        let mesh = grid(4);
        let id = |i: usize, j: usize| 5 * j + i;
        let (u, w) = (id(1, 2), id(3, 2));
        let faces: Vec<usize> = (0..mesh.num_faces())
            .filter(|&t| mesh.faces()[t].contains(&u) || mesh.faces()[t].contains(&w))
            .collect();
        assert_eq!(pinched(&mesh, &faces), Some(id(2, 2)));
    }

    /// A wheel of `n` triangles around vertex 0 (rim vertices 1..=n).
    fn wheel(n: usize) -> TriMesh {
        let mut positions = vec![[0.0; 3]];
        positions.extend((0..n).map(|k| {
            let a = std::f64::consts::TAU * k as f64 / n as f64;
            [a.cos(), a.sin(), 0.0]
        }));
        let faces = (0..n).map(|k| [0, 1 + k, 1 + (k + 1) % n]).collect();
        TriMesh::new(positions, faces).unwrap()
    }

    #[test]
    fn one_run_of_a_star_is_one_fan_and_two_runs_are_pinched_at_any_star_size() {
        // 12 faces are tested on the stack, 80 past its room: both ways must agree.
        for n in [12, 80] {
            let mesh = wheel(n);
            let stars = vertex_stars(&mesh);
            let flags = |faces: &[usize]| {
                let mut inside = vec![false; n];
                for &t in faces {
                    inside[t] = true;
                }
                inside
            };
            let run: Vec<usize> = (2..n - 1).collect();
            let all: Vec<usize> = (0..n).collect();
            let two_runs: Vec<usize> = (0..n).filter(|&t| t % (n / 2) != 0).collect();
            assert!(!is_pinched(&mesh, &stars[0], &flags(&run), 0), "n = {n}");
            assert!(!is_pinched(&mesh, &stars[0], &flags(&all), 0), "n = {n}");
            assert!(
                is_pinched(&mesh, &stars[0], &flags(&two_runs), 0),
                "n = {n}"
            );
            assert!(!is_pinched(&mesh, &stars[0], &flags(&[3]), 0), "n = {n}");
        }
    }

    #[test]
    fn bad_groups_and_radii_are_errors() {
        let (mesh, curves) = setup();
        let uv = mesh.source_points();
        let groups = vec![vec![0, 1], vec![1, 2]];
        assert_eq!(
            plan(&mesh, &uv, &curves, &[0.0; 3], Some(&groups), 0.1).unwrap_err(),
            PlanError::OverlappingGroups("b".into(), 0, 1)
        );
        let missing = vec![vec![0, 1]];
        assert_eq!(
            plan(&mesh, &uv, &curves, &[0.0; 3], Some(&missing), 0.1).unwrap_err(),
            PlanError::Ungrouped("c".into())
        );
        let out = vec![vec![0, 1, 2, 7]];
        assert!(matches!(
            plan(&mesh, &uv, &curves, &[0.0; 3], Some(&out), 0.1),
            Err(PlanError::CurveOutOfRange { index: 7, .. })
        ));
        for radius in [0.0, -1.0, f64::NAN] {
            assert!(matches!(
                plan(&mesh, &uv, &curves, &[0.0; 3], None, radius),
                Err(PlanError::BadRadius(_))
            ));
        }
        assert_eq!(
            plan(&mesh, &uv, &[], &[], None, 0.1).unwrap_err(),
            PlanError::NoCurves
        );
    }
}
