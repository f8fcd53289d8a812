//! What a file holds, for `bhf inspect` (in the spirit of `mris_info` and
//! `wb_command -file-information`): its format, encoding, counts and data arrays.

use std::path::Path;

use quick_xml::events::{BytesStart, Event};
use quick_xml::XmlVersion;

use crate::error::{IoError, Problem};
use crate::format::Format;
use crate::freesurfer;
use crate::gifti::{self, POINTSET, TRIANGLE};
use crate::surface::{file_name, kind, read_bytes, Kind};
use crate::{legacy_read, xml_read, DataArray, MeshData};

/// What one file holds, as [`inspect_file`] reports it.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct FileInfo {
    /// The format: `"VTK XML PolyData"`, `"VTK XML UnstructuredGrid"`, `"VTK legacy POLYDATA"`,
    /// `"VTK legacy UNSTRUCTURED_GRID"`, `"GIFTI"`, `"FreeSurfer surface"`,
    /// `"FreeSurfer curv"`, `"FreeSurfer annot"` or `"FreeSurfer label"`.
    pub format: String,
    /// How the data is stored: for GIFTI the arrays' `Encoding`s (e.g. `"GZipBase64Binary"`),
    /// for VTK `"ascii"`, `"binary"` (legacy), `"base64"` (XML inline), `"appended raw"`,
    /// `"appended base64"`, with `", zlib"` when compressed; `"binary, big-endian"` for
    /// FreeSurfer binary files, `"ascii"` for labels. Several are joined by `", "`; a gzipped
    /// file adds `"gzip, "` in front.
    pub encoding: String,
    /// Number of vertices (points), where the file says: surfaces, and per-vertex data files
    /// (the length of their arrays), labels (their entries).
    pub vertices: Option<usize>,
    /// Number of triangles of a surface (for a FreeSurfer curv file, the face count its header
    /// records for its surface).
    pub faces: Option<usize>,
    /// The data arrays, geometry (points, triangles) excluded, in file order.
    pub arrays: Vec<ArrayInfo>,
}

/// One data array of a file.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ArrayInfo {
    /// The name (as [`crate::read_surface`] / [`crate::read_vertex_data`] would give it).
    pub name: String,
    /// `"point"` (one tuple per vertex) or `"cell"` (one per triangle).
    pub association: String,
    /// The type as stored: GIFTI `NIFTI_TYPE_FLOAT32`, VTK XML `Float64`, legacy VTK `float`,
    /// FreeSurfer `float32` / `int32`, `text` for label files.
    pub data_type: String,
    /// Values per tuple.
    pub components: usize,
    /// Number of tuples.
    pub tuples: usize,
}

/// Describes the file at `path`: any file [`crate::read_surface`], [`crate::read_vertex_data`]
/// or [`crate::read_label`] reads. The file is read and checked in full, so a corrupt file is
/// an error (naming `path` and the problem), not a partial description.
pub fn inspect_file(path: &Path) -> Result<FileInfo, IoError> {
    let fail = |problem: String| IoError::new(path, problem);
    let bytes = read_bytes(path).map_err(fail)?;
    let content = &bytes.content;
    let mut info = match kind(path, content).map_err(fail)? {
        Kind::Vtk(Format::Legacy) => legacy_info(content),
        Kind::Vtk(format) => xml_info(content, format),
        Kind::Gifti => gifti_info(content, crate::surface::folder(path)),
        Kind::FsSurface => freesurfer::surface(content).map(|m| FileInfo {
            format: "FreeSurfer surface".into(),
            encoding: BIG_ENDIAN.into(),
            vertices: Some(m.points.len()),
            faces: Some(m.triangles.len()),
            arrays: Vec::new(),
        }),
        Kind::FsQuadSurface => Err(
            "the file is an old FreeSurfer quadrangle surface (magic 0xFF 0xFF 0xFD), which is \
             not supported"
                .into(),
        ),
        Kind::FsCurv => freesurfer::curv(content, &file_name(path)).map(|(a, faces)| FileInfo {
            format: "FreeSurfer curv".into(),
            encoding: BIG_ENDIAN.into(),
            vertices: Some(a.len()),
            faces: Some(faces),
            arrays: vec![array_info(&a, "point", "float32")],
        }),
        Kind::FsAnnot if bytes.gzipped => {
            Err("gzip-compressed annot files are not supported; gunzip it first".into())
        }
        Kind::FsAnnot => {
            freesurfer::annot(path, content, &file_name(path)).map(|(a, _)| FileInfo {
                format: "FreeSurfer annot".into(),
                encoding: BIG_ENDIAN.into(),
                vertices: Some(a.len()),
                faces: None,
                arrays: vec![array_info(&a, "point", "int32")],
            })
        }
        Kind::FsLabel => freesurfer::label(content).map(|l| {
            let n = l.vertices.len();
            let info = |name: &str, components| ArrayInfo {
                name: name.into(),
                association: "point".into(),
                data_type: "text".into(),
                components,
                tuples: n,
            };
            FileInfo {
                format: "FreeSurfer label".into(),
                encoding: "ascii".into(),
                vertices: Some(n),
                faces: None,
                arrays: vec![info("position", 3), info("value", 1)],
            }
        }),
    }
    .map_err(fail)?;
    if bytes.gzipped {
        info.encoding = format!("gzip, {}", info.encoding);
    }
    Ok(info)
}

const BIG_ENDIAN: &str = "binary, big-endian";

fn array_info(a: &DataArray, association: &str, data_type: &str) -> ArrayInfo {
    ArrayInfo {
        name: a.name.clone(),
        association: association.into(),
        data_type: data_type.into(),
        components: a.components,
        tuples: a.len(),
    }
}

/// Distinct items, in first-seen order, joined by ", ".
fn join_distinct<'a>(items: impl IntoIterator<Item = &'a str>) -> String {
    let mut seen: Vec<&str> = Vec::new();
    for i in items {
        if !seen.contains(&i) {
            seen.push(i);
        }
    }
    seen.join(", ")
}

fn gifti_info(content: &[u8], dir: &Path) -> Problem<FileInfo> {
    let g = gifti::parse(content, dir)?;
    let pointset = g.single(POINTSET)?;
    let triangle = g.single(TRIANGLE)?;
    if pointset.is_some() {
        // A surface: check it as read_surface would.
        gifti::surface(&g)?;
    }
    let data: Vec<_> = g.data_arrays().collect();
    let vertices = match pointset {
        Some((_, p)) => Some(p.tuples()),
        None => {
            let first = data.first().map(|(_, a)| a.tuples());
            first.filter(|&n| data.iter().all(|(_, a)| a.tuples() == n))
        }
    };
    let faces = triangle.map(|(_, t)| t.tuples());
    let arrays = gifti::unique_names(&g)
        .into_iter()
        .zip(&data)
        .map(|(name, (_, a))| {
            let per_cell = faces == Some(a.tuples()) && vertices != Some(a.tuples());
            ArrayInfo {
                name,
                association: if per_cell { "cell" } else { "point" }.into(),
                data_type: a.data_type.name().into(),
                components: a.components(),
                tuples: a.tuples(),
            }
        })
        .collect();
    let encoding = if g.arrays.is_empty() {
        "none (no data arrays)".to_string()
    } else {
        join_distinct(g.arrays.iter().map(|a| a.encoding.as_str()))
    };
    Ok(FileInfo {
        format: "GIFTI".into(),
        encoding,
        vertices,
        faces,
        arrays,
    })
}

/// Arrays as a mesh holds them, with the stored type looked up by `(kind, name)`.
fn mesh_arrays(
    mesh: &MeshData,
    stored_type: impl Fn(&str, &str) -> Option<String>,
) -> Vec<ArrayInfo> {
    let mut out = Vec::new();
    for (kind, arrays) in [("point", &mesh.point_data), ("cell", &mesh.cell_data)] {
        for a in arrays {
            let ty = stored_type(kind, &a.name).unwrap_or_else(|| "unknown".into());
            out.push(array_info(a, kind, &ty));
        }
    }
    out
}

/// One `<DataArray>` of a VTK XML file.
struct XmlArray {
    /// `"point"`, `"cell"`, or `""` outside PointData / CellData (points, cells).
    section: &'static str,
    name: String,
    data_type: String,
    format: String,
}

fn xml_info(content: &[u8], format: Format) -> Problem<FileInfo> {
    let mesh = xml_read::read(content, format)?;
    let (declared, appended_encoding, compressed) = scan_vtk_xml(content)?;
    let encodings = declared.iter().map(|d| match d.format.as_str() {
        "appended" => match appended_encoding.as_str() {
            "base64" => "appended base64",
            _ => "appended raw",
        },
        "binary" => "base64",
        _ => "ascii",
    });
    let mut encoding = join_distinct(encodings);
    // VTK names its compressor even in an all-ascii file, where nothing is compressed.
    if compressed && declared.iter().any(|d| d.format != "ascii") {
        encoding.push_str(", zlib");
    }
    let arrays = mesh_arrays(&mesh, |kind, name| {
        declared
            .iter()
            .find(|d| d.section == kind && d.name == name)
            .map(|d| d.data_type.clone())
    });
    Ok(FileInfo {
        format: match format {
            Format::XmlUnstructuredGrid => "VTK XML UnstructuredGrid",
            _ => "VTK XML PolyData",
        }
        .into(),
        encoding,
        vertices: Some(mesh.points.len()),
        faces: Some(mesh.triangles.len()),
        arrays,
    })
}

/// The `<DataArray>`s of a VTK XML file up to its `<AppendedData>`, the appended data's
/// encoding and whether the file names a compressor.
fn scan_vtk_xml(content: &[u8]) -> Problem<(Vec<XmlArray>, String, bool)> {
    let mut reader = quick_xml::Reader::from_reader(content);
    let mut section = "";
    let mut out = Vec::new();
    let mut compressed = false;
    let mut appended = String::new();
    let attr = |e: &BytesStart, key: &str| -> String {
        e.attributes()
            .flatten()
            .find(|a| a.key.as_ref() == key.as_bytes())
            .and_then(|a| {
                a.normalized_value(XmlVersion::Implicit1_0)
                    .ok()
                    .map(|v| v.into_owned())
            })
            .unwrap_or_default()
    };
    loop {
        let event = reader
            .read_event()
            .map_err(|e| format!("corrupt VTK XML file: {e}"))?;
        match event {
            Event::Start(e) | Event::Empty(e) => match e.name().as_ref() {
                b"VTKFile" => compressed = !attr(&e, "compressor").trim().is_empty(),
                b"PointData" => section = "point",
                b"CellData" => section = "cell",
                b"DataArray" => out.push(XmlArray {
                    section,
                    name: attr(&e, "Name"),
                    data_type: attr(&e, "type"),
                    format: attr(&e, "format"),
                }),
                b"AppendedData" => {
                    appended = attr(&e, "encoding");
                    break;
                }
                _ => {}
            },
            Event::End(e) if matches!(e.name().as_ref(), b"PointData" | b"CellData") => {
                section = "";
            }
            Event::Eof => break,
            _ => {}
        }
    }
    Ok((out, appended, compressed))
}

fn legacy_info(content: &[u8]) -> Problem<FileInfo> {
    let mesh = legacy_read::read(content)?;
    let lines: Vec<String> = content
        .split(|&b| b == b'\n')
        .map(|l| String::from_utf8_lossy(&l[..l.len().min(512)]).into_owned())
        .collect();
    let binary = lines
        .get(2)
        .is_some_and(|l| l.trim().eq_ignore_ascii_case("BINARY"));
    let dataset = lines
        .iter()
        .find_map(|l| l.strip_prefix("DATASET "))
        .map(|d| d.trim().to_ascii_uppercase())
        .unwrap_or_else(|| "POLYDATA".into());
    let declared = legacy_types(&lines, binary);
    let arrays = mesh_arrays(&mesh, |kind, name| {
        declared
            .iter()
            .find(|(k, n, _)| *k == kind && n == name)
            .map(|(_, _, t)| t.clone())
    });
    Ok(FileInfo {
        format: format!("VTK legacy {dataset}"),
        encoding: if binary { "binary" } else { "ascii" }.into(),
        vertices: Some(mesh.points.len()),
        faces: Some(mesh.triangles.len()),
        arrays,
    })
}

const LEGACY_TYPES: [&str; 14] = [
    "bit",
    "unsigned_char",
    "char",
    "unsigned_short",
    "short",
    "unsigned_int",
    "int",
    "unsigned_long",
    "long",
    "float",
    "double",
    "vtkidtype",
    "vtktypeint64",
    "vtktypeuint64",
];

/// `(kind, name, type)` of every attribute and field array a legacy file's header lines
/// declare (binary data may produce spurious lines; they match no pattern or no array name).
fn legacy_types(lines: &[String], binary: bool) -> Vec<(&'static str, String, String)> {
    let mut out = Vec::new();
    let mut kind = "";
    for line in lines {
        let w: Vec<&str> = line.split_whitespace().collect();
        let Some(&first) = w.first() else { continue };
        let mut push = |name: &str, ty: &str| {
            out.push((kind, crate::legacy_read::decode_name(name), ty.to_string()))
        };
        match (first, w.len()) {
            ("POINT_DATA", _) => kind = "point",
            ("CELL_DATA", _) => kind = "cell",
            ("SCALARS" | "VECTORS" | "NORMALS" | "TENSORS", 3..) => push(w[1], w[2]),
            ("TEXTURE_COORDINATES", 4..) => push(w[1], w[3]),
            ("COLOR_SCALARS", 3..) => push(w[1], if binary { "unsigned_char" } else { "float" }),
            (_, 4)
                if w[1].parse::<usize>().is_ok()
                    && w[2].parse::<usize>().is_ok()
                    && LEGACY_TYPES.contains(&w[3].to_ascii_lowercase().as_str()) =>
            {
                push(w[0], w[3])
            }
            _ => {}
        }
    }
    out
}
