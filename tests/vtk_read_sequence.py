"""Reads the sequence job's completed map (map.vtp) with the real VTK library (the `vtk`
package from PyPI) and checks it against the job's summary: the counts, the arrays the job
promises, |mu| equal to abs_mu, and no flipped face. Usage: vtk_read_sequence.py OUTPUT_DIR"""

import json
import math
import sys
from pathlib import Path

import vtk


def require(condition, message):
    if not condition:
        sys.exit(message)


def array(data, name, components, path):
    a = data.GetArray(name)
    require(a is not None, f"{path}: array '{name}' missing")
    require(a.GetNumberOfComponents() == components,
            f"{path}: '{name}' has {a.GetNumberOfComponents()} components, expected {components}")
    return a


def main():
    out = Path(sys.argv[1])
    path = out / "map.vtp"
    summary = json.loads((out / "summary.json").read_text())
    reader = vtk.vtkXMLPolyDataReader()
    reader.SetFileName(str(path))
    reader.Update()
    require(reader.GetErrorCode() == 0, f"{path}: VTK could not read it (error {reader.GetErrorCode()})")
    data = reader.GetOutput()
    require(data.GetNumberOfPoints() == summary["vertices"],
            f"{path}: {data.GetNumberOfPoints()} points, the summary says {summary['vertices']}")
    require(data.GetNumberOfPolys() == summary["faces"],
            f"{path}: {data.GetNumberOfPolys()} triangles, the summary says {summary['faces']}")
    points, cells = data.GetPointData(), data.GetCellData()
    array(points, "f", 3, path)
    occluded = array(points, "occluded", 1, path)
    inpainted = sum(occluded.GetValue(i) == 1 for i in range(occluded.GetNumberOfTuples()))
    require(inpainted == summary["inpainted_vertices"], f"{path}: {inpainted} occluded points")
    mu = array(cells, "mu", 2, path)
    abs_mu = array(cells, "abs_mu", 1, path)
    jacobian = array(cells, "jacobian", 1, path)
    array(cells, "mu_target", 2, path)
    for t in range(mu.GetNumberOfTuples()):
        re, im = mu.GetTuple2(t)
        require(abs(math.hypot(re, im) - abs_mu.GetValue(t)) < 1e-12, f"{path}: face {t}: abs_mu is not |mu|")
        require(jacobian.GetValue(t) > 0, f"{path}: face {t} is flipped")
    print(f"{path}: {data.GetNumberOfPoints()} points, {data.GetNumberOfPolys()} triangles, arrays ok")
    print("1 passed, 0 failed: VTK reads the sequence job's map")


if __name__ == "__main__":
    main()
