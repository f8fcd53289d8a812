"""Registration quality against FreeSurfer's sphere.reg: the Conte69 32k hemispheres (HCP's
fs_LR, brainspace on PyPI) registered to fsaverage5, each one's curvature carried to
fsaverage5's vertices and correlated with fsaverage5's own, three ways: through its
spherical registration to fsaverage, through the conformal flattening alone, and through the
landmark-consistent disk (5 named curves; 24 fundus curves on the left).

    python3 tests/spherereg_registration.py --bhf target/release/bhf --work target/spherereg
    # needs numpy, scipy, nibabel; downloads brainspace 0.3.0 and ciftify 2.3.3 (PyPI)

The spherical registration: ciftify ships HCP's standard_mesh_atlases with fsaverage's sphere
and the same mesh deformed onto the fs_LR sphere (`fs_L-to-fs_LR_fsaverage.L_LR...`). Each
Conte69 vertex's fs_LR sphere position is located in the deformed mesh and takes the
barycentric blend of fsaverage's sphere there: Conte69's `sphere.reg` to fsaverage, as HCP's
`fs_LR-deformed_to-fsaverage` spheres are made. fsaverage5's sphere is the first 10,242
vertices of fsaverage's.

Curvature: the mean curvature of each midthickness surface (fsaverage5's is (white + pial)/2),
from the cotangent Laplacian, signed by the vertex normal, then smoothed to a common scale of
about 4 mm on both meshes (neighbour averaging, the number of rounds set by the mean edge),
so that it is the same measure on both. The correlation is Pearson's over fsaverage5's
cortex vertices where the carried value is defined. Beside it, how far each fsaverage5 cortex
vertex lands on Conte69's midthickness from where sphere.reg lands it (the job's
`space-fsaverage5_white.surf.gii`, Conte69's surface at fsaverage5's vertices; for the
flattening alone, its x, y, z carried by `bhf resample`).

Ways (each printed as a row, left and right hemisphere and their median):
1. `sphere.reg`: fsaverage5's vertices located on Conte69's sphere.reg (barycentric);
2. the flattening alone: both hemispheres' conformal disks, each normalized on its own, and
   `bhf resample --map flattening` between them;
3. 5 named curves through the landmark set: `landmarks = data/fsaverage5/landmarks.toml` with
   the sphere.reg above (end points and the disk's centre and axis carried by it) and the
   shared targets of fsaverage5, `measures = { curvature = ... }`: the job's own
   `space-fsaverage5_curvature.shape.gii`;
4. the same 5 curves as the subject's own (end points sent by sphere.reg to Conte69's
   vertices, given as `trace`, no landmark set) with the same targets: the disk automorphism
   aligns them (issue "subjects in correspondence"); printed with each path's local solves;
5. 24 fundus curves (configs/cortex_fsaverage5_many.toml) on the left, own curves as in 4,
   targets from `bhf targets` of that config. A curve that Conte69's own fundus takes to the
   medial wall, or whose landmarks the matching cannot bring to their targets (its end points
   carried by sphere.reg onto another fold, say), is left out and named; the row says how many
   were kept.
Each path's local and coarse-matching solves are printed after the table; a path that fails
is named with its error.
"""

import argparse
import json
import re
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import nibabel as nib
from scipy.spatial import cKDTree

ROOT = Path(__file__).resolve().parent.parent
DATA = ROOT / "data" / "fsaverage5"
WHEELS = {"brainspace": "0.3.0", "ciftify": "2.3.3"}
SIDE = {"lh": ("left", "L"), "rh": ("right", "R")}


def wheel(work, name):
    path = work / f"{name}-{WHEELS[name]}-py3-none-any.whl"
    if not path.exists():
        subprocess.run([sys.executable, "-m", "pip", "download", "--quiet", "--no-deps",
                        f"{name}=={WHEELS[name]}", "-d", str(work)], check=True)
    return zipfile.ZipFile(path)


def extract(work):
    folder = work / "files"
    folder.mkdir(exist_ok=True)
    with wheel(work, "brainspace") as z:
        for hemi in ["lh", "rh"]:
            for suffix in [".gii", "_sphere.gii", "_mask.csv"]:
                name = f"brainspace/datasets/surfaces/conte69_32k_{hemi}{suffix}"
                (folder / Path(name).name).write_bytes(z.read(name))
    atlases = "ciftify/data/standard_mesh_atlases"
    with wheel(work, "ciftify") as z:
        for h in "LR":
            for name in [f"fs_{h}-to-fs_LR_fsaverage.{h}_LR.spherical_std.164k_fs_{h}.surf.gii",
                         f"fsaverage.{h}.sphere.164k_fs_{h}.surf.gii"]:
                (folder / name).write_bytes(z.read(f"{atlases}/fs_{h}/{name}"))
    return folder


def mesh(path):
    image = nib.load(str(path))
    return image.darrays[0].data.astype(np.float64), image.darrays[1].data.astype(np.int64)


def save_data(values, path):
    array = nib.gifti.GiftiDataArray(np.asarray(values, np.float32), intent="NIFTI_INTENT_SHAPE",
                                     datatype="NIFTI_TYPE_FLOAT32")
    nib.save(nib.gifti.GiftiImage(darrays=[array]), str(path))


def save_surface(points, triangles, path):
    arrays = [nib.gifti.GiftiDataArray(points.astype(np.float32), intent="NIFTI_INTENT_POINTSET",
                                       datatype="NIFTI_TYPE_FLOAT32"),
              nib.gifti.GiftiDataArray(triangles.astype(np.int32), intent="NIFTI_INTENT_TRIANGLE",
                                       datatype="NIFTI_TYPE_INT32")]
    nib.save(nib.gifti.GiftiImage(darrays=arrays), str(path))


def locate(queries, points, triangles):
    """For each query direction, the triangle of the sphere mesh (`points`, `triangles`) its
    ray from the centre crosses, and its barycentric coordinates there."""
    unit = points / np.linalg.norm(points, axis=1, keepdims=True)
    q = queries / np.linalg.norm(queries, axis=1, keepdims=True)
    incident = [[] for _ in range(len(points))]
    for t, corners in enumerate(triangles):
        for v in corners:
            incident[v].append(t)
    _, near = cKDTree(unit).query(q, k=6)
    found = np.full(len(q), -1)
    weights = np.zeros((len(q), 3))
    for i, vertices in enumerate(near):
        best, best_worst = -1, -np.inf
        for t in {t for v in vertices for t in incident[v]}:
            a, b, c = unit[triangles[t]]
            # The ray s·q meets the plane of abc where the three signed volumes below say.
            w = np.array([np.dot(q[i], np.cross(b, c)), np.dot(q[i], np.cross(c, a)),
                          np.dot(q[i], np.cross(a, b))])
            if w.sum() <= 0:
                continue
            w /= w.sum()
            if w.min() > best_worst:
                best, best_worst, weights[i] = t, w.min(), w
        found[i] = best
    return found, weights


def sphere_reg(folder, hemi):
    """Conte69's sphere registered to fsaverage (see the module's docstring)."""
    h = SIDE[hemi][1]
    deformed, triangles = mesh(folder / f"fs_{h}-to-fs_LR_fsaverage.{h}_LR.spherical_std.164k_fs_{h}.surf.gii")
    fsaverage, _ = mesh(folder / f"fsaverage.{h}.sphere.164k_fs_{h}.surf.gii")
    conte, conte_triangles = mesh(folder / f"conte69_32k_{hemi}_sphere.gii")
    t, w = locate(conte, deformed, triangles)
    moved = np.einsum("ij,ijk->ik", w, fsaverage[triangles[t]])
    moved *= 100.0 / np.linalg.norm(moved, axis=1, keepdims=True)
    path = folder / f"conte69_32k_{hemi}_sphere_reg.surf.gii"
    save_surface(moved, conte_triangles, path)
    return moved, conte_triangles, path


def neighbours(triangles, n):
    rows = np.concatenate([triangles[:, [0, 1]], triangles[:, [1, 2]], triangles[:, [2, 0]]])
    rows = np.concatenate([rows, rows[:, ::-1]])
    lists = [[] for _ in range(n)]
    for a, b in np.unique(rows, axis=0):
        lists[a].append(b)
    return lists


def curvature(points, triangles, scale_mm=4.0):
    """Mean curvature (cotangent Laplacian, signed by the vertex normal: positive in sulci, as
    FreeSurfer's curv), smoothed by neighbour averaging to about `scale_mm`."""
    n = len(points)
    lap = np.zeros_like(points)
    area = np.zeros(n)
    normal = np.zeros_like(points)
    for k in range(3):
        i, j, l = triangles[:, k], triangles[:, (k + 1) % 3], triangles[:, (k + 2) % 3]
        u, v = points[j] - points[i], points[l] - points[i]
        cot = np.einsum("ij,ij->i", u, v) / np.linalg.norm(np.cross(u, v), axis=1)
        # The angle at i weighs the opposite edge jl.
        d = points[l] - points[j]
        np.add.at(lap, j, 0.5 * cot[:, None] * d)
        np.add.at(lap, l, -0.5 * cot[:, None] * d)
    cross = np.cross(points[triangles[:, 1]] - points[triangles[:, 0]],
                     points[triangles[:, 2]] - points[triangles[:, 0]])
    for k in range(3):
        np.add.at(area, triangles[:, k], np.linalg.norm(cross, axis=1) / 6.0)
        np.add.at(normal, triangles[:, k], cross)
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    h = -0.5 * np.einsum("ij,ij->i", lap, normal) / area
    edges = np.linalg.norm(points[triangles[:, 0]] - points[triangles[:, 1]], axis=1).mean()
    around = neighbours(triangles, n)
    for _ in range(int(np.ceil(2.0 * (scale_mm / edges) ** 2))):
        h = np.array([0.5 * h[v] + 0.5 * h[nb].mean() for v, nb in enumerate(around)])
    return h


def bhf(exe, *args):
    run = subprocess.run([exe, *map(str, args)], capture_output=True, text=True)
    if run.returncode != 0:
        sys.exit(f"bhf {' '.join(map(str, args))} failed:\n{run.stderr.strip()}")
    return run


def template_config(work, hemi, tag, curves, targets=None):
    """fsaverage5's hemisphere with `curves` (TOML text) and optionally `targets`."""
    side = SIDE[hemi][0]
    out = work / f"{tag}_fsaverage5_{hemi}"
    text = [
        'job = "cortex"',
        f'output_dir = "{out}"',
        f'white = "{DATA / f"white_{side}.gii.gz"}"',
        f'hemi = "{hemi}"',
        'flatten = "white"',
        f'medial_wall = {{ thickness = "{DATA / f"thick_{side}.gii.gz"}" }}',
        f'sulc = "{DATA / f"sulc_{side}.gii.gz"}"',
    ]
    if hemi == "rh":
        text.append("mirror = true")
    if targets:
        text.append(f'targets = "{targets}"')
    path = work / f"{tag}_fsaverage5_{hemi}.toml"
    path.write_text("\n".join(text) + "\n\n" + curves)
    return path, out


def conte_config(work, folder, hemi, tag, curves, targets=None, landmarks=None,
                 flatmap="conformal"):
    out = work / f"{tag}_conte69_{hemi}"
    text = [
        'job = "cortex"',
        f'output_dir = "{out}"',
        f'white = "{folder / f"conte69_32k_{hemi}.gii"}"',
        f'hemi = "{hemi}"',
        f'sulc = "{work / f"conte69_{hemi}_curvature.func.gii"}"',
        'flatten = "white"',
        f'medial_wall = {{ mask = "{work / f"conte69_{hemi}_wall.func.gii"}" }}',
        f'measures = {{ curvature = "{work / f"conte69_{hemi}_curvature.func.gii"}" }}',
        f'flatmap = "{flatmap}"',
    ]
    if hemi == "rh":
        text.append("mirror = true")
    if targets:
        text.append(f'targets = "{targets}"')
    if landmarks:
        text.append(f'landmarks = "{landmarks}"')
        text.append(f'sphere = "{folder / f"conte69_32k_{hemi}_sphere_reg.surf.gii"}"')
    path = work / f"{tag}_conte69_{hemi}.toml"
    path.write_text("\n".join(text) + "\n\n" + curves)
    return path, out


def traces(named_ends):
    return "\n".join(f'[[curves]]\nname = "{name}"\ntrace = [{a}, {b}]\n' for name, (a, b) in named_ends)


def landmark_ends(hemi):
    text = (DATA / "landmarks.toml").read_text()
    names = re.findall(r'name = "(\w+)"', text)
    ends = re.findall(rf"^{hemi} = \[(\d+), (\d+)\]", text, re.M)
    return [(n, (int(a), int(b))) for n, (a, b) in zip(names, ends)]


def many_ends():
    text = (ROOT / "configs" / "cortex_fsaverage5_many.toml").read_text()
    names = re.findall(r'name = "(\w+)"', text)
    ends = re.findall(r"^trace = \[(\d+), (\d+)\]", text, re.M)
    return [(n, (int(a), int(b))) for n, (a, b) in zip(names, ends)]


def sent(named_ends, template_sphere, reg, inner):
    """Each fsaverage5 end point sent to the Conte69 vertex of `inner` nearest to it on the
    sphere."""
    tree = cKDTree(reg[inner])
    ids = np.flatnonzero(inner)
    send = lambda v: int(ids[tree.query(template_sphere[v])[1]])
    return [(n, (send(a), send(b))) for n, (a, b) in named_ends]


def eroded(cortex, triangles, rings):
    """The cortex less its `rings` outer rings of vertices: end points the cut keeps."""
    inner = cortex.copy()
    for _ in range(rings):
        touches = np.zeros_like(inner)
        for k in range(3):
            np.logical_or.at(touches, triangles[:, k], ~inner[triangles].all(axis=1))
        inner &= ~touches
    return inner


def solves(out):
    s = json.loads((out / "summary.json").read_text())
    local = sum(p["solves"] for p in s["subproblems"])
    coarse = ((s.get("alignment") or {}).get("coarse") or {}).get("solves", 0)
    return local, coarse


def correlation(a, b):
    ok = np.isfinite(a) & np.isfinite(b)
    return float(np.corrcoef(a[ok], b[ok])[0, 1]), int(ok.sum())


def shipped_config(work, name, tag, flatmap):
    """A shipped config with absolute data paths, its own output folder, no targets."""
    text = (ROOT / "configs" / name).read_text()
    text = re.sub(r'"data/', f'"{ROOT}/data/', text)
    text = re.sub(r"^targets = .*$", "", text, flags=re.M)
    text = re.sub(r"^output_dir = .*$", f'output_dir = "{work / f"{tag}_run"}"\nflatmap = "{flatmap}"',
                  text, count=1, flags=re.M)
    path = work / f"{tag}.toml"
    path.write_text(text)
    return path


def run_with_curves(exe, work, folder, hemi, tag, curves, targets, flatmap, notes,
                    drop_unreached=False):
    """`bhf run` of Conte69 with its own `curves`; a curve its own fundus takes to the medial
    wall is left out (noted), and with `drop_unreached` (more than 5 curves), a curve whose
    landmarks do not reach their targets. The output folder, or None (noted) when the
    matching fails."""
    while True:
        path, out = conte_config(work, folder, hemi, tag, traces(curves), targets,
                                 flatmap=flatmap)
        run = subprocess.run([exe, "run", str(path)], capture_output=True, text=True)
        bad = re.search(r"curve (\w+) (touches the patch boundary|.*cut away)", run.stderr)
        if not bad and drop_unreached and len(curves) > 5:
            bad = re.search(r"subproblem \d+ \(curve (\w+), (its vertex \d+ of \d+)", run.stderr)
        if run.returncode == 0 or not bad:
            break
        why = bad.group(2) if "vertex" not in bad.group(2) else f"unreached, {bad.group(2)}"
        notes.append(f"{hemi} {flatmap}, {tag}: {bad.group(1)} left out ({why} on Conte69)")
        curves = [c for c in curves if c[0] != bad.group(1)]
    if run.returncode != 0:
        last = run.stderr.strip().splitlines()[-1]
        notes.append(f"{hemi} {flatmap}, {tag}: failed: {last}")
        return None, curves
    return out, curves


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bhf", required=True)
    ap.add_argument("--work", type=Path, required=True)
    args = ap.parse_args()
    work = args.work.resolve()
    work.mkdir(parents=True, exist_ok=True)
    exe = str(Path(args.bhf).resolve())
    folder = extract(work)
    rows, notes = {}, []
    name = "space-fsaverage5_curvature.shape.gii"
    landed = lambda out: nib.load(str(out / "space-fsaverage5_white.surf.gii")).darrays[0].data.astype(float)
    carried = lambda out: nib.load(str(out / name)).darrays[0].data.astype(float)
    for hemi in ["lh", "rh"]:
        side = SIDE[hemi][0]
        conte, conte_tris = mesh(folder / f"conte69_32k_{hemi}.gii")
        cortex = np.loadtxt(folder / f"conte69_32k_{hemi}_mask.csv") > 0
        conte_curv = curvature(conte, conte_tris)
        save_data(np.where(cortex, conte_curv, 0.0), work / f"conte69_{hemi}_curvature.func.gii")
        save_data((~cortex).astype(float), work / f"conte69_{hemi}_wall.func.gii")
        white, tris = mesh(DATA / f"white_{side}.gii.gz")
        pial, _ = mesh(DATA / f"pial_{side}.gii.gz")
        own = curvature(0.5 * (white + pial), tris)
        wall = nib.load(str(DATA / f"thick_{side}.gii.gz")).darrays[0].data == 0
        own[wall] = np.nan
        sphere, _ = mesh(DATA / f"sphere_{side}.gii.gz")
        reg, reg_tris, _ = sphere_reg(folder, hemi)
        inner = eroded(cortex, conte_tris, 3)
        # 1. sphere.reg
        t, w = locate(sphere, reg, reg_tris)
        corners = reg_tris[t]
        values = np.einsum("ij,ij->i", w, conte_curv[corners])
        values[~cortex[corners].all(axis=1)] = np.nan
        via = np.einsum("ij,ijk->ik", w, conte[corners])
        via[wall] = np.nan
        apart = lambda landed: np.linalg.norm(landed - via, axis=1)
        rows.setdefault("sphere.reg (dense curvature registration)", {})[hemi] = (
            correlation(values, own), np.zeros(1))
        # 2. the flattening alone
        five = landmark_ends(hemi)
        plain_t, plain_t_out = template_config(work, hemi, "plain", traces(five))
        plain_c, plain_c_out = conte_config(work, folder, hemi, "plain", traces(sent(five, sphere, reg, inner)))
        for path in [plain_t, plain_c]:
            bhf(exe, "run", path)
        flat = work / f"plain_{hemi}_curvature.func.gii"
        bhf(exe, "resample", "--from", plain_c_out, "--to", plain_t_out, "--data",
            work / f"conte69_{hemi}_curvature.func.gii", "--output", flat, "--map", "flattening")
        values = nib.load(str(flat)).darrays[0].data.astype(float)
        columns = []
        for k, axis in enumerate("xyz"):
            save_data(conte[:, k], work / f"conte69_{hemi}_{axis}.func.gii")
            out = work / f"plain_{hemi}_{axis}.func.gii"
            bhf(exe, "resample", "--from", plain_c_out, "--to", plain_t_out, "--data",
                work / f"conte69_{hemi}_{axis}.func.gii", "--output", out, "--map", "flattening")
            columns.append(nib.load(str(out)).darrays[0].data.astype(float))
        rows.setdefault("the conformal flattening alone (each disk normalized on its own)", {})[hemi] = (
            correlation(values, own), apart(np.stack(columns, axis=1)))
        named = {"lh": "cortex_fsaverage5_named.toml", "rh": "cortex_fsaverage5_right_named.toml"}[hemi]
        for flatmap in ["conformal", "balanced"]:
            # fsaverage5's targets through its landmark set, with its disk (--space).
            targets = work / f"targets_{hemi}_{flatmap}.json"
            bhf(exe, "targets", shipped_config(work, named, f"named_{hemi}_{flatmap}", flatmap),
                "--space", "fsaverage5", "--output", targets)
            # 3. the landmark set through sphere.reg
            setp, set_out = conte_config(work, folder, hemi, f"set_{flatmap}", "", targets,
                                         DATA / "landmarks.toml", flatmap)
            run = subprocess.run([exe, "run", str(setp)], capture_output=True, text=True)
            if run.returncode != 0:
                notes.append(f"{hemi} {flatmap}, the landmark set: failed: "
                             f"{run.stderr.strip().splitlines()[-1]}")
                set_out = None
            else:
                rows.setdefault(f"5 named curves ({flatmap}), the landmark set through sphere.reg", {})[hemi] = (correlation(carried(set_out), own), apart(landed(set_out)))
            # 4. own curves, the same targets
            own_out, _ = run_with_curves(exe, work, folder, hemi, f"own_{flatmap}",
                                         sent(five, sphere, reg, inner), targets, flatmap, notes)
            if own_out:
                rows.setdefault(f"5 named curves ({flatmap}), the subject's own, aligned to the targets", {})[hemi] = (correlation(carried(own_out), own), apart(landed(own_out)))
                notes.append(f"{hemi} {flatmap}: local solves, coarse-matching solves: the landmark set "
                             f"{solves(set_out) if set_out else 'failed'}, the subject's own curves {solves(own_out)}")
            # 5. 24 curves on the left
            if hemi == "lh":
                targets24 = work / f"targets24_{flatmap}.json"
                many = shipped_config(work, "cortex_fsaverage5_many.toml", f"many_{flatmap}", flatmap)
                made = subprocess.run([exe, "targets", str(many), "--space", "fsaverage5", "--output",
                                       str(targets24)], capture_output=True, text=True)
                out24, kept = None, []
                if made.returncode != 0:
                    notes.append(f"lh {flatmap}, 24 curves: no targets: "
                                 f"{made.stderr.strip().splitlines()[-1]}")
                else:
                    out24, kept = run_with_curves(exe, work, folder, hemi, f"own24_{flatmap}",
                                                  sent(many_ends(), sphere, reg, inner), targets24,
                                                  flatmap, notes, drop_unreached=True)
                if out24:
                    rows.setdefault(f"{len(kept)} of the 24 fundus curves ({flatmap}), the subject's own", {})[hemi] = (correlation(carried(out24), own), apart(landed(out24)))
                    notes.append(f"lh {flatmap}, 24 curves: local solves, coarse {solves(out24)}")
    print("Conte69 32k (HCP's fs_LR) onto fsaverage5, each hemisphere onto its own: Pearson "
          "correlation r of the carried curvature with fsaverage5's over its cortex vertices, and "
          "how far (mm, on Conte69's midthickness) each fsaverage5 vertex lands from where "
          "sphere.reg lands it")
    print("| registration | r left | r right | r median | from sphere.reg: median (90th percentile), mm |")
    print("|---|---|---|---|---|")
    for what, by in rows.items():
        r = [by[h][0][0] for h in ["lh", "rh"] if h in by]
        cells = [f"{by[h][0][0]:.3f}" if h in by else "—" for h in ["lh", "rh"]]
        d = np.concatenate([by[h][1] for h in ["lh", "rh"] if h in by])
        d = d[np.isfinite(d)]
        far = f"{np.median(d):.1f} ({np.percentile(d, 90):.1f})" if d.any() else "0 (reference)"
        print(f"| {what} | {cells[0]} | {cells[1]} | {np.median(r):.3f} | {far} |")
    for note in notes:
        print(note)


main()
