//! Which reconstruction rebuilds a map from its Beltrami coefficient.

use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// The reconstruction used by inpainting and refinement (config key `solver`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Solver {
    /// The exact Beltrami holomorphic flow with the adaptive step (paper §4).
    #[default]
    Bhf,
    /// One linear Beltrami solve with Dirichlet values where the map is known
    /// (`docs/method.md` §6): fast, but nothing keeps it from folding.
    Lbs,
}

impl Solver {
    pub fn name(self) -> &'static str {
        match self {
            Self::Bhf => "bhf",
            Self::Lbs => "lbs",
        }
    }
}

impl fmt::Display for Solver {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Solver {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "bhf" => Ok(Self::Bhf),
            "lbs" => Ok(Self::Lbs),
            other => Err(format!(
                "unknown solver {other:?} (expected \"bhf\" or \"lbs\")"
            )),
        }
    }
}
