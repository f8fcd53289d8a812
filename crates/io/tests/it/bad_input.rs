//! Every bad input is an `Err` whose message names the file and the problem; no panics, and a
//! failed write leaves nothing behind.

use std::path::Path;

use crate::common::{dir_entries, sample_mesh};
use bhf_io::{read_mesh, write_atomic, write_mesh, DataArray, IoError};

/// Writes `content` to `name` in a fresh directory and reads it as a mesh, expecting failure.
fn read_error(name: &str, content: &[u8]) -> IoError {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join(name);
    std::fs::write(&path, content).unwrap();
    let err = read_mesh(&path).expect_err("reading should fail");
    assert_eq!(err.path, path);
    assert!(err
        .to_string()
        .starts_with(&format!("{}: ", path.display())));
    err
}

fn assert_problem(err: &IoError, expected: &str) {
    assert!(
        err.problem.contains(expected),
        "expected the problem to mention {expected:?}, got {:?}",
        err.problem
    );
}

/// A legacy ASCII POLYDATA file with 4 points, the given POLYGONS block and POINT_DATA block.
fn legacy(polygons: &str, point_data: &str) -> String {
    format!(
        "# vtk DataFile Version 3.0\ntest\nASCII\nDATASET POLYDATA\nPOINTS 4 double\n\
         0 0 0 1 0 0 1 1 0 0 1 0\n{polygons}\nPOINT_DATA 4\n{point_data}\n"
    )
}

#[test]
fn missing_file() {
    let path = Path::new("/nonexistent-dir-bhf/mesh.vtp");
    let err = read_mesh(path).unwrap_err();
    assert_eq!(err.path, path);
    assert_problem(&err, "cannot read the file");
    assert_problem(&err, "No such file");
}

#[test]
fn unknown_or_missing_extension() {
    let err = read_error("mesh.obj", b"v 0 0 0\n");
    assert_problem(
        &err,
        "unknown file extension '.obj'; expected .vtk, .vtp or .vtu",
    );
    let err = read_error("mesh", b"");
    assert_problem(&err, "no extension");
    let err = write_mesh(Path::new("out.stl"), &sample_mesh()).unwrap_err();
    assert_problem(&err, "it must end in .vtp, .vtk or .gii");
}

#[test]
fn truncated_files_are_errors() {
    for name in ["cut.vtp", "cut.vtk"] {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join(name);
        write_mesh(&path, &sample_mesh()).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        for cut in [bytes.len() / 2, bytes.len() / 3, bytes.len() - 40, 200] {
            let err = read_error(name, &bytes[..cut]);
            assert_problem(&err, "truncated");
        }
    }
}

#[test]
fn garbage_is_an_error() {
    assert_problem(
        &read_error("x.vtk", b"hello\nworld\n"),
        "not a legacy VTK file",
    );
    assert_problem(&read_error("x.vtp", b"<html></html>"), "not a VTK XML file");
    let mut noise: Vec<u8> = (0..5000u32)
        .map(|i| (i.wrapping_mul(2654435761) >> 13) as u8)
        .collect();
    noise.splice(0..0, b"<VTKFile type=\"PolyData\">".iter().copied());
    assert_problem(&read_error("x.vtp", &noise), "truncated or corrupt");
}

#[test]
fn a_piece_without_points_is_named_as_such() {
    // vtkio would unwrap the missing <Points> and panic.
    let vtp = r#"<VTKFile type="PolyData" version="1.0" byte_order="LittleEndian">
<PolyData><Piece NumberOfPoints="0" NumberOfPolys="0"></Piece></PolyData></VTKFile>"#;
    let err = read_error("nopoints.vtp", vtp.as_bytes());
    assert_problem(&err, "the <Piece> has no <Points> element");
}

#[test]
fn string_arrays_are_skipped_and_numbers_kept() {
    let vtp = r#"<VTKFile type="PolyData" version="1.0" byte_order="LittleEndian">
<PolyData><Piece NumberOfPoints="3" NumberOfPolys="1">
<PointData><DataArray type="String" Name="label" format="ascii">97 0 98 0 99 0</DataArray>
<DataArray type="Float64" Name="g" format="ascii">1 2 3</DataArray></PointData>
<Points><DataArray type="Float64" NumberOfComponents="3" format="ascii">0 0 0 1 0 0 0 1 0</DataArray></Points>
<Polys><DataArray type="Int32" Name="connectivity" format="ascii">0 1 2</DataArray>
<DataArray type="Int32" Name="offsets" format="ascii">3</DataArray></Polys>
</Piece></PolyData></VTKFile>"#;
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("labels.vtp");
    std::fs::write(&path, vtp).unwrap();
    let mesh = read_mesh(&path).unwrap();
    assert_eq!(mesh.point_array("g").unwrap().values, [1.0, 2.0, 3.0]);
    assert!(mesh.point_array("label").is_none());
}

#[test]
fn huge_field_counts_are_refused_not_allocated() {
    let cases = [
        (
            "f 4294967295 4 double",
            "17179869180 values announced, but only",
        ),
        (
            "mu 2147483647 4 double",
            "8589934588 values announced, but only",
        ),
        (
            "f 3 4294967295 double",
            "has 4294967295 tuples, but the section has 4",
        ),
    ];
    for (field, expect) in cases {
        let text = legacy(
            "POLYGONS 1 4\n3 0 1 2",
            &format!("FIELD FieldData 1\n{field}\n0 1 2"),
        );
        let err = read_error("huge_field.vtk", text.as_bytes());
        assert_problem(&err, expect);
    }
}

#[test]
fn control_characters_in_a_file_are_escaped_in_the_message() {
    let text = legacy("POLYGONS 1 4\n3 0 1 2", "").replace("POLYGONS", "POLY\x1b[31mGONS");
    let err = read_error("escape.vtk", text.as_bytes());
    assert!(!err.problem.contains('\x1b'), "{:?}", err.problem);
    assert_problem(&err, "\\x1b");
}

#[test]
fn a_quad_is_rejected_with_its_cell_number() {
    let text = legacy("POLYGONS 2 9\n3 0 1 2\n4 0 1 2 3", "");
    let err = read_error("quad.vtk", text.as_bytes());
    assert_problem(
        &err,
        "cell 1 is a quad (4 points); only triangles are supported",
    );
    let text = legacy("POLYGONS 1 6\n5 0 1 2 3 0", "");
    assert_problem(
        &read_error("penta.vtk", text.as_bytes()),
        "cell 0 is a polygon with 5 point(s)",
    );
}

#[test]
fn a_volume_cell_in_an_unstructured_grid_is_rejected() {
    let text = "# vtk DataFile Version 4.2\nug\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 4 float\n\
                0 0 0 1 0 0 0 1 0 0 0 1\nCELLS 2 9\n3 0 1 2\n4 0 1 2 3\nCELL_TYPES 2\n5\n10\n";
    let err = read_error("tet.vtk", text.as_bytes());
    assert_problem(
        &err,
        "cell 1 is a Tetra (VTK cell type 10, 4 points); only triangles are supported",
    );
}

#[test]
fn point_ids_out_of_range() {
    let text = legacy("POLYGONS 2 8\n3 0 1 2\n3 0 2 9", "");
    let err = read_error("ids.vtk", text.as_bytes());
    assert_problem(
        &err,
        "cell 1 refers to point 9, but there are only 4 points",
    );
}

#[test]
fn inconsistent_cell_counts() {
    let text = legacy("POLYGONS 3 8\n3 0 1 2\n3 0 2 3", "");
    assert_problem(
        &read_error("count.vtk", text.as_bytes()),
        "POLYGONS: the header announces 3 cells, but the list holds 2",
    );
    let text = legacy("POLYGONS 2 8\n3 0 1 2\n5 0 2 3", "");
    assert_problem(
        &read_error("size.vtk", text.as_bytes()),
        "cell 1 says it has 5 points, but only 3 numbers follow",
    );
}

#[test]
fn a_non_finite_coordinate() {
    let vtp = r#"<VTKFile type="PolyData" version="1.0" byte_order="LittleEndian">
<PolyData><Piece NumberOfPoints="3" NumberOfPolys="1">
<Points><DataArray type="Float64" NumberOfComponents="3" format="ascii">0 0 0 1 0 0 0 NaN 0</DataArray></Points>
<Polys><DataArray type="Int32" Name="connectivity" format="ascii">0 1 2</DataArray>
<DataArray type="Int32" Name="offsets" format="ascii">3</DataArray></Polys>
</Piece></PolyData></VTKFile>"#;
    assert_problem(
        &read_error("nan.vtp", vtp.as_bytes()),
        "point 2 has a non-finite coordinate",
    );
    let inf = vtp.replace("0 NaN 0", "0 1 inf");
    assert_problem(
        &read_error("inf.vtp", inf.as_bytes()),
        "point 2 has a non-finite coordinate",
    );
}

#[test]
fn array_length_mismatch_in_legacy_field_data() {
    let text = legacy(
        "POLYGONS 1 4\n3 0 1 2",
        "FIELD FieldData 1\nf 3 5 double\n0 1 2 3 4 5 6 7 8 9 10 11 12 13 14",
    );
    let err = read_error("field.vtk", text.as_bytes());
    assert_problem(&err, "array 'f' has 5 tuples, but the section has 4");
}

#[test]
fn array_length_mismatch_in_xml_is_reported_not_dropped() {
    let vtp = |point_values: &str, cell_values: &str| {
        format!(
            r#"<VTKFile type="PolyData" version="1.0" byte_order="LittleEndian">
<PolyData><Piece NumberOfPoints="3" NumberOfPolys="1">
<PointData><DataArray type="Float64" Name="g" format="ascii">{point_values}</DataArray></PointData>
<CellData><DataArray type="Float32" Name="c" NumberOfComponents="2" format="ascii">{cell_values}</DataArray></CellData>
<Points><DataArray type="Float64" NumberOfComponents="3" format="ascii">0 0 0 1 0 0 0 1 0</DataArray></Points>
<Polys><DataArray type="Int32" Name="connectivity" format="ascii">0 1 2</DataArray>
<DataArray type="Int32" Name="offsets" format="ascii">3</DataArray></Polys>
</Piece></PolyData></VTKFile>"#
        )
    };
    let dir = tempfile::tempdir().unwrap();
    let good = dir.path().join("good.vtp");
    std::fs::write(&good, vtp("1 2 3", "4 5")).unwrap();
    let mesh = read_mesh(&good).unwrap();
    assert_eq!(mesh.point_array("g").unwrap().values, vec![1.0, 2.0, 3.0]);
    assert_eq!(mesh.cell_array("c").unwrap().values, vec![4.0, 5.0]);
    let err = read_error("p.vtp", vtp("1 2 3 4 5", "4 5").as_bytes());
    assert_problem(&err, "point array 'g' has 5 values, expected 1 × 3");
    let err = read_error("c.vtp", vtp("1 2 3", "4 5 6").as_bytes());
    assert_problem(&err, "cell array 'c' has 3 values, expected 2 × 1");
}

#[test]
fn array_length_mismatch_in_xml_binary() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("m.vtp");
    write_mesh(&path, &sample_mesh()).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    // Swap the data of point array 'f' (12 values) for that of 'uv' (24 values).
    let data_of = |name: &str| {
        let tag = format!("Name=\"{name}\"");
        let start = text.find(&tag).unwrap();
        let open = start + text[start..].find('>').unwrap() + 1;
        let close = open + text[open..].find('<').unwrap();
        (open, close)
    };
    let (f0, f1) = data_of("f");
    let (u0, u1) = data_of("uv");
    let broken = format!("{}{}{}", &text[..f0], &text[u0..u1], &text[f1..]);
    let err = read_error("m.vtp", broken.as_bytes());
    assert_problem(&err, "point array 'f' has 24 values, expected 1 × 12");
}

#[test]
fn legacy_version_5_cells_are_read_from_offsets_and_connectivity() {
    let text = "# vtk DataFile Version 5.1\nx\nASCII\nDATASET POLYDATA\nPOINTS 4 float\n0 0 0 1 0 0 0 1 0 1 1 0\n\
                POLYGONS 3 6\nOFFSETS vtktypeint64\n0 3 6\nCONNECTIVITY vtktypeint64\n0 1 2 1 3 2\n";
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("v5.vtk");
    std::fs::write(&path, text).unwrap();
    assert_eq!(read_mesh(&path).unwrap().triangles, [[0, 1, 2], [1, 3, 2]]);
    let bad = text.replace("0 3 6", "1 3 6");
    assert_problem(
        &read_error("v5.vtk", bad.as_bytes()),
        "the first offset is 1",
    );
    let past = text.replace("0 3 6", "0 3 7");
    assert_problem(
        &read_error("v5.vtk", past.as_bytes()),
        "past the 6 connectivity",
    );
}

#[test]
fn absurd_counts_are_refused_before_allocating() {
    let text = "# vtk DataFile Version 4.2\nx\nBINARY\nDATASET POLYDATA\nPOINTS 4000000000 double\n\0\0\0\n";
    let err = read_error("huge.vtk", text.as_bytes());
    assert_problem(&err, "POINTS");
    assert_problem(
        &err,
        "12000000000 values of type double announced, but only 4 bytes are left",
    );
}

#[test]
fn extension_must_match_the_xml_data_set() {
    let dir = tempfile::tempdir().unwrap();
    let vtp = dir.path().join("m.vtp");
    write_mesh(&vtp, &sample_mesh()).unwrap();
    let as_vtu = std::fs::read(&vtp).unwrap();
    let err = read_error("m.vtu", &as_vtu);
    assert_problem(&err, "does not match its extension");
}

/// Each invalid mesh is refused with the given message, and no file (not even a temporary
/// one) is left in the directory; an existing file at the path keeps its content.
#[test]
fn invalid_meshes_are_not_written() {
    type Break = fn(&mut bhf_io::MeshData);
    let cases: [(Break, &str); 9] = [
        (
            |m| m.triangles[3][1] = 99,
            "triangle 3 refers to point 99, but there are only 12 points",
        ),
        (
            |m| m.lines[1].push(12),
            "line 1 refers to point 12, but there are only 12 points",
        ),
        (
            |m| m.lines[0].truncate(1),
            "line 0 has 1 point(s); a polyline needs at least 2",
        ),
        (
            |m| m.points[5][2] = f64::NAN,
            "point 5 has a non-finite coordinate",
        ),
        (
            |m| m.point_data[2].values.pop().map(drop).unwrap_or(()),
            "point array 'grad' has 35 values, expected 3 × 12",
        ),
        (
            |m| m.cell_data[0].values.push(1.0),
            "cell array 'area' has 13 values, expected 1 × 12",
        ),
        (
            |m| m.tcoords = Some("nope".into()),
            "tcoords names point array 'nope', which does not exist",
        ),
        (
            |m| m.tcoords = Some("f".into()),
            "which has 1 components; texture coordinates need 2 or 3",
        ),
        (
            |m| m.cell_data.push(DataArray::new("mu", 1, vec![0.0; 12])),
            "two cell arrays are named 'mu'",
        ),
    ];
    for (break_it, message) in cases {
        let mut mesh = sample_mesh();
        break_it(&mut mesh);
        for name in ["bad.vtp", "bad.vtk"] {
            let dir = tempfile::tempdir().unwrap();
            let fresh = dir.path().join(name);
            let err = write_mesh(&fresh, &mesh).unwrap_err();
            assert_eq!(err.path, fresh);
            assert_problem(&err, message);
            assert!(
                dir_entries(dir.path()).is_empty(),
                "{name}: nothing is left behind"
            );
            let existing = dir.path().join(format!("old-{name}"));
            std::fs::write(&existing, "keep me").unwrap();
            assert!(write_mesh(&existing, &mesh).is_err());
            assert_eq!(std::fs::read_to_string(&existing).unwrap(), "keep me");
            assert_eq!(dir_entries(dir.path()), vec![format!("old-{name}")]);
        }
    }
}

#[test]
fn legacy_names_must_be_single_words() {
    let mut mesh = sample_mesh();
    mesh.point_data[0].name = "two words".into();
    let dir = tempfile::tempdir().unwrap();
    let err = write_mesh(&dir.path().join("m.vtk"), &mesh).unwrap_err();
    assert_problem(
        &err,
        "point array 'two words' cannot be named in a legacy .vtk file",
    );
    assert!(dir_entries(dir.path()).is_empty());
    assert!(write_mesh(&dir.path().join("m.vtp"), &mesh).is_ok());
}

#[test]
fn vtu_is_not_written() {
    let dir = tempfile::tempdir().unwrap();
    let err = write_mesh(&dir.path().join("m.vtu"), &sample_mesh()).unwrap_err();
    assert_problem(&err, "writing .vtu is not supported");
    assert!(dir_entries(dir.path()).is_empty());
}

#[test]
fn failed_atomic_writes_leave_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("no-such-dir").join("x.json");
    let err = write_atomic(&missing, b"{}").unwrap_err();
    assert_problem(&err, "does not exist");
    // A directory in the way: the rename fails after the temporary file was written.
    let blocked = dir.path().join("blocked.png");
    std::fs::create_dir(&blocked).unwrap();
    std::fs::write(blocked.join("inside"), "x").unwrap();
    let err = write_atomic(&blocked, b"png bytes").unwrap_err();
    assert_problem(&err, "cannot move the finished file into place");
    assert_eq!(dir_entries(dir.path()), vec!["blocked.png".to_string()]);
}

#[test]
fn atomic_write_writes_and_replaces() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("summary.json");
    write_atomic(&path, b"{\"a\": 1}").unwrap();
    write_atomic(&path, b"{\"a\": 2}").unwrap();
    assert_eq!(std::fs::read(&path).unwrap(), b"{\"a\": 2}");
    assert_eq!(dir_entries(dir.path()), vec!["summary.json".to_string()]);
    // A path that names no file at all.
    let err = write_atomic(Path::new(""), b"x").unwrap_err();
    assert_problem(&err, "does not name a file");
}
