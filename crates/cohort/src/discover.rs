//! Finding the subjects of a subjects folder: its direct sub-folders named `sub-<label>` or
//! `<label>` that hold FreeSurfer's `surf/`.

use anyhow::{bail, Result};
use std::path::{Path, PathBuf};

/// A hemisphere's name in BIDS (`L`, `R`) and FreeSurfer (`lh`, `rh`) terms.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum HemiName {
    Lh,
    Rh,
}

impl HemiName {
    pub fn freesurfer(self) -> &'static str {
        match self {
            Self::Lh => "lh",
            Self::Rh => "rh",
        }
    }

    pub fn bids(self) -> &'static str {
        match self {
            Self::Lh => "L",
            Self::Rh => "R",
        }
    }

    /// `lh` or `rh`, as the command line takes it.
    pub fn parse(word: &str) -> Result<Self> {
        match word {
            "lh" => Ok(Self::Lh),
            "rh" => Ok(Self::Rh),
            other => bail!("--hemi takes lh or rh, not {other:?}"),
        }
    }
}

/// A subject asked for or found: its BIDS label and its folder, if there is one.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Found {
    pub label: String,
    /// The subject's folder; `Err` says why there is none (a label asked for but not found).
    pub folder: Result<PathBuf, String>,
}

/// The subjects of `subjects_dir`, by label: those in `labels` (with or without `sub-`;
/// each found as `sub-<label>` or `<label>`, or reported missing), else every sub-folder with
/// a `surf/` folder, but FreeSurfer's templates (`fsaverage*`), sorted by label. A folder name
/// that is not a BIDS label once `sub-` is dropped (letters and digits only) is skipped
/// unless asked for, when it is refused.
pub fn discover(subjects_dir: &Path, labels: &[String]) -> Result<Vec<Found>> {
    if !subjects_dir.is_dir() {
        bail!("{}: no such subjects folder", subjects_dir.display());
    }
    if !labels.is_empty() {
        let mut found: Vec<Found> = labels
            .iter()
            .map(|l| asked_for(subjects_dir, l.strip_prefix("sub-").unwrap_or(l)))
            .collect::<Result<_>>()?;
        found.sort_by(|a, b| a.label.cmp(&b.label));
        found.dedup_by(|a, b| a.label == b.label);
        return Ok(found);
    }
    let mut found = Vec::new();
    for entry in std::fs::read_dir(subjects_dir)
        .map_err(|e| anyhow::anyhow!("{}: {e}", subjects_dir.display()))?
    {
        let path = entry?.path();
        let Some(name) = path.file_name().and_then(|n| n.to_str()) else {
            continue;
        };
        let label = name.strip_prefix("sub-").unwrap_or(name);
        if name.starts_with("fsaverage") || !is_label(label) || !path.join("surf").is_dir() {
            continue;
        }
        found.push(Found {
            label: label.to_string(),
            folder: Ok(path),
        });
    }
    found.sort_by(|a, b| a.label.cmp(&b.label));
    if let Some(w) = found.windows(2).find(|w| w[0].label == w[1].label) {
        bail!(
            "{}: both sub-{1} and {1} are there: one subject, two folders",
            subjects_dir.display(),
            w[0].label
        );
    }
    Ok(found)
}

/// The subject `label` asked for on the command line.
fn asked_for(subjects_dir: &Path, label: &str) -> Result<Found> {
    if !is_label(label) {
        bail!("--participant-label {label:?}: a BIDS label has letters and digits only");
    }
    let candidates = [
        subjects_dir.join(format!("sub-{label}")),
        subjects_dir.join(label),
    ];
    let folder = candidates
        .iter()
        .find(|p| p.is_dir())
        .cloned()
        .ok_or_else(|| {
            format!(
                "{}: no such subject folder (nor {})",
                candidates[0].display(),
                candidates[1].display()
            )
        });
    Ok(Found {
        label: label.to_string(),
        folder,
    })
}

/// Letters and digits only, at least one: a BIDS label.
pub(crate) fn is_label(label: &str) -> bool {
    !label.is_empty() && label.chars().all(|c| c.is_ascii_alphanumeric())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn subjects_are_found_by_folder_and_asked_for_by_label() {
        let dir = tempfile::tempdir().unwrap();
        for name in ["sub-02", "01", "fsaverage", "sub-bad_name", "notes"] {
            std::fs::create_dir_all(dir.path().join(name)).unwrap();
        }
        for name in ["sub-02", "01", "fsaverage", "sub-bad_name"] {
            std::fs::create_dir_all(dir.path().join(name).join("surf")).unwrap();
        }
        let labels: Vec<String> = discover(dir.path(), &[])
            .unwrap()
            .into_iter()
            .map(|f| f.label)
            .collect();
        assert_eq!(labels, ["01", "02"]);
        let asked = discover(dir.path(), &["sub-02".into(), "07".into()]).unwrap();
        assert_eq!(asked[0].label, "02");
        assert!(asked[0].folder.is_ok());
        let missing = asked[1].folder.as_ref().unwrap_err();
        assert!(
            missing.contains("sub-07: no such subject folder"),
            "{missing}"
        );
        assert!(discover(dir.path(), &["a_b".into()]).is_err());
        assert!(discover(&dir.path().join("nowhere"), &[]).is_err());
    }
}
