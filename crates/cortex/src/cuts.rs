//! Relaxation cuts given back to the cortex.
//!
//! A hand-cut flat patch (FreeSurfer's `mris_flatten` input, pycortex's `flat_?h.gii`) leaves
//! out the medial wall and also thin strips of cortex, the relaxation cuts, that let a patch
//! lie in a plane. The disk map needs no such cuts: its boundary is the circle. Kept as
//! slits, each cut would open into a fan of crushed faces on the circle and split the cortex
//! on either side of it (a calcarine cut runs along the calcarine sulcus). A strip at most two
//! vertices wide is a cut: it is what a morphological opening of the wall (eroded by one ring
//! of neighbours, then dilated by one) removes; the medial wall itself is wider and stays.

/// The wall `wall` (per vertex of `triangles`) with its strips at most two vertices wide
/// returned to the cortex, and how many vertices that returned.
///
/// ```text
/// wall:   ●●●●●●●●●          opened: ●●●●●●●●●
///         ●●●●●●●●●                  ●●●●●●●●●
///         ●●●●●●●●●                  ●●●●●●●●●
///            ●                          ○        a cut one vertex wide is returned
///            ●                          ○
/// ```
pub fn closed_relaxation_cuts(triangles: &[[usize; 3]], wall: &[bool]) -> (Vec<bool>, usize) {
    let count = wall.len();
    // A wall vertex is in the eroded wall when no triangle joins it to the cortex.
    let mut core = wall.to_vec();
    for t in triangles {
        if t.iter().any(|&v| !wall[v]) {
            t.iter().for_each(|&v| core[v] = false);
        }
    }
    // The opening: the eroded wall and every wall vertex sharing a triangle with it.
    let mut opened = core.clone();
    for t in triangles {
        if t.iter().any(|&v| core[v]) {
            t.iter().for_each(|&v| opened[v] |= wall[v]);
        }
    }
    let returned = (0..count).filter(|&v| wall[v] && !opened[v]).count();
    (opened, returned)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A `w × h` grid of vertices, two triangles per square, ids row by row.
    fn grid_triangles(w: usize, h: usize) -> Vec<[usize; 3]> {
        let id = |x: usize, y: usize| y * w + x;
        (0..h - 1)
            .flat_map(|y| (0..w - 1).map(move |x| (x, y)))
            .flat_map(|(x, y)| {
                [
                    [id(x, y), id(x + 1, y), id(x + 1, y + 1)],
                    [id(x, y), id(x + 1, y + 1), id(x, y + 1)],
                ]
            })
            .collect()
    }

    #[test]
    fn a_thin_cut_is_returned_and_a_wide_wall_kept_whole() {
        let (w, h) = (12, 12);
        let triangles = grid_triangles(w, h);
        let mut wall = vec![false; w * h];
        // The medial wall: the top four rows. A cut: column 5, one vertex wide, down from
        // it to row 9; another, two wide (columns 8 and 9), down to row 6.
        for y in 0..h {
            for x in 0..w {
                wall[y * w + x] = y < 4 || (x == 5 && y < 10) || ((8..10).contains(&x) && y < 7);
            }
        }
        let (opened, returned) = closed_relaxation_cuts(&triangles, &wall);
        for y in 0..h {
            for x in 0..w {
                let v = y * w + x;
                // Row 3 touches the cortex, so it is not in the eroded wall; but the rows
                // above are, and they give it back: the medial wall is kept exactly. Where
                // the wider cut meets it, (8, 3) is eroded wall too and keeps the cut's
                // first row: a notch one vertex deep.
                let expected = y < 4 || (y == 4 && (8..10).contains(&x));
                assert_eq!(opened[v], expected, "vertex ({x}, {y})");
            }
        }
        assert_eq!(returned, 6 + 2 * 2);
    }

    #[test]
    fn a_wall_without_cuts_is_unchanged() {
        let (w, h) = (10, 10);
        let triangles = grid_triangles(w, h);
        let wall: Vec<bool> = (0..w * h).map(|v| v % w < 4).collect();
        assert_eq!(closed_relaxation_cuts(&triangles, &wall), (wall, 0));
    }
}
