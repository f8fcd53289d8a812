//! Hand-made GIFTI files for the tests: the XML is written here, byte by byte, in every
//! encoding, byte order and indexing order the format has.
#![allow(dead_code)]

use std::io::Write;

use base64::Engine as _;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Enc {
    Ascii,
    Base64,
    GzipBase64,
}

impl Enc {
    pub const ALL: [Enc; 3] = [Enc::Ascii, Enc::Base64, Enc::GzipBase64];

    pub fn name(self) -> &'static str {
        match self {
            Enc::Ascii => "ASCII",
            Enc::Base64 => "Base64Binary",
            Enc::GzipBase64 => "GZipBase64Binary",
        }
    }
}

/// A GIFTI DataArray to be written.
#[derive(Debug, Clone)]
pub struct Array {
    pub intent: &'static str,
    pub data_type: &'static str,
    pub dims: Vec<usize>,
    /// Values in row-major order; written in the order `column_major` asks for.
    pub values: Vec<f64>,
    pub name: Option<String>,
    pub encoding: Enc,
    pub big_endian: bool,
    pub column_major: bool,
}

impl Array {
    pub fn new(
        intent: &'static str,
        data_type: &'static str,
        dims: &[usize],
        values: Vec<f64>,
    ) -> Self {
        Array {
            intent,
            data_type,
            dims: dims.to_vec(),
            values,
            name: None,
            encoding: Enc::Base64,
            big_endian: false,
            column_major: false,
        }
    }

    pub fn named(mut self, name: &str) -> Self {
        self.name = Some(name.to_string());
        self
    }

    pub fn encoded(mut self, encoding: Enc, big_endian: bool, column_major: bool) -> Self {
        self.encoding = encoding;
        self.big_endian = big_endian;
        self.column_major = column_major;
        self
    }

    /// The values in stored order.
    fn stored(&self) -> Vec<f64> {
        if !self.column_major || self.dims.len() != 2 {
            return self.values.clone();
        }
        let (r, c) = (self.dims[0], self.dims[1]);
        let mut out = Vec::with_capacity(r * c);
        for j in 0..c {
            for i in 0..r {
                out.push(self.values[i * c + j]);
            }
        }
        out
    }

    /// The raw bytes of the values in stored order.
    pub fn bytes(&self) -> Vec<u8> {
        let be = self.big_endian;
        let mut out = Vec::new();
        for v in self.stored() {
            macro_rules! put {
                ($t:ty) => {{
                    let x = v as $t;
                    out.extend_from_slice(&if be { x.to_be_bytes() } else { x.to_le_bytes() });
                }};
            }
            match self.data_type {
                "NIFTI_TYPE_UINT8" => put!(u8),
                "NIFTI_TYPE_INT8" => put!(i8),
                "NIFTI_TYPE_INT16" => put!(i16),
                "NIFTI_TYPE_UINT16" => put!(u16),
                "NIFTI_TYPE_INT32" => put!(i32),
                "NIFTI_TYPE_UINT32" => put!(u32),
                "NIFTI_TYPE_INT64" => put!(i64),
                "NIFTI_TYPE_UINT64" => put!(u64),
                "NIFTI_TYPE_FLOAT32" => put!(f32),
                "NIFTI_TYPE_FLOAT64" => put!(f64),
                other => panic!("test helper: no byte layout for {other}"),
            }
        }
        out
    }

    /// The text of the `<Data>` element.
    pub fn data_text(&self) -> String {
        match self.encoding {
            Enc::Ascii => {
                let words: Vec<String> = self.stored().iter().map(|v| format!("{v}")).collect();
                // Rows on lines; column-major values one a line, the layout nibabel reads as
                // the stored order (rows of a column-major array on lines are read as rows).
                let rows = self.dims.get(1).copied().unwrap_or(1).max(1);
                let per_line = if self.column_major { 1 } else { rows };
                words
                    .chunks(per_line)
                    .map(|c| c.join(" "))
                    .collect::<Vec<_>>()
                    .join("\n")
            }
            Enc::Base64 => wrap(&b64(&self.bytes())),
            Enc::GzipBase64 => wrap(&b64(&zlib(&self.bytes()))),
        }
    }

    pub fn xml(&self) -> String {
        self.xml_with_data(&self.data_text())
    }

    /// The `<DataArray>` element with `data` as the content of `<Data>`.
    pub fn xml_with_data(&self, data: &str) -> String {
        let mut s = format!(
            "  <DataArray Intent=\"{}\"\n             DataType=\"{}\"\n             ArrayIndexingOrder=\"{}\"\n             Dimensionality=\"{}\"",
            self.intent,
            self.data_type,
            if self.column_major { "ColumnMajorOrder" } else { "RowMajorOrder" },
            self.dims.len()
        );
        for (k, d) in self.dims.iter().enumerate() {
            s.push_str(&format!("\n             Dim{k}=\"{d}\""));
        }
        s.push_str(&format!(
            "\n             Encoding=\"{}\"\n             Endian=\"{}\"\n             ExternalFileName=\"\"\n             ExternalFileOffset=\"\">\n",
            self.encoding.name(),
            if self.big_endian { "BigEndian" } else { "LittleEndian" }
        ));
        s.push_str("    <MetaData>\n");
        if let Some(n) = &self.name {
            s.push_str(&format!(
                "      <MD>\n        <Name><![CDATA[Name]]></Name>\n        <Value><![CDATA[{n}]]></Value>\n      </MD>\n"
            ));
        }
        s.push_str(
            "      <MD>\n        <Name>Description</Name>\n        <Value>made by a test &amp; by hand</Value>\n      </MD>\n",
        );
        s.push_str("    </MetaData>\n");
        if self.intent == "NIFTI_INTENT_POINTSET" {
            s.push_str(
                "    <CoordinateSystemTransformMatrix>\n      <DataSpace><![CDATA[NIFTI_XFORM_TALAIRACH]]></DataSpace>\n      <TransformedSpace><![CDATA[NIFTI_XFORM_TALAIRACH]]></TransformedSpace>\n      <MatrixData>1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1</MatrixData>\n    </CoordinateSystemTransformMatrix>\n",
            );
        }
        s.push_str(&format!("    <Data>{data}</Data>\n  </DataArray>\n"));
        s
    }
}

fn b64(bytes: &[u8]) -> String {
    base64::engine::general_purpose::STANDARD.encode(bytes)
}

/// Splits base64 text into lines of 76 characters, as some writers do (readers must cope).
fn wrap(text: &str) -> String {
    text.as_bytes()
        .chunks(76)
        .map(|c| std::str::from_utf8(c).unwrap())
        .collect::<Vec<_>>()
        .join("\n")
}

pub fn zlib(bytes: &[u8]) -> Vec<u8> {
    let mut z = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::default());
    z.write_all(bytes).unwrap();
    z.finish().unwrap()
}

pub fn gzip(bytes: &[u8]) -> Vec<u8> {
    let mut z = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::default());
    z.write_all(bytes).unwrap();
    z.finish().unwrap()
}

/// A whole GIFTI document holding `arrays` (already as XML) and `label_table` (XML or "").
pub fn document(arrays: &[String], label_table: &str) -> String {
    format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<!DOCTYPE GIFTI SYSTEM \"http://www.nitrc.org/frs/download.php/115/gifti.dtd\">\n<GIFTI Version=\"1.0\" NumberOfDataArrays=\"{}\">\n  <MetaData>\n    <MD>\n      <Name><![CDATA[UserName]]></Name>\n      <Value><![CDATA[test]]></Value>\n    </MD>\n  </MetaData>\n{}\n{}</GIFTI>\n",
        arrays.len(),
        if label_table.is_empty() { "  <LabelTable/>" } else { label_table },
        arrays.concat()
    )
}

/// A 5-point, 4-triangle square pyramid's base fan: points 0..4 on a unit square around
/// point 4 at its centre (z varies so every coordinate differs).
pub fn square() -> (Vec<[f64; 3]>, Vec<[usize; 3]>) {
    let points = vec![
        [0.0, 0.0, 0.5],
        [1.0, 0.0, -0.25],
        [1.0, 1.0, 0.125],
        [0.0, 1.0, 2.0],
        [0.5, 0.5, -1.5],
    ];
    let triangles = vec![[0, 1, 4], [1, 2, 4], [2, 3, 4], [3, 0, 4]];
    (points, triangles)
}

pub fn pointset(points: &[[f64; 3]]) -> Array {
    Array::new(
        "NIFTI_INTENT_POINTSET",
        "NIFTI_TYPE_FLOAT32",
        &[points.len(), 3],
        points.iter().flatten().copied().collect(),
    )
}

pub fn triangle(triangles: &[[usize; 3]]) -> Array {
    Array::new(
        "NIFTI_INTENT_TRIANGLE",
        "NIFTI_TYPE_INT32",
        &[triangles.len(), 3],
        triangles.iter().flatten().map(|&i| i as f64).collect(),
    )
}
