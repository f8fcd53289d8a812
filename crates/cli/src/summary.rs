//! The JSON summary that ends every long run: printed on stdout, and written atomically to a
//! file when asked.

use anyhow::Result;
use serde::Serialize;
use std::path::Path;

/// Prints `summary` as pretty JSON on stdout and, given a path, writes it there too.
pub fn emit(summary: &impl Serialize, path: Option<&Path>) -> Result<()> {
    let text = serde_json::to_string_pretty(summary)? + "\n";
    if let Some(path) = path {
        crate::create_parent(path)?;
        bhf_io::write_atomic(path, text.as_bytes())?;
    }
    print!("{text}");
    Ok(())
}
