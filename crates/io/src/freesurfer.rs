//! FreeSurfer files: binary triangle surfaces (`lh.white`, `lh.pial`, `lh.inflated`, ...),
//! binary curv files (`lh.sulc`, `lh.curv`, `lh.thickness`), `.annot` parcellations and
//! ASCII `.label` files.
//!
//! Surfaces, curv and annot files are decoded by the `neuroformats` crate. Its readers trust
//! the counts in a header and, for annot files, compute colour codes that can overflow, so
//! each file's layout is checked here first (so that a truncated or corrupt file gets a precise
//! message rather than "failed to fill whole buffer"), and a panic inside neuroformats is
//! caught and reported as an error.
//!
//! ASCII `.label` files are parsed here: neuroformats reads their coordinates and values as
//! `f32` (the text is usually written with more digits than that keeps) and rejects blank
//! lines; the format is five numbers a line.
//!
//! Every binary FreeSurfer file is big-endian.

use std::cell::Cell;
use std::io::Cursor;
use std::panic::{self, AssertUnwindSafe};
use std::path::Path;
use std::sync::Once;

use crate::error::{IoError, Problem};
use crate::mesh_data::{check_finite_points, check_ids};
use crate::{DataArray, MeshData};

/// Magic number of a triangle surface file (FreeSurfer's `TRIANGLE_FILE_MAGIC_NUMBER`).
pub(crate) const SURFACE_MAGIC: [u8; 3] = [0xFF, 0xFF, 0xFE];
/// Magic number of an old quadrangle surface file (`QUAD_FILE_MAGIC_NUMBER`).
pub(crate) const QUAD_MAGIC: [u8; 3] = [0xFF, 0xFF, 0xFD];
/// Magic number of a "new" curv file (`NEW_VERSION_MAGIC_NUMBER`).
pub(crate) const CURV_MAGIC: [u8; 3] = [0xFF, 0xFF, 0xFF];

/// A FreeSurfer ASCII `.label` file: the surface vertices it selects, with the position and
/// value it lists for each (in file order, `vertices[i]` with `positions[i]` and `values[i]`).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Label {
    /// Vertex ids (0-based, as FreeSurfer writes them).
    pub vertices: Vec<usize>,
    /// The vertex positions the label file records (usually of `?h.white`), in mm.
    pub positions: Vec<[f64; 3]>,
    /// The value column (often 0, or a statistic / probability).
    pub values: Vec<f64>,
}

/// Reads the FreeSurfer ASCII label file at `path`.
///
/// The format: a comment line (`#!ascii label , from subject ...`), the number of entries,
/// then one line per entry: `vertex x y z value`. Blank lines are ignored; a gzipped label
/// file is decompressed first.
///
/// Errors (naming `path`): an unreadable file, a missing or non-numeric count, a line without
/// five numbers, a negative vertex id (a volume label, whose entries are voxels), non-finite
/// numbers, or a count that does not match the lines that follow.
pub fn read_label(path: &Path) -> Result<Label, IoError> {
    let fail = |problem: String| IoError::new(path, problem);
    let bytes = crate::surface::read_bytes(path).map_err(fail)?;
    label(&bytes.content).map_err(fail)
}

/// The label in the text `bytes`.
pub(crate) fn label(bytes: &[u8]) -> Problem<Label> {
    let text = std::str::from_utf8(bytes)
        .map_err(|e| format!("not a FreeSurfer ASCII label file: the text is not UTF-8 ({e})"))?;
    let mut lines = text.lines().enumerate();
    lines
        .next()
        .ok_or("not a FreeSurfer label file: the file is empty")?;
    let (_, count_line) = lines
        .next()
        .ok_or("truncated FreeSurfer label file: there is no entry count on line 2")?;
    let count: usize = count_line.trim().parse().map_err(|_| {
        format!(
            "not a FreeSurfer label file: line 2 should hold the number of entries, but reads \
             '{}'",
            count_line.trim()
        )
    })?;
    let mut out = Label::default();
    for (i, line) in lines {
        let n = i + 1;
        if line.trim().is_empty() {
            continue;
        }
        let words: Vec<&str> = line.split_whitespace().collect();
        if words.len() != 5 {
            return Err(format!(
                "line {n} has {} fields; a label entry is 'vertex x y z value'",
                words.len()
            ));
        }
        let vertex: i64 = words[0]
            .parse()
            .map_err(|_| format!("line {n}: vertex id '{}' is not an integer", words[0]))?;
        if vertex < 0 {
            return Err(format!(
                "line {n}: vertex id {vertex} is negative; this is a volume label (voxels), not a \
                 surface label"
            ));
        }
        let mut numbers = [0.0; 4];
        for (k, w) in words[1..].iter().enumerate() {
            let v: f64 = w
                .parse()
                .map_err(|_| format!("line {n}: '{w}' is not a number"))?;
            if !v.is_finite() {
                return Err(format!("line {n}: '{w}' is not a finite number"));
            }
            numbers[k] = v;
        }
        out.vertices.push(vertex as usize);
        out.positions.push([numbers[0], numbers[1], numbers[2]]);
        out.values.push(numbers[3]);
    }
    if out.vertices.len() != count {
        return Err(format!(
            "truncated or corrupt FreeSurfer label file: line 2 announces {count} entries, but \
             {} follow",
            out.vertices.len()
        ));
    }
    Ok(out)
}

/// A big-endian `i32` at `at`, if the bytes are there.
fn be_i32(bytes: &[u8], at: usize) -> Option<i32> {
    let b = bytes.get(at..at.checked_add(4)?)?;
    Some(i32::from_be_bytes(b.try_into().ok()?))
}

fn magic_text(bytes: &[u8]) -> String {
    let shown: Vec<String> = bytes.iter().take(3).map(|b| format!("0x{b:02X}")).collect();
    shown.join(" ")
}

/// Where the data of a surface file starts and the counts its header announces.
#[derive(Debug, Clone, Copy)]
pub(crate) struct SurfaceLayout {
    pub(crate) vertices: usize,
    pub(crate) faces: usize,
}

fn surface_layout(bytes: &[u8]) -> Problem<SurfaceLayout> {
    if bytes.len() < 3 {
        return Err(format!(
            "truncated FreeSurfer surface: {} bytes, shorter than the 3-byte magic number",
            bytes.len()
        ));
    }
    if bytes[..3] != SURFACE_MAGIC {
        return Err(format!(
            "not a FreeSurfer triangle surface: the magic number is {}, not 0xFF 0xFF 0xFE",
            magic_text(bytes)
        ));
    }
    // The comment line ("created by ... on ...") ends with two newlines.
    let searched = &bytes[3..bytes.len().min(3 + neuroformats::max_string_length())];
    let end = searched
        .windows(2)
        .position(|w| w == b"\n\n")
        .map(|p| 3 + p + 2)
        .ok_or(
            "truncated or corrupt FreeSurfer surface: the header's comment line does not end \
             (no two newlines after the magic number)",
        )?;
    let (Some(nv), Some(nf)) = (be_i32(bytes, end), be_i32(bytes, end + 4)) else {
        return Err(
            "truncated FreeSurfer surface: the file ends before the vertex and face counts".into(),
        );
    };
    if nv < 0 || nf < 0 {
        return Err(format!(
            "corrupt FreeSurfer surface: the header announces {nv} vertices and {nf} faces"
        ));
    }
    let (vertices, faces) = (nv as usize, nf as usize);
    let need = (vertices as u64 + faces as u64) * 12;
    let available = (bytes.len() - end - 8) as u64;
    if available < need {
        return Err(format!(
            "truncated FreeSurfer surface: the header announces {vertices} vertices and {faces} \
             triangles ({need} bytes of data), but only {available} bytes follow"
        ));
    }
    Ok(SurfaceLayout { vertices, faces })
}

/// The triangle surface in the FreeSurfer surface file `bytes`.
pub(crate) fn surface(bytes: &[u8]) -> Problem<MeshData> {
    let layout = surface_layout(bytes)?;
    let surf = guard(|| {
        let mut input = Cursor::new(bytes);
        let header = neuroformats::FsSurfaceHeader::from_reader(&mut input)?;
        neuroformats::FsSurface::mesh_from_reader(&mut input, &header)
    })?
    .map_err(|e| format!("corrupt FreeSurfer surface (neuroformats: {e})"))?;
    let points: Vec<[f64; 3]> = surf
        .vertices
        .chunks_exact(3)
        .map(|c| [f64::from(c[0]), f64::from(c[1]), f64::from(c[2])])
        .collect();
    if points.len() != layout.vertices || surf.faces.len() != 3 * layout.faces {
        return Err(format!(
            "corrupt FreeSurfer surface: neuroformats read {} vertices and {} faces, the header \
             announces {} and {}",
            points.len(),
            surf.faces.len() / 3,
            layout.vertices,
            layout.faces
        ));
    }
    check_finite_points(&points)?;
    let n = points.len();
    let mut triangles = Vec::with_capacity(layout.faces);
    for (t, c) in surf.faces.chunks_exact(3).enumerate() {
        if let Some(bad) = c.iter().find(|&&v| v < 0) {
            return Err(format!(
                "triangle {t} refers to point {bad}, which is negative"
            ));
        }
        let tri = [c[0] as usize, c[1] as usize, c[2] as usize];
        check_ids("triangle", t, &tri, n)?;
        triangles.push(tri);
    }
    Ok(MeshData {
        points,
        triangles,
        ..MeshData::default()
    })
}

/// The header of a curv file: vertex count, face count (of the surface it belongs to).
fn curv_layout(bytes: &[u8]) -> Problem<(usize, usize)> {
    if bytes.len() < 3 || bytes[..3] != CURV_MAGIC {
        return Err(format!(
            "not a FreeSurfer curv file: the magic number is {}, not 0xFF 0xFF 0xFF (old-style \
             curv files without a magic number are not supported)",
            magic_text(bytes)
        ));
    }
    let (Some(nv), Some(nf), Some(per_vertex)) =
        (be_i32(bytes, 3), be_i32(bytes, 7), be_i32(bytes, 11))
    else {
        return Err(format!(
            "truncated FreeSurfer curv file: {} bytes, shorter than its 15-byte header",
            bytes.len()
        ));
    };
    if nv < 0 || nf < 0 {
        return Err(format!(
            "corrupt FreeSurfer curv file: the header announces {nv} vertices and {nf} faces"
        ));
    }
    if per_vertex != 1 {
        return Err(format!(
            "the FreeSurfer curv file stores {per_vertex} values per vertex; only 1 is supported"
        ));
    }
    let need = nv as u64 * 4;
    let available = bytes.len() as u64 - 15;
    if available < need {
        return Err(format!(
            "truncated FreeSurfer curv file: the header announces {nv} values ({need} bytes), \
             but only {available} bytes follow"
        ));
    }
    Ok((nv as usize, nf as usize))
}

/// The values of the curv file `bytes`, as one array called `name`, and the face count its
/// header records.
pub(crate) fn curv(bytes: &[u8], name: &str) -> Problem<(DataArray, usize)> {
    let (n, faces) = curv_layout(bytes)?;
    let data = guard(|| {
        let header = neuroformats::FsCurvHeader::from_reader(Cursor::new(bytes))?;
        neuroformats::FsCurv::curv_data_from_reader(Cursor::new(bytes), &header)
    })?
    .map_err(|e| format!("corrupt FreeSurfer curv file (neuroformats: {e})"))?;
    if data.len() != n {
        return Err(format!(
            "corrupt FreeSurfer curv file: neuroformats read {} values, the header announces {n}",
            data.len()
        ));
    }
    let values = data.into_iter().map(f64::from).collect();
    Ok((DataArray::new(name, 1, values), faces))
}

/// Checks the layout of an annot file (version 2 colour table) so that neuroformats, which
/// trusts every length, only sees well-formed files. Returns the vertex count.
fn annot_layout(bytes: &[u8]) -> Problem<usize> {
    let truncated = |what: &str| format!("truncated FreeSurfer annot file: it ends {what}");
    let nv = be_i32(bytes, 0).ok_or_else(|| truncated("before the vertex count"))?;
    if nv < 0 {
        return Err(format!(
            "corrupt FreeSurfer annot file: it announces {nv} vertices"
        ));
    }
    let mut pos = 4u64 + nv as u64 * 8;
    let at = |p: u64| usize::try_from(p).unwrap_or(usize::MAX);
    let has_table = be_i32(bytes, at(pos)).ok_or_else(|| {
        truncated(&format!(
            "inside its {nv} (vertex, label) pairs ({} bytes expected)",
            pos
        ))
    })?;
    if has_table != 1 {
        return Err("the FreeSurfer annot file has no colour table, which is not supported".into());
    }
    pos += 4;
    let version = be_i32(bytes, at(pos)).ok_or_else(|| truncated("before its colour table"))?;
    if version != -2 {
        return Err(format!(
            "the FreeSurfer annot file has an old-style colour table (version 1, {version} \
             entries); only version 2 (written by FreeSurfer since 2007) is supported"
        ));
    }
    pos += 8; // version, maximum structure id
    let read_string = |pos: &mut u64, what: &str| -> Problem<()> {
        let len = be_i32(bytes, at(*pos)).ok_or_else(|| truncated(&format!("before {what}")))?;
        if len < 0 || (bytes.len() as u64) < *pos + 4 + len as u64 {
            return Err(format!(
                "corrupt or truncated FreeSurfer annot file: {what} has length {len}, beyond the \
                 end of the file"
            ));
        }
        *pos += 4 + len as u64;
        Ok(())
    };
    read_string(&mut pos, "the colour table's file name")?;
    let entries =
        be_i32(bytes, at(pos)).ok_or_else(|| truncated("before the colour table entries"))?;
    if entries < 0 {
        return Err(format!(
            "corrupt FreeSurfer annot file: the colour table announces {entries} entries"
        ));
    }
    pos += 4;
    for e in 0..entries {
        pos += 4; // structure id
        read_string(&mut pos, &format!("the name of colour table entry {e}"))?;
        for k in 0..4 {
            let v = be_i32(bytes, at(pos + 4 * k))
                .ok_or_else(|| truncated(&format!("inside colour table entry {e}")))?;
            if !(0..=255).contains(&v) {
                return Err(format!(
                    "corrupt FreeSurfer annot file: colour table entry {e} has colour component \
                     {v}, outside 0..=255"
                ));
            }
            // neuroformats folds r, g, b and alpha into one i32, which overflows from 128 on.
            if k == 3 && v > 127 {
                return Err(format!(
                    "colour table entry {e} of the FreeSurfer annot file has transparency {v}; \
                     only 0..=127 is supported (FreeSurfer writes 0)"
                ));
            }
        }
        pos += 16;
    }
    Ok(nv as usize)
}

/// The parcellation in the annot file at `path` (whose content is `bytes`): per vertex, the
/// index of its region in the colour table, or -1 for a vertex in no listed region.
pub(crate) fn annot(path: &Path, bytes: &[u8], name: &str) -> Problem<(DataArray, usize)> {
    let n = annot_layout(bytes)?;
    let annot = guard(|| neuroformats::read_annot(path))?
        .map_err(|e| format!("corrupt FreeSurfer annot file (neuroformats: {e})"))?;
    // FreeSurfer's annotation code of a region is r + 256 g + 65536 b (alpha is not part of it).
    let codes: Vec<i64> = annot
        .colortable
        .regions
        .iter()
        .map(|r| i64::from(r.r) + 256 * i64::from(r.g) + 65536 * i64::from(r.b))
        .collect();
    let mut values = vec![-1.0; n];
    for (&vertex, &label) in annot.vertex_indices.iter().zip(&annot.vertex_labels) {
        let v = usize::try_from(vertex)
            .ok()
            .filter(|&v| v < n)
            .ok_or_else(|| {
                format!(
                    "the annot file assigns a label to vertex {vertex}, but it has {n} vertices"
                )
            })?;
        if let Some(index) = codes.iter().position(|&c| c == i64::from(label)) {
            values[v] = index as f64;
        }
    }
    Ok((DataArray::new(name, 1, values), codes.len()))
}

thread_local! {
    static INSIDE_NEUROFORMATS: Cell<bool> = const { Cell::new(false) };
}

static INSTALL_HOOK: Once = Once::new();

/// Runs `f` (a neuroformats call), turning a panic into an error message; while it runs on
/// this thread, the panic message is kept off stderr (other panics reach the previous hook).
fn guard<T>(f: impl FnOnce() -> T) -> Problem<T> {
    INSTALL_HOOK.call_once(|| {
        let previous = panic::take_hook();
        panic::set_hook(Box::new(move |info| {
            if !INSIDE_NEUROFORMATS.try_with(Cell::get).unwrap_or(false) {
                previous(info);
            }
        }));
    });
    let outer = INSIDE_NEUROFORMATS.with(|flag| flag.replace(true));
    let result = panic::catch_unwind(AssertUnwindSafe(f));
    INSIDE_NEUROFORMATS.with(|flag| flag.set(outer));
    result.map_err(|payload| {
        let text = if let Some(s) = payload.downcast_ref::<&str>() {
            (*s).to_string()
        } else if let Some(s) = payload.downcast_ref::<String>() {
            s.clone()
        } else {
            "unknown panic".to_string()
        };
        format!("corrupt FreeSurfer file: reading it failed inside neuroformats: {text}")
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_panic_inside_neuroformats_becomes_an_error() {
        let err = guard(|| -> u8 { panic!("index out of bounds: boom") }).unwrap_err();
        assert!(
            err.contains("inside neuroformats: index out of bounds: boom"),
            "{err}"
        );
        assert_eq!(guard(|| 7), Ok(7));
    }
}
