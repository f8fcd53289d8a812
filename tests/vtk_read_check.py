"""Reads bhf's VTK outputs with the real VTK library (the `vtk` package from PyPI) and checks
what the README promises of them: the arrays, their types, the texture coordinates, the
curves' ids and names. Usage: vtk_read_check.py OUTPUT_DIR"""

import json
import sys
from pathlib import Path

import vtk

FLOAT64, INT32 = vtk.VTK_DOUBLE, vtk.VTK_INT
# name: (components, type) of every output mesh's point and cell arrays.
POINT_ARRAYS = {
    "f": (3, FLOAT64), "uv": (2, FLOAT64), "tcoords": (2, FLOAT64), "flattening": (2, FLOAT64),
    "subproblem": (1, INT32), "landmark": (1, INT32), "sulc": (1, FLOAT64), "surface_vertex": (1, INT32),
}
CELL_ARRAYS = {"mu": (2, FLOAT64), "abs_mu": (1, FLOAT64), "jacobian": (1, FLOAT64), "log_area_ratio": (1, FLOAT64)}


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


def values(array):
    n, c = array.GetNumberOfTuples(), array.GetNumberOfComponents()
    return [array.GetTuple(i) if c > 1 else array.GetValue(i) for i in range(n)]


def check_arrays(path, attributes, expected):
    for name, (components, kind) in expected.items():
        a = attributes.GetArray(name)
        require(a is not None, f"{path}: array '{name}' missing")
        require(a.GetNumberOfComponents() == components, f"{path}: '{name}' has {a.GetNumberOfComponents()} components")
        require(a.GetDataType() == kind, f"{path}: '{name}' is {a.GetDataTypeAsString()}")


def check_mesh(path):
    data = read(path)
    require(data.GetNumberOfPoints() > 0 and data.GetNumberOfPolys() > 0, f"{path}: no triangles")
    points, cells = data.GetPointData(), data.GetCellData()
    check_arrays(path, points, POINT_ARRAYS)
    check_arrays(path, cells, CELL_ARRAYS)
    tcoords = points.GetTCoords()
    require(tcoords is not None and tcoords.GetName() == "tcoords", f"{path}: 'tcoords' is not the TCoords")
    uv = values(points.GetArray("uv"))
    for (u, v), (s, t) in zip(uv, values(tcoords)):
        require(0 <= s <= 1 and 0 <= t <= 1, f"{path}: TCoords ({s}, {t}) outside [0, 1]")
        require(abs(s - (u + 1) / 2) < 1e-12 and abs(t - (v + 1) / 2) < 1e-12, f"{path}: TCoords are not (uv + 1) / 2")
    jacobian = values(cells.GetArray("jacobian"))
    require(min(jacobian) > 0, f"{path}: a flipped face")
    for (re, im), m in zip(values(cells.GetArray("mu")), values(cells.GetArray("abs_mu"))):
        require(abs((re * re + im * im) ** 0.5 - m) < 1e-12, f"{path}: abs_mu is not |mu|")
    print(f"{path}: {data.GetNumberOfPoints()} points, {data.GetNumberOfPolys()} triangles, "
          f"{len(POINT_ARRAYS)} point and {len(CELL_ARRAYS)} cell arrays of the right types, TCoords in [0, 1]")
    return data


def check_landmarks(path, names, lines_per_curve):
    data = read(path)
    require(data.GetNumberOfLines() == lines_per_curve * len(names),
            f"{path}: {data.GetNumberOfLines()} polylines for {len(names)} curves")
    field = data.GetFieldData().GetAbstractArray("curve_names")
    require(field is not None and field.IsA("vtkStringArray"), f"{path}: no string field 'curve_names'")
    got = [field.GetValue(i) for i in range(field.GetNumberOfValues())]
    require(got == names, f"{path}: curve names {got}, expected {names}")
    ids = data.GetCellData().GetArray("curve_id")
    require(ids is not None and ids.GetDataType() == INT32, f"{path}: no Int32 cell array 'curve_id'")
    expected = [c for c in range(len(names)) for _ in range(lines_per_curve)]
    require(values(ids) == expected, f"{path}: curve_id {values(ids)}, expected {expected}")
    print(f"{path}: {data.GetNumberOfLines()} polylines, curve_id (Int32) and the names {got}")
    return data


def main():
    out = Path(sys.argv[1])
    names = [c["name"] for c in json.loads((out / "summary.json").read_text())["curves"]]
    surface = check_mesh(out / "surface.vtp")
    check_mesh(out / "flat.vtp")
    flat = check_landmarks(out / "landmarks.vtp", names, 2)
    is_target = flat.GetPointData().GetArray("is_target")
    require(is_target is not None and is_target.GetDataType() == INT32, "landmarks.vtp: no Int32 'is_target'")
    on_surface = check_landmarks(out / "landmarks_3d.vtp", names, 1)
    # The 3D curves run through vertices of the display surface.
    vertices = {surface.GetPoint(i) for i in range(surface.GetNumberOfPoints())}
    require(all(on_surface.GetPoint(i) in vertices for i in range(on_surface.GetNumberOfPoints())),
            "landmarks_3d.vtp: a point is not a vertex of surface.vtp")
    print("1 passed, 0 failed: VTK reads the cortex outputs")


if __name__ == "__main__":
    main()
