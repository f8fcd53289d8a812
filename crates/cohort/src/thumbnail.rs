//! Thumbnails of the QA pages for the report: a page is 2116 × 1520 pixels and 1.5 MB; a
//! hundred of them would take the report seconds to open.

use anyhow::{Context, Result};
use std::path::Path;

/// Width of a thumbnail in pixels (its height keeps the page's proportions).
pub const THUMBNAIL_WIDTH: u32 = 360;

/// Writes the thumbnail of the PNG `page` to `path` (only if its bytes change).
pub fn thumbnail(page: &Path, path: &Path) -> Result<()> {
    let image = image::open(page).with_context(|| format!("{}: cannot read", page.display()))?;
    let height = (image.height() as u64 * THUMBNAIL_WIDTH as u64 / image.width().max(1) as u64)
        .max(1) as u32;
    let small = image.thumbnail_exact(THUMBNAIL_WIDTH, height).to_rgb8();
    let mut bytes = Vec::new();
    small
        .write_to(
            &mut std::io::Cursor::new(&mut bytes),
            image::ImageFormat::Png,
        )
        .context("encoding the thumbnail")?;
    crate::shipped::write_if_changed(path, &bytes)?;
    Ok(())
}
