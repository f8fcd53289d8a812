//! [`MeshData`] → vtkio's model → bytes of a `.vtp` (XML, inline base64, uncompressed) or a
//! `.vtk` (legacy, big-endian binary), coordinates as `f64`, values as `f64` or `i32`; and
//! string field data, which vtkio cannot model, spliced into the `.vtp` text.
//!
//! Compression is never used: vtkio's compressed output (0.6.3; 0.7.0-rc2 cannot even read
//! zlib data back) is not in VTK's block format.

use vtkio::model::{
    Attribute, Attributes, ByteOrder, DataArray as VtkArray, DataSet, ElementType, FieldArray,
    IOBuffer, PolyDataPiece, Version, VertexNumbers, Vtk,
};

use crate::error::Problem;
use crate::format::Format;
use crate::panic_guard::catch_vtkio_panic;
use crate::{DataArray, MeshData, StringArray, ValueType};

/// The file content for `mesh` with dataset field data `field` in `format`, after checking
/// the mesh can be written faithfully.
pub(crate) fn encode(mesh: &MeshData, field: &[StringArray], format: Format) -> Problem<Vec<u8>> {
    mesh.validate()?;
    check_integers(mesh)?;
    let legacy = match format {
        Format::Legacy => true,
        Format::XmlPolyData => false,
        Format::XmlUnstructuredGrid => {
            return Err("writing .vtu is not supported; write .vtp, .vtk or .gii".into())
        }
    };
    check_names(mesh, legacy)?;
    check_field(field, legacy)?;
    let vtk = to_model(mesh, legacy);
    let mut out = Vec::new();
    let written = catch_vtkio_panic("encoding the mesh", || {
        if legacy {
            vtk.write_legacy(&mut out)
        } else {
            vtk.write_xml(&mut out)
        }
    })?;
    written.map_err(|e| format!("vtkio could not encode the mesh: {e}"))?;
    if field.is_empty() {
        return Ok(out);
    }
    splice_field_data(out, field)
}

/// Int32 arrays hold integers in range (NaN has no Int32 value).
fn check_integers(mesh: &MeshData) -> Problem<()> {
    let arrays = mesh.point_data.iter().map(|a| ("point", a));
    for (kind, a) in arrays.chain(mesh.cell_data.iter().map(|a| ("cell", a))) {
        let bad = |v: f64| v.fract() != 0.0 || !(i32::MIN as f64..=i32::MAX as f64).contains(&v);
        if a.value_type == ValueType::Int32 {
            if let Some(v) = a.values.iter().find(|&&v| bad(v)) {
                return Err(format!("{kind} array '{}' is Int32 but holds {v}", a.name));
            }
        }
    }
    Ok(())
}

fn check_field(field: &[StringArray], legacy: bool) -> Problem<()> {
    if legacy && !field.is_empty() {
        return Err("string field data is written to .vtp files only".into());
    }
    for (i, a) in field.iter().enumerate() {
        if field[..i].iter().any(|b| b.name == a.name) {
            return Err(format!("two field arrays are named '{}'", a.name));
        }
        let controls = |t: &str| t.chars().any(|c| c.is_control());
        if controls(&a.name) || a.values.iter().any(|v| controls(v)) {
            return Err(format!("field array '{}' has a control character", a.name));
        }
    }
    Ok(())
}

/// `xml` with a `<FieldData>` of `field` as the first child of `<PolyData>`, where VTK's
/// format puts it. VTK's ascii form of a string array: each string's bytes as integers, each
/// string ended by a 0.
fn splice_field_data(xml: Vec<u8>, field: &[StringArray]) -> Problem<Vec<u8>> {
    let text = String::from_utf8(xml).map_err(|_| "vtkio wrote a non-UTF-8 .vtp")?;
    let at = text
        .find("<PolyData>")
        .map(|i| i + "<PolyData>".len())
        .ok_or("vtkio wrote a .vtp without a <PolyData> element")?;
    let mut block = String::from("\n<FieldData>\n");
    for a in field {
        let codes: Vec<String> = a
            .values
            .iter()
            .flat_map(|v| v.bytes().chain([0]))
            .map(|b| b.to_string())
            .collect();
        block.push_str(&format!(
            "<DataArray type=\"String\" Name=\"{}\" NumberOfTuples=\"{}\" format=\"ascii\">\n{}\n</DataArray>\n",
            quick_xml::escape::escape(&a.name),
            a.values.len(),
            codes.join(" ")
        ));
    }
    block.push_str("</FieldData>");
    Ok([&text[..at], &block, &text[at..]].concat().into_bytes())
}

/// Legacy headers are whitespace-separated words, so names there must be one word.
fn check_names(mesh: &MeshData, legacy: bool) -> Problem<()> {
    let arrays = mesh.point_data.iter().map(|a| ("point", a));
    for (kind, a) in arrays.chain(mesh.cell_data.iter().map(|a| ("cell", a))) {
        let name = &a.name;
        if name.chars().any(char::is_control) {
            return Err(format!(
                "{kind} array '{name}' has a control character in its name"
            ));
        }
        if legacy && (name.is_empty() || name.chars().any(char::is_whitespace)) {
            return Err(format!(
                "{kind} array '{name}' cannot be named in a legacy .vtk file (names there must \
                 be non-empty and without spaces); write .vtp or rename it"
            ));
        }
    }
    Ok(())
}

fn to_model(mesh: &MeshData, legacy: bool) -> Vtk {
    let points: Vec<f64> = mesh.points.iter().flatten().copied().collect();
    let lines = mesh.lines.iter().map(Vec::as_slice);
    let triangles = mesh.triangles.iter().map(|t| t.as_slice());
    let piece = PolyDataPiece {
        points: IOBuffer::F64(points),
        lines: topology(lines, legacy),
        polys: topology(triangles, legacy),
        data: Attributes {
            point: point_attributes(mesh, legacy),
            cell: cell_attributes(mesh, legacy),
        },
        ..Default::default()
    };
    Vtk {
        // 4.2 is the last legacy version with the cell layout ParaView and vtkio share;
        // XML 1.0 is the first with the 64-bit headers vtkio writes.
        version: if legacy {
            Version::new_legacy(4, 2)
        } else {
            Version::new_xml(1, 0)
        },
        title: "bhf-stitch mesh".to_string(),
        // Legacy binary is big-endian by definition; XML states its order, so native is fine.
        byte_order: if legacy {
            ByteOrder::BigEndian
        } else {
            ByteOrder::LittleEndian
        },
        data: DataSet::inline(piece),
        file_path: None,
    }
}

/// Cells as vtkio wants them per format, or `None` for an empty section.
fn topology<'a>(
    cells: impl ExactSizeIterator<Item = &'a [usize]>,
    legacy: bool,
) -> Option<VertexNumbers> {
    let num_cells = cells.len();
    if num_cells == 0 {
        return None;
    }
    if legacy {
        // Ids fit: validation capped the point count at u32::MAX.
        let mut vertices = Vec::new();
        for cell in cells {
            vertices.push(cell.len() as u32);
            vertices.extend(cell.iter().map(|&i| i as u32));
        }
        let num_cells = num_cells as u32;
        Some(VertexNumbers::Legacy {
            num_cells,
            vertices,
        })
    } else {
        let mut connectivity = Vec::new();
        let mut offsets = Vec::with_capacity(num_cells);
        for cell in cells {
            connectivity.extend(cell.iter().map(|&i| i as u64));
            offsets.push(connectivity.len() as u64);
        }
        Some(VertexNumbers::XML {
            connectivity,
            offsets,
        })
    }
}

fn point_attributes(mesh: &MeshData, legacy: bool) -> Vec<Attribute> {
    let is_tcoords = |a: &DataArray| mesh.tcoords.as_deref() == Some(a.name.as_str());
    let arrays = mesh
        .point_data
        .iter()
        .map(|a| (a, buffer(a, a.values.clone()), is_tcoords(a)));
    attributes(arrays, legacy)
}

/// VTK orders cells verts, lines, polys: an array of the triangles' values gets NaN (or -1)
/// for each line cell first.
fn cell_attributes(mesh: &MeshData, legacy: bool) -> Vec<Attribute> {
    let arrays = mesh.cell_data.iter().map(|a| {
        let mut values = Vec::with_capacity(a.values.len());
        if a.len() == mesh.triangles.len() {
            let fill = match a.value_type {
                ValueType::Float64 => f64::NAN,
                ValueType::Int32 => -1.0,
            };
            values.resize(mesh.lines.len() * a.components, fill);
        }
        values.extend_from_slice(&a.values);
        (a, buffer(a, values), false)
    });
    attributes(arrays, legacy)
}

/// `values` in `a`'s stored type (Int32 values were checked to be integers in range).
fn buffer(a: &DataArray, values: Vec<f64>) -> IOBuffer {
    match a.value_type {
        ValueType::Float64 => IOBuffer::F64(values),
        ValueType::Int32 => IOBuffer::I32(values.into_iter().map(|v| v as i32).collect()),
    }
}

/// 1-component arrays become Scalars, 3-component ones Vectors and the tcoords array TCoords;
/// ParaView lists all arrays by name whatever their role. VTK's legacy reader keeps only the
/// first SCALARS and the first VECTORS of a section, so in `.vtk` files those roles go to the
/// first such array only, and every other array goes into a FIELD of its own (always read),
/// so the arrays keep their order.
fn attributes<'a>(
    arrays: impl Iterator<Item = (&'a DataArray, IOBuffer, bool)>,
    legacy: bool,
) -> Vec<Attribute> {
    let mut out = Vec::new();
    let (mut have_scalars, mut have_vectors) = (false, false);
    for (a, values, is_tcoords) in arrays {
        let n = a.components as u32;
        let elem = match n {
            _ if is_tcoords => ElementType::TCoords(n),
            1 if !(legacy && have_scalars) => {
                have_scalars = true;
                ElementType::Scalars {
                    num_comp: 1,
                    lookup_table: None,
                }
            }
            3 if !(legacy && have_vectors) => {
                have_vectors = true;
                ElementType::Vectors
            }
            _ if legacy => {
                out.push(Attribute::Field {
                    name: "FieldData".to_string(),
                    data_array: vec![FieldArray::new(a.name.clone(), n).with_data(values)],
                });
                continue;
            }
            _ => ElementType::Generic(n),
        };
        out.push(Attribute::DataArray(VtkArray {
            name: a.name.clone(),
            elem,
            data: values,
        }));
    }
    out
}
