//! The file conventions every command shares: points are the source positions (`x, y, 0` for
//! a planar domain), a map's values are the point array `f` (Re, Im, 0), a Beltrami
//! coefficient is the cell array `mu` (2 components, or 3 with the third 0).

use crate::shown;
use anyhow::{bail, Context, Result};
use bhf_io::{DataArray, MeshData};
use bhf_mesh::{differentials, TriMesh, C64};
use std::path::Path;

/// A mesh file read and checked: its raw contents and the validated mesh.
pub struct Domain {
    pub data: MeshData,
    pub mesh: TriMesh,
}

/// Reads `path` and builds its mesh; every problem names the file.
pub fn read_domain(path: &Path) -> Result<Domain> {
    let data = bhf_io::read_mesh(path)?;
    let mesh = TriMesh::new(data.points.clone(), data.triangles.clone())
        .with_context(|| format!("{}: not a usable triangle mesh", shown(path)))?;
    Ok(Domain { data, mesh })
}

/// The cell array `name` as a Beltrami coefficient per face: 2 components (or 3 with the
/// third 0), finite, `|μ| < 1`.
pub fn read_mu(path: &Path, data: &MeshData, name: &str) -> Result<Vec<C64>> {
    let file = shown(path);
    let array = data
        .cell_array(name)
        .with_context(|| format!("{file}: no cell array '{name}' (the Beltrami coefficient)"))?;
    if !(array.components == 2 || array.components == 3) {
        bail!("{file}: cell array '{name}' has {} components; expected 2 (Re, Im) or 3 with the third 0", array.components);
    }
    (0..array.len())
        .map(|face| {
            let tuple = array.tuple(face);
            let mu = C64::new(tuple[0], tuple[1]);
            if !(mu.re.is_finite() && mu.im.is_finite()) {
                bail!("{file}: '{name}' of face {face} is not finite");
            }
            if array.components == 3 && tuple[2] != 0.0 {
                bail!(
                    "{file}: '{name}' of face {face} has a non-zero third component {}",
                    tuple[2]
                );
            }
            if !(mu.norm() < 1.0) {
                bail!(
                    "{file}: |{name}| = {} at face {face}; a Beltrami coefficient needs |μ| < 1",
                    mu.norm()
                );
            }
            Ok(mu)
        })
        .collect()
}

/// The point array `name` as a map: 2 components, or 3 with the third 0; finite.
pub fn read_map(path: &Path, data: &MeshData, name: &str) -> Result<Vec<C64>> {
    let file = shown(path);
    let array = data
        .point_array(name)
        .with_context(|| format!("{file}: no point array '{name}' (the map's values)"))?;
    if !(array.components == 2 || array.components == 3) {
        bail!("{file}: point array '{name}' has {} components; expected 2 (Re, Im) or 3 with the third 0", array.components);
    }
    (0..array.len())
        .map(|v| {
            let t = array.tuple(v);
            if !(t[0].is_finite() && t[1].is_finite()) {
                bail!("{file}: '{name}' of vertex {v} is not finite");
            }
            if array.components == 3 && t[2] != 0.0 {
                bail!(
                    "{file}: '{name}' of vertex {v} has a non-zero third component {}",
                    t[2]
                );
            }
            Ok(C64::new(t[0], t[1]))
        })
        .collect()
}

/// The point array `name` as per-vertex flags: one component, every value 0 or 1.
pub fn read_mask(path: &Path, data: &MeshData, name: &str) -> Result<Vec<bool>> {
    let file = shown(path);
    let array = data.point_array(name).with_context(|| {
        format!("{file}: no point array '{name}' (1 marks a vertex to inpaint)")
    })?;
    if array.components != 1 {
        bail!(
            "{file}: point array '{name}' has {} components; expected 1",
            array.components
        );
    }
    array
        .values
        .iter()
        .enumerate()
        .map(|(v, &x)| {
            if x == 0.0 || x == 1.0 {
                Ok(x == 1.0)
            } else {
                bail!("{file}: '{name}' of vertex {v} is {x}; expected 0 or 1")
            }
        })
        .collect()
}

/// The start map of a reconstruction: the identity of a planar domain.
pub fn identity_of_planar(path: &Path, mesh: &TriMesh) -> Result<Vec<C64>> {
    if !mesh.is_planar() {
        bail!(
            "{}: the mesh is a 3D surface; this command needs a planar domain (all z = 0)",
            shown(path)
        );
    }
    Ok(mesh.source_points())
}

/// A map file: the domain's points and faces, the map `f`, and per face its `mu`, `abs_mu`,
/// `jacobian`, plus any `extra_cells` (e.g. the target coefficient).
pub fn map_output(mesh: &TriMesh, f: &[C64], extra_cells: Vec<DataArray>) -> MeshData {
    let d = differentials(mesh, f);
    let mu: Vec<C64> = d.iter().map(|x| x.mu()).collect();
    let mut cell_data = vec![
        complex_array("mu", &mu, 2),
        DataArray::new("abs_mu", 1, mu.iter().map(|m| m.norm()).collect()),
        DataArray::new("jacobian", 1, d.iter().map(|x| x.jacobian()).collect()),
    ];
    cell_data.extend(extra_cells);
    MeshData {
        points: mesh.positions().to_vec(),
        triangles: mesh.faces().to_vec(),
        lines: Vec::new(),
        point_data: vec![complex_array("f", f, 3)],
        cell_data,
        tcoords: None,
    }
}

/// Complex values as an array of `components` (2, or 3 with a 0 third) per tuple.
pub fn complex_array(name: &str, values: &[C64], components: usize) -> DataArray {
    let mut flat = Vec::with_capacity(values.len() * components);
    for v in values {
        flat.extend_from_slice(&[v.re, v.im, 0.0][..components]);
    }
    DataArray::new(name, components, flat)
}
