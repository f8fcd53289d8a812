//! The in-memory mesh that every reader produces and every writer consumes.

use crate::error::Problem;

/// A triangle mesh with optional polylines and per-point / per-triangle data arrays.
///
/// This is the format-independent content of a `.vtk`, `.vtp` or `.vtu` file.
/// Readers return meshes that pass every check [`crate::write_mesh`] makes, so anything read
/// can be written back as `.vtp` (and as `.vtk` if its array names have no spaces).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MeshData {
    /// Point positions `[x, y, z]`; planar data has `z = 0`. All coordinates are finite.
    pub points: Vec<[f64; 3]>,
    /// Triangles as point ids into `points`, in stored order (orientation kept).
    pub triangles: Vec<[usize; 3]>,
    /// Polylines as point ids into `points`; each has at least 2 points. Often empty.
    pub lines: Vec<Vec<usize>>,
    /// Arrays with one tuple per point (`len() == points.len()`).
    pub point_data: Vec<DataArray>,
    /// Arrays with one tuple per triangle (`len() == triangles.len()`; the lines then get NaN,
    /// or -1 in an Int32 array, when written), or one per cell in VTK's order, the lines
    /// first (`len() == lines.len() + triangles.len()`; only written, readers keep the
    /// triangles' tuples).
    pub cell_data: Vec<DataArray>,
    /// Name of the point array (2 or 3 components) that is the texture-coordinate (TCoords)
    /// attribute: written as such, and set on read when the file marks one.
    pub tcoords: Option<String>,
}

/// A named array of tuples, stored row-major as `f64`: tuple `i` is
/// `values[i * components .. (i + 1) * components]`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct DataArray {
    /// Name shown in ParaView; unique among the point (or cell) arrays of one mesh.
    pub name: String,
    /// Number of components per tuple (1 for a scalar field, 3 for a vector field, ...).
    pub components: usize,
    /// All tuples back to back; `values.len()` is a multiple of `components`.
    pub values: Vec<f64>,
    /// The type the VTK writers store the values as (readers give `Float64`).
    pub value_type: ValueType,
}

/// How a [`DataArray`]'s values are stored in a VTK file.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum ValueType {
    /// `Float64`: exact for every value.
    #[default]
    Float64,
    /// `Int32`: ids and labels, which ParaView then colours as categories.
    Int32,
}

/// A named list of strings: VTK field data of a whole dataset (a `vtkStringArray`), such as
/// the names that a cell array of ids refers to.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct StringArray {
    pub name: String,
    pub values: Vec<String>,
}

impl MeshData {
    /// The point array called `name`, if there is one (the first, should names repeat).
    pub fn point_array(&self, name: &str) -> Option<&DataArray> {
        self.point_data.iter().find(|a| a.name == name)
    }

    /// The cell (per-triangle) array called `name`, if there is one.
    pub fn cell_array(&self, name: &str) -> Option<&DataArray> {
        self.cell_data.iter().find(|a| a.name == name)
    }

    /// Checks everything a writer relies on: finite points, ids in range, array lengths,
    /// unique array names and a valid `tcoords` reference.
    pub(crate) fn validate(&self) -> Problem<()> {
        let n_points = self.points.len();
        if n_points > u32::MAX as usize {
            return Err(format!(
                "the mesh has {n_points} points; VTK files written here hold at most {}",
                u32::MAX
            ));
        }
        check_finite_points(&self.points)?;
        for (t, tri) in self.triangles.iter().enumerate() {
            check_ids("triangle", t, tri, n_points)?;
        }
        for (l, line) in self.lines.iter().enumerate() {
            check_line(l, line)?;
            check_ids("line", l, line, n_points)?;
        }
        check_arrays("point", &self.point_data, n_points)?;
        check_cell_arrays(&self.cell_data, self.lines.len(), self.triangles.len())?;
        self.check_tcoords()
    }

    fn check_tcoords(&self) -> Problem<()> {
        let Some(name) = &self.tcoords else {
            return Ok(());
        };
        let array = self
            .point_array(name)
            .ok_or_else(|| format!("tcoords names point array '{name}', which does not exist"))?;
        if !(2..=3).contains(&array.components) {
            return Err(format!(
                "tcoords names point array '{name}', which has {} components; texture coordinates need 2 or 3",
                array.components
            ));
        }
        Ok(())
    }
}

impl DataArray {
    /// An array called `name` whose tuples have `components` values each, taken row-major
    /// from `values`. Nothing is checked here; [`crate::write_mesh`] checks lengths.
    pub fn new(name: impl Into<String>, components: usize, values: Vec<f64>) -> Self {
        DataArray {
            name: name.into(),
            components,
            values,
            value_type: ValueType::Float64,
        }
    }

    /// An array of integers (ids, labels) written as `Int32`; see [`DataArray::new`].
    pub fn int32(name: impl Into<String>, components: usize, values: &[i32]) -> Self {
        DataArray {
            value_type: ValueType::Int32,
            ..DataArray::new(name, components, values.iter().map(|&v| v as f64).collect())
        }
    }

    /// The `components` values of tuple `i`.
    ///
    /// # Panics
    /// If `i >= self.len()`.
    pub fn tuple(&self, i: usize) -> &[f64] {
        &self.values[i * self.components..(i + 1) * self.components]
    }

    /// Number of tuples (`values.len() / components`; 0 when `components` is 0).
    pub fn len(&self) -> usize {
        self.values.len().checked_div(self.components).unwrap_or(0)
    }

    /// Whether the array holds no tuples.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// `"point 5 has a non-finite coordinate"` for the first point with a NaN or infinite coordinate.
pub(crate) fn check_finite_points(points: &[[f64; 3]]) -> Problem<()> {
    match points.iter().position(|p| p.iter().any(|c| !c.is_finite())) {
        Some(i) => Err(format!("point {i} has a non-finite coordinate")),
        None => Ok(()),
    }
}

/// Every id of `what` number `index` must be below `n_points`.
pub(crate) fn check_ids(what: &str, index: usize, ids: &[usize], n_points: usize) -> Problem<()> {
    match ids.iter().find(|&&id| id >= n_points) {
        Some(id) => Err(format!(
            "{what} {index} refers to point {id}, but there are only {n_points} points"
        )),
        None => Ok(()),
    }
}

/// A polyline needs two points to be drawable in ParaView.
pub(crate) fn check_line(index: usize, ids: &[usize]) -> Problem<()> {
    if ids.len() < 2 {
        return Err(format!(
            "line {index} has {} point(s); a polyline needs at least 2",
            ids.len()
        ));
    }
    Ok(())
}

/// Lengths, component counts and name uniqueness of the `kind` ("point" or "cell") arrays,
/// which must hold `n` tuples each.
pub(crate) fn check_arrays(kind: &str, arrays: &[DataArray], n: usize) -> Problem<()> {
    for (i, a) in arrays.iter().enumerate() {
        check_array_length(kind, a, n)?;
        if arrays[..i].iter().any(|b| b.name == a.name) {
            return Err(format!("two {kind} arrays are named '{}'", a.name));
        }
    }
    Ok(())
}

/// Cell arrays hold a tuple per triangle, or per line and triangle; names are unique.
fn check_cell_arrays(arrays: &[DataArray], lines: usize, triangles: usize) -> Problem<()> {
    for a in arrays {
        if a.components > 0 && a.values.len() == a.components * (lines + triangles) {
            continue;
        }
        check_array_length("cell", a, triangles)?;
    }
    for (i, a) in arrays.iter().enumerate() {
        if arrays[..i].iter().any(|b| b.name == a.name) {
            return Err(format!("two cell arrays are named '{}'", a.name));
        }
    }
    Ok(())
}

/// `"point array 'f' has 300 values, expected 3 × 121"` unless `a` holds exactly `n` tuples.
pub(crate) fn check_array_length(kind: &str, a: &DataArray, n: usize) -> Problem<()> {
    if a.components == 0 {
        return Err(format!("{kind} array '{}' has 0 components", a.name));
    }
    if a.values.len() != a.components * n {
        return Err(format!(
            "{kind} array '{}' has {} values, expected {} × {n}",
            a.name,
            a.values.len(),
            a.components
        ));
    }
    Ok(())
}
