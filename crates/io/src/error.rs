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
    /// An error about `path` described by `problem`. Control characters in the problem (from
    /// a corrupt file's content quoted in it) are escaped, so the message stays one plain line
    /// on a terminal.
    pub fn new(path: &Path, problem: impl Into<String>) -> Self {
        IoError {
            path: crate::output_set::final_place(path),
            problem: escape_controls(&problem.into()),
        }
    }
}

/// Internal result: the problem in words, without the path, which the public entry points add.
pub(crate) type Problem<T> = Result<T, String>;

fn escape_controls(text: &str) -> String {
    text.chars()
        .flat_map(|c| {
            let escaped: Vec<char> = if c.is_control() {
                c.escape_default().collect()
            } else {
                vec![c]
            };
            escaped
        })
        .collect()
}

#[cfg(test)]
mod tests {
    #[test]
    fn control_characters_are_escaped() {
        let e = super::IoError::new(
            std::path::Path::new("a.gii"),
            "value 'x\u{1b}[31m\n' is odd",
        );
        assert_eq!(e.problem, "value 'x\\u{1b}[31m\\n' is odd");
    }
}
