//! Int32 arrays, a cell array over lines and string field data, as the main job's
//! `landmarks.vtp` has them: what the file holds, and what this crate reads back.

use bhf_io::{read_mesh, write_mesh, write_mesh_with_field_data, DataArray, MeshData, StringArray};

fn two_curves() -> MeshData {
    MeshData {
        points: (0..5).map(|i| [i as f64, 0.5 * i as f64, 0.0]).collect(),
        lines: vec![vec![0, 1, 2], vec![3, 4]],
        point_data: vec![DataArray::int32("is_target", 1, &[0, 0, 0, 1, 1])],
        cell_data: vec![DataArray::int32("curve_id", 1, &[0, 1])],
        ..Default::default()
    }
}

fn names() -> Vec<StringArray> {
    vec![StringArray {
        name: "curve_names".into(),
        values: vec!["central".into(), "a & <b>".into()],
    }]
}

#[test]
fn int32_arrays_and_field_strings_are_written_as_vtk_types() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("curves.vtp");
    write_mesh_with_field_data(&path, &two_curves(), &names()).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.contains("type=\"Int32\" Name=\"curve_id\""), "{text}");
    assert!(text.contains("type=\"Int32\" Name=\"is_target\""), "{text}");
    let field = &text[text.find("<FieldData>").unwrap()..text.find("</FieldData>").unwrap()];
    assert!(field.contains("type=\"String\" Name=\"curve_names\" NumberOfTuples=\"2\""));
    // "central\0a & <b>\0" byte by byte.
    let codes: Vec<String> = "central\0a & <b>\0"
        .bytes()
        .map(|b| b.to_string())
        .collect();
    assert!(field.contains(&codes.join(" ")), "{field}");
    assert!(text.find("<FieldData>") < text.find("<Piece"));
    // Read back: the lines' own cell values, as f64.
    let back = read_mesh(&path).unwrap();
    assert_eq!(back.lines, two_curves().lines);
    assert_eq!(
        back.point_array("is_target").unwrap().values,
        [0.0, 0.0, 0.0, 1.0, 1.0]
    );
}

#[test]
fn int32_arrays_refuse_fractions_and_legacy_files_refuse_strings() {
    let dir = tempfile::tempdir().unwrap();
    let mut mesh = two_curves();
    mesh.cell_data[0].values[1] = 0.5;
    let err = write_mesh(&dir.path().join("a.vtp"), &mesh)
        .unwrap_err()
        .to_string();
    assert!(err.contains("'curve_id' is Int32 but holds 0.5"), "{err}");
    let path = dir.path().join("a.vtk");
    let err = write_mesh_with_field_data(&path, &two_curves(), &names()).unwrap_err();
    assert!(err.to_string().contains(".vtp files only"), "{err}");
    assert!(!path.exists());
    // A cell array of neither the triangles' nor all cells' length is refused.
    let mut mesh = two_curves();
    mesh.cell_data[0] = DataArray::int32("curve_id", 1, &[0, 1, 2]);
    assert!(write_mesh(&dir.path().join("b.vtp"), &mesh).is_err());
}

#[test]
fn int32_arrays_round_trip_through_legacy_files_too() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("curves.vtk");
    write_mesh(&path, &two_curves()).unwrap();
    let back = read_mesh(&path).unwrap();
    assert_eq!(
        back.point_array("is_target").unwrap().values,
        [0.0, 0.0, 0.0, 1.0, 1.0]
    );
    let bytes = std::fs::read(&path).unwrap();
    let text = String::from_utf8_lossy(&bytes);
    assert!(text.contains("SCALARS is_target int"), "{text}");
}
