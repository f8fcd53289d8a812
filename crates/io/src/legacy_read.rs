//! Legacy `.vtk` files (ASCII or big-endian binary), parsed by vtkio's legacy parser.
//!
//! vtkio stops quietly where it cannot parse further and returns what it has, so the parse
//! position is checked against the end of the file: anything left over is a corrupt or
//! truncated file. A file cut exactly between two sections still looks complete; the legacy
//! format has no end marker to tell.
//!
//! Dataset field data (the `FIELD` block VTK writes right after `DATASET`, e.g. a time value)
//! is cut out before vtkio sees the file, since vtkio cannot parse it there; it is not part
//! of a [`MeshData`] anyway.

use std::borrow::Cow;

use vtkio::model::{DataSet, Piece, Vtk};

use crate::assemble;
use crate::error::Problem;
use crate::panic_guard::catch_vtkio_panic;
use crate::MeshData;

/// The mesh in the legacy VTK file whose content is `bytes`.
pub(crate) fn read(bytes: &[u8]) -> Problem<MeshData> {
    check_version_line(bytes)?;
    check_counts(bytes)?;
    let bytes = without_dataset_field(bytes)?;
    let vtk = parse(&bytes)?;
    match vtk.data {
        DataSet::PolyData { pieces, .. } => assemble::poly_data(only_piece(pieces)?),
        DataSet::UnstructuredGrid { pieces, .. } => assemble::unstructured(only_piece(pieces)?),
        other => Err(format!(
            "the file holds a {} data set; only POLYDATA and UNSTRUCTURED_GRID are supported",
            data_set_name(&other)
        )),
    }
}

fn only_piece<P>(pieces: Vec<Piece<P>>) -> Problem<P> {
    match pieces.into_iter().next() {
        Some(Piece::Inline(p)) => Ok(*p),
        _ => Err("the file holds no data set piece".to_string()),
    }
}

fn data_set_name(d: &DataSet) -> &'static str {
    match d {
        DataSet::ImageData { .. } => "STRUCTURED_POINTS",
        DataSet::StructuredGrid { .. } => "STRUCTURED_GRID",
        DataSet::RectilinearGrid { .. } => "RECTILINEAR_GRID",
        DataSet::UnstructuredGrid { .. } => "UNSTRUCTURED_GRID",
        DataSet::PolyData { .. } => "POLYDATA",
        DataSet::Field { .. } => "FIELD",
    }
}

/// Runs vtkio's big-endian parser (the byte order VTK and ParaView write) and insists that it
/// consumed the whole file.
fn parse(bytes: &[u8]) -> Problem<Vtk> {
    let parsed = catch_vtkio_panic("parsing the legacy VTK file", || {
        let result = vtkio::parser::parse_be(bytes);
        if result.is_done() {
            let (rest, vtk) = result.unwrap();
            Some((bytes.len() - rest.len(), vtk))
        } else {
            None
        }
    })?;
    let (consumed, vtk) = parsed.ok_or(
        "truncated or corrupt legacy VTK file: it does not parse as POLYDATA or \
         UNSTRUCTURED_GRID (points, cells or data are missing or malformed)",
    )?;
    let rest = &bytes[consumed..];
    if rest.iter().all(u8::is_ascii_whitespace) {
        return Ok(vtk);
    }
    Err(format!(
        "truncated or corrupt legacy VTK file: cannot parse past byte {consumed} (line {}), \
         which reads {}",
        line_of(bytes, consumed),
        snippet(rest)
    ))
}

/// Only versions up to 4.2 use the cell layout vtkio 0.6.3 parses.
fn check_version_line(bytes: &[u8]) -> Problem<()> {
    let first = bytes.split(|&b| b == b'\n').next().unwrap_or_default();
    let first = String::from_utf8_lossy(first);
    let words: Vec<&str> = first.trim_start_matches('#').split_whitespace().collect();
    let is_vtk = words.len() >= 4
        && words[0].eq_ignore_ascii_case("vtk")
        && words[1].eq_ignore_ascii_case("DataFile")
        && words[2].eq_ignore_ascii_case("Version");
    if !first.starts_with('#') || !is_vtk {
        return Err(
            "not a legacy VTK file: the first line is not '# vtk DataFile Version x.y'".into(),
        );
    }
    let major = words[3]
        .split('.')
        .next()
        .and_then(|m| m.parse::<u32>().ok());
    match major {
        Some(m) if m >= 5 => Err(format!(
            "legacy VTK version {} (cells stored as OFFSETS/CONNECTIVITY) is not supported by \
             vtkio 0.6.3; save the file as .vtp, or as legacy VTK 4.2",
            words[3]
        )),
        _ => Ok(()),
    }
}

/// vtkio reserves memory for the counts a header announces before reading the data, so a
/// corrupt count would exhaust memory. Every announced count must fit in the file's size.
fn check_counts(bytes: &[u8]) -> Problem<()> {
    const KEYWORDS: [(&str, &str, u64); 9] = [
        ("POINTS", "points", 3),
        ("VERTICES", "vertex cells", 1),
        ("LINES", "line cells", 1),
        ("POLYGONS", "polygons", 1),
        ("TRIANGLE_STRIPS", "triangle strips", 1),
        ("CELLS", "cells", 1),
        ("CELL_TYPES", "cell types", 1),
        ("POINT_DATA", "point data tuples", 1),
        ("CELL_DATA", "cell data tuples", 1),
    ];
    let too_big = |n: u64, per: u64| n.saturating_mul(per) > bytes.len() as u64;
    for line in line_starts(bytes).map(|start| &bytes[start..]) {
        for (keyword, what, per_item) in KEYWORDS {
            let Some((count, second)) = announced_count(line, keyword) else {
                continue;
            };
            // The second number (as in POLYGONS n size) counts all ids of the section.
            if too_big(count, per_item) || second.is_some_and(|s| too_big(s, 1)) {
                return Err(format!(
                    "truncated or corrupt legacy VTK file: {keyword} announces {count} {what}, \
                     more than a file of {} bytes can hold",
                    bytes.len()
                ));
            }
        }
    }
    Ok(())
}

/// Where each line begins (binary data yields spurious lines, which match no keyword).
fn line_starts(bytes: &[u8]) -> impl Iterator<Item = usize> + '_ {
    let after_newlines = bytes
        .iter()
        .enumerate()
        .filter(|(_, &b)| b == b'\n')
        .map(|(i, _)| i + 1);
    std::iter::once(0).chain(after_newlines)
}

/// The numbers after `keyword` if `line` starts with it: `(first, second if any)`.
fn announced_count(line: &[u8], keyword: &str) -> Option<(u64, Option<u64>)> {
    let rest = line.strip_prefix(keyword.as_bytes())?.strip_prefix(b" ")?;
    let end = rest
        .iter()
        .position(|&b| b == b'\n')
        .unwrap_or(rest.len())
        .min(80);
    let text = String::from_utf8_lossy(&rest[..end]);
    let mut numbers = text.split_whitespace().map(|w| w.parse::<u64>().ok());
    let first = numbers.next()??;
    Some((first, numbers.next().flatten()))
}

/// `bytes` without the FIELD block that may follow the `DATASET` line.
fn without_dataset_field(bytes: &[u8]) -> Problem<Cow<'_, [u8]>> {
    let Some(dataset) = line_starts(bytes).find(|&s| bytes[s..].starts_with(b"DATASET")) else {
        return Ok(Cow::Borrowed(bytes));
    };
    let binary = is_binary(bytes);
    let mut c = Cursor {
        bytes,
        pos: dataset,
    };
    c.next_line();
    c.skip_whitespace();
    if !c.rest().starts_with(b"FIELD") {
        return Ok(Cow::Borrowed(bytes));
    }
    let start = c.pos;
    let corrupt =
        |what: &str| format!("corrupt dataset FIELD block in the legacy VTK file: {what}");
    c.word();
    c.word();
    let arrays = c.number().ok_or_else(|| corrupt("no array count"))?;
    c.next_line();
    for _ in 0..arrays {
        let name = String::from_utf8_lossy(c.word()).into_owned();
        let (comps, tuples) = (c.number(), c.number());
        let (Some(comps), Some(tuples)) = (comps, tuples) else {
            return Err(corrupt(&format!("array '{name}' has no size")));
        };
        let ty = String::from_utf8_lossy(c.word()).into_owned();
        c.next_line();
        let count = comps.saturating_mul(tuples);
        if binary {
            let size = legacy_type_size(&ty)
                .ok_or_else(|| corrupt(&format!("array '{name}' has type '{ty}'")))?;
            c.pos = c
                .pos
                .saturating_add(count.saturating_mul(size))
                .min(bytes.len());
        } else {
            for _ in 0..count {
                if c.word().is_empty() {
                    break;
                }
            }
        }
        c.skip_whitespace();
        if c.rest().starts_with(b"METADATA") {
            let end = find(c.rest(), b"\n\n").map_or(bytes.len(), |p| c.pos + p + 2);
            c.pos = end;
        }
    }
    let mut out = bytes[..start].to_vec();
    out.extend_from_slice(&bytes[c.pos..]);
    Ok(Cow::Owned(out))
}

fn is_binary(bytes: &[u8]) -> bool {
    let third = bytes.split(|&b| b == b'\n').nth(2).unwrap_or_default();
    String::from_utf8_lossy(third)
        .trim()
        .eq_ignore_ascii_case("BINARY")
}

/// Bytes per value of a legacy data type name.
fn legacy_type_size(ty: &str) -> Option<usize> {
    Some(match ty.to_ascii_lowercase().as_str() {
        "char" | "unsigned_char" => 1,
        "short" | "unsigned_short" => 2,
        "int" | "unsigned_int" | "float" => 4,
        "long" | "unsigned_long" | "double" | "vtkidtype" | "vtktypeint64" | "vtktypeuint64" => 8,
        _ => return None,
    })
}

/// A read position in a legacy file.
struct Cursor<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl<'a> Cursor<'a> {
    fn rest(&self) -> &'a [u8] {
        &self.bytes[self.pos.min(self.bytes.len())..]
    }

    fn skip_whitespace(&mut self) {
        let n = self
            .rest()
            .iter()
            .take_while(|b| b.is_ascii_whitespace())
            .count();
        self.pos += n;
    }

    /// The next word (empty at the end of the file).
    fn word(&mut self) -> &'a [u8] {
        self.skip_whitespace();
        let rest = self.rest();
        let n = rest.iter().take_while(|b| !b.is_ascii_whitespace()).count();
        self.pos += n;
        &rest[..n]
    }

    fn number(&mut self) -> Option<usize> {
        std::str::from_utf8(self.word()).ok()?.parse().ok()
    }

    /// Moves past the end of the current line.
    fn next_line(&mut self) {
        let n = self
            .rest()
            .iter()
            .position(|&b| b == b'\n')
            .map_or(self.rest().len(), |p| p + 1);
        self.pos += n;
    }
}

fn find(haystack: &[u8], needle: &[u8]) -> Option<usize> {
    haystack.windows(needle.len()).position(|w| w == needle)
}

fn line_of(bytes: &[u8], offset: usize) -> usize {
    1 + bytes[..offset].iter().filter(|&&b| b == b'\n').count()
}

/// Up to 40 bytes of `rest` after leading whitespace, quoted, non-printable bytes escaped.
fn snippet(rest: &[u8]) -> String {
    let start = rest
        .iter()
        .position(|b| !b.is_ascii_whitespace())
        .unwrap_or(0);
    let shown: String = rest[start..]
        .iter()
        .take(40)
        .flat_map(|&b| std::ascii::escape_default(b))
        .map(char::from)
        .collect();
    format!("\"{shown}\"")
}
