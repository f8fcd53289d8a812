//! Bad GIFTI and FreeSurfer input: every failure is an error naming the file and the problem,
//! never a panic, for truncated, corrupt and unsupported files.

use std::path::{Path, PathBuf};

use crate::freesurfer_util::{annot_bytes, curv_bytes, label_text, surface_bytes, Region};
use crate::gifti_util::{document, gzip, pointset, square, triangle, Array, Enc};
use bhf_io::{inspect_file, read_label, read_surface, read_vertex_data, IoError};

fn write(dir: &Path, name: &str, content: &[u8]) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, content).unwrap();
    path
}

/// Every reader that applies to files named `name`, as `Result<(), IoError>`.
fn read_all(path: &Path) -> Vec<Result<(), IoError>> {
    vec![
        read_surface(path).map(|_| ()),
        read_vertex_data(path).map(|_| ()),
        read_label(path).map(|_| ()),
        inspect_file(path).map(|_| ()),
    ]
}

fn assert_names_file(err: &IoError, path: &Path) {
    assert_eq!(err.path, path);
    assert!(err
        .to_string()
        .starts_with(&format!("{}: ", path.display())));
    assert!(!err.problem.is_empty());
}

/// Reads `content` saved as `name` with `reader`, expecting an error that names the file and
/// mentions `expected`.
fn expect_error(
    name: &str,
    content: &[u8],
    reader: fn(&Path) -> Result<(), IoError>,
    expected: &str,
) -> IoError {
    let dir = tempfile::tempdir().unwrap();
    let path = write(dir.path(), name, content);
    let err = reader(&path).expect_err("reading should fail");
    assert_names_file(&err, &path);
    assert!(
        err.problem.contains(expected),
        "expected {expected:?} in the problem, got {:?}",
        err.problem
    );
    err
}

fn surface(p: &Path) -> Result<(), IoError> {
    read_surface(p).map(|_| ())
}

fn vertex_data(p: &Path) -> Result<(), IoError> {
    read_vertex_data(p).map(|_| ())
}

fn label(p: &Path) -> Result<(), IoError> {
    read_label(p).map(|_| ())
}

fn small_surface() -> Vec<u8> {
    let (points, triangles) = square();
    surface_bytes(&points, &triangles)
}

fn small_annot() -> Vec<u8> {
    let regions = [
        Region::new(0, "unknown", [25, 5, 25, 0]),
        Region::new(1, "insula", [255, 192, 32, 0]),
    ];
    annot_bytes(
        3,
        &[
            (0, 25 + 5 * 256 + 25 * 65536),
            (1, 255 + 192 * 256 + 32 * 65536),
            (2, 0),
        ],
        &regions,
    )
}

fn gifti_surface(enc: Enc) -> Vec<u8> {
    let (points, triangles) = square();
    let shape = Array::new(
        "NIFTI_INTENT_SHAPE",
        "NIFTI_TYPE_FLOAT32",
        &[5],
        vec![1.0; 5],
    )
    .named("s");
    document(
        &[
            pointset(&points).encoded(enc, true, false).xml(),
            triangle(&triangles).encoded(enc, false, true).xml(),
            shape.encoded(enc, false, false).xml(),
        ],
        "",
    )
    .into_bytes()
}

#[test]
fn every_truncation_is_an_error_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let mut files: Vec<(&str, Vec<u8>)> = vec![
        ("lh.white", small_surface()),
        ("lh.thickness", curv_bytes(&[1.0, 2.0, 3.0, 4.0], 4)),
        ("lh.aparc.annot", small_annot()),
    ];
    for enc in Enc::ALL {
        files.push(("s.surf.gii", gifti_surface(enc)));
    }
    for (name, full) in &files {
        // GIFTI prefixes are valid only once </GIFTI> is complete.
        let complete = match std::str::from_utf8(full) {
            Ok(text) if text.contains("</GIFTI>") => text.find("</GIFTI>").unwrap() + 8,
            _ => full.len(),
        };
        let step = if full.len() > 2000 { 11 } else { 1 };
        for cut in (0..complete).step_by(step) {
            let path = write(dir.path(), name, &full[..cut]);
            let results = read_all(&path);
            for r in &results {
                if let Err(e) = r {
                    assert_names_file(e, &path);
                }
            }
            // read_surface / read_vertex_data / inspect_file (read_label never applies here).
            let applicable = if name.ends_with(".gii") || *name == "lh.white" {
                [&results[0], &results[3]]
            } else {
                [&results[1], &results[3]]
            };
            for r in applicable {
                assert!(
                    r.is_err(),
                    "{name} cut to {cut} of {} bytes was accepted",
                    full.len()
                );
            }
        }
        // The whole file reads.
        let path = write(dir.path(), name, full);
        assert!(
            inspect_file(&path).is_ok(),
            "{name}: {:?}",
            inspect_file(&path)
        );
    }
    // A truncated gzip stream.
    let gz = gzip(&gifti_surface(Enc::GzipBase64));
    for cut in (10..gz.len()).step_by(101) {
        let path = write(dir.path(), "s.surf.gii.gz", &gz[..cut]);
        let err = read_surface(&path).unwrap_err();
        assert_names_file(&err, &path);
        assert!(
            err.problem.contains("gzip") || err.problem.contains("truncated"),
            "{err}"
        );
    }
}

#[test]
fn truncated_label_files_are_errors_or_complete_entries() {
    let dir = tempfile::tempdir().unwrap();
    let full = label_text(&[(1, [1.5, 2.5, 3.5], 0.0), (20, [4.0, 5.0, 6.0], 1.0)]);
    for cut in 0..full.len() {
        let path = write(dir.path(), "lh.cortex.label", &full.as_bytes()[..cut]);
        match read_label(&path) {
            Err(e) => assert_names_file(&e, &path),
            // Cut inside the last number: still two valid entries.
            Ok(l) => {
                assert_eq!(l.vertices, vec![1, 20]);
                assert!(cut > full.rfind("6 ").unwrap());
            }
        }
    }
}

#[test]
fn corrupt_bytes_never_panic() {
    // Overwrite each byte in turn with values that break counts, lengths and magic numbers.
    let dir = tempfile::tempdir().unwrap();
    let files = [
        ("lh.white", small_surface()),
        ("lh.sulc", curv_bytes(&[1.0, 2.0, 3.0], 2)),
        ("lh.aparc.annot", small_annot()),
        ("s.surf.gii", gifti_surface(Enc::Ascii)),
    ];
    for (name, full) in &files {
        let (step, values): (usize, &[u8]) = if full.len() > 2000 {
            (37, &[b'<', b'"', 0xFF])
        } else {
            (1, &[0x00, 0x80, 0xFF])
        };
        for at in (0..full.len()).step_by(step) {
            for &value in values {
                let mut bytes = full.clone();
                bytes[at] = value;
                let path = write(dir.path(), name, &bytes);
                for r in read_all(&path) {
                    if let Err(e) = r {
                        assert_names_file(&e, &path);
                    }
                }
            }
        }
    }
}

#[test]
fn bad_magic_numbers() {
    let mut bytes = small_surface();
    bytes[2] = 0xFA;
    let err = expect_error("lh.pial", &bytes, surface, "unrecognised file");
    assert!(
        err.problem.contains("the magic number is 0xFF 0xFF 0xFA"),
        "{err}"
    );
    expect_error("lh.pial", b"", surface, "the file is empty");
    let mut quad = small_surface();
    quad[2] = 0xFD;
    expect_error("lh.orig", &quad, surface, "quadrangle surface");
    // An old-style curv file (a 3-byte vertex count, no magic number).
    expect_error(
        "lh.curv",
        &[0, 0, 3, 0, 0, 0, 1, 0, 0, 0, 0],
        vertex_data,
        "unrecognised file",
    );
    // Right kind of file, wrong reader.
    let curv = curv_bytes(&[1.0], 0);
    expect_error(
        "lh.sulc",
        &curv,
        surface,
        "holds per-vertex data, not a surface",
    );
    let mut curv2 = curv.clone();
    curv2[14] = 3; // values per vertex
    expect_error("lh.sulc", &curv2, vertex_data, "stores 3 values per vertex");
}

#[test]
fn truncated_binary_files_say_what_is_missing() {
    let s = small_surface();
    let err = expect_error(
        "lh.white",
        &s[..s.len() - 1],
        surface,
        "truncated FreeSurfer surface",
    );
    assert!(
        err.problem.contains(
            "announces 5 vertices and 4 triangles (108 bytes of data), but only 107 bytes follow"
        ),
        "{err}"
    );
    expect_error("lh.white", &s[..20], surface, "comment line does not end");
    let c = curv_bytes(&[1.0, 2.0], 1);
    expect_error(
        "lh.curv",
        &c[..c.len() - 2],
        vertex_data,
        "announces 2 values (8 bytes), but only 6 bytes follow",
    );
    expect_error(
        "lh.curv",
        &c[..9],
        vertex_data,
        "shorter than its 15-byte header",
    );
    let a = small_annot();
    expect_error(
        "lh.aparc.annot",
        &a[..10],
        vertex_data,
        "truncated FreeSurfer annot file",
    );
}

#[test]
fn freesurfer_content_errors() {
    let (points, mut triangles) = square();
    triangles[2][1] = 7;
    expect_error(
        "lh.white",
        &surface_bytes(&points, &triangles),
        surface,
        "triangle 2 refers to point 7, but there are only 5 points",
    );
    let mut nan = points.clone();
    nan[1][2] = f64::NAN;
    expect_error(
        "lh.white",
        &surface_bytes(&nan, &square().1),
        surface,
        "not finite",
    );
    let regions = [Region::new(0, "unknown", [25, 5, 300, 0])];
    expect_error(
        "x.annot",
        &annot_bytes(1, &[(0, 0)], &regions),
        vertex_data,
        "outside 0..=255",
    );
    let regions = [Region::new(0, "unknown", [25, 5, 25, 200])];
    expect_error(
        "x.annot",
        &annot_bytes(1, &[(0, 0)], &regions),
        vertex_data,
        "transparency 200",
    );
    let regions = [Region::new(0, "unknown", [25, 5, 25, 0])];
    expect_error(
        "x.annot",
        &annot_bytes(2, &[(0, 0), (5, 0)], &regions),
        vertex_data,
        "vertex 5, but it has 2 vertices",
    );
    let mut old = annot_bytes(1, &[(0, 0)], &regions);
    old[16..20].copy_from_slice(&3i32.to_be_bytes()); // a version-1 colour table: entry count
    expect_error("x.annot", &old, vertex_data, "old-style colour table");
    expect_error(
        "x.annot",
        &crate::freesurfer_util::gzip(&annot_bytes(1, &[(0, 0)], &regions)),
        vertex_data,
        "gzip-compressed annot",
    );
}

#[test]
fn label_file_errors() {
    let good = label_text(&[(1, [1.0, 2.0, 3.0], 0.0), (2, [1.0, 2.0, 3.0], 0.0)]);
    let fewer = good.replace("\n2\n", "\n3\n");
    expect_error(
        "a.label",
        fewer.as_bytes(),
        label,
        "line 2 announces 3 entries, but 2 follow",
    );
    expect_error(
        "a.label",
        good.replace("\n2\n", "\ntwo\n").as_bytes(),
        label,
        "line 2 should hold the number of entries",
    );
    expect_error(
        "a.label",
        good.replace("1  1 ", "-1  1 ").as_bytes(),
        label,
        "volume label",
    );
    expect_error(
        "a.label",
        good.replace("2  1 ", "2  x ").as_bytes(),
        label,
        "line 4: 'x' is not a number",
    );
    expect_error(
        "a.label",
        good.replace("2  1 ", "2  inf ").as_bytes(),
        label,
        "not a finite number",
    );
    expect_error(
        "a.label",
        good.replace(" 0\n", "\n").as_bytes(),
        label,
        "has 4 fields",
    );
    expect_error("a.label", &[0xFF, 0xFE, b'\n'], label, "not UTF-8");
    expect_error("a.label", b"", label, "the file is empty");
}

fn one_array(
    intent: &'static str,
    data_type: &'static str,
    dims: &[usize],
    values: Vec<f64>,
    enc: Enc,
) -> Array {
    Array::new(intent, data_type, dims, values).encoded(enc, false, false)
}

#[test]
fn gifti_data_errors() {
    let shape = |enc| {
        one_array(
            "NIFTI_INTENT_SHAPE",
            "NIFTI_TYPE_FLOAT32",
            &[4],
            vec![1.0; 4],
            enc,
        )
    };
    // Bad base64.
    let xml = document(&[shape(Enc::Base64).xml_with_data("AAAA@@@@AAAA")], "");
    expect_error(
        "b.shape.gii",
        xml.as_bytes(),
        vertex_data,
        "bad base64 data",
    );
    // Base64 fine, but not zlib data.
    let xml = document(
        &[shape(Enc::GzipBase64).xml_with_data("AAECAwQFBgcICQ==")],
        "",
    );
    let err = expect_error(
        "b.shape.gii",
        xml.as_bytes(),
        vertex_data,
        "does not decompress",
    );
    assert!(
        err.problem.starts_with("DataArray 0 (NIFTI_INTENT_SHAPE)"),
        "{err}"
    );
    // Whole file claims gzip but is not.
    let mut fake = vec![0x1f, 0x8b, 8, 0];
    fake.extend_from_slice(b"garbage garbage");
    expect_error(
        "b.surf.gii.gz",
        &fake,
        surface,
        "gzip-compressed but does not decompress",
    );
    // Wrong element count vs Dim0 × Dim1.
    let wrong = one_array(
        "NIFTI_INTENT_VECTOR",
        "NIFTI_TYPE_FLOAT32",
        &[3, 2],
        vec![1.0; 6],
        Enc::Ascii,
    );
    let xml = document(&[wrong.xml_with_data("1 2 3 4 5")], "");
    expect_error(
        "w.func.gii",
        xml.as_bytes(),
        vertex_data,
        "the ASCII data holds 5 values, but Dim0 × Dim1 = 3 × 2 = 6",
    );
    for enc in [Enc::Base64, Enc::GzipBase64] {
        let short = one_array(
            "NIFTI_INTENT_VECTOR",
            "NIFTI_TYPE_FLOAT32",
            &[3, 2],
            vec![1.0; 5],
            enc,
        );
        let liar = Array {
            dims: vec![3, 2],
            ..short.clone()
        };
        let xml = document(&[liar.xml_with_data(&short.data_text())], "");
        expect_error(
            "w.func.gii",
            xml.as_bytes(),
            vertex_data,
            "the data holds 20 bytes, but Dim0 × Dim1 = 3 × 2 = 6 of NIFTI_TYPE_FLOAT32 takes 24 bytes",
        );
    }
    let xml = document(&[shape(Enc::Ascii).xml_with_data("1 2 three 4")], "");
    expect_error(
        "a.shape.gii",
        xml.as_bytes(),
        vertex_data,
        "ASCII value 2 is 'three', not a number",
    );
    let ints = one_array(
        "NIFTI_INTENT_LABEL",
        "NIFTI_TYPE_INT32",
        &[2],
        vec![1.0; 2],
        Enc::Ascii,
    );
    let xml = document(&[ints.xml_with_data("1 2.5")], "");
    expect_error(
        "a.label.gii",
        xml.as_bytes(),
        vertex_data,
        "'2.5', not an integer",
    );
}

#[test]
fn gifti_header_errors() {
    let base = one_array(
        "NIFTI_INTENT_SHAPE",
        "NIFTI_TYPE_FLOAT32",
        &[2],
        vec![1.0, 2.0],
        Enc::Base64,
    )
    .xml();
    let cases = [
        (
            "NIFTI_TYPE_FLOAT32",
            "NIFTI_TYPE_COMPLEX64",
            "DataType NIFTI_TYPE_COMPLEX64, which is not supported",
        ),
        (
            "Encoding=\"Base64Binary\"",
            "Encoding=\"ExternalFileBinary\"",
            "names no ExternalFileName",
        ),
        (
            "Encoding=\"Base64Binary\"",
            "Encoding=\"Base85\"",
            "Encoding \"Base85\"; expected ASCII, Base64Binary, GZipBase64Binary or ExternalFileBinary",
        ),
        (
            "Endian=\"LittleEndian\"",
            "Endian=\"MiddleEndian\"",
            "Endian MiddleEndian",
        ),
        (
            "RowMajorOrder",
            "DiagonalOrder",
            "ArrayIndexingOrder DiagonalOrder",
        ),
        (
            "Dimensionality=\"1\"",
            "Dimensionality=\"0\"",
            "Dimensionality '0'; expected 1 to 6",
        ),
        ("Dim0=\"2\"", "Dim0=\"-2\"", "Dim0=\"-2\", not a count"),
        ("Dim0=\"2\"", "", "has no Dim0 attribute"),
        (
            "DataType=\"NIFTI_TYPE_FLOAT32\"",
            "",
            "has no DataType attribute",
        ),
    ];
    for (from, to, expected) in cases {
        assert!(base.contains(from), "{from}");
        let xml = document(&[base.replace(from, to)], "");
        expect_error("h.shape.gii", xml.as_bytes(), vertex_data, expected);
    }
    let xml = document(std::slice::from_ref(&base), "")
        .replace("NumberOfDataArrays=\"1\"", "NumberOfDataArrays=\"2\"");
    expect_error(
        "h.shape.gii",
        xml.as_bytes(),
        vertex_data,
        "announces 2 data arrays, but the file holds 1",
    );
    expect_error(
        "h.gii",
        b"<VTKFile type=\"PolyData\"></VTKFile>",
        vertex_data,
        "the root element is <VTKFile>",
    );
    expect_error("h.gii", b"plain text", vertex_data, "not a GIFTI file");
    expect_error(
        "h.gii",
        b"<GIFTI><MetaData></GIFTI>",
        vertex_data,
        "truncated or corrupt GIFTI XML",
    );
    expect_error(
        "h.gii",
        b"<GIFTI><DataArray></DataArray></GIFTI>",
        vertex_data,
        "has no DataType attribute",
    );
    let err = expect_error(
        "h.gii",
        b"<GIFTI><MetaData>",
        vertex_data,
        "truncated GIFTI file",
    );
    assert!(err.problem.contains("inside <MetaData>"), "{err}");
    expect_error("h.gii", b"<GIFTI>&bogus;</GIFTI>", vertex_data, "entity");
}

#[test]
fn gifti_surface_errors() {
    let (points, triangles) = square();
    let p = pointset(&points);
    let t = triangle(&triangles);
    let surf = |arrays: &[Array]| document(&arrays.iter().map(Array::xml).collect::<Vec<_>>(), "");
    // Triangle ids out of range, negative.
    let mut bad = t.clone();
    bad.values[7] = 5.0;
    expect_error(
        "s.surf.gii",
        surf(&[p.clone(), bad]).as_bytes(),
        surface,
        "triangle 2 refers to point 5, but there are only 5 points",
    );
    let mut neg = t.clone();
    neg.values[0] = -1.0;
    expect_error(
        "s.surf.gii",
        surf(&[p.clone(), neg]).as_bytes(),
        surface,
        "triangle 0 refers to point -1, which is negative",
    );
    // Non-finite coordinates, in binary and ASCII.
    let mut inf = p.clone();
    inf.values[4] = f64::INFINITY;
    expect_error(
        "s.surf.gii",
        surf(&[inf.clone(), t.clone()]).as_bytes(),
        surface,
        "point 1 has a non-finite coordinate",
    );
    let ascii_nan = p.clone().encoded(Enc::Ascii, false, false);
    let text = ascii_nan.data_text().replacen("0.5", "NaN", 1);
    let xml = document(&[ascii_nan.xml_with_data(&text), t.xml()], "");
    expect_error(
        "s.surf.gii",
        xml.as_bytes(),
        surface,
        "point 0 has a non-finite coordinate",
    );
    // Shapes and types.
    let flat2 = Array::new(
        "NIFTI_INTENT_POINTSET",
        "NIFTI_TYPE_FLOAT32",
        &[5, 2],
        vec![0.0; 10],
    );
    expect_error(
        "s.surf.gii",
        surf(&[flat2, t.clone()]).as_bytes(),
        surface,
        "has dimensions [5, 2]; expected N × 3",
    );
    let float_ids = Array {
        data_type: "NIFTI_TYPE_FLOAT32",
        ..t.clone()
    };
    expect_error(
        "s.surf.gii",
        surf(&[p.clone(), float_ids]).as_bytes(),
        surface,
        "triangles need an integer type",
    );
    expect_error(
        "s.surf.gii",
        surf(&[p.clone(), p.clone(), t.clone()]).as_bytes(),
        surface,
        "holds 2 NIFTI_INTENT_POINTSET arrays",
    );
    expect_error(
        "s.surf.gii",
        surf(std::slice::from_ref(&p)).as_bytes(),
        surface,
        "no NIFTI_INTENT_TRIANGLE array",
    );
    let odd = Array::new(
        "NIFTI_INTENT_SHAPE",
        "NIFTI_TYPE_FLOAT32",
        &[3],
        vec![0.0; 3],
    )
    .named("odd");
    expect_error(
        "s.surf.gii",
        surf(&[p, t, odd]).as_bytes(),
        surface,
        "'odd') has 3 tuples, but the surface has 5 points and 4 triangles",
    );
}

#[test]
fn missing_files_and_unknown_kinds() {
    let path = Path::new("/nonexistent-dir-bhf/lh.pial");
    for r in read_all(path) {
        let e = r.unwrap_err();
        assert_names_file(&e, path);
        assert!(e.problem.contains("cannot read the file"), "{e}");
    }
    let err = expect_error("notes.txt", b"hello", surface, "unrecognised file");
    assert!(err.problem.contains("not GIFTI (.gii, .gii.gz)"), "{err}");
}
