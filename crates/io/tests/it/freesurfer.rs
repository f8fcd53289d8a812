//! FreeSurfer binary surfaces, curv, annot and ASCII label files, written byte by byte here
//! (big-endian, as FreeSurfer writes them), read back through this crate and cross-checked
//! with neuroformats' own readers.

use std::path::{Path, PathBuf};

use crate::freesurfer_util::{annot_bytes, curv_bytes, label_text, surface_bytes, Region};
use bhf_io::{inspect_file, read_label, read_surface, read_vertex_data, ArrayInfo, FileInfo};

fn write(dir: &Path, name: &str, content: &[u8]) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, content).unwrap();
    path
}

/// A small closed surface: an octahedron, 6 vertices and 8 triangles, coordinates exact in f32.
fn octahedron() -> (Vec<[f64; 3]>, Vec<[usize; 3]>) {
    let points = vec![
        [1.5, 0.0, 0.0],
        [-1.5, 0.0, 0.0],
        [0.0, 2.25, 0.0],
        [0.0, -2.25, 0.0],
        [0.0, 0.0, 3.125],
        [0.0, 0.0, -3.125],
    ];
    let triangles = vec![
        [0, 2, 4],
        [2, 1, 4],
        [1, 3, 4],
        [3, 0, 4],
        [2, 0, 5],
        [1, 2, 5],
        [3, 1, 5],
        [0, 3, 5],
    ];
    (points, triangles)
}

#[test]
fn binary_surface_is_found_by_magic_whatever_its_name() {
    let dir = tempfile::tempdir().unwrap();
    let (points, triangles) = octahedron();
    // FreeSurfer appends tags (volume geometry, command lines) after the faces; they are skipped.
    let mut bytes = surface_bytes(&points, &triangles);
    bytes.extend_from_slice(b"\0\0\0\x14valid = 1  # volume info valid\n");
    for name in [
        "lh.pial",
        "rh.white",
        "lh.inflated",
        "lh.sphere.reg",
        "octa",
        "octa.gii",
    ] {
        let path = write(dir.path(), name, &bytes);
        let mesh = read_surface(&path).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(mesh.points, points, "{name}");
        assert_eq!(mesh.triangles, triangles, "{name}");
        assert!(mesh.point_data.is_empty() && mesh.cell_data.is_empty());
    }
    let path = dir.path().join("lh.pial");
    // neuroformats reads the same bytes to the same numbers.
    let nf = neuroformats::read_surf(&path).unwrap();
    assert_eq!(nf.header.num_vertices, 6);
    assert_eq!(nf.header.num_faces, 8);
    assert_eq!(
        nf.header.info_line,
        "created by bhf-io tests on Tue Jan  1 00:00:00 2030\n\n"
    );
    let flat: Vec<f32> = points.iter().flatten().map(|&c| c as f32).collect();
    assert_eq!(nf.mesh.vertices, flat);
    let ids: Vec<i32> = triangles.iter().flatten().map(|&i| i as i32).collect();
    assert_eq!(nf.mesh.faces, ids);

    assert_eq!(
        inspect_file(&path).unwrap(),
        FileInfo {
            format: "FreeSurfer surface".into(),
            encoding: "binary, big-endian".into(),
            vertices: Some(6),
            faces: Some(8),
            arrays: vec![],
        }
    );
    let err = read_vertex_data(&path).unwrap_err();
    assert!(err.problem.contains("holds no per-vertex data"), "{err}");
}

#[test]
fn gzipped_surface_reads_too() {
    let dir = tempfile::tempdir().unwrap();
    let (points, triangles) = octahedron();
    let gz = crate::freesurfer_util::gzip(&surface_bytes(&points, &triangles));
    let path = write(dir.path(), "lh.white.gz", &gz);
    assert_eq!(read_surface(&path).unwrap().triangles, triangles);
    assert_eq!(
        inspect_file(&path).unwrap().encoding,
        "gzip, binary, big-endian"
    );
}

#[test]
fn curv_files_give_one_array_named_after_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let values = [2.5f32, 0.0, -0.125, 3.75, 1e-3, 4.5];
    for name in ["lh.thickness", "lh.sulc", "rh.curv"] {
        let path = write(dir.path(), name, &curv_bytes(&values, 8));
        let arrays = read_vertex_data(&path).unwrap();
        assert_eq!(arrays.len(), 1);
        assert_eq!(arrays[0].name, name);
        assert_eq!(arrays[0].components, 1);
        let expected: Vec<f64> = values.iter().map(|&v| f64::from(v)).collect();
        assert_eq!(arrays[0].values, expected);

        let nf = neuroformats::read_curv(&path).unwrap();
        assert_eq!(nf.data, values);
        assert_eq!(nf.header.num_vertices, 6);
        assert_eq!(nf.header.num_faces, 8);

        assert_eq!(
            inspect_file(&path).unwrap(),
            FileInfo {
                format: "FreeSurfer curv".into(),
                encoding: "binary, big-endian".into(),
                vertices: Some(6),
                faces: Some(8),
                arrays: vec![ArrayInfo {
                    name: name.into(),
                    association: "point".into(),
                    data_type: "float32".into(),
                    components: 1,
                    tuples: 6,
                }],
            }
        );
        let err = read_surface(&path).unwrap_err();
        assert!(err.problem.contains("FreeSurfer curv file"), "{err}");
        assert!(err.problem.contains("read_vertex_data"), "{err}");
    }
    let gz = write(
        dir.path(),
        "lh.sulc.gz",
        &crate::freesurfer_util::gzip(&curv_bytes(&values, 8)),
    );
    assert_eq!(read_vertex_data(&gz).unwrap()[0].values.len(), 6);
}

#[test]
fn annot_gives_colour_table_index_per_vertex() {
    let dir = tempfile::tempdir().unwrap();
    let regions = [
        Region::new(0, "unknown", [25, 5, 25, 0]),
        Region::new(1, "bankssts", [25, 100, 40, 0]),
        Region::new(2, "caudalanteriorcingulate", [125, 100, 160, 0]),
    ];
    let code = |r: &Region| r.rgba[0] + 256 * r.rgba[1] + 65536 * r.rgba[2];
    // (vertex, annotation code) pairs, out of vertex order; vertex 4 has a code in no region.
    let pairs = [
        (1, code(&regions[2])),
        (0, code(&regions[1])),
        (3, code(&regions[1])),
        (2, code(&regions[0])),
        (4, 123_456),
    ];
    let path = write(
        dir.path(),
        "lh.aparc.annot",
        &annot_bytes(5, &pairs, &regions),
    );
    let arrays = read_vertex_data(&path).unwrap();
    assert_eq!(arrays.len(), 1);
    assert_eq!(arrays[0].name, "lh.aparc.annot");
    assert_eq!(arrays[0].values, vec![1.0, 2.0, 0.0, 1.0, -1.0]);

    let nf = neuroformats::read_annot(&path).unwrap();
    assert_eq!(nf.vertex_indices, vec![1, 0, 3, 2, 4]);
    assert_eq!(
        nf.regions(),
        vec!["unknown", "bankssts", "caudalanteriorcingulate"]
    );
    assert_eq!(nf.colortable.regions[1].label, code(&regions[1]));

    let info = inspect_file(&path).unwrap();
    assert_eq!(info.format, "FreeSurfer annot");
    assert_eq!(info.vertices, Some(5));
    assert_eq!(info.arrays[0].data_type, "int32");
    assert!(read_surface(&path).is_err());
}

#[test]
fn ascii_label_reads_vertices_positions_and_values() {
    let dir = tempfile::tempdir().unwrap();
    let entries = [
        (17usize, [-37.571, 12.25, 0.001], 0.0),
        (3, [1.0, -2.0, 3.5], 0.8765432101),
        (10241, [60.0, -100.123456789, 78.5], -1.0),
    ];
    let path = write(
        dir.path(),
        "lh.V1_exvivo.label",
        label_text(&entries).as_bytes(),
    );
    let label = read_label(&path).unwrap();
    assert_eq!(label.vertices, vec![17, 3, 10241]);
    assert_eq!(
        label.positions,
        vec![
            [-37.571, 12.25, 0.001],
            [1.0, -2.0, 3.5],
            [60.0, -100.123456789, 78.5]
        ]
    );
    assert_eq!(label.values, vec![0.0, 0.8765432101, -1.0]);

    // neuroformats agrees (in f32).
    let nf = neuroformats::read_label(&path).unwrap();
    let ids: Vec<i32> = nf.vertexes.iter().map(|v| v.index).collect();
    assert_eq!(ids, vec![17, 3, 10241]);
    assert_eq!(nf.vertexes[2].coord2, -100.123456789f64 as f32);
    assert_eq!(nf.vertexes[1].value, 0.8765432101f64 as f32);

    let info = inspect_file(&path).unwrap();
    assert_eq!(info.format, "FreeSurfer label");
    assert_eq!(info.encoding, "ascii");
    assert_eq!(info.vertices, Some(3));
    assert_eq!(info.arrays.len(), 2);
    assert_eq!(info.arrays[0].components, 3);

    // Blank lines (a trailing one, CRLF line ends) are fine.
    let crlf = label_text(&entries).replace('\n', "\r\n") + "\r\n\r\n";
    let path = write(dir.path(), "crlf.label", crlf.as_bytes());
    assert_eq!(read_label(&path).unwrap(), label);
    assert!(read_surface(&path)
        .unwrap_err()
        .problem
        .contains("read_label"));
    assert!(read_vertex_data(&path)
        .unwrap_err()
        .problem
        .contains("read_label"));
}
