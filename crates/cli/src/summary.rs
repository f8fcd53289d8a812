//! The JSON summary that ends every long run: written with the run's other outputs (one set,
//! all or none), then printed on stdout.

use anyhow::Result;
use bhf_io::OutputSet;
use serde::Serialize;
use std::path::Path;

/// Adds `summary` (pretty JSON) at `path`, if given, to the run's `outputs`, commits them all,
/// then prints the summary on stdout.
pub fn emit(mut outputs: OutputSet, summary: &impl Serialize, path: Option<&Path>) -> Result<()> {
    let text = serde_json::to_string_pretty(summary)? + "\n";
    if let Some(path) = path {
        bhf_io::write_atomic(&outputs.stage(path)?, text.as_bytes())?;
    }
    outputs.commit()?;
    print!("{text}");
    Ok(())
}
