//! The FreeSurfer fsaverage5 left hemisphere shipped in data/fsaverage5 (from nilearn's wheel,
//! see data/README.md): surfaces and per-vertex data read with the counts FreeSurfer has.

use std::collections::HashSet;
use std::path::PathBuf;

use bhf_io::{inspect_file, read_surface, read_vertex_data, MeshData};

const VERTICES: usize = 10242;
const FACES: usize = 20480;

fn data(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../data/fsaverage5")
        .join(name)
}

fn surface(name: &str) -> MeshData {
    read_surface(&data(name)).unwrap_or_else(|e| panic!("{e}"))
}

/// V - E + F of a triangle mesh, E counted as distinct undirected edges.
fn euler_characteristic(m: &MeshData) -> i64 {
    let mut edges = HashSet::new();
    for t in &m.triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            edges.insert((a.min(b), a.max(b)));
        }
    }
    m.points.len() as i64 - edges.len() as i64 + m.triangles.len() as i64
}

#[test]
fn closed_surfaces_have_fsaverage5_counts_and_topology() {
    let pial = surface("pial_left.gii.gz");
    assert_eq!((pial.points.len(), pial.triangles.len()), (VERTICES, FACES));
    // A closed genus-0 surface: a sphere's topology.
    assert_eq!(euler_characteristic(&pial), 2);
    assert!(pial.point_data.is_empty() && pial.cell_data.is_empty());
    // The left hemisphere lies at x <= ~0 (RAS), within a head's size.
    assert!(pial
        .points
        .iter()
        .all(|p| p[0] < 2.0 && p.iter().all(|c| c.abs() < 110.0)));
    for name in [
        "white_left.gii.gz",
        "infl_left.gii.gz",
        "sphere_left.gii.gz",
    ] {
        let m = surface(name);
        assert_eq!(m.points.len(), VERTICES, "{name}");
        // FreeSurfer surfaces of one subject share their triangles, vertex for vertex.
        assert_eq!(m.triangles, pial.triangles, "{name}");
        assert_ne!(m.points, pial.points, "{name}");
    }
    let sphere = surface("sphere_left.gii.gz");
    for p in &sphere.points {
        let r = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
        assert!((r - 100.0).abs() < 0.01, "sphere radius {r}");
    }
}

#[test]
fn flat_map_is_a_cut_planar_patch() {
    let flat = surface("flat_left.gii.gz");
    assert_eq!((flat.points.len(), flat.triangles.len()), (VERTICES, 18654));
    let pial = surface("pial_left.gii.gz");
    let sorted = |t: &[usize; 3]| {
        let mut s = *t;
        s.sort_unstable();
        s
    };
    let closed: HashSet<[usize; 3]> = pial.triangles.iter().map(sorted).collect();
    assert!(flat.triangles.iter().all(|t| closed.contains(&sorted(t))));
    let mut used = vec![false; VERTICES];
    for t in &flat.triangles {
        for &i in t {
            used[i] = true;
        }
    }
    // The vertices of the patch are planar (z = 0); the 777 cut away keep 3-D coordinates.
    assert!((0..VERTICES)
        .filter(|&i| used[i])
        .all(|i| flat.points[i][2] == 0.0));
    assert_eq!(used.iter().filter(|&&u| !u).count(), 777);
}

#[test]
fn per_vertex_data_has_one_value_per_vertex() {
    for (file, freesurfer_name) in [
        ("sulc_left.gii.gz", "lh.sulc"),
        ("curv_left.gii.gz", "lh.curv"),
        ("thick_left.gii.gz", "lh.thickness"),
    ] {
        let arrays = read_vertex_data(&data(file)).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(arrays.len(), 1, "{file}");
        assert_eq!(arrays[0].components, 1);
        assert_eq!(arrays[0].len(), VERTICES, "{file}");
        assert!(
            arrays[0].name.ends_with(freesurfer_name),
            "{}",
            arrays[0].name
        );
        assert!(arrays[0].values.iter().all(|v| v.is_finite()));
        let info = inspect_file(&data(file)).unwrap();
        assert_eq!(info.format, "GIFTI");
        assert_eq!(info.encoding, "gzip, GZipBase64Binary");
        assert_eq!((info.vertices, info.faces), (Some(VERTICES), None));
        assert_eq!(info.arrays[0].data_type, "NIFTI_TYPE_FLOAT32");
    }
    let thick = &read_vertex_data(&data("thick_left.gii.gz")).unwrap()[0].values;
    let curv = &read_vertex_data(&data("curv_left.gii.gz")).unwrap()[0].values;
    // The medial wall is where thickness is 0 (curvature is 0 there too).
    let wall: Vec<usize> = (0..VERTICES).filter(|&i| thick[i] == 0.0).collect();
    assert_eq!(wall.len(), 263);
    assert!(wall.iter().all(|&i| curv[i] == 0.0));
    assert!(thick.iter().all(|&t| (-0.01..5.0).contains(&t)));
}

#[test]
fn inspect_reports_the_surfaces() {
    for name in [
        "pial_left.gii.gz",
        "white_left.gii.gz",
        "infl_left.gii.gz",
        "sphere_left.gii.gz",
    ] {
        let info = inspect_file(&data(name)).unwrap();
        assert_eq!(info.format, "GIFTI");
        assert_eq!(info.encoding, "gzip, GZipBase64Binary");
        assert_eq!(
            (info.vertices, info.faces),
            (Some(VERTICES), Some(FACES)),
            "{name}"
        );
        assert!(info.arrays.is_empty());
    }
}
