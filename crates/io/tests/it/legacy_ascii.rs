//! Hand-written ASCII legacy files, as other tools and people write them.

use bhf_io::read_mesh;

fn read_text(name: &str, text: &str) -> bhf_io::MeshData {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join(name);
    std::fs::write(&path, text).unwrap();
    read_mesh(&path).unwrap()
}

/// POLYGONS after LINES, so the cell data covers the line first; point SCALARS with a lookup
/// table line, a second SCALARS without one, integer and float types, a FIELD in both
/// sections, TEXTURE_COORDINATES, and CELL_DATA before POINT_DATA.
const SQUARE: &str = "# vtk DataFile Version 3.0
a square in two triangles, with a diagonal line
ASCII
DATASET POLYDATA
POINTS 4 float
0 0 0  1 0 0
1 1 0  0 1 0
LINES 1 3
2 0 2
POLYGONS 2 8
3 0 1 2
3 0 2 3
CELL_DATA 3
SCALARS id int 1
LOOKUP_TABLE default
-1 10 20
FIELD extra 1
mu 2 3 double
0 0 0.25 -0.5 1e-3 2E+2
POINT_DATA 4
SCALARS height double
LOOKUP_TABLE default
0.5 -1.5 2.25 3
SCALARS flags unsigned_char 1
0 1 0 1
TEXTURE_COORDINATES uv 2 float
0 0 1 0 1 1 0 1
FIELD FieldData 2
temperature 1 4 float
300 301.5 302 303
velocity 3 4 double
1 0 0 0 1 0 0 0 1 1 1 1
";

#[test]
fn reads_polygons_scalars_and_fields() {
    let mesh = read_text("square.vtk", SQUARE);
    assert_eq!(
        mesh.points,
        vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0]
        ]
    );
    assert_eq!(mesh.triangles, vec![[0, 1, 2], [0, 2, 3]]);
    assert_eq!(mesh.lines, vec![vec![0, 2]]);
    assert_eq!(mesh.tcoords.as_deref(), Some("uv"));

    let point = |name: &str| {
        let a = mesh
            .point_array(name)
            .unwrap_or_else(|| panic!("point array {name}"));
        (a.components, a.values.clone())
    };
    assert_eq!(point("height"), (1, vec![0.5, -1.5, 2.25, 3.0]));
    assert_eq!(point("flags"), (1, vec![0.0, 1.0, 0.0, 1.0]));
    assert_eq!(
        point("uv"),
        (2, vec![0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0, 1.0])
    );
    assert_eq!(point("temperature"), (1, vec![300.0, 301.5, 302.0, 303.0]));
    assert_eq!(point("velocity").1[9..], [1.0, 1.0, 1.0]);
    assert_eq!(mesh.point_data.len(), 5);

    // Three cells in the file (the line, then two triangles); the mesh keeps the triangles'.
    let id = mesh.cell_array("id").unwrap();
    assert_eq!((id.components, id.values.clone()), (1, vec![10.0, 20.0]));
    let mu = mesh.cell_array("mu").unwrap();
    assert_eq!(
        (mu.components, mu.values.clone()),
        (2, vec![0.25, -0.5, 1e-3, 200.0])
    );
    assert_eq!(mesh.cell_data.len(), 2);
}

#[test]
fn vertices_are_ignored_and_strips_split() {
    let text = "# vtk DataFile Version 2.0
strip
ASCII
DATASET POLYDATA
POINTS 5 double
0 0 0 1 0 0 0 1 0 1 1 0 2 1 0
VERTICES 1 2
1 4
TRIANGLE_STRIPS 1 6
5 0 1 2 3 4
CELL_DATA 2
SCALARS s double 1
LOOKUP_TABLE default
-1 7
";
    let mesh = read_text("strip.vtk", text);
    // Every other strip triangle is flipped so all keep the strip's orientation.
    assert_eq!(mesh.triangles, vec![[0, 1, 2], [2, 1, 3], [2, 3, 4]]);
    assert!(mesh.lines.is_empty());
    assert_eq!(mesh.cell_array("s").unwrap().values, vec![7.0, 7.0, 7.0]);
}

#[test]
fn unstructured_grid_with_triangles_and_a_polyline() {
    let text = "# vtk DataFile Version 4.2
ug
ASCII
DATASET UNSTRUCTURED_GRID
POINTS 4 float
0 0 0 1 0 0 1 1 0 0 1 0
CELLS 4 15
3 0 1 2
4 0 1 2 3
1 3
3 0 2 3
CELL_TYPES 4
5
4
1
7
CELL_DATA 4
SCALARS c float 1
LOOKUP_TABLE default
1 2 3 4
";
    let mesh = read_text("ug.vtk", text);
    assert_eq!(mesh.triangles, vec![[0, 1, 2], [0, 2, 3]]);
    assert_eq!(mesh.lines, vec![vec![0, 1, 2, 3]]);
    assert_eq!(mesh.cell_array("c").unwrap().values, vec![1.0, 4.0]);
}

#[test]
fn dataset_field_data_before_the_points_is_skipped() {
    let text = SQUARE.replace(
        "DATASET POLYDATA\n",
        "DATASET POLYDATA\nFIELD FieldData 2\nTIME 1 1 double\n2.5\nCYCLE 1 1 int\n7\n",
    );
    let with_field = read_text("timed.vtk", &text);
    assert_eq!(with_field, read_text("plain.vtk", SQUARE));
}
