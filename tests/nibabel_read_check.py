"""Reads bhf's GIFTI and FreeSurfer outputs with nibabel (PyPI) and checks what they promise.
Usage: nibabel_read_check.py CORTEX_OUTPUT_DIR RESAMPLED.func.gii RESAMPLED_CURV VERTICES STRUCTURE
(STRUCTURE: the AnatomicalStructurePrimary the job's hemisphere gives, e.g. CortexLeft)"""

import sys
from pathlib import Path

import numpy as np
import nibabel as nib


def require(condition, message):
    if not condition:
        sys.exit(message)


def check_flat_map(out, vertices, structure):
    path = out / "flat.surf.gii"
    flat = nib.load(path)
    points = flat.agg_data("pointset")
    triangles = flat.agg_data("triangle")
    require(points.shape == (vertices, 3) and np.all(points[:, 2] == 0), f"{path}: {points.shape}, not a flat surface of {vertices} vertices")
    require(triangles.max() < len(points), f"{path}: a triangle refers past the points")
    pointset = flat.get_arrays_from_intent("NIFTI_INTENT_POINTSET")[0].meta
    require(pointset.get("GeometricType") == "Flat", f"{path}: GeometricType is {pointset.get('GeometricType')}")
    for meta in [flat.meta, pointset]:
        require(meta.get("AnatomicalStructurePrimary") == structure, f"{path}: AnatomicalStructurePrimary is {meta.get('AnatomicalStructurePrimary')}")
    # The cut's vertices belong to no triangle and sit on the rim.
    cut = np.setdiff1d(np.arange(vertices), triangles.ravel())
    require(len(cut) > 0 and np.allclose(np.hypot(points[cut, 0], points[cut, 1]), 1, atol=1e-6), f"{path}: cut vertices off the rim")

    path = out / "flat.func.gii"
    func = nib.load(path)
    require(func.meta.get("AnatomicalStructurePrimary") == structure, f"{path}: no AnatomicalStructurePrimary {structure}")
    arrays = {a.meta.get("Name"): a.data for a in func.darrays}
    require(list(arrays) == ["u", "v", "subproblem", "landmark", "abs_mu"], f"{path}: arrays {list(arrays)}")
    for name, a in arrays.items():
        require(a.shape == (vertices,), f"{path}: '{name}' has shape {a.shape}, expected ({vertices},)")
    kept = np.setdiff1d(np.arange(vertices), cut)
    require(np.allclose(arrays["u"][kept], points[kept, 0]) and np.allclose(arrays["v"][kept], points[kept, 1]),
            f"{path}: u, v are not the flat surface's coordinates")
    require(np.isnan(arrays["u"][cut]).all() and (arrays["subproblem"][cut] == -1).all(), f"{path}: the cut's vertices have values")
    require(np.isfinite(arrays["abs_mu"][kept]).all() and (arrays["abs_mu"][kept] < 1).all(), f"{path}: |mu| not in [0, 1)")
    landmark = arrays["landmark"]
    require(set(np.unique(landmark)) >= {-1, 0}, f"{path}: no landmark ids")
    print(f"nibabel reads {out}/flat.surf.gii and flat.func.gii: {vertices} vertices ({len(cut)} on the rim), {structure}, "
          f"{len(arrays)} arrays")


def main():
    out, gifti, curv = Path(sys.argv[1]), sys.argv[2], sys.argv[3]
    vertices, structure = int(sys.argv[4]), sys.argv[5]
    check_flat_map(out, vertices, structure)
    data = nib.load(gifti).darrays[0].data
    require(data.shape == (vertices,), f"{gifti}: {data.shape} values, expected {vertices}")
    require(np.isnan(data).any() and np.isfinite(data).sum() > vertices // 2,
            f"{gifti}: expected numbers on the cortex and NaN on the medial wall")
    values = nib.freesurfer.read_morph_data(curv)
    require(values.shape == (vertices,), f"{curv}: {values.shape} values, expected {vertices}")
    require(np.array_equal(np.isnan(values), np.isnan(data)) and
            np.allclose(values[np.isfinite(values)], data[np.isfinite(data)]),
            f"{curv}: differs from {gifti}")
    print(f"nibabel reads {gifti} and {curv} ({vertices} values)")
    print("1 passed, 0 failed: nibabel reads the GIFTI and curv outputs")


if __name__ == "__main__":
    main()
