//! Legacy `.vtk` files, versions 2.0 to 5.1, ASCII or big-endian binary, POLYDATA or
//! UNSTRUCTURED_GRID, parsed here into vtkio's data model and assembled as XML files are.
//!
//! Parsed by hand because vtkio's legacy parser does not read what VTK 9 and ParaView write:
//! 0.6.3 refuses version 5.1 (cells as OFFSETS/CONNECTIVITY), `vtktypeint64` arrays and the
//! METADATA blocks after arrays, skips whitespace before binary data (misreading arrays whose
//! first byte is 9, 10, 13 or 32), and reserves memory for whatever count a corrupt header
//! announces; 0.7.0-rc2 fails on VTK 9.7's own 4.2 and 5.1 output. Here every count is checked
//! against the bytes left before anything is reserved, so a corrupt file is an error, never an
//! abort. A file cut exactly between two sections still looks complete: the format has no end
//! marker.
//!
//! Skipped, as not part of a mesh: dataset field data (a time value), lookup tables, METADATA
//! (array information), and string arrays.

use num_traits::FromPrimitive;
use vtkio::model::{
    Attribute, Attributes, CellType, Cells, DataArrayBase, ElementType, IOBuffer, PolyDataPiece,
    UnstructuredGridPiece, VertexNumbers,
};

use crate::assemble;
use crate::error::Problem;
use crate::MeshData;

/// The mesh in the legacy VTK file whose content is `bytes`.
pub(crate) fn read(bytes: &[u8]) -> Problem<MeshData> {
    let mut r = Reader::new(bytes)?;
    let dataset = r.header_line()?;
    let words: Vec<&str> = dataset.split_whitespace().collect();
    match words.as_slice() {
        [kw, kind] if kw.eq_ignore_ascii_case("DATASET") => match kind.to_ascii_uppercase().as_str() {
            "POLYDATA" => r.poly_data(),
            "UNSTRUCTURED_GRID" => r.unstructured(),
            other => Err(format!(
                "the file holds a {other} data set; only POLYDATA and UNSTRUCTURED_GRID are supported"
            )),
        },
        _ => Err(format!(
            "line {}: expected 'DATASET POLYDATA' or 'DATASET UNSTRUCTURED_GRID', found {}",
            r.line - 1,
            quoted(dataset.as_bytes())
        )),
    }
}

/// The sections of a data set: geometry, topology, then attributes.
#[derive(Default)]
struct Sections {
    points: Option<Vec<f64>>,
    cells: [Option<VertexNumbers>; 5],
    types: Option<Vec<CellType>>,
    data: Attributes,
}

/// Where each topology section goes in [`Sections::cells`].
const TOPOLOGY: [&str; 5] = ["VERTICES", "LINES", "POLYGONS", "TRIANGLE_STRIPS", "CELLS"];

/// A read position in a legacy file, and what its header said.
#[derive(Clone, Copy)]
struct Reader<'a> {
    bytes: &'a [u8],
    pos: usize,
    /// 1-based number of the line at `pos`.
    line: usize,
    binary: bool,
    /// Version 5 and later store cells as OFFSETS and CONNECTIVITY arrays.
    offsets: bool,
}

impl<'a> Reader<'a> {
    /// Reads the three header lines: version, title, ASCII or BINARY.
    fn new(bytes: &'a [u8]) -> Problem<Self> {
        let mut r = Reader {
            bytes,
            pos: 0,
            line: 1,
            binary: false,
            offsets: false,
        };
        let version = r.raw_line();
        let words: Vec<&str> = version.trim_start_matches('#').split_whitespace().collect();
        let is_vtk = version.starts_with('#')
            && words.len() >= 4
            && words[0].eq_ignore_ascii_case("vtk")
            && words[1].eq_ignore_ascii_case("DataFile")
            && words[2].eq_ignore_ascii_case("Version");
        if !is_vtk {
            return Err(
                "not a legacy VTK file: the first line is not '# vtk DataFile Version x.y'".into(),
            );
        }
        let major = words[3]
            .split('.')
            .next()
            .and_then(|m| m.parse::<u32>().ok());
        r.offsets = match major {
            Some(m @ 1..=5) => m >= 5,
            _ => {
                return Err(format!(
                    "legacy VTK version {} is not one of 1.0 to 5.1",
                    words[3]
                ))
            }
        };
        r.raw_line();
        let encoding = r.raw_line().trim().to_ascii_uppercase();
        r.binary = match encoding.as_str() {
            "ASCII" => false,
            "BINARY" => true,
            _ => {
                return Err(format!(
                    "line 3: expected ASCII or BINARY, found {}",
                    quoted(encoding.as_bytes())
                ))
            }
        };
        Ok(r)
    }

    fn poly_data(&mut self) -> Problem<MeshData> {
        let s = self.sections()?;
        if s.types.is_some() || s.cells[4].is_some() {
            return Err("a POLYDATA data set with CELLS or CELL_TYPES sections".into());
        }
        let [verts, lines, polys, strips, _] = s.cells;
        assemble::poly_data(PolyDataPiece {
            points: IOBuffer::F64(s.points.ok_or("the file has no POINTS section")?),
            verts,
            lines,
            polys,
            strips,
            data: s.data,
        })
    }

    fn unstructured(&mut self) -> Problem<MeshData> {
        let s = self.sections()?;
        let [None, None, None, None, cells] = s.cells else {
            return Err("an UNSTRUCTURED_GRID data set with POLYDATA cell sections".into());
        };
        let points = s.points.ok_or("the file has no POINTS section")?;
        let (cells, types) = match (cells, s.types) {
            (Some(c), Some(t)) => (c, t),
            (None, None) if points.is_empty() => (VertexNumbers::default(), Vec::new()),
            _ => return Err("the file needs both a CELLS and a CELL_TYPES section".into()),
        };
        assemble::unstructured(UnstructuredGridPiece {
            points: IOBuffer::F64(points),
            cells: Cells {
                cell_verts: cells,
                types,
            },
            data: s.data,
        })
    }

    /// Every section up to the end of the file.
    fn sections(&mut self) -> Problem<Sections> {
        let mut s = Sections::default();
        // Point or cell data, once a POINT_DATA or CELL_DATA line says which and how many.
        let mut target: Option<(bool, usize)> = None;
        while let Some(line) = self.next_header()? {
            let at = self.line - 1;
            let words: Vec<&str> = line.split_whitespace().collect();
            let keyword = words[0].to_ascii_uppercase();
            self.section(&mut s, &mut target, &keyword, &words)
                .map_err(|e| format!("line {at} ({}): {e}", quoted(keyword.as_bytes())))?;
        }
        Ok(s)
    }

    /// The section whose header line's words are `w` (`keyword` the first, upper case).
    fn section(
        &mut self,
        s: &mut Sections,
        target: &mut Option<(bool, usize)>,
        keyword: &str,
        w: &[&str],
    ) -> Problem<()> {
        match keyword {
            "POINTS" => {
                let n = number(w, 1)?.checked_mul(3).ok_or("too many points")?;
                s.points = Some(
                    self.values(n, word(w, 2)?)?
                        .ok_or("points of type string")?,
                );
            }
            k if TOPOLOGY.contains(&k) => {
                let slot = TOPOLOGY.iter().position(|&t| t == k).expect("listed");
                s.cells[slot] = Some(self.cells(number(w, 1)?, number(w, 2)?)?);
            }
            "CELL_TYPES" => s.types = Some(self.cell_types(number(w, 1)?)?),
            "FIELD" if target.is_none() => {
                self.field(number(w, 2)?, None)?;
            }
            "POINT_DATA" => *target = Some((true, number(w, 1)?)),
            "CELL_DATA" => *target = Some((false, number(w, 1)?)),
            "METADATA" => self.skip_metadata(),
            _ => {
                let (point, n) = target.ok_or("not a section of a legacy VTK data set")?;
                let found = self.attribute(keyword, w, n)?;
                let list = if point {
                    &mut s.data.point
                } else {
                    &mut s.data.cell
                };
                list.extend(found);
            }
        }
        Ok(())
    }

    /// One attribute section of `n` tuples (its header's words are `w`); none for the skipped.
    fn attribute(&mut self, keyword: &str, w: &[&str], n: usize) -> Problem<Vec<Attribute>> {
        let array = |name: &str, elem: ElementType, data: Vec<f64>| {
            Attribute::DataArray(DataArrayBase {
                name: decode_name(name),
                elem,
                data: IOBuffer::F64(data),
            })
        };
        let tuples = |k: usize| {
            n.checked_mul(k)
                .ok_or_else(|| "too many values".to_string())
        };
        let name = word(w, 1)?;
        Ok(match keyword {
            "SCALARS" => {
                let comps = if w.len() > 3 { number(w, 3)? } else { 1 };
                if !(1..=4).contains(&comps) {
                    return Err(format!(
                        "SCALARS with {comps} components; VTK allows 1 to 4"
                    ));
                }
                self.optional_lookup_table_line();
                let data = self.values(tuples(comps)?, word(w, 2)?)?;
                let elem = ElementType::Scalars {
                    num_comp: comps as u32,
                    lookup_table: None,
                };
                data.map_or_else(Vec::new, |d| vec![array(name, elem, d)])
            }
            "VECTORS" | "NORMALS" | "TENSORS" | "TENSORS6" => {
                let (comps, elem) = match keyword {
                    "VECTORS" => (3, ElementType::Vectors),
                    "NORMALS" => (3, ElementType::Normals),
                    "TENSORS" => (9, ElementType::Tensors),
                    _ => (6, ElementType::Generic(6)),
                };
                let data = self.values(tuples(comps)?, word(w, 2)?)?;
                data.map_or_else(Vec::new, |d| vec![array(name, elem, d)])
            }
            "TEXTURE_COORDINATES" => {
                let dim = number(w, 2)?;
                if !(1..=3).contains(&dim) {
                    return Err(format!(
                        "texture coordinates of dimension {dim}; VTK allows 1 to 3"
                    ));
                }
                let data = self.values(tuples(dim)?, word(w, 3)?)?;
                data.map_or_else(Vec::new, |d| {
                    vec![array(name, ElementType::TCoords(dim as u32), d)]
                })
            }
            "COLOR_SCALARS" => {
                let comps = number(w, 2)?;
                let ty = if self.binary {
                    "unsigned_char"
                } else {
                    "float"
                };
                let mut data = self.values(tuples(comps)?, ty)?.expect("numeric");
                if self.binary {
                    data.iter_mut().for_each(|v| *v /= 255.0);
                }
                vec![array(
                    word(w, 1)?,
                    ElementType::ColorScalars(comps as u32),
                    data,
                )]
            }
            "LOOKUP_TABLE" => {
                let ty = if self.binary {
                    "unsigned_char"
                } else {
                    "float"
                };
                self.values(number(w, 2)?.checked_mul(4).ok_or("too many values")?, ty)?;
                Vec::new()
            }
            "FIELD" => self.field(number(w, 2)?, Some(n))?,
            other => return Err(format!("unknown attribute section '{other}'")),
        })
    }

    /// A FIELD block of `arrays` arrays; each must have `tuples` tuples if given.
    fn field(&mut self, arrays: usize, tuples: Option<usize>) -> Problem<Vec<Attribute>> {
        let mut found = Vec::new();
        for _ in 0..arrays {
            let line = self
                .next_header()?
                .ok_or("the file ends inside a FIELD block")?;
            let w: Vec<&str> = line.split_whitespace().collect();
            if w[0].eq_ignore_ascii_case("NULL_ARRAY") {
                continue;
            }
            let (name, comps, count) = (decode_name(word(&w, 0)?), number(&w, 1)?, number(&w, 2)?);
            if tuples.is_some_and(|t| t != count) {
                return Err(format!(
                    "array '{name}' has {count} tuples, but the section has {}",
                    tuples.unwrap_or_default()
                ));
            }
            let n = comps.checked_mul(count).ok_or("too many values")?;
            if let Some(data) = self
                .values(n, word(&w, 3)?)
                .map_err(|e| format!("array '{name}': {e}"))?
            {
                let elem = u32::try_from(comps).map_err(|_| "too many components")?;
                found.push(Attribute::Field {
                    name: String::new(),
                    data_array: vec![DataArrayBase {
                        name,
                        elem,
                        data: IOBuffer::F64(data),
                    }],
                });
            }
            if self
                .peek_header()
                .is_some_and(|l| l.eq_ignore_ascii_case("METADATA"))
            {
                self.next_header()?;
                self.skip_metadata();
            }
        }
        Ok(found)
    }

    /// A topology section: `a` cells (or `a` offsets in version 5) and `b` numbers.
    fn cells(&mut self, a: usize, b: usize) -> Problem<VertexNumbers> {
        if !self.offsets {
            let numbers = self.values(b, "int")?.expect("numeric");
            let vertices = numbers
                .iter()
                .map(|&v| to_id(v))
                .collect::<Problem<Vec<u32>>>()?;
            let num_cells = u32::try_from(a).map_err(|_| format!("{a} cells is too many"))?;
            return Ok(VertexNumbers::Legacy {
                num_cells,
                vertices,
            });
        }
        let offsets = self.id_array("OFFSETS", a)?;
        let connectivity = self.id_array("CONNECTIVITY", b)?;
        // Version 5 lists n + 1 offsets starting at 0; vtkio's XML layout has the n ends.
        match offsets.split_first() {
            Some((0, ends)) => Ok(VertexNumbers::XML {
                connectivity,
                offsets: ends.to_vec(),
            }),
            Some((first, _)) => Err(format!("the first offset is {first}, not 0")),
            None if connectivity.is_empty() => Ok(VertexNumbers::XML {
                connectivity,
                offsets,
            }),
            None => Err("no offsets but connectivity entries".into()),
        }
    }

    /// `OFFSETS type` or `CONNECTIVITY type`, then `n` non-negative integers.
    fn id_array(&mut self, keyword: &str, n: usize) -> Problem<Vec<u64>> {
        let line = self
            .next_header()?
            .ok_or_else(|| format!("the file ends before {keyword}"))?;
        let w: Vec<&str> = line.split_whitespace().collect();
        if !w[0].eq_ignore_ascii_case(keyword) || w.len() < 2 {
            return Err(format!(
                "expected '{keyword} type', found {}",
                quoted(line.as_bytes())
            ));
        }
        let values = self
            .values(n, w[1])?
            .ok_or_else(|| format!("{keyword} of type '{}'", w[1]))?;
        values.iter().map(|&v| big_id(v)).collect()
    }

    fn cell_types(&mut self, n: usize) -> Problem<Vec<CellType>> {
        let codes = self.values(n, "int")?.expect("numeric");
        codes
            .iter()
            .enumerate()
            .map(|(c, &t)| {
                u8::try_from(t as i64)
                    .ok()
                    .filter(|_| t.fract() == 0.0)
                    .and_then(CellType::from_u8)
                    .ok_or_else(|| format!("cell {c} has the unknown VTK cell type {t}"))
            })
            .collect()
    }

    /// `n` values of type `ty` as `f64`; `None` (the values skipped) for string arrays.
    fn values(&mut self, n: usize, ty: &str) -> Problem<Option<Vec<f64>>> {
        let ty = ty.to_ascii_lowercase();
        if matches!(ty.as_str(), "string" | "utf8_string" | "variant") {
            self.skip_strings(n)?;
            return Ok(None);
        }
        let size = type_size(&ty).ok_or_else(|| format!("unknown data type '{ty}'"))?;
        let left = self.bytes.len() - self.pos;
        if self.binary {
            if n.saturating_mul(size) > left {
                return Err(format!(
                    "truncated or corrupt file: {n} values of type {ty} announced, but only {left} bytes are left"
                ));
            }
            let data = &self.bytes[self.pos..self.pos + n * size];
            self.pos += n * size;
            return Ok(Some(
                data.chunks_exact(size)
                    .map(|b| big_endian(&ty, b))
                    .collect(),
            ));
        }
        // Each ASCII value takes at least one character and one separator.
        if n > left.div_ceil(2) {
            return Err(format!(
                "truncated or corrupt file: {n} values announced, but only {left} bytes are left"
            ));
        }
        let mut out = Vec::with_capacity(n);
        for k in 0..n {
            let w = self.word();
            if w.is_empty() {
                return Err(format!("truncated file: it ends after {k} of {n} values"));
            }
            let v = parse_value(w)
                .ok_or_else(|| format!("value {k} reads {}, not a number", quoted(w)))?;
            out.push(v);
        }
        Ok(Some(out))
    }

    /// ASCII string arrays hold one string a line. Binary ones have variable-length headers
    /// per string; no array this crate reads is made of strings, so those are refused.
    fn skip_strings(&mut self, n: usize) -> Problem<()> {
        if self.binary {
            return Err(
                "a string array in a binary file, which is not supported; save it as ASCII or .vtp"
                    .into(),
            );
        }
        for _ in 0..n {
            self.raw_line();
        }
        Ok(())
    }

    /// The `LOOKUP_TABLE name` line VTK writes after a SCALARS header.
    fn optional_lookup_table_line(&mut self) {
        if self.peek_header().is_some_and(|l| {
            l.to_ascii_uppercase().starts_with("LOOKUP_TABLE ") && l.split_whitespace().count() == 2
        }) {
            self.raw_line();
        }
    }

    /// METADATA lines run to the first empty line.
    fn skip_metadata(&mut self) {
        while self.pos < self.bytes.len() && !self.raw_line().trim().is_empty() {}
    }

    /// The next non-empty line, as text, moved past; `None` at the end of the file.
    fn next_header(&mut self) -> Problem<Option<String>> {
        loop {
            if self.pos >= self.bytes.len() {
                return Ok(None);
            }
            let line = self.raw_line();
            if !line.trim().is_empty() {
                let printable = line
                    .bytes()
                    .all(|b| b.is_ascii_graphic() || b == b' ' || b == b'\t' || b == b'\r');
                if !printable {
                    return Err(format!(
                        "line {}: expected a section header, found {}",
                        self.line - 1,
                        quoted(line.as_bytes())
                    ));
                }
                return Ok(Some(line.trim().to_string()));
            }
        }
    }

    fn peek_header(&self) -> Option<String> {
        let mut copy = *self;
        copy.next_header().ok().flatten()
    }

    /// A header line that must be there.
    fn header_line(&mut self) -> Problem<String> {
        self.next_header()?
            .ok_or_else(|| "the file ends after its header".to_string())
    }

    /// The rest of the current line (without its newline), and moves past the newline.
    fn raw_line(&mut self) -> String {
        let rest = &self.bytes[self.pos.min(self.bytes.len())..];
        let end = rest.iter().position(|&b| b == b'\n').unwrap_or(rest.len());
        self.pos += (end + 1).min(rest.len());
        self.line += 1;
        String::from_utf8_lossy(&rest[..end]).into_owned()
    }

    /// The next whitespace-separated word (empty at the end of the file).
    fn word(&mut self) -> &'a [u8] {
        while self.pos < self.bytes.len() && self.bytes[self.pos].is_ascii_whitespace() {
            self.line += usize::from(self.bytes[self.pos] == b'\n');
            self.pos += 1;
        }
        let start = self.pos;
        while self.pos < self.bytes.len() && !self.bytes[self.pos].is_ascii_whitespace() {
            self.pos += 1;
        }
        &self.bytes[start..self.pos]
    }
}

fn word(words: &[impl AsRef<str>], k: usize) -> Problem<&str> {
    words
        .get(k)
        .map(AsRef::as_ref)
        .ok_or_else(|| format!("the header has no word {}", k + 1))
}

fn number(words: &[impl AsRef<str>], k: usize) -> Problem<usize> {
    let w = word(words, k)?;
    w.parse()
        .map_err(|_| format!("{} is not a count", quoted(w.as_bytes())))
}

/// Bytes per value of a legacy data type name.
fn type_size(ty: &str) -> Option<usize> {
    Some(match ty {
        "char" | "unsigned_char" => 1,
        "short" | "unsigned_short" => 2,
        "int" | "unsigned_int" | "float" => 4,
        "long" | "unsigned_long" | "double" | "vtkidtype" | "vtktypeint64" | "vtktypeuint64" => 8,
        _ => return None,
    })
}

fn big_endian(ty: &str, b: &[u8]) -> f64 {
    let a8 = |b: &[u8]| <[u8; 8]>::try_from(b).expect("8 bytes");
    match ty {
        "char" => f64::from(b[0] as i8),
        "unsigned_char" => f64::from(b[0]),
        "short" => f64::from(i16::from_be_bytes([b[0], b[1]])),
        "unsigned_short" => f64::from(u16::from_be_bytes([b[0], b[1]])),
        "int" => f64::from(i32::from_be_bytes([b[0], b[1], b[2], b[3]])),
        "unsigned_int" => f64::from(u32::from_be_bytes([b[0], b[1], b[2], b[3]])),
        "float" => f64::from(f32::from_be_bytes([b[0], b[1], b[2], b[3]])),
        "double" => f64::from_be_bytes(a8(b)),
        "unsigned_long" | "vtktypeuint64" => u64::from_be_bytes(a8(b)) as f64,
        _ => i64::from_be_bytes(a8(b)) as f64,
    }
}

fn parse_value(w: &[u8]) -> Option<f64> {
    let text = std::str::from_utf8(w).ok()?;
    text.parse::<f64>().ok()
}

fn to_id(v: f64) -> Problem<u32> {
    if v >= 0.0 && v <= f64::from(u32::MAX) && v.fract() == 0.0 {
        Ok(v as u32)
    } else {
        Err(format!("{v} is not a point id or count"))
    }
}

fn big_id(v: f64) -> Problem<u64> {
    if v >= 0.0 && v.fract() == 0.0 && v < 2f64.powi(53) {
        Ok(v as u64)
    } else {
        Err(format!("{v} is not a point id or offset"))
    }
}

/// VTK writes names with `%XX` for spaces and other special characters.
pub(crate) fn decode_name(name: &str) -> String {
    let b = name.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut k = 0;
    while k < b.len() {
        let hex = b
            .get(k + 1..k + 3)
            .and_then(|h| std::str::from_utf8(h).ok());
        match (b[k], hex.and_then(|h| u8::from_str_radix(h, 16).ok())) {
            (b'%', Some(byte)) => {
                out.push(byte);
                k += 3;
            }
            (c, _) => {
                out.push(c);
                k += 1;
            }
        }
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// Up to 40 bytes, quoted, control characters and non-ASCII bytes escaped.
pub(crate) fn quoted(bytes: &[u8]) -> String {
    let shown: String = bytes
        .iter()
        .take(40)
        .flat_map(|&b| std::ascii::escape_default(b))
        .map(char::from)
        .collect();
    let more = if bytes.len() > 40 { "…" } else { "" };
    format!("\"{shown}{more}\"")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_unstructured_grid_of_version_5_with_metadata_and_strings_reads() {
        let text = "# vtk DataFile Version 5.1\nt\nASCII\nDATASET UNSTRUCTURED_GRID\n\
            POINTS 4 float\n0 0 0 1 0 0 0 1 0 1 1 0\n\
            CELLS 4 7\nOFFSETS vtktypeint64\n0 3 6 7\nCONNECTIVITY vtktypeint64\n0 1 2 1 3 2 3\n\
            CELL_TYPES 3\n5\n5\n1\n\
            CELL_DATA 3\nSCALARS c double 1\nLOOKUP_TABLE default\n1.5 2.5 9\n\
            METADATA\nINFORMATION 1\nNAME L2_NORM_RANGE LOCATION vtkDataArray\nDATA 2 1.5 9\n\n\
            POINT_DATA 4\nFIELD FieldData 2\nname 1 4 string\na b\nc\nd\ne\n\
            w 1 4 double\n1 2 3 4\n";
        let mesh = read(text.as_bytes()).unwrap();
        assert_eq!(mesh.triangles, [[0, 1, 2], [1, 3, 2]]);
        assert_eq!(mesh.cell_array("c").unwrap().values, [1.5, 2.5]);
        assert_eq!(mesh.point_array("w").unwrap().values, [1.0, 2.0, 3.0, 4.0]);
        assert!(mesh.point_array("name").is_none());
    }

    #[test]
    fn names_are_percent_decoded_and_quotes_escape_control_bytes() {
        assert_eq!(decode_name("Texture%20Coordinates"), "Texture Coordinates");
        assert_eq!(decode_name("a%2"), "a%2");
        assert_eq!(quoted(b"ab\x07\n"), "\"ab\\x07\\n\"");
    }
}
