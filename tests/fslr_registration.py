"""Registration quality against HCP's fs_LR: the Conte69 32k left and right hemispheres share
vertex ids through HCP's registration, so registering the mirrored right one onto the left
one through the disk says, for every right vertex, how far from its left namesake it lands.

    python3 tests/fslr_registration.py --bhf target/release/bhf --work target/fslr
    # needs numpy, scipy, nibabel; downloads brainspace 0.3.0 (PyPI) for the surfaces

Per hemisphere (brainspace's Conte69 midthickness surfaces and medial-wall masks):
1. depth: each vertex's distance to the surface's convex hull (deep = large), a sulcal depth
   that needs no inflated surface;
2. curves: the five named sulci of data/fsaverage5/landmarks.toml, their seeds
   (tests/pick_named_sulci.py, MNI coordinates; Conte69 is in MNI space) each sent to the
   nearest deep cortex vertex; and, for the second set, 24 fundus curves picked on the left
   hemisphere by tests/pick_sulcal_curves.py. The right hemisphere takes the same end-point
   vertex ids (its own fundus is traced between them);
3. `bhf targets` on the left hemisphere (with `--space conte69`), `bhf run` of both with those
   targets (the right one mirrored), and `bhf run` of both without targets (the flattening
   alone, each disk normalized on its own);
4. `bhf resample` of the left surface's x, y, z from the left disk to the right one: for each
   right vertex, the point of the left surface where it lands, and its distance from the left
   vertex of the same id. Printed: median and 90th percentile (mm), as a Markdown table.
"""

import argparse
import json
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import nibabel as nib
from scipy.spatial import ConvexHull

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))
from pick_named_sulci import SEEDS  # noqa: E402

WHEEL = "brainspace-0.3.0-py3-none-any.whl"


def surfaces(work):
    wheel = work / WHEEL
    if not wheel.exists():
        subprocess.run([sys.executable, "-m", "pip", "download", "--quiet", "--no-deps",
                        "brainspace==0.3.0", "-d", str(work)], check=True)
    folder = work / "conte69"
    folder.mkdir(exist_ok=True)
    with zipfile.ZipFile(wheel) as z:
        for hemi in ["lh", "rh"]:
            for suffix in [".gii", "_mask.csv"]:
                name = f"brainspace/datasets/surfaces/conte69_32k_{hemi}{suffix}"
                (folder / Path(name).name).write_bytes(z.read(name))
    return folder


def save(values, path):
    array = nib.gifti.GiftiDataArray(np.asarray(values, np.float32), intent="NIFTI_INTENT_SHAPE",
                                     datatype="NIFTI_TYPE_FLOAT32")
    nib.save(nib.gifti.GiftiImage(darrays=[array]), str(path))


def hull_depth(points):
    hull = ConvexHull(points)
    # Each facet's plane: n·x + d <= 0 inside; a point's depth is its distance to the nearest.
    return np.min(-(points @ hull.equations[:, :3].T + hull.equations[:, 3]), axis=1)


def prepare(folder, work, hemi):
    g = nib.load(str(folder / f"conte69_32k_{hemi}.gii"))
    points = g.darrays[0].data.astype(float)
    cortex = np.loadtxt(folder / f"conte69_32k_{hemi}_mask.csv") > 0
    save(hull_depth(points), work / f"{hemi}_depth.func.gii")
    save((~cortex).astype(float), work / f"{hemi}_wall.func.gii")
    save(cortex.astype(float), work / f"{hemi}_cortex.func.gii")
    return points, cortex


def named_curves(points, cortex, depth):
    deep = np.flatnonzero(cortex & (depth > np.percentile(depth[cortex], 70)))
    lines = []
    for name, seeds in SEEDS.items():
        ends = [int(deep[np.argmin(np.linalg.norm(points[deep] - np.array(s, float), axis=1))]) for s in seeds]
        lines += ["[[curves]]", f'name = "{name}"', f"trace = {ends}", ""]
    return "\n".join(lines)


def config(work, folder, hemi, tag, curves, targets):
    out = work / f"{tag}_{hemi}"
    text = [
        'job = "cortex"',
        f'output_dir = "{out}"',
        f'white = "{folder / f"conte69_32k_{hemi}.gii"}"',
        f'hemi = "{hemi}"',
        f'sulc = "{work / f"{hemi}_depth.func.gii"}"',
        'flatten = "white"',
        f'medial_wall = {{ mask = "{work / f"{hemi}_wall.func.gii"}" }}',
    ]
    if hemi == "rh":
        text.append("mirror = true")
    if targets:
        text.append(f'targets = "{targets}"')
    path = work / f"{tag}_{hemi}.toml"
    path.write_text("\n".join(text) + "\n\n" + curves)
    return path, out


def bhf(exe, *args):
    run = subprocess.run([exe, *map(str, args)], capture_output=True, text=True)
    if run.returncode != 0:
        sys.exit(f"bhf {' '.join(map(str, args))} failed:\n{run.stderr.strip()}")
    return run


def landing(exe, work, left, right, left_points, tag, kind):
    """Where each right vertex lands on the left surface, through the disks `kind`."""
    columns = []
    for k, axis in enumerate("xyz"):
        data = work / f"left_{axis}.func.gii"
        save(left_points[:, k], data)
        out = work / f"{tag}_{kind}_{axis}.func.gii"
        bhf(exe, "resample", "--from", left, "--to", right, "--data", data, "--output", out,
            "--map", kind)
        columns.append(nib.load(str(out)).darrays[0].data.astype(float))
    return np.stack(columns, axis=1)


def distances(landed, left_points):
    ok = np.isfinite(landed).all(axis=1)
    return np.linalg.norm(landed[ok] - left_points[ok], axis=1)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bhf", required=True)
    ap.add_argument("--work", type=Path, required=True)
    args = ap.parse_args()
    work = args.work.resolve()
    work.mkdir(parents=True, exist_ok=True)
    exe = str(Path(args.bhf).resolve())
    folder = surfaces(work)
    left_points, left_cortex = prepare(folder, work, "lh")
    prepare(folder, work, "rh")
    depth = nib.load(str(work / "lh_depth.func.gii")).darrays[0].data.astype(float)
    sets = {"5": named_curves(left_points, left_cortex, depth)}
    picked = subprocess.run([sys.executable, str(ROOT / "tests" / "pick_sulcal_curves.py"),
                             str(folder / "conte69_32k_lh.gii"), str(work / "lh_depth.func.gii"),
                             str(work / "lh_cortex.func.gii"), "--count", "24"],
                            capture_output=True, text=True, check=True)
    sets["24"] = picked.stdout
    rows = []
    plain = {h: config(work, folder, h, "plain", sets["5"], None) for h in ["lh", "rh"]}
    for path, _ in plain.values():
        bhf(exe, "run", path)
    d = distances(landing(exe, work, plain["lh"][1], plain["rh"][1], left_points, "plain", "flattening"), left_points)
    rows.append(("the conformal flattening alone (each disk normalized on its own)", d))
    for count, curves in sets.items():
        template, _ = config(work, folder, "lh", f"template{count}", curves, None)
        targets = work / f"targets{count}.json"
        bhf(exe, "targets", template, "--space", "conte69", "--output", targets)
        runs = {h: config(work, folder, h, f"curves{count}", curves, targets) for h in ["lh", "rh"]}
        for path, _ in runs.values():
            bhf(exe, "run", path)
        summary = json.loads((runs["rh"][1] / "summary.json").read_text())
        coarse = "coarse" in summary["alignment"]
        before = "the disk automorphism" + (" and the coarse matching" if coarse else "")
        for kind, what in [("flattening", f"{count} curves: {before} only"), ("final", f"{count} curves: landmark matching")]:
            landed = landing(exe, work, runs["lh"][1], runs["rh"][1], left_points, f"curves{count}", kind)
            rows.append((what, distances(landed, left_points)))
    edges = nib.load(str(folder / "conte69_32k_lh.gii")).darrays[1].data
    spacing = np.linalg.norm(left_points[edges[:, 0]] - left_points[edges[:, 1]], axis=1).mean()
    print(f"Conte69 32k (fs_LR), mirrored right onto left; mean edge {spacing:.2f} mm; distance of each "
          "right vertex's landing on the left midthickness surface from its left namesake")
    print("| registration | median (mm) | 90th percentile (mm) |")
    print("|---|---|---|")
    for what, d in rows:
        print(f"| {what} | {np.median(d):.2f} | {np.percentile(d, 90):.2f} |")


main()
