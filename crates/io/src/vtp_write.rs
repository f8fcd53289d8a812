//! [`MeshData`] streamed to a `.vtp` file: XML PolyData 1.0, inline base64 binary with 64-bit
//! size headers, little-endian, uncompressed; coordinates `f64`, values `f64` or `i32`, ids
//! `u64`; string field data as VTK's ascii string arrays.
//!
//! Written here rather than by vtkio (which still writes legacy `.vtk`): vtkio builds the whole
//! file in memory, a copy of every array in its model, then their base64 text, then the XML
//! text — 3 to 4 times the file, 200 MB and more for the 55 MB map of a native-resolution
//! hemisphere, more than any stage of the job before it. This holds one block per array.
//! The elements, types and attributes are the ones vtkio wrote, which VTK and ParaView read.

use std::io::{self, Write};

use base64::engine::general_purpose::STANDARD;
use base64::write::EncoderWriter;
use quick_xml::escape::escape;

use crate::{DataArray, MeshData, StringArray, ValueType};

/// Bytes of an array encoded at a time.
const BLOCK_BYTES: usize = 48 * 1024;

/// Writes `mesh` with dataset field data `field` to `out`; the mesh was checked (ids in
/// range, lengths, names, Int32 values integral and in range).
pub(crate) fn write_vtp(
    mesh: &MeshData,
    field: &[StringArray],
    out: &mut dyn Write,
) -> io::Result<()> {
    writeln!(out, r#"<?xml version="1.0"?>"#)?;
    writeln!(
        out,
        r#"<VTKFile type="PolyData" version="1.0" byte_order="LittleEndian" header_type="UInt64">"#
    )?;
    writeln!(out, "<PolyData>")?;
    write_field_data(field, out)?;
    writeln!(
        out,
        r#"<Piece NumberOfPoints="{}" NumberOfVerts="0" NumberOfLines="{}" NumberOfStrips="0" NumberOfPolys="{}">"#,
        mesh.points.len(),
        mesh.lines.len(),
        mesh.triangles.len()
    )?;
    write_point_data(mesh, out)?;
    write_cell_data(mesh, out)?;
    writeln!(out, "<Points>")?;
    let coordinates = mesh.points.iter().flatten().copied();
    let attributes = " Name=\"Points\" NumberOfComponents=\"3\"";
    write_array(out, attributes, 3 * mesh.points.len(), coordinates)?;
    writeln!(out, "</Points>")?;
    let lines = mesh.lines.iter().map(Vec::as_slice);
    write_cells(out, "Lines", lines)?;
    write_cells(out, "Polys", mesh.triangles.iter().map(|t| t.as_slice()))?;
    writeln!(out, "</Piece>\n</PolyData>\n</VTKFile>")
}

/// `<FieldData>`, first in `<PolyData>` where VTK puts it. VTK's ascii form of a string
/// array: each string's bytes as integers, each string ended by a 0.
fn write_field_data(field: &[StringArray], out: &mut dyn Write) -> io::Result<()> {
    if field.is_empty() {
        return Ok(());
    }
    writeln!(out, "<FieldData>")?;
    for a in field {
        let codes: Vec<String> = a
            .values
            .iter()
            .flat_map(|v| v.bytes().chain([0]))
            .map(|b| b.to_string())
            .collect();
        writeln!(
            out,
            "<DataArray type=\"String\" Name=\"{}\" NumberOfTuples=\"{}\" format=\"ascii\">\n{}\n</DataArray>",
            escape(&a.name),
            a.values.len(),
            codes.join(" ")
        )?;
    }
    writeln!(out, "</FieldData>")
}

/// 1-component arrays are Scalars (the first names the role), 3-component ones Vectors, the
/// [`MeshData::tcoords`] array TCoords.
fn write_point_data(mesh: &MeshData, out: &mut dyn Write) -> io::Result<()> {
    if mesh.point_data.is_empty() {
        return Ok(());
    }
    let tcoords = mesh.tcoords.as_deref();
    let is_tcoords = |a: &&DataArray| Some(a.name.as_str()) == tcoords;
    let first = |components: usize| {
        mesh.point_data
            .iter()
            .find(|a| a.components == components && !is_tcoords(a))
    };
    let mut roles = String::new();
    for (role, array) in [
        ("Scalars", first(1)),
        ("Vectors", first(3)),
        ("TCoords", mesh.point_data.iter().find(is_tcoords)),
    ] {
        if let Some(a) = array {
            roles.push_str(&format!(" {role}=\"{}\"", escape(&a.name)));
        }
    }
    writeln!(out, "<PointData{roles}>")?;
    for a in &mesh.point_data {
        write_values(out, a, a.values.len(), a.values.iter().copied())?;
    }
    writeln!(out, "</PointData>")
}

/// VTK orders cells verts, lines, polys: an array of the triangles' values gets NaN (or -1)
/// for each line cell first.
fn write_cell_data(mesh: &MeshData, out: &mut dyn Write) -> io::Result<()> {
    if mesh.cell_data.is_empty() {
        return Ok(());
    }
    let roles = match mesh.cell_data.iter().find(|a| a.components == 1) {
        Some(a) => format!(" Scalars=\"{}\"", escape(&a.name)),
        None => String::new(),
    };
    writeln!(out, "<CellData{roles}>")?;
    for a in &mesh.cell_data {
        let fill = match a.value_type {
            ValueType::Float64 => f64::NAN,
            ValueType::Int32 => -1.0,
        };
        let lines = if a.len() == mesh.triangles.len() {
            mesh.lines.len() * a.components
        } else {
            0
        };
        let values = std::iter::repeat_n(fill, lines).chain(a.values.iter().copied());
        write_values(out, a, lines + a.values.len(), values)?;
    }
    writeln!(out, "</CellData>")
}

/// One named array in its stored type: `count` values.
fn write_values(
    out: &mut dyn Write,
    a: &DataArray,
    count: usize,
    values: impl Iterator<Item = f64>,
) -> io::Result<()> {
    let attributes = format!(
        " Name=\"{}\" NumberOfComponents=\"{}\"",
        escape(&a.name),
        a.components
    );
    match a.value_type {
        ValueType::Float64 => write_array(out, &attributes, count, values),
        // Checked before writing: integral and in range.
        ValueType::Int32 => write_array(out, &attributes, count, values.map(|v| v as i32)),
    }
}

/// `<Lines>` or `<Polys>` with their connectivity and offsets; nothing for no cells.
fn write_cells<'a>(
    out: &mut dyn Write,
    section: &str,
    cells: impl Iterator<Item = &'a [usize]> + Clone,
) -> io::Result<()> {
    if cells.clone().next().is_none() {
        return Ok(());
    }
    writeln!(out, "<{section}>")?;
    let ids = cells.clone().map(<[usize]>::len).sum();
    let connectivity = cells.clone().flatten().map(|&v| v as u64);
    write_array(out, " Name=\"connectivity\"", ids, connectivity)?;
    let offsets = cells.clone().scan(0u64, |end, cell| {
        *end += cell.len() as u64;
        Some(*end)
    });
    write_array(out, " Name=\"offsets\"", cells.count(), offsets)?;
    writeln!(out, "</{section}>")
}

/// A value as VTK stores it.
trait Element: Copy {
    const TYPE: &'static str;
    const BYTES: usize;
    fn put(self, block: &mut Vec<u8>);
}

impl Element for f64 {
    const TYPE: &'static str = "Float64";
    const BYTES: usize = 8;
    fn put(self, block: &mut Vec<u8>) {
        block.extend_from_slice(&self.to_le_bytes());
    }
}

impl Element for i32 {
    const TYPE: &'static str = "Int32";
    const BYTES: usize = 4;
    fn put(self, block: &mut Vec<u8>) {
        block.extend_from_slice(&self.to_le_bytes());
    }
}

impl Element for u64 {
    const TYPE: &'static str = "UInt64";
    const BYTES: usize = 8;
    fn put(self, block: &mut Vec<u8>) {
        block.extend_from_slice(&self.to_le_bytes());
    }
}

/// A `<DataArray>` of the `count` `values`: base64 of the byte count (`UInt64`) followed by
/// the bytes, one stream, as VTK reads inline binary data.
fn write_array<E: Element>(
    out: &mut dyn Write,
    attributes: &str,
    count: usize,
    values: impl Iterator<Item = E>,
) -> io::Result<()> {
    write!(
        out,
        "<DataArray type=\"{}\"{attributes} format=\"binary\">",
        E::TYPE
    )?;
    let bytes = count * E::BYTES;
    let mut encoder = EncoderWriter::new(&mut *out, &STANDARD);
    encoder.write_all(&(bytes as u64).to_le_bytes())?;
    let mut block = Vec::with_capacity(BLOCK_BYTES + E::BYTES);
    let mut written = 0;
    for v in values {
        written += E::BYTES;
        v.put(&mut block);
        if block.len() >= BLOCK_BYTES {
            encoder.write_all(&block)?;
            block.clear();
        }
    }
    encoder.write_all(&block)?;
    encoder.finish()?;
    drop(encoder);
    debug_assert_eq!(written, bytes, "the count given is the values'");
    writeln!(out, "</DataArray>")
}
