//! Rewrites a VTK XML file into the one binary form vtkio decodes reliably: every binary
//! `<DataArray>` inline, base64, uncompressed, with 64-bit headers.
//!
//! vtkio alone fails on what VTK and ParaView write by default. 0.6.3 read raw appended data
//! as XML text (any `<` byte broke it), decompressed zlib data of more than one block (arrays
//! over 32 KiB) to the first block only and compressed inline data not at all; 0.7.0-rc2
//! refuses raw appended data ("unknown variant `raw`") and panics on zlib data (measured on
//! the VTK 9.7 fixtures of tests/fixtures). 0.6.3 also failed on empty arrays (a polydata's
//! empty `<Verts>`), read a missing `header_type` as UInt64 instead of VTK's UInt32 and
//! rejected dataset `<FieldData>` (not re-checked on 0.7.0-rc2). So this module
//! decodes every binary array itself and hands vtkio a plain file. Along the way it records
//! each point and cell array with its exact value count, since vtkio silently drops arrays
//! whose length does not match.

use std::io::Read;

use crate::error::Problem;
use crate::xml_text::{
    base64_encode, base64_prefix, find, lookup, next_element, start_tag, tag, Attrs,
};

/// The rewritten file and what it declares.
pub(crate) struct Prepared {
    pub(crate) text: Vec<u8>,
    pub(crate) declared: Vec<DeclaredArray>,
}

/// One `<DataArray>` inside `<PointData>` or `<CellData>`.
#[derive(Debug, Clone)]
pub(crate) struct DeclaredArray {
    /// `"point"` or `"cell"`.
    pub(crate) kind: &'static str,
    pub(crate) name: String,
    pub(crate) components: usize,
    /// Number of values its data holds, if its type is known.
    pub(crate) values: Option<usize>,
}

/// How the file lays out binary data, from the `<VTKFile>` attributes.
#[derive(Debug, Clone, Copy)]
struct Layout {
    header_bytes: usize,
    little_endian: bool,
    zlib: bool,
}

/// Rewrites `bytes` (a whole VTK XML file) as described in the module doc.
pub(crate) fn prepare(bytes: &[u8]) -> Problem<Prepared> {
    let no_file = || "not a VTK XML file: there is no <VTKFile> element".to_string();
    let file_at = find(bytes, b"<VTKFile", 0).ok_or_else(no_file)?;
    let (file_attrs, file_body, _) = start_tag(bytes, file_at).ok_or_else(no_file)?;
    let layout = Layout::new(&file_attrs)?;
    let body_end = find(bytes, b"<AppendedData", file_body).unwrap_or(bytes.len());
    let appended = appended_payload(bytes, body_end)?;
    let sections = attribute_sections(&bytes[..body_end]);
    // A whole piece without points (a cut-off file is reported as truncated further on).
    let closed_piece = find(bytes, b"</Piece", file_body).is_some();
    if closed_piece && find(bytes, b"<Points", file_body).is_none() {
        return Err(
            "the <Piece> has no <Points> element: a mesh needs its point coordinates".into(),
        );
    }

    let mut out = Vec::with_capacity(bytes.len() + bytes.len() / 3);
    out.extend_from_slice(&bytes[..file_at]);
    out.extend_from_slice(vtkfile_tag(&file_attrs).as_bytes());
    let mut declared = Vec::new();
    let mut pos = file_body;
    for (at, end, is_array) in rewrites(&bytes[..body_end], file_body) {
        out.extend_from_slice(&bytes[pos..at]);
        let kind = section_of(&sections, at);
        if is_array && kind.is_some() && is_string_array(&bytes[at..end]) {
            // Labels and names per point: not numeric, not part of a mesh (vtkio refuses them).
            pos = end;
            continue;
        }
        if is_array {
            let array = rewrite_array(&bytes[at..end], layout, appended)?;
            out.extend_from_slice(&array.element);
            if let Some(kind) = section_of(&sections, at) {
                declared.push(array.declared(kind));
            }
        }
        pos = end;
    }
    out.extend_from_slice(&bytes[pos..body_end]);
    if body_end < bytes.len() {
        out.extend_from_slice(b"\n</VTKFile>\n");
    }
    Ok(Prepared {
        text: out,
        declared,
    })
}

impl Layout {
    fn new(attrs: &Attrs) -> Problem<Layout> {
        let header_bytes = match lookup(attrs, "header_type") {
            None | Some("UInt32") => 4,
            Some("UInt64") => 8,
            Some(other) => return Err(format!("unknown header_type '{other}' in <VTKFile>")),
        };
        let zlib = match lookup(attrs, "compressor").map(str::trim) {
            None | Some("") => false,
            Some("vtkZLibDataCompressor") => true,
            Some(other) => {
                return Err(format!(
                    "the file is compressed with {other}, which is not supported (only zlib)"
                ))
            }
        };
        Ok(Layout {
            header_bytes,
            little_endian: lookup(attrs, "byte_order") != Some("BigEndian"),
            zlib,
        })
    }

    /// The header number at index `i` of `head`, or `None` if `head` is too short.
    fn number(&self, head: &[u8], i: usize) -> Option<usize> {
        let b = head.get(i * self.header_bytes..(i + 1) * self.header_bytes)?;
        let fold = |v: u64, &byte: &u8| (v << 8) | u64::from(byte);
        let v = if self.little_endian {
            b.iter().rev().fold(0, fold)
        } else {
            b.iter().fold(0, fold)
        };
        usize::try_from(v).ok()
    }
}

/// The `<VTKFile>` start tag for the rewritten file: 64-bit headers, no compressor.
fn vtkfile_tag(attrs: &Attrs) -> String {
    let mut kept: Attrs = attrs
        .iter()
        .filter(|(k, _)| k != "header_type" && k != "compressor")
        .cloned()
        .collect();
    kept.push(("header_type".into(), "UInt64".into()));
    tag("VTKFile", &kept)
}

/// In file order from `from` on, the `<DataArray>` elements to rewrite and the dataset
/// `<FieldData>` elements to drop (with the arrays inside them): `(start, end, is_array)`.
fn rewrites(text: &[u8], from: usize) -> Vec<(usize, usize, bool)> {
    let mut out = Vec::new();
    let mut pos = from;
    while let Some((start, end)) = next_element(text, b"<FieldData", pos) {
        out.push((start, end, false));
        pos = end;
    }
    let fields = out.clone();
    let mut pos = from;
    while let Some((start, end)) = next_element(text, b"<DataArray", pos) {
        if !fields.iter().any(|&(s, e, _)| s < start && start < e) {
            out.push((start, end, true));
        }
        pos = end;
    }
    out.sort_unstable();
    out
}

/// Where binary data comes from: the raw bytes or base64 text starting at an array's data.
#[derive(Clone, Copy)]
enum Source<'a> {
    Raw(&'a [u8]),
    Base64(&'a [u8]),
}

impl Source<'_> {
    fn prefix(self, n: usize) -> Option<Vec<u8>> {
        match self {
            Source::Raw(bytes) => bytes.get(..n).map(<[u8]>::to_vec),
            Source::Base64(text) => base64_prefix(text, n),
        }
    }
}

/// The payload of `<AppendedData>` (after its `_` marker), if the file has one.
fn appended_payload(bytes: &[u8], at: usize) -> Problem<Option<Source<'_>>> {
    if at >= bytes.len() {
        return Ok(None);
    }
    let (attrs, body, _) =
        start_tag(bytes, at).ok_or("truncated VTK XML file: <AppendedData> is cut short")?;
    let marker = find(bytes, b"_", body).ok_or("the <AppendedData> block has no '_' marker")?;
    let payload = &bytes[marker + 1..];
    Ok(Some(match lookup(&attrs, "encoding") {
        Some("raw") => Source::Raw(payload),
        _ => Source::Base64(payload),
    }))
}

/// Byte ranges of the `<PointData>` and `<CellData>` elements, with their kind.
fn attribute_sections(text: &[u8]) -> Vec<(usize, usize, &'static str)> {
    let mut sections = Vec::new();
    for (open, kind) in [(&b"<PointData"[..], "point"), (&b"<CellData"[..], "cell")] {
        let mut pos = 0;
        while let Some((start, end)) = next_element(text, open, pos) {
            sections.push((start, end, kind));
            pos = end;
        }
    }
    sections
}

fn section_of(sections: &[(usize, usize, &'static str)], at: usize) -> Option<&'static str> {
    sections
        .iter()
        .find(|&&(start, end, _)| start < at && at < end)
        .map(|s| s.2)
}

fn is_string_array(element: &[u8]) -> bool {
    start_tag(element, 0).is_some_and(|(attrs, _, _)| lookup(&attrs, "type") == Some("String"))
}

/// One `<DataArray>` element as rewritten, with what it declares.
struct RewrittenArray {
    element: Vec<u8>,
    attrs: Attrs,
    values: Option<usize>,
}

impl RewrittenArray {
    fn declared(&self, kind: &'static str) -> DeclaredArray {
        DeclaredArray {
            kind,
            name: lookup(&self.attrs, "Name").unwrap_or_default().to_string(),
            components: lookup(&self.attrs, "NumberOfComponents")
                .and_then(|c| c.trim().parse().ok())
                .unwrap_or(1),
            values: self.values,
        }
    }
}

/// `element` is one whole `<DataArray ...>...</DataArray>` (or self-closing) element.
fn rewrite_array(
    element: &[u8],
    layout: Layout,
    appended: Option<Source>,
) -> Problem<RewrittenArray> {
    let (attrs, body, self_closing) =
        start_tag(element, 0).ok_or("a <DataArray> tag is cut short")?;
    let content = if self_closing {
        &element[body..body]
    } else {
        let close = find(element, b"</DataArray", body).unwrap_or(element.len());
        &element[body..close]
    };
    // Text comes first; child elements such as <InformationKey> follow it.
    let split = content
        .iter()
        .position(|&b| b == b'<')
        .unwrap_or(content.len());
    let (text, children) = content.split_at(split);
    let name = lookup(&attrs, "Name").unwrap_or("(unnamed)").to_string();
    let what = format!("array '{name}'");
    let size = lookup(&attrs, "type").and_then(scalar_size);
    let data = match lookup(&attrs, "format").unwrap_or("ascii") {
        "ascii" if text.iter().all(u8::is_ascii_whitespace) => Vec::new(),
        "ascii" => {
            let values = std::str::from_utf8(text).map_or(0, |t| t.split_whitespace().count());
            let element = element.to_vec();
            return Ok(RewrittenArray {
                element,
                attrs,
                values: Some(values),
            });
        }
        "binary" => decode(Source::Base64(text), layout, &what)?,
        "appended" => {
            let payload = appended.ok_or(format!(
                "{what} refers to appended data, but the file has none"
            ))?;
            let offset = lookup(&attrs, "offset")
                .and_then(|o| o.trim().parse::<usize>().ok())
                .ok_or(format!("{what} is appended but has no valid offset"))?;
            decode(skip(payload, offset, &what)?, layout, &what)?
        }
        other => return Err(format!("{what} has unknown format '{other}'")),
    };
    let values = size.map(|s| data.len() / s);
    Ok(RewrittenArray {
        element: inline_element(&attrs, &data, layout, children),
        attrs,
        values,
    })
}

fn skip<'a>(payload: Source<'a>, offset: usize, what: &str) -> Problem<Source<'a>> {
    let past_end = || format!("{what}: its offset {offset} is past the end of the appended data");
    Ok(match payload {
        Source::Raw(b) => Source::Raw(b.get(offset..).ok_or_else(past_end)?),
        Source::Base64(b) => Source::Base64(b.get(offset..).ok_or_else(past_end)?),
    })
}

/// The array as an inline, uncompressed, base64 `<DataArray>` with a 64-bit header.
fn inline_element(attrs: &Attrs, data: &[u8], layout: Layout, children: &[u8]) -> Vec<u8> {
    let mut kept: Attrs = attrs
        .iter()
        .filter(|(k, _)| k != "format" && k != "offset")
        .cloned()
        .collect();
    kept.push(("format".into(), "binary".into()));
    let n = data.len() as u64;
    let mut block = if layout.little_endian {
        n.to_le_bytes().to_vec()
    } else {
        n.to_be_bytes().to_vec()
    };
    block.extend_from_slice(data);
    let mut out = tag("DataArray", &kept).into_bytes();
    out.extend_from_slice(base64_encode(&block).as_bytes());
    out.extend_from_slice(children);
    out.extend_from_slice(b"</DataArray>");
    out
}

/// The data bytes of one binary array: `[n][n bytes]`, or when zlib-compressed
/// `[blocks][block size][last block size][compressed size]*blocks` then the blocks.
fn decode(source: Source, layout: Layout, what: &str) -> Problem<Vec<u8>> {
    let corrupt = || format!("{what}: its binary data is truncated or corrupt");
    let hb = layout.header_bytes;
    let head = source.prefix(hb).ok_or_else(corrupt)?;
    let first = layout.number(&head, 0).ok_or_else(corrupt)?;
    if !layout.zlib {
        let all = source
            .prefix(hb.checked_add(first).ok_or_else(corrupt)?)
            .ok_or_else(corrupt)?;
        return Ok(all[hb..].to_vec());
    }
    let blocks = first;
    let full = blocks
        .checked_add(3)
        .and_then(|n| n.checked_mul(hb))
        .ok_or_else(corrupt)?;
    let head = source.prefix(full).ok_or_else(corrupt)?;
    let number = |i| layout.number(&head, i).ok_or_else(corrupt);
    let (block_size, last_size) = (number(1)?, number(2)?);
    let sizes = (0..blocks)
        .map(|i| number(3 + i))
        .collect::<Problem<Vec<usize>>>()?;
    let total = sizes
        .iter()
        .try_fold(full, |acc, &s| acc.checked_add(s))
        .ok_or_else(corrupt)?;
    let all = source.prefix(total).ok_or_else(corrupt)?;
    let mut out = Vec::new();
    let mut at = full;
    for (i, &size) in sizes.iter().enumerate() {
        let is_last = i + 1 == blocks;
        let expected = if is_last && last_size != 0 {
            last_size
        } else {
            block_size
        };
        inflate(&all[at..at + size], expected, &mut out)
            .map_err(|_| format!("{what}: its zlib-compressed data is corrupt"))?;
        at += size;
    }
    Ok(out)
}

/// Appends the zlib stream `input`, which must inflate to exactly `expected` bytes, to `out`.
fn inflate(input: &[u8], expected: usize, out: &mut Vec<u8>) -> Result<(), ()> {
    let before = out.len();
    let limit = expected as u64 + 1;
    flate2::read::ZlibDecoder::new(input)
        .take(limit)
        .read_to_end(out)
        .map_err(|_| ())?;
    if out.len() - before == expected {
        Ok(())
    } else {
        Err(())
    }
}

fn scalar_size(vtk_type: &str) -> Option<usize> {
    Some(match vtk_type {
        "Int8" | "UInt8" => 1,
        "Int16" | "UInt16" => 2,
        "Int32" | "UInt32" | "Float32" => 4,
        "Int64" | "UInt64" | "Float64" => 8,
        _ => return None,
    })
}
