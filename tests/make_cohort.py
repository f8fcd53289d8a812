"""A test cohort as a FreeSurfer subjects folder, made from the shipped fsaverage5 hemispheres
with nibabel (run from the repository root):

    python3 tests/make_cohort.py SUBJECTS_DIR [--copies N]

Each fsaverage5 hemisphere has its surf/?h.sulc, ?h.curv and ?h.thickness.
sub-01: fsaverage5, both hemispheres; sub-02: both, white, pial and inflated moved by a smooth
field of up to 0.3 mm; sub-03: the left one only, its vertices renumbered backwards; sub-04:
both, its left white surface cut short (broken on purpose); sub-S1: a real individual on its
own mesh, pycortex's S1 (data/s1: white, pial, inflated; no sulc, no sphere.reg), its left
hemisphere as it is and its mirror image as a right one, the cortex label from its flat
patch, and its five named curves as FreeSurfer path labels (label/?h.central.label, ...: the
end points of the S1 test in tests/cli.rs). `--copies N` adds sub-c001 ... sub-cNNN, each a
copy of sub-01 (hard links: a 100-subject cohort costs no disk), for timing and for the report
of a large cohort; `--templates-only` leaves sub-S1 out.
"""

import argparse
import os
from pathlib import Path

import nibabel as nib
import numpy as np

DATA = Path(__file__).resolve().parent.parent / "data" / "fsaverage5"
SIDES = {"lh": "left", "rh": "right"}


def hemisphere(folder, hemi, moved=lambda p: p, order=None):
    """One hemisphere of fsaverage5 as FreeSurfer files in `folder` (surf/, label/)."""
    side = SIDES[hemi]
    (folder / "surf").mkdir(parents=True, exist_ok=True)
    (folder / "label").mkdir(parents=True, exist_ok=True)
    white = nib.load(DATA / f"white_{side}.gii.gz")
    n = len(white.darrays[0].data)
    order = np.arange(n) if order is None else np.asarray(order)
    new_id = np.empty(n, dtype=np.int64)
    new_id[order] = np.arange(n)
    for source, name, move in [("white", "white", True), ("pial", "pial", True),
                               ("infl", "inflated", True), ("sphere", "sphere.reg", False)]:
        g = nib.load(DATA / f"{source}_{side}.gii.gz")
        points = g.darrays[0].data.astype(np.float64)[order]
        if move:
            points = moved(points)
        faces = new_id[g.darrays[1].data]
        nib.freesurfer.write_geometry(str(folder / "surf" / f"{hemi}.{name}"), points, faces)
    for source, name in [("sulc", "sulc"), ("curv", "curv"), ("thick", "thickness")]:
        values = nib.load(DATA / f"{source}_{side}.gii.gz").darrays[0].data[order]
        nib.freesurfer.write_morph_data(str(folder / "surf" / f"{hemi}.{name}"), values)
    thickness = nib.load(DATA / f"thick_{side}.gii.gz").darrays[0].data[order]
    cortex = np.flatnonzero(thickness != 0)
    lines = ["#!ascii label, from tests/make_cohort.py", str(len(cortex))]
    lines += [f"{v} 0.0 0.0 0.0 0.0" for v in cortex]
    (folder / "label" / f"{hemi}.cortex.label").write_text("\n".join(lines) + "\n")


def bump(points):
    """A smooth displacement of up to 0.3 mm."""
    x, y, z = points[:, 0], points[:, 1], points[:, 2]
    return points + 0.3 * np.stack([np.sin(0.11 * y), np.sin(0.13 * z), np.sin(0.07 * x)], axis=1)


S1 = DATA.parent / "s1"
# End points of the five named curves on S1's left white surface (tests/cli.rs,
# another_subjects_own_curves_reach_the_templates_shared_targets).
S1_CURVES = {
    "central": (64189, 92323),
    "superior_temporal": (103306, 43121),
    "intraparietal": (60771, 14828),
    "superior_frontal": (142783, 108258),
    "calcarine": (32014, 197),
}


def s1_subject(folder):
    """pycortex's S1 as a FreeSurfer subject: lh as shipped, rh its mirror image (x -> -x)."""
    (folder / "surf").mkdir(parents=True, exist_ok=True)
    (folder / "label").mkdir(parents=True, exist_ok=True)
    flat = nib.load(S1 / "flat_lh.gii").darrays[1].data
    cortex = np.unique(flat)
    for hemi, sign in [("lh", 1.0), ("rh", -1.0)]:
        for source, name in [("wm", "white"), ("pia", "pial"), ("inflated", "inflated")]:
            g = nib.load(S1 / f"{source}_lh.gii")
            points = g.darrays[0].data.astype(np.float64) * np.array([sign, 1.0, 1.0])
            faces = g.darrays[1].data if sign > 0 else g.darrays[1].data[:, ::-1]
            nib.freesurfer.write_geometry(str(folder / "surf" / f"{hemi}.{name}"), points, faces)
        lines = ["#!ascii label, from tests/make_cohort.py", str(len(cortex))]
        lines += [f"{v} 0.0 0.0 0.0 0.0" for v in cortex]
        (folder / "label" / f"{hemi}.cortex.label").write_text("\n".join(lines) + "\n")
        for curve, ends in S1_CURVES.items():
            path = ["#!ascii label, a path: its first and last vertices are the curve's ends", "2"]
            path += [f"{v} 0.0 0.0 0.0 0.0" for v in ends]
            (folder / "label" / f"{hemi}.{curve}.label").write_text("\n".join(path) + "\n")


def copy_linked(source, target):
    for path in source.rglob("*"):
        if path.is_file():
            dest = target / path.relative_to(source)
            dest.parent.mkdir(parents=True, exist_ok=True)
            if not dest.exists():
                os.link(path, dest)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("subjects_dir", type=Path)
    ap.add_argument("--copies", type=int, default=0)
    ap.add_argument("--templates-only", action="store_true")
    args = ap.parse_args()
    root = args.subjects_dir
    for hemi in SIDES:
        hemisphere(root / "sub-01", hemi)
        hemisphere(root / "sub-02", hemi, moved=bump)
        hemisphere(root / "sub-04", hemi)
    hemisphere(root / "sub-03", "lh", order=np.arange(10242)[::-1])
    white = root / "sub-04" / "surf" / "lh.white"
    white.write_bytes(white.read_bytes()[: white.stat().st_size // 2])
    if not args.templates_only:
        s1_subject(root / "sub-S1")
    for k in range(1, args.copies + 1):
        copy_linked(root / "sub-01", root / f"sub-c{k:03d}")
    print(f"{root}: {4 + (not args.templates_only) + args.copies} subjects")


if __name__ == "__main__":
    main()
