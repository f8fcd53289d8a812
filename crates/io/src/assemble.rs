//! vtkio's data model (one piece of PolyData or UnstructuredGrid) → [`MeshData`], with every
//! check a reader owes its caller: cell kinds, point ids, finite points, array lengths.
//!
//! Cells are numbered as VTK numbers them (PolyData: verts, then lines, polys, strips), which is
//! also the Cell ID ParaView shows, so messages like "cell 17 is a quad" can be looked up there.

use vtkio::model::{
    Attribute, CellType, ElementType, IOBuffer, PolyDataPiece, UnstructuredGridPiece, VertexNumbers,
};

use crate::error::Problem;
use crate::mesh_data::{check_array_length, check_arrays, check_finite_points};
use crate::{DataArray, MeshData};

/// A PolyData piece as a mesh. Vertex cells are dropped; triangle strips are split into
/// triangles (strip-stitching triangles that repeat a point are dropped), each triangle
/// taking its strip's cell data.
pub(crate) fn poly_data(piece: PolyDataPiece) -> Problem<MeshData> {
    let points = points(piece.points)?;
    let mut cells = CellSorter::new(points.len());
    let sections = [
        ("VERTICES", piece.verts, Kind::Vertex),
        ("LINES", piece.lines, Kind::Line),
        ("POLYGONS", piece.polys, Kind::Polygon),
        ("TRIANGLE_STRIPS", piece.strips, Kind::Strip),
    ];
    for (section, numbers, kind) in sections {
        if let Some(numbers) = numbers {
            let list = CellList::new(numbers, section)?;
            for ids in list.iter() {
                cells.add(kind, ids)?;
            }
        }
    }
    finish(points, cells, piece.data.point, piece.data.cell)
}

/// An UnstructuredGrid piece as a mesh; accepts triangle, 3-point polygon, triangle strip,
/// line, polyline and vertex cells, and rejects every other cell type.
pub(crate) fn unstructured(piece: UnstructuredGridPiece) -> Problem<MeshData> {
    let points = points(piece.points)?;
    let list = CellList::new(piece.cells.cell_verts, "CELLS")?;
    if list.len() != piece.cells.types.len() {
        return Err(format!(
            "the file lists {} cells but {} cell types",
            list.len(),
            piece.cells.types.len()
        ));
    }
    let mut cells = CellSorter::new(points.len());
    for (ids, &cell_type) in list.iter().zip(&piece.cells.types) {
        cells.add(Kind::of(cell_type), ids)?;
    }
    finish(points, cells, piece.data.point, piece.data.cell)
}

fn finish(
    points: Vec<[f64; 3]>,
    cells: CellSorter,
    point_attributes: Vec<Attribute>,
    cell_attributes: Vec<Attribute>,
) -> Problem<MeshData> {
    let (point_data, tcoords) = arrays("point", point_attributes)?;
    for a in &point_data {
        check_array_length("point", a, points.len())?;
    }
    let (all_cells, _) = arrays("cell", cell_attributes)?;
    let mut cell_data = Vec::with_capacity(all_cells.len());
    for a in all_cells {
        check_array_length("cell", &a, cells.n_cells)?;
        cell_data.push(gather(&a, &cells.triangle_cells));
    }
    check_arrays("point", &point_data, points.len())?;
    check_arrays("cell", &cell_data, cells.triangles.len())?;
    Ok(MeshData {
        points,
        triangles: cells.triangles,
        lines: cells.lines,
        point_data,
        cell_data,
        tcoords,
    })
}

/// The tuples of `a` at `rows`, in that order.
fn gather(a: &DataArray, rows: &[usize]) -> DataArray {
    let mut values = Vec::with_capacity(rows.len() * a.components);
    for &r in rows {
        values.extend_from_slice(a.tuple(r));
    }
    DataArray::new(a.name.clone(), a.components, values)
}

fn points(buffer: IOBuffer) -> Problem<Vec<[f64; 3]>> {
    let flat =
        to_f64(buffer).ok_or("the point coordinates are bit-typed, which is not supported")?;
    if flat.len() % 3 != 0 {
        return Err(format!(
            "the point coordinates hold {} values, not a multiple of 3",
            flat.len()
        ));
    }
    let points: Vec<[f64; 3]> = flat.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
    check_finite_points(&points)?;
    Ok(points)
}

/// Integer and `f32` buffers widen to `f64`; `None` for packed bit arrays.
fn to_f64(buffer: IOBuffer) -> Option<Vec<f64>> {
    match buffer {
        IOBuffer::F64(v) => Some(v),
        IOBuffer::Bit(_) => None,
        other => other.cast_into::<f64>(),
    }
}

/// The data arrays among `attributes` (FIELD arrays included, lookup tables skipped), and the
/// name of the first one marked as texture coordinates with 2 or 3 components.
fn arrays(kind: &str, attributes: Vec<Attribute>) -> Problem<(Vec<DataArray>, Option<String>)> {
    let mut out = Vec::new();
    let mut tcoords = None;
    for attribute in attributes {
        match attribute {
            Attribute::DataArray(a) => {
                if a.elem == ElementType::LookupTable {
                    continue;
                }
                if matches!(a.elem, ElementType::TCoords(2..=3)) && tcoords.is_none() {
                    tcoords = Some(a.name.clone());
                }
                out.push(convert(kind, a.name, a.elem.num_comp(), a.data)?);
            }
            Attribute::Field { data_array, .. } => {
                for f in data_array {
                    out.push(convert(kind, f.name, f.elem, f.data)?);
                }
            }
        }
    }
    Ok((out, tcoords))
}

fn convert(kind: &str, name: String, components: u32, data: IOBuffer) -> Problem<DataArray> {
    let values = to_f64(data)
        .ok_or_else(|| format!("{kind} array '{name}' is bit-typed, which is not supported"))?;
    Ok(DataArray::new(name, components as usize, values))
}

/// What a cell is, as far as this crate cares.
#[derive(Debug, Clone, Copy)]
enum Kind {
    Vertex,
    Line,
    Polygon,
    Triangle,
    Strip,
    Unsupported(CellType),
}

impl Kind {
    fn of(cell_type: CellType) -> Kind {
        match cell_type {
            CellType::Vertex | CellType::PolyVertex => Kind::Vertex,
            CellType::Line | CellType::PolyLine => Kind::Line,
            CellType::Triangle => Kind::Triangle,
            CellType::Polygon => Kind::Polygon,
            CellType::TriangleStrip => Kind::Strip,
            other => Kind::Unsupported(other),
        }
    }
}

/// Sorts cells, in VTK order, into triangles and lines, remembering which VTK cell each
/// triangle came from so cell data can follow.
struct CellSorter {
    n_points: usize,
    n_cells: usize,
    triangles: Vec<[usize; 3]>,
    triangle_cells: Vec<usize>,
    lines: Vec<Vec<usize>>,
}

impl CellSorter {
    fn new(n_points: usize) -> Self {
        CellSorter {
            n_points,
            n_cells: 0,
            triangles: Vec::new(),
            triangle_cells: Vec::new(),
            lines: Vec::new(),
        }
    }

    fn add(&mut self, kind: Kind, ids: &[u64]) -> Problem<()> {
        let cell = self.n_cells;
        self.n_cells += 1;
        let ids = self.point_ids(cell, ids)?;
        match kind {
            Kind::Vertex => {}
            Kind::Line if ids.len() >= 2 => self.lines.push(ids),
            Kind::Line => {
                return Err(format!(
                    "cell {cell} is a line with {} point(s); a polyline needs at least 2",
                    ids.len()
                ))
            }
            Kind::Polygon | Kind::Triangle if ids.len() == 3 => {
                self.push_triangle(cell, [ids[0], ids[1], ids[2]]);
            }
            Kind::Polygon | Kind::Triangle => return Err(not_a_triangle(cell, ids.len())),
            Kind::Strip => self.add_strip(cell, &ids)?,
            Kind::Unsupported(t) => return Err(unsupported(cell, t, ids.len())),
        }
        Ok(())
    }

    fn point_ids(&self, cell: usize, ids: &[u64]) -> Problem<Vec<usize>> {
        ids.iter()
            .map(|&id| match usize::try_from(id) {
                Ok(i) if i < self.n_points => Ok(i),
                _ => Err(format!(
                    "cell {cell} refers to point {id}, but there are only {} points",
                    self.n_points
                )),
            })
            .collect()
    }

    /// Triangle `j` of a strip is `(p[j], p[j+1], p[j+2])`, with every other one flipped so
    /// all share the strip's orientation (as VTK decomposes strips).
    fn add_strip(&mut self, cell: usize, ids: &[usize]) -> Problem<()> {
        if ids.len() < 3 {
            return Err(format!(
                "cell {cell} is a triangle strip with {} point(s); a strip needs at least 3",
                ids.len()
            ));
        }
        for j in 0..ids.len() - 2 {
            let (a, b, c) = (ids[j], ids[j + 1], ids[j + 2]);
            if a == b || b == c || a == c {
                continue;
            }
            let tri = if j % 2 == 0 { [a, b, c] } else { [b, a, c] };
            self.push_triangle(cell, tri);
        }
        Ok(())
    }

    fn push_triangle(&mut self, cell: usize, tri: [usize; 3]) {
        self.triangles.push(tri);
        self.triangle_cells.push(cell);
    }
}

fn not_a_triangle(cell: usize, n: usize) -> String {
    match n {
        4 => format!("cell {cell} is a quad (4 points); only triangles are supported"),
        _ => format!("cell {cell} is a polygon with {n} point(s); only triangles are supported"),
    }
}

fn unsupported(cell: usize, t: CellType, n: usize) -> String {
    match t {
        CellType::Quad | CellType::Pixel => not_a_triangle(cell, 4),
        _ => format!(
            "cell {cell} is a {t:?} (VTK cell type {}, {n} points); only triangles are supported \
             (lines and vertices are accepted too)",
            t as u8
        ),
    }
}

/// Cells as one flat id list plus end offsets, whichever way the file stored them.
struct CellList {
    ids: Vec<u64>,
    ends: Vec<usize>,
}

impl CellList {
    /// Checks that the counts and offsets the file gives are consistent (vtkio does not).
    fn new(numbers: VertexNumbers, section: &str) -> Problem<CellList> {
        match numbers {
            VertexNumbers::Legacy {
                num_cells,
                vertices,
            } => Self::from_legacy(num_cells as usize, &vertices, section),
            VertexNumbers::XML {
                connectivity,
                offsets,
            } => Self::from_offsets(connectivity, &offsets, section),
        }
    }

    /// Legacy layout: `n id_1 .. id_n` per cell.
    fn from_legacy(num_cells: usize, vertices: &[u32], section: &str) -> Problem<CellList> {
        let mut list = CellList {
            ids: Vec::with_capacity(vertices.len().saturating_sub(num_cells)),
            ends: Vec::with_capacity(num_cells.min(vertices.len())),
        };
        let mut pos = 0;
        while pos < vertices.len() {
            let n = vertices[pos] as usize;
            let cell = &vertices[pos + 1..];
            if n > cell.len() {
                return Err(format!(
                    "{section}: cell {} says it has {n} points, but only {} numbers follow",
                    list.ends.len(),
                    cell.len()
                ));
            }
            list.ids.extend(cell[..n].iter().map(|&i| u64::from(i)));
            list.ends.push(list.ids.len());
            pos += 1 + n;
        }
        if list.ends.len() != num_cells {
            return Err(format!(
                "{section}: the header announces {num_cells} cells, but the list holds {}",
                list.ends.len()
            ));
        }
        Ok(list)
    }

    /// XML layout: all ids back to back, and the end of each cell.
    fn from_offsets(connectivity: Vec<u64>, offsets: &[u64], section: &str) -> Problem<CellList> {
        let mut ends = Vec::with_capacity(offsets.len());
        let mut previous = 0;
        for (c, &end) in offsets.iter().enumerate() {
            let end = usize::try_from(end).unwrap_or(usize::MAX);
            if end < previous || end > connectivity.len() {
                return Err(format!(
                    "{section}: the offset of cell {c} ({end}) is out of order or past the \
                     {} connectivity entries",
                    connectivity.len()
                ));
            }
            ends.push(end);
            previous = end;
        }
        if previous != connectivity.len() {
            return Err(format!(
                "{section}: the offsets cover {previous} of the {} connectivity entries",
                connectivity.len()
            ));
        }
        Ok(CellList {
            ids: connectivity,
            ends,
        })
    }

    fn len(&self) -> usize {
        self.ends.len()
    }

    fn iter(&self) -> impl Iterator<Item = &[u64]> + '_ {
        let starts = std::iter::once(0).chain(self.ends.iter().copied());
        starts.zip(&self.ends).map(|(s, &e)| &self.ids[s..e])
    }
}
