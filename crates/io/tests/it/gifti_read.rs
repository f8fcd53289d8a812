//! GIFTI reading against files written by hand in the test: all three encodings, both byte
//! orders, row- and column-major, every supported data type, label and functional files.

use std::path::{Path, PathBuf};

use crate::gifti_util::{document, gzip, pointset, square, triangle, Array, Enc};
use bhf_io::{inspect_file, read_surface, read_vertex_data, ArrayInfo};

fn write(dir: &Path, name: &str, content: &[u8]) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, content).unwrap();
    path
}

#[test]
fn surface_in_every_encoding_byte_order_and_layout() {
    let dir = tempfile::tempdir().unwrap();
    let (points, triangles) = square();
    let thickness = vec![2.5, 3.25, -0.0, 1e-3, 4.0];
    let uv: Vec<f64> = (0..10).map(|k| k as f64 / 8.0 - 0.5).collect();
    for enc in Enc::ALL {
        for big_endian in [false, true] {
            for column_major in [false, true] {
                let arrays = [
                    pointset(&points).encoded(enc, big_endian, column_major),
                    triangle(&triangles).encoded(enc, big_endian, column_major),
                    Array::new(
                        "NIFTI_INTENT_SHAPE",
                        "NIFTI_TYPE_FLOAT64",
                        &[5],
                        thickness.clone(),
                    )
                    .named("thickness")
                    .encoded(enc, big_endian, column_major),
                    Array::new(
                        "NIFTI_INTENT_VECTOR",
                        "NIFTI_TYPE_FLOAT32",
                        &[5, 2],
                        uv.clone(),
                    )
                    .named("uv")
                    .encoded(enc, big_endian, column_major),
                ];
                let xml = document(&arrays.map(|a| a.xml()), "");
                let name = format!("{}_{big_endian}_{column_major}.surf.gii", enc.name());
                let path = write(dir.path(), &name, xml.as_bytes());
                let mesh = read_surface(&path).unwrap_or_else(|e| panic!("{e}"));
                assert_eq!(mesh.points, points, "{name}");
                assert_eq!(mesh.triangles, triangles, "{name}");
                assert_eq!(mesh.point_data.len(), 2, "{name}");
                let t = mesh.point_array("thickness").unwrap();
                assert_eq!((t.components, &t.values), (1, &thickness), "{name}");
                assert!(t.values[2].is_sign_negative(), "{name}: -0.0 kept");
                let a = mesh.point_array("uv").unwrap();
                assert_eq!((a.components, &a.values), (2, &uv), "{name}");
                assert!(mesh.cell_data.is_empty() && mesh.lines.is_empty());

                let info = inspect_file(&path).unwrap();
                assert_eq!(info.format, "GIFTI");
                assert_eq!(info.encoding, enc.name());
                assert_eq!((info.vertices, info.faces), (Some(5), Some(4)));
                assert_eq!(
                    info.arrays,
                    vec![
                        ArrayInfo {
                            name: "thickness".into(),
                            association: "point".into(),
                            data_type: "NIFTI_TYPE_FLOAT64".into(),
                            components: 1,
                            tuples: 5
                        },
                        ArrayInfo {
                            name: "uv".into(),
                            association: "point".into(),
                            data_type: "NIFTI_TYPE_FLOAT32".into(),
                            components: 2,
                            tuples: 5
                        },
                    ]
                );
            }
        }
    }
}

#[test]
fn every_data_type_reads_exactly() {
    let dir = tempfile::tempdir().unwrap();
    let cases: [(&str, Vec<f64>); 10] = [
        ("NIFTI_TYPE_UINT8", vec![0.0, 1.0, 127.0, 200.0, 255.0]),
        ("NIFTI_TYPE_INT8", vec![-128.0, -1.0, 0.0, 5.0, 127.0]),
        (
            "NIFTI_TYPE_INT16",
            vec![-32768.0, -2.0, 0.0, 300.0, 32767.0],
        ),
        ("NIFTI_TYPE_UINT16", vec![0.0, 1.0, 256.0, 4096.0, 65535.0]),
        (
            "NIFTI_TYPE_INT32",
            vec![-2147483648.0, -7.0, 0.0, 65536.0, 2147483647.0],
        ),
        (
            "NIFTI_TYPE_UINT32",
            vec![0.0, 3.0, 65537.0, 1e9, 4294967295.0],
        ),
        ("NIFTI_TYPE_INT64", vec![-9e15, -1.0, 0.0, 1.0, 9e15]),
        ("NIFTI_TYPE_UINT64", vec![0.0, 1.0, 2.0, 4e15, 1.8e19]),
        (
            "NIFTI_TYPE_FLOAT32",
            vec![-1.5, 0.1f32 as f64, 3.0e38f32 as f64, 1e-40f32 as f64, 7.0],
        ),
        (
            "NIFTI_TYPE_FLOAT64",
            vec![-1e300, 0.1, std::f64::consts::PI, 5e-324, 7.0],
        ),
    ];
    for (data_type, values) in cases {
        for enc in Enc::ALL {
            for big_endian in [false, true] {
                let array = Array::new("NIFTI_INTENT_SHAPE", data_type, &[5], values.clone())
                    .named(data_type)
                    .encoded(enc, big_endian, false);
                let xml = document(&[array.xml()], "");
                let name = format!("{data_type}_{}_{big_endian}.shape.gii", enc.name());
                let path = write(dir.path(), &name, xml.as_bytes());
                let read = read_vertex_data(&path).unwrap_or_else(|e| panic!("{e}"));
                assert_eq!(read.len(), 1);
                assert_eq!(read[0].name, data_type);
                assert_eq!(read[0].components, 1);
                assert_eq!(read[0].values, values, "{name}");
                let info = inspect_file(&path).unwrap();
                assert_eq!(info.arrays[0].data_type, data_type);
                assert_eq!((info.vertices, info.faces), (Some(5), None));
            }
        }
    }
}

#[test]
fn column_major_matrix_becomes_row_major_tuples() {
    let dir = tempfile::tempdir().unwrap();
    // 4 vertices × 3 components, tuple i = (i, 10 + i, 100 + i).
    let rows: Vec<f64> = (0..4)
        .flat_map(|i| [i as f64, 10.0 + i as f64, 100.0 + i as f64])
        .collect();
    for enc in Enc::ALL {
        let array = Array::new(
            "NIFTI_INTENT_VECTOR",
            "NIFTI_TYPE_FLOAT32",
            &[4, 3],
            rows.clone(),
        )
        .encoded(enc, true, true);
        // The stored order really is column-major: 0 1 2 3 10 11 ...
        if enc == Enc::Ascii {
            assert!(array.data_text().starts_with("0\n1\n2\n3\n10\n11"));
        }
        let path = write(
            dir.path(),
            "m.func.gii",
            document(&[array.xml()], "").as_bytes(),
        );
        let read = read_vertex_data(&path).unwrap();
        assert_eq!(
            read[0].name, "vector_0",
            "unnamed arrays are named by intent and index"
        );
        assert_eq!(read[0].components, 3);
        assert_eq!(read[0].tuple(2), &[2.0, 12.0, 102.0]);
        assert_eq!(read[0].values, rows);
    }
}

#[test]
fn label_gii_gives_label_keys() {
    let dir = tempfile::tempdir().unwrap();
    let table = "  <LabelTable>\n    <Label Key=\"0\" Red=\"1\" Green=\"1\" Blue=\"1\" Alpha=\"0\"><![CDATA[???]]></Label>\n    <Label Key=\"17\" Red=\"0.5\" Green=\"0.2\" Blue=\"0.1\" Alpha=\"1\">precentral</Label>\n    <Label Key=\"1000\" Red=\"0\" Green=\"0\" Blue=\"1\" Alpha=\"1\">medial &lt;wall&gt;</Label>\n  </LabelTable>";
    let keys = vec![0.0, 17.0, 17.0, 1000.0, 0.0];
    for enc in Enc::ALL {
        let array = Array::new("NIFTI_INTENT_LABEL", "NIFTI_TYPE_INT32", &[5], keys.clone())
            .named("aparc")
            .encoded(enc, false, false);
        let path = write(
            dir.path(),
            "lh.aparc.label.gii",
            document(&[array.xml()], table).as_bytes(),
        );
        let read = read_vertex_data(&path).unwrap();
        assert_eq!(read.len(), 1);
        assert_eq!((read[0].name.as_str(), &read[0].values), ("aparc", &keys));
        let info = inspect_file(&path).unwrap();
        assert_eq!(info.arrays[0].data_type, "NIFTI_TYPE_INT32");
        assert_eq!(info.arrays[0].association, "point");
    }
}

#[test]
fn func_gii_has_one_array_per_data_array_and_unique_names() {
    let dir = tempfile::tempdir().unwrap();
    let arrays: Vec<String> = (0..4)
        .map(|t| {
            let values: Vec<f64> = (0..6).map(|v| (t * 10 + v) as f64).collect();
            let a = Array::new(
                "NIFTI_INTENT_TIME_SERIES",
                "NIFTI_TYPE_FLOAT32",
                &[6],
                values,
            );
            // Two named alike, two unnamed.
            match t {
                0 | 1 => a.named("bold"),
                _ => a,
            }
            .encoded(Enc::GzipBase64, false, false)
            .xml()
        })
        .collect();
    let path = write(
        dir.path(),
        "run1.func.gii",
        document(&arrays, "").as_bytes(),
    );
    let read = read_vertex_data(&path).unwrap();
    let names: Vec<&str> = read.iter().map(|a| a.name.as_str()).collect();
    assert_eq!(names, ["bold", "bold_1", "time_series_2", "time_series_3"]);
    assert_eq!(read[3].values, vec![30.0, 31.0, 32.0, 33.0, 34.0, 35.0]);
    assert!(read_surface(&path)
        .unwrap_err()
        .problem
        .contains("holds no NIFTI_INTENT_POINTSET array"));
}

#[test]
fn per_triangle_array_becomes_cell_data() {
    let dir = tempfile::tempdir().unwrap();
    let (points, triangles) = square();
    let area = vec![0.25, 0.5, 0.75, 1.0];
    let arrays = [
        pointset(&points).xml(),
        triangle(&triangles).xml(),
        Array::new(
            "NIFTI_INTENT_SHAPE",
            "NIFTI_TYPE_FLOAT32",
            &[4],
            area.clone(),
        )
        .named("area")
        .xml(),
    ];
    let path = write(dir.path(), "s.surf.gii", document(&arrays, "").as_bytes());
    let mesh = read_surface(&path).unwrap();
    assert!(mesh.point_data.is_empty());
    assert_eq!(mesh.cell_array("area").unwrap().values, area);
    assert_eq!(inspect_file(&path).unwrap().arrays[0].association, "cell");
}

#[test]
fn gzipped_file_and_detection_by_content() {
    let dir = tempfile::tempdir().unwrap();
    let (points, triangles) = square();
    let xml = document(&[pointset(&points).xml(), triangle(&triangles).xml()], "");
    let gz = write(dir.path(), "lh.pial.gii.gz", &gzip(xml.as_bytes()));
    assert_eq!(read_surface(&gz).unwrap().points, points);
    let info = inspect_file(&gz).unwrap();
    assert_eq!(info.encoding, "gzip, Base64Binary");
    assert!(info.arrays.is_empty());
    // Any name, if the content is GIFTI.
    let odd = write(dir.path(), "surface.xml", xml.as_bytes());
    assert_eq!(read_surface(&odd).unwrap().triangles, triangles);
    // Only geometry: no per-vertex data to read.
    let err = read_vertex_data(&odd).unwrap_err();
    assert!(err.problem.contains("no per-vertex data"), "{err}");
}

#[test]
fn gzip_wrapped_array_data_is_accepted() {
    // Some writers gzip (RFC 1952) instead of zlib (RFC 1950) the GZipBase64Binary data.
    use base64::Engine as _;
    let dir = tempfile::tempdir().unwrap();
    let values = vec![1.5, -2.0, 8.0];
    let array = Array::new(
        "NIFTI_INTENT_SHAPE",
        "NIFTI_TYPE_FLOAT32",
        &[3],
        values.clone(),
    )
    .encoded(Enc::GzipBase64, false, false);
    let data = base64::engine::general_purpose::STANDARD.encode(gzip(&array.bytes()));
    let path = write(
        dir.path(),
        "g.shape.gii",
        document(&[array.xml_with_data(&data)], "").as_bytes(),
    );
    assert_eq!(read_vertex_data(&path).unwrap()[0].values, values);
}

/// Data in an external raw file at an offset (as nibabel and Workbench write it), and the
/// NIfTI-style encoding names, read like inline data.
#[test]
fn external_files_and_nifti_style_encoding_names_read_the_same_values() {
    let dir = tempfile::tempdir().unwrap();
    let values: Vec<f64> = (0..6).map(|k| 0.5 * k as f64 - 1.0).collect();
    let array = Array::new(
        "NIFTI_INTENT_SHAPE",
        "NIFTI_TYPE_FLOAT32",
        &[3, 2],
        values.clone(),
    );
    let mut raw = vec![7u8; 13];
    raw.extend(array.bytes());
    std::fs::write(dir.path().join("data.bin"), &raw).unwrap();
    let external = array
        .xml()
        .replace(
            "Encoding=\"Base64Binary\"",
            "Encoding=\"ExternalFileBinary\"",
        )
        .replace("ExternalFileName=\"\"", "ExternalFileName=\"data.bin\"")
        .replace("ExternalFileOffset=\"\"", "ExternalFileOffset=\"13\"");
    let b64bin = array.xml().replace(
        "Encoding=\"Base64Binary\"",
        "Encoding=\"GIFTI_ENCODING_B64BIN\"",
    );
    for (name, xml) in [("ext.func.gii", &external), ("b64bin.func.gii", &b64bin)] {
        let path = write(
            dir.path(),
            name,
            document(std::slice::from_ref(xml), "").as_bytes(),
        );
        let read = read_vertex_data(&path).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(
            (read[0].components, &read[0].values),
            (2, &values),
            "{name}"
        );
    }
    std::fs::write(dir.path().join("data.bin"), &raw[..20]).unwrap();
    let path = write(
        dir.path(),
        "short.func.gii",
        document(&[external], "").as_bytes(),
    );
    let err = read_vertex_data(&path).unwrap_err().to_string();
    assert!(err.contains("data.bin has 20 bytes, too few"), "{err}");
}

/// Older nibabel releases and pycortex write the NIfTI-style byte-order words: both orders
/// read as the standard's words do.
#[test]
fn nifti_style_endian_words_read_like_the_standard_ones() {
    let dir = tempfile::tempdir().unwrap();
    let values: Vec<f64> = (0..6).map(|k| 0.75 * k as f64 - 2.0).collect();
    for (big_endian, word) in [(false, "GIFTI_ENDIAN_LITTLE"), (true, "GIFTI_ENDIAN_BIG")] {
        let standard = if big_endian {
            "BigEndian"
        } else {
            "LittleEndian"
        };
        let xml = Array::new(
            "NIFTI_INTENT_SHAPE",
            "NIFTI_TYPE_FLOAT32",
            &[3, 2],
            values.clone(),
        )
        .encoded(Enc::GzipBase64, big_endian, false)
        .xml();
        assert!(xml.contains(standard));
        let renamed = xml.replace(
            &format!("Endian=\"{standard}\""),
            &format!("Endian=\"{word}\""),
        );
        let name = format!("{word}.func.gii");
        let path = write(dir.path(), &name, document(&[renamed], "").as_bytes());
        let read = read_vertex_data(&path).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(
            (read[0].components, &read[0].values),
            (2, &values),
            "{name}"
        );
    }
}

/// nibabel writes ASCII ColumnMajorOrder arrays one row per tuple and reads them so: the same
/// triangles here.
#[test]
fn nibabel_column_major_ascii_reads_as_nibabel_reads_it() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/nibabel_colmajor_ascii.surf.gii");
    let mesh = read_surface(&path).unwrap();
    assert_eq!(
        mesh.points,
        [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [1.0, 1.0, 0.5]
        ]
    );
    assert_eq!(mesh.triangles, [[0, 1, 2], [1, 3, 2]]);
}
