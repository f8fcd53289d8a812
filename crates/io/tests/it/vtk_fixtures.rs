//! Files written by VTK 9.7 itself (see fixtures/make_fixtures.py), in every encoding it
//! offers: they must read to the same mesh, exactly.

use std::path::{Path, PathBuf};

use crate::common::assert_bit_identical;
use bhf_io::{read_mesh, write_mesh, MeshData};

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(name)
}

/// The small mesh of make_fixtures.py.
fn check_small(mesh: &MeshData, file: &str) {
    let expected_points: Vec<[f64; 3]> = (0..6)
        .map(|i| [(i % 3) as f64, (i / 3) as f64, 0.0])
        .collect();
    assert_eq!(mesh.points, expected_points, "{file}: points");
    assert_eq!(
        mesh.triangles,
        vec![[0, 1, 4], [0, 4, 3], [1, 2, 5], [1, 5, 4]],
        "{file}"
    );
    assert_eq!(mesh.lines, vec![vec![3, 4, 5]], "{file}: lines");
    assert_eq!(mesh.tcoords.as_deref(), Some("uv"), "{file}: tcoords");
    let values = |a: Option<&bhf_io::DataArray>, components: usize| {
        let a = a.unwrap_or_else(|| panic!("{file}: an array is missing"));
        assert_eq!(a.components, components, "{file}: components of {}", a.name);
        a.values.clone()
    };
    let f: Vec<f64> = (0..6).map(|i| 1.25 * i as f64 + 0.1).collect();
    assert_eq!(values(mesh.point_array("f"), 1), f, "{file}: f");
    let uv: Vec<f64> = expected_points
        .iter()
        .flat_map(|p| [p[0] / 2.0, p[1]])
        .collect();
    assert_eq!(values(mesh.point_array("uv"), 2), uv, "{file}: uv");
    let vec: Vec<f64> = (0..6)
        .flat_map(|i| [i as f64, -(i as f64), 2.0 * i as f64])
        .collect();
    assert_eq!(values(mesh.point_array("vec"), 3), vec, "{file}: vec");
    let id: Vec<f64> = (0..6).map(|i| 10.0 * i as f64).collect();
    assert_eq!(values(mesh.point_array("id"), 1), id, "{file}: id");
    // The line's values (g = 100, tag = 7) belong to no triangle.
    assert_eq!(
        values(mesh.cell_array("g"), 1),
        vec![0.25, 1.25, 2.25, 3.25],
        "{file}: g"
    );
    assert_eq!(
        values(mesh.cell_array("tag"), 1),
        vec![1.0, 2.0, 3.0, 4.0],
        "{file}: tag"
    );
    let mut names: Vec<&str> = mesh.point_data.iter().map(|a| a.name.as_str()).collect();
    names.sort_unstable();
    assert_eq!(
        names,
        ["f", "id", "uv", "vec"],
        "{file}: no other point arrays"
    );
    assert_eq!(mesh.cell_data.len(), 2, "{file}: no other cell arrays");
}

const SMALL: [&str; 13] = [
    "vtk_ascii.vtp",
    "vtk_inline_binary.vtp",
    "vtk_inline_binary_uint32.vtp",
    "vtk_inline_zlib.vtp",
    "vtk_appended_raw.vtp",
    "vtk_appended_raw_uint32.vtp",
    "vtk_appended_raw_zlib.vtp",
    "vtk_appended_base64_zlib.vtp",
    "vtk_appended_raw_zlib.vtu",
    "vtk_legacy42_ascii.vtk",
    "vtk_legacy42_binary.vtk",
    "vtk_legacy51_ascii.vtk",
    "vtk_legacy51_binary.vtk",
];

#[test]
fn every_vtk_encoding_reads_to_the_same_mesh() {
    for file in SMALL {
        let mesh = read_mesh(&fixture(file)).unwrap_or_else(|e| panic!("{e}"));
        check_small(&mesh, file);
    }
}

/// ParaView's default output (appended raw, zlib) of a mesh whose points span two zlib
/// blocks and whose raw data holds '<' bytes.
#[test]
fn multi_block_raw_appended_zlib() {
    let mesh = read_mesh(&fixture("big_appended_raw_zlib.vtp")).unwrap();
    let n = 45;
    let mut points = Vec::new();
    let mut f = Vec::new();
    for j in 0..n {
        for i in 0..n {
            let (x, y) = (i as f64 * 0.125, j as f64 * 0.25);
            points.push([x, y, 0.0]);
            f.push(x * 3.0 - y / 7.0);
        }
    }
    assert_eq!(mesh.points, points);
    assert_eq!(mesh.point_array("f").unwrap().values, f);
    assert_eq!(mesh.triangles.len(), 2 * (n - 1) * (n - 1));
    assert_eq!(mesh.triangles[2 * 45 + 1], [46, 46 + n + 1, 46 + n]);
    assert!(mesh.cell_data.is_empty() && mesh.lines.is_empty());
}

/// What VTK 9 writes into legacy files, in versions 4.2 and 5.1, ASCII and binary: names
/// with spaces (`%20`), `vtktypeint64` arrays, and binary data starting with a space byte.
#[test]
fn legacy_files_read_names_64_bit_arrays_and_binary_data_exactly() {
    for version in [42, 51] {
        for encoding in ["ascii", "binary"] {
            let file = format!("vtk_features{version}_{encoding}.vtk");
            let mesh = read_mesh(&fixture(&file)).unwrap_or_else(|e| panic!("{e}"));
            let values = |name: &str| {
                mesh.point_array(name)
                    .unwrap_or_else(|| panic!("{file}: {name}"))
                    .values
                    .clone()
            };
            let curvature: Vec<f64> = (0..6).map(|i| 0.5 * i as f64).collect();
            assert_eq!(values("mean curvature"), curvature, "{file}");
            let ids: Vec<f64> = (0..6).map(|i| (2f64).powi(40) + i as f64).collect();
            assert_eq!(values("big id"), ids, "{file}");
            let tiny = values("tiny");
            let exact = 2f64.powi(-500);
            // ASCII keeps 11 significant digits; binary is exact.
            let tolerance = if encoding == "ascii" {
                1e-10 * exact
            } else {
                0.0
            };
            assert!((tiny[0] - exact).abs() <= tolerance, "{file}: {}", tiny[0]);
            assert_eq!(&tiny[1..], [1.0; 5], "{file}");
            assert_eq!(mesh.triangles.len(), 4, "{file}");
        }
    }
}

/// What VTK wrote, once read, writes back and reads again unchanged.
#[test]
fn vtk_files_survive_our_round_trip() {
    let dir = tempfile::tempdir().unwrap();
    for file in ["vtk_appended_raw_zlib.vtp", "vtk_legacy42_binary.vtk"] {
        let mesh = read_mesh(&fixture(file)).unwrap();
        for out in ["again.vtp", "again.vtk"] {
            let path = dir.path().join(out);
            write_mesh(&path, &mesh).unwrap();
            assert_bit_identical(&read_mesh(&path).unwrap(), &mesh);
        }
    }
}
