//! The landmark set and shared targets shipped with the program (fsaverage5's five named
//! sulci, `data/fsaverage5/`; targets in the conformal disk and in the area-balanced one),
//! built into the binary so that an installed `bhf` has them, and written beside a cohort's
//! outputs for its configs to name.

use anyhow::Result;
use std::path::{Path, PathBuf};

/// The shipped template's files: name in its folder, bytes.
const FILES: [(&str, &[u8]); 5] = [
    (
        "landmarks.toml",
        include_bytes!("../../../data/fsaverage5/landmarks.toml"),
    ),
    (
        "sphere_left.gii.gz",
        include_bytes!("../../../data/fsaverage5/sphere_left.gii.gz"),
    ),
    (
        "sphere_right.gii.gz",
        include_bytes!("../../../data/fsaverage5/sphere_right.gii.gz"),
    ),
    (
        "targets.json",
        include_bytes!("../../../data/fsaverage5/targets.json"),
    ),
    (
        "targets_balanced.json",
        include_bytes!("../../../data/fsaverage5/targets_balanced.json"),
    ),
];

/// The shipped landmark set and targets, as written under `output_dir`.
pub struct Shipped {
    pub landmarks: PathBuf,
    /// In the conformal disk, and in the area-balanced one (`flatmap = "balanced"`).
    pub targets: PathBuf,
    pub targets_balanced: PathBuf,
}

/// Where the shipped template's files go in a cohort's output folder.
pub fn folder(output_dir: &Path) -> PathBuf {
    output_dir.join("templates").join("fsaverage5")
}

/// Writes the shipped template's files under `output_dir` (each only if its bytes differ,
/// so that a workflow engine sees them unchanged) and returns where they are.
pub fn write_shipped(output_dir: &Path) -> Result<Shipped> {
    let dir = folder(output_dir);
    for (name, bytes) in FILES {
        write_if_changed(&dir.join(name), bytes)?;
    }
    Ok(Shipped {
        landmarks: dir.join("landmarks.toml"),
        targets: dir.join("targets.json"),
        targets_balanced: dir.join("targets_balanced.json"),
    })
}

/// Writes `bytes` to `path` (atomically, making its folder) unless it holds them already;
/// returns whether it wrote.
pub fn write_if_changed(path: &Path, bytes: &[u8]) -> Result<bool> {
    if std::fs::read(path).is_ok_and(|old| old == bytes) {
        return Ok(false);
    }
    if let Some(parent) = path.parent() {
        std::fs::create_dir_all(parent)
            .map_err(|e| anyhow::anyhow!("{}: cannot make the folder: {e}", parent.display()))?;
    }
    bhf_io::write_atomic(path, bytes)?;
    Ok(true)
}
