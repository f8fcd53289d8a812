//! inspect_file on VTK files (the VTK-made fixtures): format, encoding, counts and the stored
//! type of every array; and FileInfo as JSON.

use std::path::PathBuf;

use bhf_io::{inspect_file, ArrayInfo, FileInfo};

fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(name)
}

fn array(
    name: &str,
    association: &str,
    data_type: &str,
    components: usize,
    tuples: usize,
) -> ArrayInfo {
    ArrayInfo {
        name: name.into(),
        association: association.into(),
        data_type: data_type.into(),
        components,
        tuples,
    }
}

#[test]
fn vtk_xml_files() {
    let cases = [
        ("vtk_ascii.vtp", "ascii"),
        ("vtk_inline_binary.vtp", "base64"),
        ("vtk_inline_zlib.vtp", "base64, zlib"),
        ("vtk_appended_raw.vtp", "appended raw"),
        ("vtk_appended_raw_zlib.vtp", "appended raw, zlib"),
        ("vtk_appended_base64_zlib.vtp", "appended base64, zlib"),
    ];
    let arrays = vec![
        array("f", "point", "Float64", 1, 6),
        array("uv", "point", "Float32", 2, 6),
        array("vec", "point", "Float64", 3, 6),
        array("id", "point", "Int32", 1, 6),
        array("g", "cell", "Float64", 1, 4),
        array("tag", "cell", "Int32", 1, 4),
    ];
    for (file, encoding) in cases {
        let info = inspect_file(&fixture(file)).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(
            info,
            FileInfo {
                format: "VTK XML PolyData".into(),
                encoding: encoding.into(),
                vertices: Some(6),
                faces: Some(4),
                arrays: arrays.clone(),
            },
            "{file}"
        );
    }
    let info = inspect_file(&fixture("vtk_appended_raw_zlib.vtu")).unwrap();
    assert_eq!(info.format, "VTK XML UnstructuredGrid");
    assert_eq!(info.encoding, "appended raw, zlib");
    assert_eq!((info.vertices, info.faces), (Some(6), Some(4)));
    for a in &arrays {
        assert!(info.arrays.contains(a), "{a:?} in {:?}", info.arrays);
    }
}

#[test]
fn legacy_vtk_files() {
    for (file, encoding) in [
        ("vtk_legacy42_ascii.vtk", "ascii"),
        ("vtk_legacy42_binary.vtk", "binary"),
    ] {
        let info = inspect_file(&fixture(file)).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(info.format, "VTK legacy POLYDATA", "{file}");
        assert_eq!(info.encoding, encoding, "{file}");
        assert_eq!((info.vertices, info.faces), (Some(6), Some(4)));
        let types: Vec<(&str, &str, &str)> = info
            .arrays
            .iter()
            .map(|a| {
                (
                    a.association.as_str(),
                    a.name.as_str(),
                    a.data_type.as_str(),
                )
            })
            .collect();
        for expected in [
            ("point", "uv", "float"),
            ("point", "f", "double"),
            ("point", "id", "int"),
            ("cell", "g", "double"),
            ("cell", "tag", "int"),
        ] {
            assert!(
                types.contains(&expected),
                "{file}: {expected:?} not in {types:?}"
            );
        }
    }
}

#[test]
fn file_info_serializes_to_json() {
    let info = FileInfo {
        format: "FreeSurfer curv".into(),
        encoding: "binary, big-endian".into(),
        vertices: Some(3),
        faces: None,
        arrays: vec![array("lh.sulc", "point", "float32", 1, 3)],
    };
    assert_eq!(
        serde_json::to_string(&info).unwrap(),
        r#"{"format":"FreeSurfer curv","encoding":"binary, big-endian","vertices":3,"faces":null,"arrays":[{"name":"lh.sulc","association":"point","data_type":"float32","components":1,"tuples":3}]}"#
    );
}
