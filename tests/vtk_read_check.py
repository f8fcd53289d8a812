"""Reads bhf's VTK outputs with the real VTK library (the `vtk` package from PyPI) and checks
that the arrays the pipeline promises are there. Usage: vtk_read_check.py OUTPUT_DIR"""

import sys
from pathlib import Path

import vtk


def read(path):
    reader = vtk.vtkXMLPolyDataReader()
    reader.SetFileName(str(path))
    reader.Update()
    if reader.GetErrorCode() != 0:
        sys.exit(f"{path}: VTK could not read it (error {reader.GetErrorCode()})")
    return reader.GetOutput()


def require(condition, message):
    if not condition:
        sys.exit(message)


def check_mesh(path):
    data = read(path)
    require(data.GetNumberOfPoints() > 0 and data.GetNumberOfPolys() > 0, f"{path}: no triangles")
    points, cells = data.GetPointData(), data.GetCellData()
    for name in ["uv", "subproblem", "landmark", "sulc"]:
        require(points.GetArray(name) is not None, f"{path}: point array '{name}' missing")
    for name in ["abs_mu", "jacobian"]:
        require(cells.GetArray(name) is not None, f"{path}: cell array '{name}' missing")
    tcoords = points.GetTCoords()
    require(tcoords is not None and tcoords.GetName() == "uv", f"{path}: uv is not the TCoords")
    jacobian = cells.GetArray("jacobian")
    require(min(jacobian.GetValue(i) for i in range(jacobian.GetNumberOfTuples())) > 0, f"{path}: a flipped face")
    print(f"{path}: {data.GetNumberOfPoints()} points, {data.GetNumberOfPolys()} triangles, arrays ok")


def check_landmarks(path):
    data = read(path)
    require(data.GetNumberOfLines() > 0, f"{path}: no polylines")
    require(data.GetPointData().GetArray("is_target") is not None, f"{path}: 'is_target' missing")
    print(f"{path}: {data.GetNumberOfLines()} polylines")


def main():
    out = Path(sys.argv[1])
    check_mesh(out / "surface.vtp")
    check_mesh(out / "flat.vtp")
    check_landmarks(out / "landmarks.vtp")
    print("1 passed, 0 failed: VTK reads the cortex outputs")


if __name__ == "__main__":
    main()
