"""Reads bhf's GIFTI and FreeSurfer outputs with nibabel (PyPI) and checks what they promise.
Usage: nibabel_read_check.py CORTEX_OUTPUT_DIR RESAMPLED.func.gii RESAMPLED_CURV VERTICES"""

import sys
from pathlib import Path

import numpy as np
import nibabel as nib


def require(condition, message):
    if not condition:
        sys.exit(message)


def main():
    out, gifti, curv, vertices = Path(sys.argv[1]), sys.argv[2], sys.argv[3], int(sys.argv[4])
    flat = nib.load(out / "flat.gii")
    points = flat.agg_data("pointset")
    triangles = flat.agg_data("triangle")
    require(points.shape[1] == 3 and np.all(points[:, 2] == 0), f"{out}/flat.gii: not a flat surface")
    require(triangles.max() < len(points), f"{out}/flat.gii: a triangle refers past the points")
    data = nib.load(gifti).darrays[0].data
    require(data.shape == (vertices,), f"{gifti}: {data.shape} values, expected {vertices}")
    require(np.isnan(data).any() and np.isfinite(data).sum() > vertices // 2,
            f"{gifti}: expected numbers on the cortex and NaN on the medial wall")
    values = nib.freesurfer.read_morph_data(curv)
    require(values.shape == (vertices,), f"{curv}: {values.shape} values, expected {vertices}")
    require(np.array_equal(np.isnan(values), np.isnan(data)) and
            np.allclose(values[np.isfinite(values)], data[np.isfinite(data)]),
            f"{curv}: differs from {gifti}")
    print(f"nibabel reads {out}/flat.gii ({len(points)} points), {gifti} and {curv} ({vertices} values)")


if __name__ == "__main__":
    main()
