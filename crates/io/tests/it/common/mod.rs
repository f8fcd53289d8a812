//! Helpers shared by the integration tests.
#![allow(dead_code)]

use bhf_io::{DataArray, MeshData};

/// A 4 × 3 grid of points with awkward coordinates, 12 triangles (some clockwise), 2
/// polylines, point arrays of 1, 2, 3 and 5 components (the 2-component one is the tcoords)
/// and cell arrays of 1, 2 and 3 components.
pub fn sample_mesh() -> MeshData {
    let (nx, ny) = (4, 3);
    let mut points = Vec::new();
    for j in 0..ny {
        for i in 0..nx {
            let x = i as f64 * 0.1 - 1e-300;
            let y = j as f64 / 3.0 + 1e10 * (i == 3) as u8 as f64;
            points.push([x, y, if i == 0 { -0.0 } else { (i * j) as f64 * 1e-17 }]);
        }
    }
    let mut triangles = Vec::new();
    for j in 0..ny - 1 {
        for i in 0..nx - 1 {
            let a = j * nx + i;
            triangles.push([a, a + 1, a + nx + 1]);
            // Stored clockwise on purpose: orientation must survive.
            triangles.push([a, a + nx, a + nx + 1]);
        }
    }
    let n = points.len();
    let t = triangles.len();
    let values = |count: usize, scale: f64| -> Vec<f64> {
        (0..count)
            .map(|k| (k as f64 + 0.5) * scale * if k % 3 == 0 { -1.0 } else { 1.0 })
            .collect()
    };
    MeshData {
        points,
        triangles,
        lines: vec![vec![0, 1, 2, 3], vec![11, 7]],
        point_data: vec![
            DataArray::new("f", 1, values(n, std::f64::consts::PI)),
            DataArray::new("uv", 2, values(2 * n, 1.0 / 7.0)),
            DataArray::new("grad", 3, values(3 * n, 1e-200)),
            DataArray::new("five", 5, values(5 * n, 3e150)),
        ],
        cell_data: vec![
            DataArray::new("area", 1, values(t, 0.01)),
            DataArray::new("mu", 2, values(2 * t, -1.0 / 3.0)),
            DataArray::new("normal", 3, values(3 * t, 1.0)),
        ],
        tcoords: Some("uv".into()),
    }
}

/// Asserts `actual` equals `expected` bit for bit (so -0.0 ≠ 0.0), arrays matched by name.
pub fn assert_bit_identical(actual: &MeshData, expected: &MeshData) {
    let bits =
        |p: &[[f64; 3]]| -> Vec<[u64; 3]> { p.iter().map(|c| c.map(f64::to_bits)).collect() };
    assert_eq!(bits(&actual.points), bits(&expected.points), "points");
    assert_eq!(actual.triangles, expected.triangles, "triangles");
    assert_eq!(actual.lines, expected.lines, "lines");
    assert_eq!(actual.tcoords, expected.tcoords, "tcoords");
    assert_arrays(&actual.point_data, &expected.point_data, "point");
    assert_arrays(&actual.cell_data, &expected.cell_data, "cell");
}

fn assert_arrays(actual: &[DataArray], expected: &[DataArray], kind: &str) {
    let names = |a: &[DataArray]| a.iter().map(|x| x.name.clone()).collect::<Vec<_>>();
    assert_eq!(
        names(actual),
        names(expected),
        "{kind} array names and order"
    );
    for (a, e) in actual.iter().zip(expected) {
        assert_eq!(
            a.components, e.components,
            "{kind} array '{}' components",
            e.name
        );
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(
            bits(&a.values),
            bits(&e.values),
            "{kind} array '{}' values",
            e.name
        );
    }
}

/// Names of the entries of `dir`, sorted.
pub fn dir_entries(dir: &std::path::Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}
