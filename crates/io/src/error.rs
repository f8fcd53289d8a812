//! The crate's single error type.

use std::path::{Path, PathBuf};

/// A failure to read or write one file: which file, and what went wrong.
///
/// `Display` gives `"{path}: {problem}"`, so the message alone tells a user what to fix.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{}: {problem}", path.display())]
pub struct IoError {
    /// The file that was being read or written.
    pub path: PathBuf,
    /// What went wrong, in words (no trailing period), e.g. `"point 5 has a non-finite coordinate"`.
    pub problem: String,
}

impl IoError {
    /// An error about `path` described by `problem`.
    pub fn new(path: &Path, problem: impl Into<String>) -> Self {
        IoError {
            path: path.to_path_buf(),
            problem: problem.into(),
        }
    }
}

/// Internal result: the problem in words, without the path, which the public entry points add.
pub(crate) type Problem<T> = Result<T, String>;
