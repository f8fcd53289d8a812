//! Which file format a path names, by its extension.

use std::path::Path;

use crate::error::Problem;

/// A file format this crate knows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Format {
    /// `.vtk`: legacy VTK, POLYDATA or UNSTRUCTURED_GRID.
    Legacy,
    /// `.vtp`: XML PolyData.
    XmlPolyData,
    /// `.vtu`: XML UnstructuredGrid (read only).
    XmlUnstructuredGrid,
}

impl Format {
    /// The format named by `path`'s extension (case-insensitive).
    pub(crate) fn from_path(path: &Path) -> Problem<Format> {
        const KNOWN: &str = "expected .vtk, .vtp or .vtu";
        let ext = path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase())
            .ok_or_else(|| format!("the file name has no extension; {KNOWN}"))?;
        match ext.as_str() {
            "vtk" => Ok(Format::Legacy),
            "vtp" => Ok(Format::XmlPolyData),
            "vtu" => Ok(Format::XmlUnstructuredGrid),
            _ => Err(format!("unknown file extension '.{ext}'; {KNOWN}")),
        }
    }
}
