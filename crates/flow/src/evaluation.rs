//! How the flow evaluates its Cauchy sums: exactly pair by pair, hierarchically, or whichever
//! is faster for the problem's size.

use crate::{fast_cauchy_sum, CauchyScratch, CauchySum, FastOptions};
use bhf_mesh::{TriMesh, C64};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// Below this many (target, contributing edge) pairs the dense sum is faster than the
/// hierarchical one (`bhf bench --sizes 9,13,17,25,33`: they cross between 13² and 17²).
const AUTO_DENSE_PAIRS: usize = 200_000;

#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// Dense below a size where the hierarchical sum wins, hierarchical above.
    #[default]
    Auto,
    /// Every target against every triangle, in closed form: the reference.
    Dense,
    /// The fast multipole evaluation, to `FastOptions::tolerance`.
    Fast,
}

impl fmt::Display for Method {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Auto => "auto",
            Self::Dense => "dense",
            Self::Fast => "fast",
        })
    }
}

impl FromStr for Method {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "auto" => Ok(Self::Auto),
            "dense" => Ok(Self::Dense),
            "fast" => Ok(Self::Fast),
            other => Err(format!(
                "unknown Cauchy evaluation {other:?} (expected \"auto\", \"dense\" or \"fast\")"
            )),
        }
    }
}

/// The config's `[options.step.cauchy]` table.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CauchyOptions {
    pub method: Method,
    pub fast: FastOptions,
}

impl CauchyOptions {
    pub fn dense() -> Self {
        Self {
            method: Method::Dense,
            ..Self::default()
        }
    }

    pub fn fast() -> Self {
        Self {
            method: Method::Fast,
            ..Self::default()
        }
    }

    /// Whether `sums_at` takes the hierarchical path for `targets` points and `sum`'s edges.
    pub fn uses_fast(&self, targets: usize, sum: &CauchySum) -> bool {
        match self.method {
            Method::Dense => false,
            Method::Fast => true,
            Method::Auto => targets.saturating_mul(sum.num_edges()) > AUTO_DENSE_PAIRS,
        }
    }
}

/// `Σ_T q_T C_T(c)` at every target, by the method `options` picks; `dense` is the prepared
/// exact sum of the same `f` and `q`.
pub(crate) fn sums_at(
    mesh: &TriMesh,
    f: &[C64],
    q: &[C64],
    dense: &CauchySum,
    targets: &[C64],
    options: &CauchyOptions,
) -> Vec<C64> {
    if options.uses_fast(targets.len(), dense) {
        return fast_cauchy_sum(mesh, f, q, targets, &options.fast).0;
    }
    targets
        .par_iter()
        .map_init(CauchyScratch::default, |scratch, &c| dense.eval(c, scratch))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use bhf_mesh::grid;

    #[test]
    fn auto_is_dense_on_small_problems_and_fast_on_large_ones() {
        let pick = |n: usize| {
            let mesh = grid(n);
            let q = vec![C64::new(0.1, 0.0); mesh.num_faces()];
            let q: Vec<C64> = q.iter().enumerate().map(|(t, v)| v * t as f64).collect();
            let sum = CauchySum::new(&mesh, &mesh.source_points(), &q);
            CauchyOptions::default().uses_fast(mesh.num_vertices(), &sum)
        };
        assert!(!pick(8));
        assert!(pick(32));
        assert!(!CauchyOptions::dense().uses_fast(1 << 20, &CauchySum::empty()));
        assert!(CauchyOptions::fast().uses_fast(1, &CauchySum::empty()));
    }
}
