"""Reads a cohort's maps on the template's vertices with nibabel (PyPI) and checks what they
promise. Usage: template_space_check.py COHORT_OUTPUT_DIR VERTICES WALL_VERTICES

Every participant's `*_space-<template>_<measure>.shape.gii` (the sulcal depth, and any
`measures` the cohort's template names) holds one value per template vertex,
NaN exactly on the template's medial wall, and says it lies on the left template
(AnatomicalStructurePrimary CortexLeft: a right hemisphere is mirrored onto the left
template's disk); the group level's mean and standard deviation of each hemisphere equal
numpy's over those files. Every participant's `*_space-<template>_<surface>.surf.gii` (white,
and pial and mid-thickness when the template names them in `template_surfaces`) has the
template's vertices and, within a hemisphere, the same triangles for every subject; its
structure is the subject's hemisphere; white and pial enclose positive volumes (normals
outward), pial the larger; mid-thickness is halfway between them."""

import sys
from pathlib import Path

import numpy as np
import nibabel as nib


def require(condition, message):
    if not condition:
        sys.exit(message)


def values(path, vertices, wall):
    image = nib.load(path)
    data = image.agg_data()
    require(data.shape == (vertices,), f"{path}: shape {data.shape}, not ({vertices},)")
    require(int(np.isnan(data).sum()) == wall, f"{path}: {int(np.isnan(data).sum())} NaN, not the template's {wall} medial-wall vertices")
    structure = image.meta.get("AnatomicalStructurePrimary") or image.darrays[0].meta.get("AnatomicalStructurePrimary")
    require(structure == "CortexLeft", f"{path}: AnatomicalStructurePrimary {structure}")
    return data.astype(np.float64)


def signed_volume(points, triangles):
    a, b, c = (points[triangles[:, k]].astype(np.float64) for k in range(3))
    return float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)


def check_surfaces(out, side, vertices):
    structure = {"L": "CortexLeft", "R": "CortexRight"}[side]
    by_subject = {}
    for f in sorted(out.glob(f"sub-*/anat/sub-*_hemi-{side}_space-*_*.surf.gii")):
        space, surface = f.name.split("_space-")[1][: -len(".surf.gii")].split("_", 1)
        if space == "disk":
            continue
        image = nib.load(f)
        points, triangles = image.agg_data()
        require(points.shape == (vertices, 3), f"{f}: {points.shape[0]} vertices, not {vertices}")
        named = image.darrays[0].meta.get("AnatomicalStructurePrimary")
        require(named == structure, f"{f}: AnatomicalStructurePrimary {named}, not {structure}")
        by_subject.setdefault(f.name.split("_hemi-")[0], {})[surface] = (points.astype(np.float64), triangles)
    require(by_subject, f"{out}: no hemi-{side} surface on the template")
    first = next(iter(by_subject.values()))["white"][1]
    counts = {}
    for subject, surfaces in by_subject.items():
        for name, (points, triangles) in surfaces.items():
            require(np.array_equal(triangles, first), f"{subject} hemi-{side} {name}: not the template's triangles")
            counts[name] = counts.get(name, 0) + 1
        volumes = {name: signed_volume(p, t) for name, (p, t) in surfaces.items()}
        require(volumes["white"] > 0, f"{subject} hemi-{side} white: volume {volumes['white']:.0f}, normals inward")
        if "pial" in surfaces:
            require(volumes["pial"] > volumes["white"], f"{subject} hemi-{side}: pial encloses {volumes['pial']:.0f}, white {volumes['white']:.0f}")
        if "midthickness" in surfaces:
            used = np.unique(first)
            halfway = 0.5 * (surfaces["white"][0] + surfaces["pial"][0])
            gap = np.abs(surfaces["midthickness"][0][used] - halfway[used]).max()
            require(gap <= 1e-4, f"{subject} hemi-{side}: mid-thickness {gap:.2e} mm from halfway")
    for name, count in sorted(counts.items()):
        print(f"hemi-{side}: {count} {name} surfaces on the template checked")


def main():
    out, vertices, wall = Path(sys.argv[1]), int(sys.argv[2]), int(sys.argv[3])
    for side in ["L", "R"]:
        files = sorted(out.glob(f"sub-*/anat/sub-*_hemi-{side}_space-*_*.shape.gii"))
        by_measure = {}
        for f in files:
            space, measure = f.name.split("_space-")[1][: -len(".shape.gii")].split("_", 1)
            by_measure.setdefault((space, measure), []).append(f)
        require(("sulc" in {m for _, m in by_measure}), f"{out}: no hemi-{side} sulcal depth on the template")
        for (space, measure), paths in sorted(by_measure.items()):
            maps = np.stack([values(f, vertices, wall) for f in paths])
            group = {desc: nib.load(out / "group" / f"hemi-{side}_space-{space}_desc-{desc}_{measure}.shape.gii").agg_data() for desc in ["mean", "sd"]}
            cortex = ~np.isnan(maps[0])
            scale = np.abs(maps[:, cortex]).max()
            require(np.abs(group["mean"][cortex] - maps[:, cortex].mean(0)).max() <= 1e-6 * scale, f"hemi-{side} {measure}: the group mean is not the mean")
            if len(paths) > 1:
                require(np.abs(group["sd"][cortex] - maps[:, cortex].std(0, ddof=1)).max() <= 1e-6 * scale, f"hemi-{side} {measure}: the group deviation is not the deviation")
            print(f"hemi-{side}: {len(paths)} {measure} maps on {space}, group mean and deviation checked")
        check_surfaces(out, side, vertices)


main()
