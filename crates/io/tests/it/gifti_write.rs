//! write_gifti_surface: what it writes reads back through read_surface (and nibabel, when
//! asked), and bad input writes nothing.

use std::io::Read;
use std::path::{Path, PathBuf};

use crate::common::dir_entries;
use bhf_io::{inspect_file, read_surface, write_gifti_surface, ArrayInfo, DataArray};

/// A 3 × 3 grid flat map (z = 0), 8 triangles; every number exact in f32.
fn flat_grid() -> (Vec<[f64; 3]>, Vec<[usize; 3]>) {
    let mut points = Vec::new();
    for j in 0..3 {
        for i in 0..3 {
            points.push([i as f64 * 0.5 - 0.5, j as f64 * 0.25, 0.0]);
        }
    }
    let mut triangles = Vec::new();
    for j in 0..2 {
        for i in 0..2 {
            let a = j * 3 + i;
            triangles.push([a, a + 1, a + 4]);
            triangles.push([a, a + 4, a + 3]);
        }
    }
    (points, triangles)
}

fn arrays(n: usize) -> Vec<DataArray> {
    vec![
        DataArray::new("distortion", 1, (0..n).map(|i| i as f64 * 0.125).collect()),
        DataArray::new(
            "sphere <xyz> & more",
            3,
            (0..3 * n).map(|k| k as f64 - 4.5).collect(),
        ),
    ]
}

fn gunzip(bytes: &[u8]) -> Vec<u8> {
    let mut out = Vec::new();
    flate2::read::GzDecoder::new(bytes)
        .read_to_end(&mut out)
        .unwrap();
    out
}

#[test]
fn round_trip_through_read_surface() {
    let dir = tempfile::tempdir().unwrap();
    let (points, triangles) = flat_grid();
    let arrays = arrays(points.len());
    let path = dir.path().join("flat.surf.gii");
    write_gifti_surface(&path, &points, &triangles, &arrays).unwrap();
    let mesh = read_surface(&path).unwrap();
    assert_eq!(mesh.points, points);
    assert_eq!(mesh.triangles, triangles);
    assert_eq!(mesh.point_data, arrays);
    assert!(mesh.cell_data.is_empty());

    let text = String::from_utf8(std::fs::read(&path).unwrap()).unwrap();
    assert!(text.starts_with("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<!DOCTYPE GIFTI"));
    assert!(text.contains("<CoordinateSystemTransformMatrix>"));
    assert!(text.contains("<DataSpace><![CDATA[NIFTI_XFORM_UNKNOWN]]></DataSpace>"));
    assert!(text.contains("<Name>GeometricType</Name>\n<Value>Flat</Value>"));
    assert!(text.contains("<Value>sphere &lt;xyz&gt; &amp; more</Value>"));
    assert_eq!(text.matches("Encoding=\"GZipBase64Binary\"").count(), 4);

    let info = inspect_file(&path).unwrap();
    assert_eq!(info.format, "GIFTI");
    assert_eq!(info.encoding, "GZipBase64Binary");
    assert_eq!((info.vertices, info.faces), (Some(9), Some(8)));
    assert_eq!(
        info.arrays[1],
        ArrayInfo {
            name: "sphere <xyz> & more".into(),
            association: "point".into(),
            data_type: "NIFTI_TYPE_FLOAT32".into(),
            components: 3,
            tuples: 9,
        }
    );
}

#[test]
fn values_are_stored_as_float32() {
    let dir = tempfile::tempdir().unwrap();
    let (mut points, triangles) = flat_grid();
    points[4] = [0.1, 1.0 / 3.0, 1e-3];
    let f = vec![std::f64::consts::PI; 9];
    let path = dir.path().join("rounded.gii");
    write_gifti_surface(&path, &points, &triangles, &[DataArray::new("pi", 1, f)]).unwrap();
    let mesh = read_surface(&path).unwrap();
    let as_f32 = |v: f64| f64::from(v as f32);
    assert_eq!(mesh.points[4], points[4].map(as_f32));
    assert_eq!(mesh.point_data[0].values[0], as_f32(std::f64::consts::PI));
    // Not all z = 0 any more: not marked as a flat map.
    let text = String::from_utf8(std::fs::read(&path).unwrap()).unwrap();
    assert!(!text.contains("GeometricType"));
}

#[test]
fn gz_name_gzips_the_whole_file() {
    let dir = tempfile::tempdir().unwrap();
    let (points, triangles) = flat_grid();
    let path = dir.path().join("lh.flat.surf.gii.gz");
    write_gifti_surface(&path, &points, &triangles, &[]).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    assert_eq!(&bytes[..2], &[0x1f, 0x8b]);
    assert!(String::from_utf8(gunzip(&bytes))
        .unwrap()
        .contains("<GIFTI"));
    let mesh = read_surface(&path).unwrap();
    assert_eq!((mesh.points, mesh.triangles), (points, triangles));
    assert_eq!(
        inspect_file(&path).unwrap().encoding,
        "gzip, GZipBase64Binary"
    );
}

#[test]
fn fsaverage5_pial_survives_a_round_trip() {
    let src =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../data/fsaverage5/pial_left.gii.gz");
    let pial = read_surface(&src).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("pial.surf.gii");
    write_gifti_surface(&path, &pial.points, &pial.triangles, &[]).unwrap();
    let back = read_surface(&path).unwrap();
    assert_eq!(back.points, pial.points, "f32 coordinates are kept exactly");
    assert_eq!(back.triangles, pial.triangles);
}

fn write_error(
    points: &[[f64; 3]],
    triangles: &[[usize; 3]],
    arrays: &[DataArray],
    expected: &str,
) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.surf.gii");
    let err = write_gifti_surface(&path, points, triangles, arrays).unwrap_err();
    assert_eq!(err.path, path);
    assert!(
        err.problem.contains(expected),
        "expected {expected:?} in {err}"
    );
    assert!(dir_entries(dir.path()).is_empty(), "nothing written");
}

#[test]
fn bad_surfaces_are_refused_and_nothing_is_written() {
    let (points, triangles) = flat_grid();
    let mut nan = points.clone();
    nan[3][1] = f64::NAN;
    write_error(&nan, &triangles, &[], "point 3 has a non-finite coordinate");
    let mut huge = points.clone();
    huge[2][0] = 1e39;
    write_error(
        &huge,
        &triangles,
        &[],
        "point 2 has a coordinate beyond the FLOAT32 range",
    );
    let mut bad_ids = triangles.clone();
    bad_ids[5][2] = 9;
    write_error(
        &points,
        &bad_ids,
        &[],
        "triangle 5 refers to point 9, but there are only 9 points",
    );
    write_error(
        &points,
        &triangles,
        &[DataArray::new("short", 1, vec![1.0; 8])],
        "point array 'short' has 8 values, expected 1 × 9",
    );
    write_error(
        &points,
        &triangles,
        &[
            DataArray::new("a", 1, vec![1.0; 9]),
            DataArray::new("a", 1, vec![2.0; 9]),
        ],
        "two point arrays are named 'a'",
    );
    write_error(
        &points,
        &triangles,
        &[DataArray::new("big", 1, vec![1e300; 9])],
        "beyond the FLOAT32 range",
    );
    let err = write_gifti_surface(
        Path::new("/nonexistent-bhf/x.gii"),
        &points,
        &triangles,
        &[],
    )
    .unwrap_err();
    assert!(err.problem.contains("does not exist"), "{err}");
}

/// Run with `BHF_NIBABEL_PYTHON=/path/to/python` (a Python with nibabel installed, e.g. in a
/// throwaway venv): nibabel must load what write_gifti_surface wrote, with the same numbers.
#[test]
#[ignore = "needs a Python with nibabel: set BHF_NIBABEL_PYTHON"]
fn nibabel_reads_the_written_file() {
    let python = std::env::var("BHF_NIBABEL_PYTHON").expect("set BHF_NIBABEL_PYTHON");
    let dir = tempfile::tempdir().unwrap();
    let (points, triangles) = flat_grid();
    let arrays = arrays(points.len());
    for name in ["flat.surf.gii", "flat.surf.gii.gz"] {
        let path = dir.path().join(name);
        write_gifti_surface(&path, &points, &triangles, &arrays).unwrap();
        let script = r#"
import gzip, sys, warnings
warnings.simplefilter("error")
import nibabel as nib
import numpy as np
path = sys.argv[1]
if path.endswith(".gz"):
    img = nib.GiftiImage.from_bytes(gzip.open(path).read())
else:
    img = nib.load(path)
coords, faces = img.agg_data(("pointset", "triangle"))
print(coords.shape, coords.dtype, faces.shape, faces.dtype)
print(len(img.darrays), [d.meta.get("Name") for d in img.darrays])
print(img.darrays[0].coordsys.dataspace, img.darrays[0].coordsys.xformspace)
print(repr(coords[4].tolist()), faces[7].tolist(), img.darrays[3].data[8].tolist())
nib.save(img, sys.argv[2])
"#;
        let resaved = dir.path().join(format!("nibabel-{name}.gii"));
        let out = std::process::Command::new(&python)
            .args([
                "-c",
                script,
                path.to_str().unwrap(),
                resaved.to_str().unwrap(),
            ])
            .output()
            .unwrap();
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(
            out.status.success(),
            "nibabel failed: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        println!("{name}:\n{stdout}");
        let lines: Vec<&str> = stdout.lines().collect();
        assert_eq!(lines[0], "(9, 3) float32 (8, 3) int32");
        assert_eq!(
            lines[1],
            "4 [None, None, 'distortion', 'sphere <xyz> & more']"
        );
        assert_eq!(lines[2], "0 0");
        assert_eq!(lines[3], "[0.0, 0.25, 0.0] [4, 8, 7] [19.5, 20.5, 21.5]");
        // And what nibabel writes (base64 binary, its own layout) reads back here the same.
        let mesh = read_surface(&resaved).unwrap();
        assert_eq!((&mesh.points, &mesh.triangles), (&points, &triangles));
        assert_eq!(mesh.point_data, arrays);
    }
}

#[test]
fn data_files_round_trip_through_the_readers() {
    let dir = tempfile::tempdir().unwrap();
    let values = vec![0.5, -1.25, f64::NAN, 3.0];
    let gifti = dir.path().join("thickness.func.gii");
    bhf_io::write_gifti_data(
        &gifti,
        &[bhf_io::DataArray::new("resampled", 1, values.clone())],
        4,
    )
    .unwrap();
    let read = bhf_io::read_vertex_data(&gifti).unwrap();
    assert_eq!(read.len(), 1);
    assert_eq!(read[0].name, "resampled");
    assert!(read[0].values[2].is_nan());
    for k in [0, 1, 3] {
        assert_eq!(read[0].values[k], values[k]);
    }
    // curv files hold NaN too (nibabel reads them), but this reader refuses them: finite here.
    let curv = dir.path().join("lh.resampled");
    let finite = vec![0.5, -1.25, 2.0, 3.0];
    bhf_io::write_curv(&curv, &finite, 7).unwrap();
    assert_eq!(bhf_io::read_vertex_data(&curv).unwrap()[0].values, finite);
    // A wrong count is refused and nothing is written.
    let bad = dir.path().join("bad.func.gii");
    let err = bhf_io::write_gifti_data(&bad, &[bhf_io::DataArray::new("x", 1, values)], 5)
        .unwrap_err()
        .to_string();
    assert!(err.contains("bad.func.gii"), "{err}");
    assert!(!bad.exists());
}
