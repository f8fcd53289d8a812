//! The adaptive quadtree of the fast Cauchy sum, and its interaction lists found by a dual
//! tree traversal: which source cells reach each target cell through expansions, and which
//! leaf pairs are summed exactly.

use bhf_mesh::C64;
use rayon::prelude::*;
use std::ops::Range;

/// Deeper than this, coincident points stop splitting a cell.
const MAX_DEPTH: usize = 40;

/// A square cell. Its sources are triangles placed by centroid, so they may reach outside it:
/// `source_radius` covers their vertices.
#[derive(Debug, Clone)]
pub(crate) struct Cell {
    pub centre: C64,
    /// Half the side: the scale of the cell's expansions.
    pub half: f64,
    pub parent: Option<u32>,
    pub children: Range<u32>,
    /// Range into [`QuadTree::sources`].
    pub sources: Range<u32>,
    /// Range into [`QuadTree::targets`].
    pub targets: Range<u32>,
    /// Largest distance from the centre to a vertex of one of its triangles.
    pub source_radius: f64,
    /// Largest distance from the centre to one of its targets.
    pub target_radius: f64,
}

impl Cell {
    pub fn is_leaf(&self) -> bool {
        self.children.is_empty()
    }

    pub fn has_sources(&self) -> bool {
        !self.sources.is_empty()
    }

    pub fn has_targets(&self) -> bool {
        !self.targets.is_empty()
    }

    /// The scale of the cell's moments: its size, or the reach of its triangles where they
    /// stick out farther, so that no scaled moment grows with the order.
    pub fn moment_scale(&self) -> f64 {
        self.half.max(self.source_radius)
    }
}

/// Cells in breadth-first order, so that each level is a contiguous range and children come
/// after their parents.
#[derive(Debug, Clone)]
pub(crate) struct QuadTree {
    pub cells: Vec<Cell>,
    pub levels: Vec<Range<usize>>,
    /// Source ids (indices into the triangles given to [`QuadTree::new`]) in cell order.
    pub sources: Vec<u32>,
    /// Target ids in cell order.
    pub targets: Vec<u32>,
}

/// Per target cell, the source cells it meets: `far` through an expansion, `near` (leaves
/// only) exactly. Compressed rows: cell `c`'s list is `list[offsets[c]..offsets[c + 1]]`.
#[derive(Debug, Clone)]
pub(crate) struct Interactions {
    pub far: Rows,
    pub near: Rows,
}

#[derive(Debug, Clone)]
pub(crate) struct Rows {
    offsets: Vec<usize>,
    list: Vec<u32>,
}

impl Rows {
    fn from_pairs(num_cells: usize, mut pairs: Vec<(u32, u32)>) -> Self {
        pairs.sort_by_key(|&(target, _)| target);
        let mut offsets = vec![0; num_cells + 1];
        for &(target, _) in &pairs {
            offsets[target as usize + 1] += 1;
        }
        for c in 0..num_cells {
            offsets[c + 1] += offsets[c];
        }
        Self {
            offsets,
            list: pairs.into_iter().map(|(_, source)| source).collect(),
        }
    }

    pub fn of(&self, cell: usize) -> &[u32] {
        &self.list[self.offsets[cell]..self.offsets[cell + 1]]
    }

    pub fn len(&self) -> usize {
        self.list.len()
    }
}

impl QuadTree {
    /// Builds the tree over triangles (`triangles`, placed by centroid) and `targets`; a cell
    /// splits while it holds more than `leaf_size` of them together.
    pub fn new(triangles: &[[C64; 3]], targets: &[C64], leaf_size: usize) -> Self {
        let centroids: Vec<C64> = triangles
            .iter()
            .map(|t| (t[0] + t[1] + t[2]) / 3.0)
            .collect();
        let (centre, half) = bounding_square(centroids.iter().chain(targets));
        let mut tree = Self {
            cells: vec![Cell {
                centre,
                half,
                parent: None,
                children: 0..0,
                sources: 0..triangles.len() as u32,
                targets: 0..targets.len() as u32,
                source_radius: 0.0,
                target_radius: 0.0,
            }],
            levels: Vec::new(),
            sources: (0..triangles.len() as u32).collect(),
            targets: (0..targets.len() as u32).collect(),
        };
        let mut level_start = 0;
        for depth in 0..=MAX_DEPTH {
            let level_end = tree.cells.len();
            if level_start == level_end {
                break;
            }
            tree.levels.push(level_start..level_end);
            if depth == MAX_DEPTH {
                break;
            }
            for cell in level_start..level_end {
                let c = &tree.cells[cell];
                if c.sources.len() + c.targets.len() > leaf_size {
                    tree.split(cell, &centroids, targets);
                }
            }
            level_start = level_end;
        }
        tree.measure_radii(triangles, targets);
        tree
    }

    /// Sorts the cell's items into its quadrants and appends the non-empty ones as children.
    fn split(&mut self, cell: usize, centroids: &[C64], targets: &[C64]) {
        let Cell {
            centre,
            half,
            sources,
            targets: own_targets,
            ..
        } = self.cells[cell].clone();
        let source_split = partition(&mut self.sources, sources, |i| {
            quadrant(centre, centroids[i as usize])
        });
        let target_split = partition(&mut self.targets, own_targets, |i| {
            quadrant(centre, targets[i as usize])
        });
        let first = self.cells.len() as u32;
        for k in 0..4 {
            let (s, t) = (source_split[k].clone(), target_split[k].clone());
            if s.is_empty() && t.is_empty() {
                continue;
            }
            let offset = C64::new(
                if k & 1 == 1 { 0.5 } else { -0.5 },
                if k & 2 == 2 { 0.5 } else { -0.5 },
            );
            self.cells.push(Cell {
                centre: centre + offset * half,
                half: 0.5 * half,
                parent: Some(cell as u32),
                children: 0..0,
                sources: s,
                targets: t,
                source_radius: 0.0,
                target_radius: 0.0,
            });
        }
        self.cells[cell].children = first..self.cells.len() as u32;
    }

    fn measure_radii(&mut self, triangles: &[[C64; 3]], targets: &[C64]) {
        let (sources, target_ids) = (&self.sources, &self.targets);
        self.cells.par_iter_mut().for_each(|cell| {
            let c = cell.centre;
            cell.source_radius = sources[range(&cell.sources)]
                .iter()
                .flat_map(|&s| triangles[s as usize])
                .map(|v| (v - c).norm_sqr())
                .fold(0.0, f64::max)
                .sqrt();
            cell.target_radius = target_ids[range(&cell.targets)]
                .iter()
                .map(|&t| (targets[t as usize] - c).norm_sqr())
                .fold(0.0, f64::max)
                .sqrt();
        });
    }

    /// The dual tree traversal: a pair of cells interacts through an expansion when both
    /// truncations converge at least at the rate `separation` (`r_B ≤ ρ (D − r_A)` and
    /// `r_A ≤ ρ (D − r_B)`); otherwise the larger cell is split, down to leaf pairs, which are
    /// summed exactly.
    pub fn interactions(&self, separation: f64) -> Interactions {
        let (mut far, mut near) = (Vec::new(), Vec::new());
        let mut stack = vec![(0u32, 0u32)];
        while let Some((a, b)) = stack.pop() {
            let (ca, cb) = (&self.cells[a as usize], &self.cells[b as usize]);
            if !ca.has_targets() || !cb.has_sources() {
                continue;
            }
            let d = (ca.centre - cb.centre).norm();
            let (ra, rb) = (ca.target_radius, cb.source_radius);
            if d > ra + rb && rb <= separation * (d - ra) && ra <= separation * (d - rb) {
                far.push((a, b));
            } else if ca.is_leaf() && cb.is_leaf() {
                near.push((a, b));
            } else if cb.is_leaf() || (!ca.is_leaf() && ca.half >= cb.half) {
                stack.extend(ca.children.clone().rev().map(|child| (child, b)));
            } else {
                stack.extend(cb.children.clone().rev().map(|child| (a, child)));
            }
        }
        Interactions {
            far: Rows::from_pairs(self.cells.len(), far),
            near: Rows::from_pairs(self.cells.len(), near),
        }
    }
}

pub(crate) fn range(r: &Range<u32>) -> Range<usize> {
    r.start as usize..r.end as usize
}

/// Which quarter of a cell centred at `centre` holds `z`: bit 0 east, bit 1 north.
fn quadrant(centre: C64, z: C64) -> usize {
    usize::from(z.re >= centre.re) | (usize::from(z.im >= centre.im) << 1)
}

/// Stable in-place counting sort of `ids[range]` by `key` into four buckets.
fn partition(ids: &mut [u32], range: Range<u32>, key: impl Fn(u32) -> usize) -> [Range<u32>; 4] {
    let slice = &mut ids[range.start as usize..range.end as usize];
    let keys: Vec<usize> = slice.iter().map(|&i| key(i)).collect();
    let mut starts = [0u32; 5];
    for &k in &keys {
        starts[k + 1] += 1;
    }
    for k in 0..4 {
        starts[k + 1] += starts[k];
    }
    let mut next = starts;
    let mut sorted = vec![0u32; slice.len()];
    for (&id, &k) in slice.iter().zip(&keys) {
        sorted[next[k] as usize] = id;
        next[k] += 1;
    }
    slice.copy_from_slice(&sorted);
    std::array::from_fn(|k| range.start + starts[k]..range.start + starts[k + 1])
}

/// The smallest square around the points, grown a little so that none lies on its edge.
fn bounding_square<'a>(points: impl Iterator<Item = &'a C64>) -> (C64, f64) {
    let (mut lo, mut hi) = (
        C64::new(f64::INFINITY, f64::INFINITY),
        C64::new(f64::NEG_INFINITY, f64::NEG_INFINITY),
    );
    for z in points {
        lo = C64::new(lo.re.min(z.re), lo.im.min(z.im));
        hi = C64::new(hi.re.max(z.re), hi.im.max(z.im));
    }
    if !(lo.re <= hi.re) {
        return (C64::new(0.0, 0.0), 1.0);
    }
    let half = 0.5 * (hi.re - lo.re).max(hi.im - lo.im);
    let half = if half > 0.0 { half * (1.0 + 1e-9) } else { 1.0 };
    (0.5 * (lo + hi), half)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scattered(n: usize, seed: u64) -> Vec<C64> {
        let mut state = seed;
        let mut next = move || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        (0..n).map(|_| C64::new(next(), next() * next())).collect()
    }

    #[test]
    fn every_item_sits_in_one_leaf_inside_its_cell() {
        let points = scattered(2000, 7);
        let triangles: Vec<[C64; 3]> = points
            .chunks(3)
            .filter(|c| c.len() == 3)
            .map(|c| [c[0], c[1], c[2]])
            .collect();
        let tree = QuadTree::new(&triangles, &points, 16);
        let mut seen = vec![0; points.len()];
        for cell in tree.cells.iter().filter(|c| c.is_leaf()) {
            assert!(cell.sources.len() + cell.targets.len() <= 16);
            for &t in &tree.targets[range(&cell.targets)] {
                seen[t as usize] += 1;
                let d = points[t as usize] - cell.centre;
                assert!(d.re.abs() <= cell.half && d.im.abs() <= cell.half);
            }
        }
        assert!(seen.iter().all(|&n| n == 1));
        assert_eq!(
            tree.levels.iter().map(|l| l.len()).sum::<usize>(),
            tree.cells.len()
        );
    }

    #[test]
    fn every_target_meets_every_source_exactly_once() {
        let points = scattered(900, 3);
        let triangles: Vec<[C64; 3]> = points.chunks(3).map(|c| [c[0], c[1], c[2]]).collect();
        let tree = QuadTree::new(&triangles, &points, 8);
        let lists = tree.interactions(0.6);
        assert!(lists.far.len() > 0 && lists.near.len() > 0);
        // Count, for each (target, source) pair, the interactions that cover it: the target's
        // cell or an ancestor, against a source cell holding the source.
        let ancestors_of_leaf = |leaf: usize| {
            let mut chain = vec![leaf];
            while let Some(p) = tree.cells[*chain.last().unwrap()].parent {
                chain.push(p as usize);
            }
            chain
        };
        let mut counts = vec![0u32; points.len() * triangles.len()];
        for (leaf, cell) in tree.cells.iter().enumerate().filter(|(_, c)| c.is_leaf()) {
            for a in ancestors_of_leaf(leaf) {
                let rows =
                    lists
                        .far
                        .of(a)
                        .iter()
                        .chain(if a == leaf { lists.near.of(a) } else { &[] });
                for &b in rows {
                    for &t in &tree.targets[range(&cell.targets)] {
                        for &s in &tree.sources[range(&tree.cells[b as usize].sources)] {
                            counts[t as usize * triangles.len() + s as usize] += 1;
                        }
                    }
                }
            }
        }
        assert!(counts.iter().all(|&n| n == 1));
    }
}
