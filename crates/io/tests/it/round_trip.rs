//! Writing then reading gives back the same mesh, bit for bit, in both written formats.

use crate::common::{assert_bit_identical, dir_entries, sample_mesh};
use bhf_io::{read_mesh, write_mesh, DataArray, MeshData};

fn round_trip(mesh: &MeshData, file_name: &str) -> MeshData {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join(file_name);
    write_mesh(&path, mesh).unwrap();
    assert_eq!(
        dir_entries(dir.path()),
        vec![file_name.to_string()],
        "only the file is left"
    );
    read_mesh(&path).unwrap()
}

#[test]
fn vtp_round_trip_is_bit_identical() {
    let mesh = sample_mesh();
    assert_bit_identical(&round_trip(&mesh, "mesh.vtp"), &mesh);
}

#[test]
fn legacy_vtk_round_trip_is_bit_identical() {
    let mesh = sample_mesh();
    assert_bit_identical(&round_trip(&mesh, "mesh.vtk"), &mesh);
}

#[test]
fn round_trip_without_lines_or_tcoords() {
    let mut mesh = sample_mesh();
    mesh.lines.clear();
    mesh.tcoords = None;
    for name in ["a.vtp", "b.vtk"] {
        assert_bit_identical(&round_trip(&mesh, name), &mesh);
    }
}

#[test]
fn round_trip_of_lines_only_and_of_an_empty_mesh() {
    let mut lines_only = sample_mesh();
    lines_only.triangles.clear();
    lines_only.cell_data.clear();
    let empty = MeshData::default();
    for name in ["a.vtp", "b.vtk"] {
        assert_bit_identical(&round_trip(&lines_only, name), &lines_only);
        assert_bit_identical(&round_trip(&empty, name), &empty);
    }
}

#[test]
fn vtp_keeps_names_with_spaces_and_xml_characters() {
    let mut mesh = sample_mesh();
    mesh.point_data[0].name = "Beltrami |mu| <&\"'>".into();
    mesh.cell_data[1].name = "mu (re, im)".into();
    assert_bit_identical(&round_trip(&mesh, "names.vtp"), &mesh);
}

#[test]
fn non_finite_data_values_survive() {
    let mut mesh = sample_mesh();
    mesh.point_data[0].values[3] = f64::NAN;
    mesh.cell_data[0].values[1] = f64::INFINITY;
    mesh.cell_data[0].values[2] = f64::NEG_INFINITY;
    for name in ["a.vtp", "b.vtk"] {
        assert_bit_identical(&round_trip(&mesh, name), &mesh);
    }
}

#[test]
fn writing_replaces_an_existing_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("m.vtp");
    std::fs::write(&path, "old content").unwrap();
    let mesh = sample_mesh();
    write_mesh(&path, &mesh).unwrap();
    assert_bit_identical(&read_mesh(&path).unwrap(), &mesh);
    assert_eq!(dir_entries(dir.path()), vec!["m.vtp".to_string()]);
}

#[test]
fn data_array_accessors() {
    let a = DataArray::new("v", 3, vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
    assert_eq!(a.len(), 2);
    assert!(!a.is_empty());
    assert_eq!(a.tuple(1), &[4.0, 5.0, 6.0]);
    let mesh = sample_mesh();
    assert_eq!(mesh.point_array("grad").unwrap().components, 3);
    assert_eq!(mesh.cell_array("mu").unwrap().len(), mesh.triangles.len());
    assert!(mesh.point_array("mu").is_none());
    assert!(mesh.cell_array("f").is_none());
}
