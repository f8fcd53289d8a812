//! XML `.vtp` (PolyData) and `.vtu` (UnstructuredGrid) files: binary data decoded by
//! [`xml_prep`], the structure and ascii data by vtkio, then an error, instead of vtkio's
//! silence, for any point or cell array vtkio dropped.

use vtkio::model::{Attribute, Attributes, DataSet, Piece, Vtk};

use crate::assemble;
use crate::error::Problem;
use crate::format::Format;
use crate::panic_guard::catch_vtkio_panic;
use crate::xml_prep::{self, DeclaredArray};
use crate::MeshData;

/// The mesh in the XML file whose content is `bytes`; `format` says which data set type the
/// file's extension promises.
pub(crate) fn read(bytes: &[u8], format: Format) -> Problem<MeshData> {
    let prepared = xml_prep::prepare(bytes)?;
    let declared = prepared.declared;
    let text = prepared.text;
    let vtk = catch_vtkio_panic("decoding the XML file", || Vtk::parse_xml(&text[..]))?
        .map_err(|e| format!("truncated or corrupt VTK XML file: {e}"))?;
    match (format, vtk.data) {
        (Format::XmlPolyData, DataSet::PolyData { pieces, .. }) => {
            let piece = only_piece(pieces)?;
            check_declared(
                &declared,
                &piece.data,
                piece.num_points(),
                piece.num_cells(),
            )?;
            assemble::poly_data(piece)
        }
        (Format::XmlUnstructuredGrid, DataSet::UnstructuredGrid { pieces, .. }) => {
            let piece = only_piece(pieces)?;
            let n_cells = piece.cells.types.len();
            check_declared(&declared, &piece.data, piece.num_points(), n_cells)?;
            assemble::unstructured(piece)
        }
        (_, other) => Err(format!(
            "the file holds {} data, which does not match its extension",
            data_set_name(&other)
        )),
    }
}

fn only_piece<P>(pieces: Vec<Piece<P>>) -> Problem<P> {
    if pieces.len() != 1 {
        return Err(format!(
            "the file has {} pieces; only single-piece files are supported",
            pieces.len()
        ));
    }
    match pieces.into_iter().next() {
        Some(Piece::Inline(p)) => Ok(*p),
        _ => Err("the file's piece refers to another file, which is not supported".into()),
    }
}

/// Every array the file declares must have survived vtkio's decoding.
fn check_declared(
    declared: &[DeclaredArray],
    decoded: &Attributes,
    n_points: usize,
    n_cells: usize,
) -> Problem<()> {
    for (kind, attributes, n) in [
        ("point", &decoded.point, n_points),
        ("cell", &decoded.cell, n_cells),
    ] {
        let mut remaining: Vec<&str> = attributes.iter().map(Attribute::name).collect();
        for d in declared.iter().filter(|d| d.kind == kind) {
            match remaining.iter().position(|&name| name == d.name) {
                Some(i) => {
                    remaining.remove(i);
                }
                None => return Err(lost_array(d, n)),
            }
        }
    }
    Ok(())
}

fn lost_array(d: &DeclaredArray, n: usize) -> String {
    let (kind, name, components) = (d.kind, &d.name, d.components);
    match d.values {
        Some(values) if values != components * n => {
            format!("{kind} array '{name}' has {values} values, expected {components} × {n}")
        }
        _ => format!(
            "{kind} array '{name}' could not be decoded (corrupt data, or an encoding vtkio \
             does not support)"
        ),
    }
}

fn data_set_name(d: &DataSet) -> &'static str {
    match d {
        DataSet::ImageData { .. } => "ImageData",
        DataSet::StructuredGrid { .. } => "StructuredGrid",
        DataSet::RectilinearGrid { .. } => "RectilinearGrid",
        DataSet::UnstructuredGrid { .. } => "UnstructuredGrid",
        DataSet::PolyData { .. } => "PolyData",
        DataSet::Field { .. } => "field",
    }
}
