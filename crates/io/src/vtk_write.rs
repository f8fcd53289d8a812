//! [`MeshData`] → vtkio's model → bytes of a legacy `.vtk` (4.2, big-endian binary),
//! coordinates as `f64`, values as `f64` or `i32`; and the checks every mesh writer makes
//! first (`.vtp` files are streamed by `vtp_write`).

use vtkio::model::{
    Attribute, Attributes, ByteOrder, DataArray as VtkArray, DataSet, ElementType, FieldArray,
    IOBuffer, PolyDataPiece, Version, VertexNumbers, Vtk,
};

use crate::error::Problem;
use crate::panic_guard::catch_vtkio_panic;
use crate::{DataArray, MeshData, StringArray, ValueType};

/// Checks that `mesh` and its dataset field data `field` can be written faithfully, to a
/// legacy `.vtk` file or to a `.vtp`.
pub(crate) fn check(mesh: &MeshData, field: &[StringArray], legacy: bool) -> Problem<()> {
    mesh.validate()?;
    check_integers(mesh)?;
    check_names(mesh, legacy)?;
    check_field(field, legacy)
}

/// The legacy file content for `mesh`, after checking it can be written faithfully.
pub(crate) fn encode_legacy(mesh: &MeshData, field: &[StringArray]) -> Problem<Vec<u8>> {
    check(mesh, field, true)?;
    let vtk = to_model(mesh);
    let mut out = Vec::new();
    let written = catch_vtkio_panic("encoding the mesh", || vtk.write_legacy(&mut out))?;
    written.map_err(|e| format!("vtkio could not encode the mesh: {e}"))?;
    Ok(out)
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

fn to_model(mesh: &MeshData) -> Vtk {
    let points: Vec<f64> = mesh.points.iter().flatten().copied().collect();
    let lines = mesh.lines.iter().map(Vec::as_slice);
    let triangles = mesh.triangles.iter().map(|t| t.as_slice());
    let piece = PolyDataPiece {
        points: IOBuffer::F64(points),
        lines: topology(lines),
        polys: topology(triangles),
        data: Attributes {
            point: point_attributes(mesh),
            cell: cell_attributes(mesh),
        },
        ..Default::default()
    };
    Vtk {
        // 4.2 is the last legacy version with the cell layout ParaView and vtkio share.
        version: Version::new_legacy(4, 2),
        title: "bhf-stitch mesh".to_string(),
        // Legacy binary is big-endian by definition.
        byte_order: ByteOrder::BigEndian,
        data: DataSet::inline(piece),
        file_path: None,
    }
}

/// Cells as vtkio's legacy writer wants them, or `None` for an empty section.
fn topology<'a>(cells: impl ExactSizeIterator<Item = &'a [usize]>) -> Option<VertexNumbers> {
    let num_cells = cells.len();
    if num_cells == 0 {
        return None;
    }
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
}

fn point_attributes(mesh: &MeshData) -> Vec<Attribute> {
    let is_tcoords = |a: &DataArray| mesh.tcoords.as_deref() == Some(a.name.as_str());
    let arrays = mesh
        .point_data
        .iter()
        .map(|a| (a, buffer(a, a.values.clone()), is_tcoords(a)));
    attributes(arrays)
}

/// VTK orders cells verts, lines, polys: an array of the triangles' values gets NaN (or -1)
/// for each line cell first.
fn cell_attributes(mesh: &MeshData) -> Vec<Attribute> {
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
    attributes(arrays)
}

/// `values` in `a`'s stored type (Int32 values were checked to be integers in range).
fn buffer(a: &DataArray, values: Vec<f64>) -> IOBuffer {
    match a.value_type {
        ValueType::Float64 => IOBuffer::F64(values),
        ValueType::Int32 => IOBuffer::I32(values.into_iter().map(|v| v as i32).collect()),
    }
}

/// The first 1-component array is SCALARS, the first 3-component one VECTORS and the tcoords
/// array TCOORDS; VTK's legacy reader keeps only the first SCALARS and the first VECTORS of a
/// section, so every other array goes into a FIELD of its own (always read), and the arrays
/// keep their order. ParaView lists all arrays by name whatever their role.
fn attributes<'a>(arrays: impl Iterator<Item = (&'a DataArray, IOBuffer, bool)>) -> Vec<Attribute> {
    let mut out = Vec::new();
    let (mut have_scalars, mut have_vectors) = (false, false);
    for (a, values, is_tcoords) in arrays {
        let n = a.components as u32;
        let elem = match n {
            _ if is_tcoords => ElementType::TCoords(n),
            1 if !have_scalars => {
                have_scalars = true;
                ElementType::Scalars {
                    num_comp: 1,
                    lookup_table: None,
                }
            }
            3 if !have_vectors => {
                have_vectors = true;
                ElementType::Vectors
            }
            _ => {
                out.push(Attribute::Field {
                    name: "FieldData".to_string(),
                    data_array: vec![FieldArray::new(a.name.clone(), n).with_data(values)],
                });
                continue;
            }
        };
        out.push(Attribute::DataArray(VtkArray {
            name: a.name.clone(),
            elem,
            data: values,
        }));
    }
    out
}
