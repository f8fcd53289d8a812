//! Multipole and local expansions of the Cauchy kernel `1/(u − c)` (2D fast multipole method,
//! Greengard–Rokhlin), for sources that are triangles with a constant density.
//!
//! A cell with centre `b` and scale `s` keeps its sources as scaled moments
//! `M̃_k = s^{−k} Σ_T q_T ∬_T (u − b)^k dA(u)`, `k < p`, so that `Σ_T q_T C_T(c) =
//! −Σ_k M_k / (c − b)^{k+1}` for `|c − b|` beyond the sources. A cell with centre `a` and
//! scale `s` keeps a far field as scaled local coefficients `L̃_l`, the field being
//! `Σ_l L̃_l ((c − a)/s)^l`. Scaling keeps every coefficient of order one at any depth.
//!
//! Coefficients are stored as `[re_0 … re_{p−1}, im_0 … im_{p−1}]` so that the binomial
//! products, which carry most of the work, run on contiguous real arrays.

use bhf_mesh::C64;

/// The binomial tables for one order `p`.
#[derive(Debug, Clone)]
pub(crate) struct Operators {
    order: usize,
    /// `C(k + l, k)` in column blocks of [`BLOCK`]: at `((l / BLOCK) · p + k) · BLOCK + l %
    /// BLOCK`, zero past `l = p − 1`.
    m2l: Vec<f64>,
    /// `C(n, k)` at `n · p + k` (zero for `k > n`).
    binomial: Vec<f64>,
    /// `1 / ((k + 1)(k + 2))`: the triangle moment's factor.
    moment_factor: Vec<f64>,
}

/// Local coefficients computed together in the multipole-to-local product: their running
/// sums stay in registers while the moments stream past.
const BLOCK: usize = 8;

/// A complex vector of `p` coefficients, split into real and imaginary parts.
pub(crate) struct Coefficients<'a> {
    pub re: &'a [f64],
    pub im: &'a [f64],
}

impl Operators {
    pub fn new(order: usize) -> Self {
        assert!(order >= 1, "an expansion has at least one term");
        let mut pascal = vec![vec![1.0f64; 1]; 2 * order];
        for n in 1..2 * order {
            let mut row = vec![1.0; n + 1];
            for k in 1..n {
                row[k] = pascal[n - 1][k - 1] + pascal[n - 1][k];
            }
            pascal[n] = row;
        }
        let choose = |n: usize, k: usize| if k <= n { pascal[n][k] } else { 0.0 };
        let grid = |f: &dyn Fn(usize, usize) -> f64| -> Vec<f64> {
            (0..order * order)
                .map(|i| f(i / order, i % order))
                .collect()
        };
        Self {
            order,
            m2l: (0..order.div_ceil(BLOCK) * order * BLOCK)
                .map(|i| {
                    let (block, k, j) = (i / (order * BLOCK), i / BLOCK % order, i % BLOCK);
                    let l = block * BLOCK + j;
                    if l < order {
                        choose(k + l, k)
                    } else {
                        0.0
                    }
                })
                .collect(),
            binomial: grid(&|n, k| choose(n, k)),
            moment_factor: (0..order)
                .map(|k| 1.0 / ((k + 1) * (k + 2)) as f64)
                .collect(),
        }
    }

    pub fn order(&self) -> usize {
        self.order
    }

    /// Adds `q ∬_T ((u − b)/s)^k dA(u)` for `k < p` to `out`, exactly:
    /// `∬_T (Σ λ_i a_i)^k dA = 2 A h_k(a_1, a_2, a_3) / ((k+1)(k+2))`, with `h_k` the complete
    /// homogeneous symmetric polynomial and `A` the signed area, as in the closed form.
    pub fn add_triangle_moments(
        &self,
        triangle: &[C64; 3],
        q: C64,
        centre: C64,
        scale: f64,
        out: &mut [f64],
    ) {
        let [a1, a2, a3] = triangle.map(|v| (v - centre) / scale);
        let d1 = triangle[1] - triangle[0];
        let d2 = triangle[2] - triangle[0];
        let signed_area = 0.5 * (d1.re * d2.im - d1.im * d2.re);
        let w = q * (2.0 * signed_area);
        let (re, im) = out.split_at_mut(self.order);
        let (mut h1, mut h2, mut h3) = (C64::new(1.0, 0.0), C64::new(1.0, 0.0), C64::new(1.0, 0.0));
        for k in 0..self.order {
            if k > 0 {
                h1 *= a1;
                h2 = h1 + a2 * h2;
                h3 = h2 + a3 * h3;
            }
            let term = w * h3 * self.moment_factor[k];
            re[k] += term.re;
            im[k] += term.im;
        }
    }

    /// Adds the moments of a child (centre `child`, scale `s_c`) to its parent's
    /// (`parent`, `s_p`): `M_n = Σ_{k≤n} C(n,k) δ^{n−k} M^c_k`, `δ = child − parent`.
    pub fn add_shifted_multipole(
        &self,
        from: Coefficients,
        (child, child_scale): (C64, f64),
        (parent, parent_scale): (C64, f64),
        out: &mut [f64],
        work: &mut Work,
    ) {
        let delta = child - parent;
        work.scale_into(from, C64::new(child_scale, 0.0) / delta);
        work.clear_sum(self.order);
        for k in 0..self.order {
            let (xr, xi) = (work.x_re[k], work.x_im[k]);
            for n in k..self.order {
                let c = self.binomial[n * self.order + k];
                work.y_re[n] += c * xr;
                work.y_im[n] += c * xi;
            }
        }
        work.add_scaled_sum(C64::new(1.0, 0.0), delta / parent_scale, out);
    }

    /// Adds the far field of a source cell's moments (`source`, `s_b`) to a target cell's
    /// local coefficients (`target`, `s_a`): `L_l = −(−1/D)^l D^{−1} Σ_k C(k+l,k) M_k D^{−k}`,
    /// `D = target − source`.
    pub fn add_multipole_to_local(
        &self,
        from: Coefficients,
        (source, source_scale): (C64, f64),
        (target, target_scale): (C64, f64),
        out: &mut [f64],
        work: &mut Work,
    ) {
        let d = target - source;
        work.scale_into(from, C64::new(source_scale, 0.0) / d);
        work.clear_sum(self.order);
        let p = self.order;
        let (x_re, x_im) = (&work.x_re[..p], &work.x_im[..p]);
        for (block, columns) in self.m2l.chunks_exact(p * BLOCK).enumerate() {
            let (mut sum_re, mut sum_im) = ([0.0; BLOCK], [0.0; BLOCK]);
            for ((row, &xr), &xi) in columns.chunks_exact(BLOCK).zip(x_re).zip(x_im) {
                for j in 0..BLOCK {
                    sum_re[j] += row[j] * xr;
                    sum_im[j] += row[j] * xi;
                }
            }
            let start = block * BLOCK;
            let width = BLOCK.min(p - start);
            work.y_re[start..start + width].copy_from_slice(&sum_re[..width]);
            work.y_im[start..start + width].copy_from_slice(&sum_im[..width]);
        }
        work.add_scaled_sum(-1.0 / d, -target_scale / d, out);
    }

    /// Adds a parent's local coefficients (`parent`, `s_p`) re-expanded about a child
    /// (`child`, `s_c`): `L^c_m = Σ_{l≥m} C(l,m) δ^{l−m} L_l`, `δ = child − parent`.
    pub fn add_shifted_local(
        &self,
        from: Coefficients,
        (parent, parent_scale): (C64, f64),
        (child, child_scale): (C64, f64),
        out: &mut [f64],
        work: &mut Work,
    ) {
        let delta = child - parent;
        work.scale_into(from, delta / parent_scale);
        work.clear_sum(self.order);
        for l in 0..self.order {
            let (xr, xi) = (work.x_re[l], work.x_im[l]);
            let row = &self.binomial[l * self.order..l * self.order + l + 1];
            for ((yr, yi), &c) in work.y_re.iter_mut().zip(&mut work.y_im).zip(row) {
                *yr += c * xr;
                *yi += c * xi;
            }
        }
        work.add_scaled_sum(C64::new(1.0, 0.0), C64::new(child_scale, 0.0) / delta, out);
    }

    /// The local expansion's value at `c`: `Σ_l L̃_l ((c − a)/s)^l`, by Horner's rule.
    pub fn evaluate_local(&self, local: Coefficients, (centre, scale): (C64, f64), c: C64) -> C64 {
        let x = (c - centre) / scale;
        let mut value = C64::new(0.0, 0.0);
        for l in (0..self.order).rev() {
            value = value * x + C64::new(local.re[l], local.im[l]);
        }
        value
    }
}

/// Scratch vectors of one translation.
#[derive(Debug, Clone, Default)]
pub(crate) struct Work {
    x_re: Vec<f64>,
    x_im: Vec<f64>,
    y_re: Vec<f64>,
    y_im: Vec<f64>,
}

impl Work {
    /// `x_k = from_k · ratio^k`.
    fn scale_into(&mut self, from: Coefficients, ratio: C64) {
        self.x_re.clear();
        self.x_im.clear();
        let mut power = C64::new(1.0, 0.0);
        for (&re, &im) in from.re.iter().zip(from.im) {
            let x = C64::new(re, im) * power;
            self.x_re.push(x.re);
            self.x_im.push(x.im);
            power *= ratio;
        }
    }

    fn clear_sum(&mut self, order: usize) {
        self.y_re.clear();
        self.y_re.resize(order, 0.0);
        self.y_im.clear();
        self.y_im.resize(order, 0.0);
    }

    /// `out_k += factor · ratio^k · y_k`.
    fn add_scaled_sum(&self, factor: C64, ratio: C64, out: &mut [f64]) {
        let (re, im) = out.split_at_mut(self.y_re.len());
        let mut power = factor;
        for k in 0..self.y_re.len() {
            let y = C64::new(self.y_re[k], self.y_im[k]) * power;
            re[k] += y.re;
            im[k] += y.im;
            power *= ratio;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::triangle_cauchy;

    const P: usize = 30;

    fn split(v: &[f64]) -> Coefficients<'_> {
        let (re, im) = v.split_at(v.len() / 2);
        Coefficients { re, im }
    }

    fn multipole_value(m: &[f64], (b, s): (C64, f64), c: C64) -> C64 {
        let coeffs = split(m);
        (0..P)
            .map(|k| {
                -C64::new(coeffs.re[k], coeffs.im[k]) * s.powi(k as i32)
                    / (c - b).powi(k as i32 + 1)
            })
            .sum()
    }

    fn triangles() -> Vec<([C64; 3], C64)> {
        vec![
            (
                [C64::new(0.1, 0.0), C64::new(0.3, 0.05), C64::new(0.15, 0.2)],
                C64::new(0.7, -0.2),
            ),
            (
                [
                    C64::new(-0.2, -0.1),
                    C64::new(0.0, -0.25),
                    C64::new(-0.05, 0.1),
                ],
                C64::new(-0.3, 0.5),
            ),
            // Clockwise: the signed area, as in the closed form.
            (
                [C64::new(0.0, 0.0), C64::new(-0.1, 0.2), C64::new(0.2, 0.1)],
                C64::new(1.0, 0.0),
            ),
        ]
    }

    fn exact(c: C64) -> C64 {
        triangles()
            .iter()
            .map(|(t, q)| q * triangle_cauchy(t, c))
            .sum()
    }

    #[test]
    fn moments_shifts_and_local_expansions_reproduce_the_closed_form() {
        let ops = Operators::new(P);
        let mut work = Work::default();
        let (b, sb) = (C64::new(0.02, 0.01), 0.3);
        let mut m = vec![0.0; 2 * P];
        for (t, q) in triangles() {
            ops.add_triangle_moments(&t, q, b, sb, &mut m);
        }
        let far = C64::new(2.5, -1.7);
        let rel = |a: C64, b: C64| (a - b).norm() / b.norm();
        assert!(rel(multipole_value(&m, (b, sb), far), exact(far)) < 1e-13);

        // Shift to a parent centre and scale.
        let (parent, sp) = (C64::new(0.3, -0.2), 0.7);
        let mut mp = vec![0.0; 2 * P];
        ops.add_shifted_multipole(split(&m), (b, sb), (parent, sp), &mut mp, &mut work);
        assert!(rel(multipole_value(&mp, (parent, sp), far), exact(far)) < 1e-12);

        // Far field as a local expansion about a distant centre, shifted to a nearby child.
        let (a, sa) = (C64::new(4.0, 3.0), 0.5);
        let mut local = vec![0.0; 2 * P];
        ops.add_multipole_to_local(split(&mp), (parent, sp), (a, sa), &mut local, &mut work);
        let (child, sc) = (C64::new(3.8, 3.15), 0.25);
        let mut child_local = vec![0.0; 2 * P];
        ops.add_shifted_local(
            split(&local),
            (a, sa),
            (child, sc),
            &mut child_local,
            &mut work,
        );
        for c in [a, C64::new(3.9, 2.8), C64::new(3.7, 3.3)] {
            let truth = exact(c);
            assert!(rel(ops.evaluate_local(split(&local), (a, sa), c), truth) < 1e-11);
            assert!(
                rel(
                    ops.evaluate_local(split(&child_local), (child, sc), c),
                    truth
                ) < 1e-11
            );
        }
    }

    #[test]
    fn the_error_falls_with_the_order_at_the_separation_rate() {
        // Sources within 0.3 of b, the target 0.29 from a, |a − b| = 2: both truncations
        // shrink like (0.3 / 1.7)^p ≈ 0.18^p, so four more terms gain at least 1e-2.
        let (b, a) = (C64::new(0.0, 0.0), C64::new(2.0, 0.0));
        let c = C64::new(1.75, 0.15);
        let mut errors = Vec::new();
        for p in [6usize, 10, 14] {
            let ops = Operators::new(p);
            let mut work = Work::default();
            let mut m = vec![0.0; 2 * p];
            for (t, q) in triangles() {
                ops.add_triangle_moments(&t, q, b, 0.3, &mut m);
            }
            let mut local = vec![0.0; 2 * p];
            ops.add_multipole_to_local(split(&m), (b, 0.3), (a, 0.3), &mut local, &mut work);
            let value = ops.evaluate_local(split(&local), (a, 0.3), c);
            errors.push((value - exact(c)).norm() / exact(c).norm());
        }
        assert!(
            errors[0] < 1e-3 && errors[1] < 1e-6 && errors[2] < 1e-9,
            "{errors:?}"
        );
        assert!(
            errors[1] < errors[0] * 1e-2 && errors[2] < errors[1] * 1e-2,
            "{errors:?}"
        );
    }
}
