//! Cotangent weights of a mesh's intrinsic Delaunay triangulation (Bobenko & Springborn 2007;
//! Fisher, Springborn, Bobenko and Schröder 2006).
//!
//! The cotangent weight of an edge is negative where the two angles opposite it add up to
//! more than π; a real subject's surface has thousands of such edges (4 % of S1's, 8 % of
//! fsaverage5's), and a harmonic map with negative weights can fold. Clamping them at 0
//! keeps the maximum principle but changes the energy: on fsaverage5 the clamped harmonic map
//! has mean |μ| 0.097 against 0.040. Flipping those edges *intrinsically* (the surface's metric
//! unchanged, each new edge a geodesic across the two triangles it splits, its length from
//! their layout in the plane) until every interior edge is Delaunay gives a triangulation of
//! the same flat-cone metric whose cotangent weights are all ≥ 0, and whose Dirichlet energy
//! discretizes the same smooth one. Its edges join vertex pairs that need not be edges of the
//! mesh; the weights come as `(a, b, w)` triples, which the [`crate::DirichletSolver`] takes
//! as they are.
//!
//! Written here rather than taken from a crate: the one Rust crate found with intrinsic flips
//! (`halfedge` 0.2) brings a whole half-edge mesh library for this one function.

use crate::TriMesh;

/// No twin: a boundary side.
const NONE: usize = usize::MAX;
/// An edge is flipped when its weight is below this (relative to 1): round-off must not flip
/// a Delaunay edge back and forth.
const NOT_DELAUNAY: f64 = -1e-12;
/// Flips at most this many times the number of edges (the flip algorithm terminates in exact
/// arithmetic; in floating point this guards a cycle of near-cocircular quads).
const MAX_FLIPS_PER_EDGE: usize = 100;

/// `(a, b, w)` for every edge of the intrinsic Delaunay triangulation of `mesh`, `w` the
/// cotangent weight `½ (cot α + cot β)` (one term on a boundary edge, which is not flipped
/// and may stay negative). Interior weights are ≥ 0 up to round-off; a pair of vertices may
/// be listed twice (two intrinsic edges between them), and a loop edge (`a == b`), which no
/// Laplacian sees, is left out. A planar mesh that is already Delaunay gets its own
/// cotangent weights back.
pub fn intrinsic_delaunay_weights(mesh: &TriMesh) -> Vec<(usize, usize, f64)> {
    let mut t = Intrinsic::of(mesh);
    t.flip_to_delaunay();
    t.weights()
}

/// The triangulation as faces of vertex ids with a length and a twin per side: side `k` of
/// face `f` (half-edge `3f + k`) runs from corner `k` to corner `k + 1`.
struct Intrinsic {
    faces: Vec<[usize; 3]>,
    length: Vec<f64>,
    twin: Vec<usize>,
}

impl Intrinsic {
    fn of(mesh: &TriMesh) -> Self {
        let faces = mesh.faces().to_vec();
        let p = mesh.positions();
        let distance = |a: usize, b: usize| {
            (0..3)
                .map(|k| (p[a][k] - p[b][k]).powi(2))
                .sum::<f64>()
                .sqrt()
        };
        let mut length = vec![0.0; 3 * faces.len()];
        let mut twin = vec![NONE; 3 * faces.len()];
        let topology = mesh.topology();
        for (f, face) in faces.iter().enumerate() {
            for k in 0..3 {
                length[3 * f + k] = distance(face[k], face[(k + 1) % 3]);
            }
        }
        for (e, pair) in topology.edge_faces().iter().enumerate() {
            if let [Some(f), Some(g)] = *pair {
                let [a, b] = topology.edges()[e];
                let (hf, hg) = (side_of(&faces[f], f, a, b), side_of(&faces[g], g, a, b));
                twin[hf] = hg;
                twin[hg] = hf;
            }
        }
        Self {
            faces,
            length,
            twin,
        }
    }

    fn vertex(&self, h: usize) -> usize {
        self.faces[h / 3][h % 3]
    }

    /// The next half-edge of `h`'s face.
    fn next(h: usize) -> usize {
        3 * (h / 3) + (h % 3 + 1) % 3
    }

    /// `½ cot` of the angle opposite `h` in its face.
    fn half_cot(&self, h: usize) -> f64 {
        let (n, m) = (Self::next(h), Self::next(Self::next(h)));
        half_cot_opposite(self.length[h], self.length[n], self.length[m])
    }

    /// `h`'s cotangent weight, both faces' terms; `NONE` twin: one.
    fn weight(&self, h: usize) -> f64 {
        let w = self.half_cot(h);
        match self.twin[h] {
            NONE => w,
            o => w + self.half_cot(o),
        }
    }

    fn flip_to_delaunay(&mut self) {
        let sides = self.length.len();
        let mut queued = vec![false; sides];
        let mut stack: Vec<usize> = (0..sides)
            .filter(|&h| self.twin[h] != NONE && h < self.twin[h])
            .collect();
        stack.iter().for_each(|&h| queued[h] = true);
        let mut budget = MAX_FLIPS_PER_EDGE * stack.len().max(1);
        while let Some(h) = stack.pop() {
            queued[h] = false;
            if self.twin[h] == NONE || self.weight(h) >= NOT_DELAUNAY || budget == 0 {
                continue;
            }
            budget -= 1;
            for s in self.flip(h) {
                let key = if self.twin[s] == NONE {
                    s
                } else {
                    s.min(self.twin[s])
                };
                if self.twin[key] != NONE && !queued[key] {
                    queued[key] = true;
                    stack.push(key);
                }
            }
        }
    }

    /// Flips the interior edge `h` (face `(a, b, c)`, its twin's `(b, a, d)`) to `c–d`, the
    /// faces becoming `(c, a, d)` and `(d, b, c)`; returns the four sides around the quad.
    fn flip(&mut self, h: usize) -> [usize; 4] {
        let o = self.twin[h];
        let (f, g) = (h / 3, o / 3);
        let (h_bc, h_ca) = (Self::next(h), Self::next(Self::next(h)));
        let (o_ad, o_db) = (Self::next(o), Self::next(Self::next(o)));
        let (a, b, c, d) = (
            self.vertex(h),
            self.vertex(h_bc),
            self.vertex(h_ca),
            self.vertex(o_db),
        );
        let (l_ab, l_bc, l_ca) = (self.length[h], self.length[h_bc], self.length[h_ca]);
        let (l_ad, l_db) = (self.length[o_ad], self.length[o_db]);
        let l_cd = flipped_length(l_ab, l_bc, l_ca, l_ad, l_db);
        let outer = [
            (self.twin[h_ca], l_ca),
            (self.twin[o_ad], l_ad),
            (self.twin[o_db], l_db),
            (self.twin[h_bc], l_bc),
        ];
        self.faces[f] = [c, a, d];
        self.faces[g] = [d, b, c];
        // Face f's sides: c→a, a→d, d→c; face g's: d→b, b→c, c→d.
        let new = [3 * f, 3 * f + 1, 3 * g, 3 * g + 1];
        for (&side, &(t, l)) in new.iter().zip(&outer) {
            self.length[side] = l;
            self.twin[side] = t;
            if t != NONE {
                self.twin[t] = side;
            }
        }
        let (dc, cd) = (3 * f + 2, 3 * g + 2);
        self.length[dc] = l_cd;
        self.length[cd] = l_cd;
        self.twin[dc] = cd;
        self.twin[cd] = dc;
        new
    }

    fn weights(&self) -> Vec<(usize, usize, f64)> {
        (0..self.length.len())
            .filter(|&h| self.twin[h] == NONE || h < self.twin[h])
            .map(|h| (self.vertex(h), self.vertex(Self::next(h)), self.weight(h)))
            .filter(|&(a, b, _)| a != b)
            .collect()
    }
}

/// The half-edge of face `f` (corners `face`) that joins `a` and `b`, either way round.
fn side_of(face: &[usize; 3], f: usize, a: usize, b: usize) -> usize {
    let k = (0..3)
        .find(|&k| {
            let (u, v) = (face[k], face[(k + 1) % 3]);
            (u, v) == (a, b) || (u, v) == (b, a)
        })
        .expect("the edge is a side of its face");
    3 * f + k
}

/// `½ cot` of the angle opposite the side of length `a` in a triangle with sides `a, b, c`:
/// `(b² + c² − a²) / (8 · area)`, the area by Heron's formula in its stable form; 0 for a
/// degenerate triangle (it has no angle to speak of).
fn half_cot_opposite(a: f64, b: f64, c: f64) -> f64 {
    let area = triangle_area(a, b, c);
    if area > 0.0 {
        (b * b + c * c - a * a) / (8.0 * area)
    } else {
        0.0
    }
}

/// Heron's formula, sides sorted (Kahan's stable arrangement).
fn triangle_area(a: f64, b: f64, c: f64) -> f64 {
    let mut s = [a, b, c];
    s.sort_by(|x, y| y.total_cmp(x));
    let [a, b, c] = s;
    let q = (a + (b + c)) * (c - (a - b)) * (c + (a - b)) * (a + (b - c));
    0.25 * q.max(0.0).sqrt()
}

/// The length of `c–d` across the quad of triangles `(a, b, c)` and `(b, a, d)` laid out in
/// the plane on either side of `a–b`.
fn flipped_length(l_ab: f64, l_bc: f64, l_ca: f64, l_ad: f64, l_db: f64) -> f64 {
    // a at 0, b at l_ab on the real axis; c above, d below.
    let apex = |to_a: f64, to_b: f64, sign: f64| {
        let x = (l_ab * l_ab + to_a * to_a - to_b * to_b) / (2.0 * l_ab);
        let y = (to_a * to_a - x * x).max(0.0).sqrt();
        (x, sign * y)
    };
    let (cx, cy) = apex(l_ca, l_bc, 1.0);
    let (dx, dy) = apex(l_ad, l_db, -1.0);
    ((cx - dx).powi(2) + (cy - dy).powi(2)).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{cotan_weights, grid, DirichletSolver};
    use std::collections::BTreeMap;

    /// Weights summed by unordered vertex pair.
    fn by_pair(w: &[(usize, usize, f64)]) -> BTreeMap<(usize, usize), f64> {
        let mut m = BTreeMap::new();
        for &(a, b, x) in w {
            *m.entry((a.min(b), a.max(b))).or_insert(0.0) += x;
        }
        m
    }

    #[test]
    fn a_delaunay_mesh_keeps_its_cotangent_weights() {
        let mesh = grid(5);
        let ours = by_pair(&intrinsic_delaunay_weights(&mesh));
        let topology = mesh.topology();
        let theirs: BTreeMap<(usize, usize), f64> = topology
            .edges()
            .iter()
            .zip(cotan_weights(&mesh))
            .map(|(&[a, b], w)| ((a.min(b), a.max(b)), w))
            .collect();
        assert_eq!(ours.len(), theirs.len());
        for (k, w) in &theirs {
            assert!(
                (ours[k] - w).abs() < 1e-12,
                "{k:?}: {} against {w}",
                ours[k]
            );
        }
    }

    /// A square split along its long way round: two thin triangles whose shared diagonal has
    /// opposite angles of about 160° each.
    fn kite() -> TriMesh {
        let positions = vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.5, 0.1, 0.0],
            [0.5, -0.1, 0.0],
        ];
        TriMesh::new(positions, vec![[0, 1, 2], [1, 0, 3]]).unwrap()
    }

    #[test]
    fn a_non_delaunay_edge_is_flipped_to_the_other_diagonal() {
        let w = by_pair(&intrinsic_delaunay_weights(&kite()));
        assert!(!w.contains_key(&(0, 1)), "the long diagonal is gone: {w:?}");
        // The short diagonal 2–3, of length 0.2: its weight is ½ cot of the angle at 0 plus
        // at 1, each opposite 2–3 in a triangle with sides √0.26, √0.26, 0.2.
        let s = 0.26f64.sqrt();
        let expected = 2.0 * half_cot_opposite(0.2, s, s);
        assert!((w[&(2, 3)] - expected).abs() < 1e-12);
        assert!(w[&(2, 3)] > 0.0);
    }

    #[test]
    fn interior_weights_are_nonnegative_on_a_bent_and_sheared_surface() {
        // A grid bent into a ridge and sheared: many obtuse pairs of angles.
        let flat = grid(8);
        let bent: Vec<[f64; 3]> = flat
            .positions()
            .iter()
            .map(|&[x, y, _]| [x + 0.6 * y, 0.3 * y, (3.0 * x).sin() * 0.4])
            .collect();
        let mesh = flat.with_positions(bent).unwrap();
        let negative_before = cotan_weights(&mesh).iter().filter(|&&w| w < 0.0).count();
        assert!(
            negative_before > 10,
            "the test surface has negative weights"
        );
        let boundary = mesh.topology().boundary_vertex_mask();
        for (a, b, w) in intrinsic_delaunay_weights(&mesh) {
            if !(boundary[a] && boundary[b]) {
                assert!(w >= -1e-9, "edge {a}–{b} has weight {w}");
            }
        }
    }

    #[test]
    fn on_a_flat_mesh_the_weights_keep_linear_functions_harmonic() {
        // Any triangulation of a flat metric has a Laplacian that annihilates linear
        // functions: the solve with linear boundary values gives the linear function inside.
        let flat = grid(6);
        let sheared: Vec<[f64; 3]> = flat
            .positions()
            .iter()
            .map(|&[x, y, _]| [x + 0.9 * y, 0.25 * y, 0.0])
            .collect();
        let mesh = flat.with_positions(sheared).unwrap();
        let boundary = mesh.topology().boundary_vertex_mask();
        let linear: Vec<crate::C64> = mesh
            .positions()
            .iter()
            .map(|p| crate::C64::new(2.0 * p[0] - p[1] + 0.5, p[0] + 3.0 * p[1]))
            .collect();
        let solved = DirichletSolver::new(&intrinsic_delaunay_weights(&mesh), &boundary)
            .unwrap()
            .solve(&linear);
        for (s, l) in solved.iter().zip(&linear) {
            assert!((s - l).norm() < 1e-10);
        }
    }

    #[test]
    fn the_flipped_length_is_the_distance_across_the_quad() {
        // a = 0, b = 2, c = (1, 1), d = (0.5, −2).
        let (ab, bc, ca) = (2.0, 2f64.sqrt(), 2f64.sqrt());
        let (ad, db) = ((0.25f64 + 4.0).sqrt(), (2.25f64 + 4.0).sqrt());
        let expected = (0.25f64 + 9.0).sqrt();
        assert!((flipped_length(ab, bc, ca, ad, db) - expected).abs() < 1e-14);
    }
}
