//! The hierarchical (fast multipole) evaluation of `Σ_T q_T C_T(c)` at many points
//! (`docs/method.md` §2 "Fast evaluation"): exact closed forms between nearby leaves,
//! multipole and local expansions of the triangle moments everywhere else.

use crate::expansion::{Coefficients, Operators, Work};
use crate::quadtree::{range, Interactions, QuadTree};
use crate::{CauchyScratch, CauchySum};
use bhf_mesh::{TriMesh, C64};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Accuracy and shape of the hierarchical evaluation. Read from a config, out-of-range values
/// are errors (see [`FastOptions::check`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "UncheckedFastOptions")]
pub struct FastOptions {
    /// Requested error relative to the largest value of the sum.
    pub tolerance: f64,
    /// A quadtree cell splits while it holds more triangles and targets than this.
    pub leaf_size: usize,
    /// Convergence rate that a pair of cells must reach to interact through expansions
    /// (smaller: fewer expansion terms, more exact near-field work).
    pub separation: f64,
}

impl Default for FastOptions {
    fn default() -> Self {
        Self {
            tolerance: 1e-10,
            leaf_size: 64,
            separation: 0.6,
        }
    }
}

/// [`FastOptions`] as written in a config, before [`FastOptions::check`].
#[derive(Deserialize)]
#[serde(deny_unknown_fields, default)]
struct UncheckedFastOptions {
    tolerance: f64,
    leaf_size: usize,
    separation: f64,
}

impl Default for UncheckedFastOptions {
    fn default() -> Self {
        let FastOptions {
            tolerance,
            leaf_size,
            separation,
        } = FastOptions::default();
        Self {
            tolerance,
            leaf_size,
            separation,
        }
    }
}

impl TryFrom<UncheckedFastOptions> for FastOptions {
    type Error = String;

    fn try_from(raw: UncheckedFastOptions) -> Result<Self, String> {
        let options = Self {
            tolerance: raw.tolerance,
            leaf_size: raw.leaf_size,
            separation: raw.separation,
        };
        options.check().map(|()| options)
    }
}

impl FastOptions {
    /// `tolerance` in `[1e-15, 1)` (the dense sum itself rounds at about 1e-14), `leaf_size`
    /// at least 1, `separation` in `(0, 1)`.
    pub fn check(&self) -> Result<(), String> {
        if !(1e-15..1.0).contains(&self.tolerance) {
            return Err(format!("tolerance {} is not in [1e-15, 1)", self.tolerance));
        }
        if self.leaf_size == 0 {
            return Err("leaf_size must be at least 1".into());
        }
        if !(self.separation > 0.0 && self.separation < 1.0) {
            return Err(format!("separation {} is not in (0, 1)", self.separation));
        }
        Ok(())
    }

    /// Terms per expansion: the two truncation errors of an interaction shrink like `ρ^p`
    /// relative to its size, so `p = ⌈ln tol / ln ρ⌉` (measured on random densities over
    /// random and folded meshes, `tests/fast_sum.rs`: the error stays 100 times below `tol`).
    pub fn order(&self) -> usize {
        let p = self.tolerance.ln() / self.separation.ln();
        (p.ceil() as usize).max(1)
    }
}

/// What one evaluation did.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct FastStats {
    pub order: usize,
    pub cells: usize,
    pub leaves: usize,
    /// Cell pairs joined by a multipole-to-local translation.
    pub far_pairs: usize,
    /// Leaf pairs summed exactly.
    pub near_pairs: usize,
}

/// `Σ_T q_T ∬_{f(T)} dA(u) / (u − c)` at every `c` in `targets`, by the fast multipole
/// method; agrees with [`CauchySum::eval`] to `options.tolerance` relative to the largest
/// value.
///
/// Inputs: `f` (`V`) the map, `q` (`F`) the face density (faces with `q = 0` cost nothing),
/// `targets` (`N`) any points, vertices of the image included. Output: `N` values, the same
/// bytes for any thread count. Memory `O(V + F + N)`.
pub fn fast_cauchy_sum(
    mesh: &TriMesh,
    f: &[C64],
    q: &[C64],
    targets: &[C64],
    options: &FastOptions,
) -> (Vec<C64>, FastStats) {
    assert_eq!(f.len(), mesh.num_vertices(), "one map value per vertex");
    assert_eq!(q.len(), mesh.num_faces(), "one density value per face");
    if let Err(problem) = options.check() {
        panic!("fast_cauchy_sum: {problem}");
    }
    let faces: Vec<usize> = (0..q.len())
        .filter(|&t| q[t] != C64::new(0.0, 0.0))
        .collect();
    let triangles: Vec<[C64; 3]> = faces
        .iter()
        .map(|&t| mesh.faces()[t].map(|v| f[v]))
        .collect();
    let tree = QuadTree::new(&triangles, targets, options.leaf_size);
    let lists = tree.interactions(options.separation);
    let ops = Operators::new(options.order());
    let sources = Sources {
        mesh,
        f,
        q,
        faces: &faces,
        triangles: &triangles,
    };
    let multipoles = upward_pass(&tree, &ops, &sources);
    let (locals, active) = downward_pass(&tree, &lists, &ops, &multipoles);
    let values = evaluate_leaves(&tree, &lists, &ops, &sources, targets, &locals, &active);
    let stats = FastStats {
        order: ops.order(),
        cells: tree.cells.len(),
        leaves: tree.cells.iter().filter(|c| c.is_leaf()).count(),
        far_pairs: lists.far.len(),
        near_pairs: lists.near.len(),
    };
    (values, stats)
}

/// The density's triangles: `faces[s]` is the mesh face of source `s`, `triangles[s]` its
/// image.
struct Sources<'a> {
    mesh: &'a TriMesh,
    f: &'a [C64],
    q: &'a [C64],
    faces: &'a [usize],
    triangles: &'a [[C64; 3]],
}

fn coefficients(arena: &[f64], cell: usize, order: usize) -> Coefficients<'_> {
    let block = &arena[2 * order * cell..2 * order * (cell + 1)];
    let (re, im) = block.split_at(order);
    Coefficients { re, im }
}

/// Moments of every cell: triangles into leaves, then children into parents, deepest level
/// first.
fn upward_pass(tree: &QuadTree, ops: &Operators, sources: &Sources) -> Vec<f64> {
    let stride = 2 * ops.order();
    let mut arena = vec![0.0; stride * tree.cells.len()];
    for level in tree.levels.iter().rev() {
        let (head, tail) = arena.split_at_mut(stride * level.end);
        head[stride * level.start..]
            .par_chunks_mut(stride)
            .zip(&tree.cells[level.clone()])
            .for_each_init(Work::default, |work, (out, cell)| {
                let own = (cell.centre, cell.moment_scale());
                if cell.is_leaf() {
                    for &s in &tree.sources[range(&cell.sources)] {
                        let s = s as usize;
                        let q = sources.q[sources.faces[s]];
                        ops.add_triangle_moments(&sources.triangles[s], q, own.0, own.1, out);
                    }
                    return;
                }
                for child in range(&cell.children) {
                    let c = &tree.cells[child];
                    let from = coefficients(tail, child - level.end, ops.order());
                    ops.add_shifted_multipole(from, (c.centre, c.moment_scale()), own, out, work);
                }
            });
    }
    arena
}

/// Local expansions of every cell with targets: the parent's, shifted, plus the translations
/// of its far list, shallowest level first. `active[c]` is false where the local is zero.
fn downward_pass(
    tree: &QuadTree,
    lists: &Interactions,
    ops: &Operators,
    multipoles: &[f64],
) -> (Vec<f64>, Vec<bool>) {
    let mut active = vec![false; tree.cells.len()];
    for (c, cell) in tree.cells.iter().enumerate() {
        let inherited = cell.parent.is_some_and(|p| active[p as usize]);
        active[c] = inherited || !lists.far.of(c).is_empty();
    }
    let stride = 2 * ops.order();
    let mut arena = vec![0.0; stride * tree.cells.len()];
    for level in &tree.levels {
        let (head, tail) = arena.split_at_mut(stride * level.start);
        let head: &[f64] = head;
        tail[..stride * level.len()]
            .par_chunks_mut(stride)
            .zip(level.clone())
            .for_each_init(Work::default, |work, (out, c)| {
                if !active[c] {
                    return;
                }
                let cell = &tree.cells[c];
                let own = (cell.centre, cell.half);
                if let Some(p) = cell.parent.map(|p| p as usize).filter(|&p| active[p]) {
                    let parent = &tree.cells[p];
                    let from = coefficients(head, p, ops.order());
                    ops.add_shifted_local(from, (parent.centre, parent.half), own, out, work);
                }
                for &b in lists.far.of(c) {
                    let source = &tree.cells[b as usize];
                    let from = coefficients(multipoles, b as usize, ops.order());
                    ops.add_multipole_to_local(
                        from,
                        (source.centre, source.moment_scale()),
                        own,
                        out,
                        work,
                    );
                }
            });
    }
    (arena, active)
}

/// Each leaf's targets: the local expansion plus the exact sum over the triangles of its
/// near leaves.
fn evaluate_leaves(
    tree: &QuadTree,
    lists: &Interactions,
    ops: &Operators,
    sources: &Sources,
    targets: &[C64],
    locals: &[f64],
    active: &[bool],
) -> Vec<C64> {
    let leaves: Vec<usize> = (0..tree.cells.len())
        .filter(|&c| tree.cells[c].is_leaf() && tree.cells[c].has_targets())
        .collect();
    let per_leaf: Vec<Vec<C64>> = leaves
        .par_iter()
        .map_init(
            || NearField::new(sources.mesh),
            |near, &c| {
                let cell = &tree.cells[c];
                near.gather(tree, lists.near.of(c), sources);
                tree.targets[range(&cell.targets)]
                    .iter()
                    .map(|&t| {
                        let z = targets[t as usize];
                        let far = if active[c] {
                            let local = coefficients(locals, c, ops.order());
                            ops.evaluate_local(local, (cell.centre, cell.half), z)
                        } else {
                            C64::new(0.0, 0.0)
                        };
                        far + near.sum.eval(z, &mut near.scratch)
                    })
                    .collect()
            },
        )
        .collect();
    let mut values = vec![C64::new(0.0, 0.0); targets.len()];
    for (&c, leaf_values) in leaves.iter().zip(per_leaf) {
        for (&t, v) in tree.targets[range(&tree.cells[c].targets)]
            .iter()
            .zip(leaf_values)
        {
            values[t as usize] = v;
        }
    }
    values
}

/// The exact sum over the triangles of some leaves, as an edge sum: an edge between two of
/// them keeps the difference of their densities, so each vertex's logarithm is taken once
/// per target.
struct NearField {
    sum: CauchySum,
    scratch: CauchyScratch,
    /// Per mesh edge: accumulated density difference (left face minus right face).
    edge_density: Vec<C64>,
    touched_edges: Vec<u32>,
    /// Per mesh vertex: its index in `sum` (`u32::MAX`: absent).
    local: Vec<u32>,
    touched_vertices: Vec<u32>,
}

impl NearField {
    fn new(mesh: &TriMesh) -> Self {
        Self {
            sum: CauchySum::empty(),
            scratch: CauchyScratch::default(),
            edge_density: vec![C64::new(0.0, 0.0); mesh.topology().edges().len()],
            touched_edges: Vec::new(),
            local: vec![u32::MAX; mesh.num_vertices()],
            touched_vertices: Vec::new(),
        }
    }

    fn gather(&mut self, tree: &QuadTree, leaves: &[u32], sources: &Sources) {
        let topology = sources.mesh.topology();
        for &b in leaves {
            for &s in &tree.sources[range(&tree.cells[b as usize].sources)] {
                let face = sources.faces[s as usize];
                let q = sources.q[face];
                for e in topology.face_edges()[face] {
                    if self.edge_density[e] == C64::new(0.0, 0.0) {
                        self.touched_edges.push(e as u32);
                    }
                    if topology.edge_faces()[e][0] == Some(face) {
                        self.edge_density[e] += q;
                    } else {
                        self.edge_density[e] -= q;
                    }
                }
            }
        }
        self.sum.clear();
        for &v in &self.touched_vertices {
            self.local[v as usize] = u32::MAX;
        }
        self.touched_vertices.clear();
        for &e in &self.touched_edges {
            let e = e as usize;
            let density = std::mem::take(&mut self.edge_density[e]);
            let ends = topology.edges()[e];
            self.sum.push_edge(
                ends,
                density,
                sources.f,
                &mut self.local,
                &mut self.touched_vertices,
            );
        }
        self.touched_edges.clear();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use bhf_mesh::grid;

    #[test]
    fn options_out_of_range_are_refused_when_read() {
        let read = |text: &str| serde_json::from_str::<FastOptions>(text);
        assert_eq!(read("{}").unwrap(), FastOptions::default());
        assert_eq!(read(r#"{"tolerance": 1e-6}"#).unwrap().tolerance, 1e-6);
        for bad in [
            r#"{"tolerance": 0}"#,
            r#"{"separation": 1.0}"#,
            r#"{"leaf_size": 0}"#,
        ] {
            assert!(read(bad).is_err(), "{bad}");
        }
        assert!(read(r#"{"tolerence": 1e-6}"#).is_err());
    }

    #[test]
    fn order_grows_with_the_requested_digits() {
        let at = |tolerance| FastOptions {
            tolerance,
            ..FastOptions::default()
        };
        assert!(at(1e-6).order() < at(1e-10).order());
        assert!(at(1e-10).order() < at(1e-14).order());
    }

    #[test]
    fn no_density_gives_zero_and_no_targets_gives_nothing() {
        let mesh = grid(4);
        let f = mesh.source_points();
        let zero = vec![C64::new(0.0, 0.0); mesh.num_faces()];
        let (values, _) = fast_cauchy_sum(&mesh, &f, &zero, &f, &FastOptions::default());
        assert!(values.iter().all(|v| *v == C64::new(0.0, 0.0)));
        let one = vec![C64::new(1.0, 0.0); mesh.num_faces()];
        let (values, _) = fast_cauchy_sum(&mesh, &f, &one, &[], &FastOptions::default());
        assert!(values.is_empty());
    }
}
