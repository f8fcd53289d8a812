//! FreeSurfer files laid out byte by byte for the tests (big-endian throughout).
#![allow(dead_code)]

use std::io::Write;

pub const INFO_LINE: &str = "created by bhf-io tests on Tue Jan  1 00:00:00 2030\n\n";

/// A triangle surface file: magic 0xFF 0xFF 0xFE, the comment line ending in two newlines,
/// vertex and face counts (int32), coordinates (float32), vertex ids (int32).
pub fn surface_bytes(points: &[[f64; 3]], triangles: &[[usize; 3]]) -> Vec<u8> {
    let mut b = vec![0xFF, 0xFF, 0xFE];
    b.extend_from_slice(INFO_LINE.as_bytes());
    b.extend_from_slice(&(points.len() as i32).to_be_bytes());
    b.extend_from_slice(&(triangles.len() as i32).to_be_bytes());
    for p in points {
        for &c in p {
            b.extend_from_slice(&(c as f32).to_be_bytes());
        }
    }
    for t in triangles {
        for &i in t {
            b.extend_from_slice(&(i as i32).to_be_bytes());
        }
    }
    b
}

/// A "new-style" curv file: magic 0xFF 0xFF 0xFF, vertex count, face count, values per vertex
/// (1), then the values (float32).
pub fn curv_bytes(values: &[f32], faces: i32) -> Vec<u8> {
    let mut b = vec![0xFF, 0xFF, 0xFF];
    b.extend_from_slice(&(values.len() as i32).to_be_bytes());
    b.extend_from_slice(&faces.to_be_bytes());
    b.extend_from_slice(&1i32.to_be_bytes());
    for v in values {
        b.extend_from_slice(&v.to_be_bytes());
    }
    b
}

pub struct Region {
    pub id: i32,
    pub name: String,
    pub rgba: [i32; 4],
}

impl Region {
    pub fn new(id: i32, name: &str, rgba: [i32; 4]) -> Self {
        Region {
            id,
            name: name.into(),
            rgba,
        }
    }
}

/// An annot file with a version-2 colour table: vertex count, (vertex, code) pairs, 1 (a
/// colour table follows), -2 (version), the maximum id + 1, the table's file name, the entry
/// count, then per entry id, name length, name (NUL-terminated), r, g, b, alpha.
pub fn annot_bytes(n_vertices: i32, pairs: &[(i32, i32)], regions: &[Region]) -> Vec<u8> {
    let mut b = Vec::new();
    let int = |b: &mut Vec<u8>, v: i32| b.extend_from_slice(&v.to_be_bytes());
    int(&mut b, n_vertices);
    for &(v, code) in pairs {
        int(&mut b, v);
        int(&mut b, code);
    }
    int(&mut b, 1);
    int(&mut b, -2);
    int(&mut b, regions.iter().map(|r| r.id).max().unwrap_or(-1) + 1);
    let file = b"/usr/local/freesurfer/FreeSurferColorLUT.txt\0";
    int(&mut b, file.len() as i32);
    b.extend_from_slice(file);
    int(&mut b, regions.len() as i32);
    for r in regions {
        int(&mut b, r.id);
        int(&mut b, r.name.len() as i32 + 1);
        b.extend_from_slice(r.name.as_bytes());
        b.push(0);
        for c in r.rgba {
            int(&mut b, c);
        }
    }
    b
}

/// An ASCII label file as FreeSurfer writes it.
pub fn label_text(entries: &[(usize, [f64; 3], f64)]) -> String {
    let mut s = format!(
        "#!ascii label  , from subject fsaverage5 vox2ras=TkReg\n{}\n",
        entries.len()
    );
    for (v, p, value) in entries {
        s.push_str(&format!("{v}  {}  {}  {} {}\n", p[0], p[1], p[2], value));
    }
    s
}

pub fn gzip(bytes: &[u8]) -> Vec<u8> {
    let mut z = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::default());
    z.write_all(bytes).unwrap();
    z.finish().unwrap()
}
