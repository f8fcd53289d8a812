"""Picks the five named landmark curves of data/fsaverage5/landmarks.toml, reproducibly, and
draws them on the inflated surface (data/fsaverage5/landmarks.png).

    python3 tests/pick_named_sulci.py          # needs numpy, scipy, nibabel, nilearn, matplotlib

Procedure, per hemisphere of fsaverage5 (coordinates in its white surface's space, close to
MNI305; the right hemisphere's seeds are the left's with x negated):
1. each sulcus has two seed points, at its two ends in standard anatomy (SEEDS below);
2. each seed goes to the nearest vertex of the cortex (thickness > 0) whose sulcal depth is in
   the deepest 30 % (sulc above its 70th percentile) — a vertex of the fundus;
3. the curve is the fundus path between the two (bhf traces it the same way: shortest path
   with edge cost length * (1 + 8 (1 - depth)), depth scaled to [0, 1]); it is drawn here;
4. the disk's centre and axis vertices are the cortex vertices nearest CENTRE and AXIS.
"""

import heapq
from pathlib import Path

import numpy as np
import nibabel as nib

ROOT = Path(__file__).resolve().parent.parent
DATA = ROOT / "data" / "fsaverage5"

# Left-hemisphere end points (x, y, z) of each sulcus, from standard anatomy.
# The disk's normalization: CENTRE goes to its centre, AXIS onto its positive real axis.
CENTRE = (-48, -26, 34)
AXIS = (-30, 56, 6)

SEEDS = {
    "central": [(-38, -30, 64), (-56, -12, 26)],
    "superior_temporal": [(-52, 2, -22), (-48, -54, 14)],
    "intraparietal": [(-36, -38, 44), (-26, -72, 36)],
    "superior_frontal": [(-24, 42, 34), (-24, 6, 60)],
    "calcarine": [(-10, -58, 6), (-8, -96, 2)],
}


def load(name):
    return [d.data for d in nib.load(DATA / name).darrays]


def fundus_path(points, faces, depth, a, b):
    lo, hi = depth.min(), depth.max()
    d = (depth - lo) / (hi - lo)
    neighbours = [[] for _ in range(len(points))]
    for f in faces:
        for k in range(3):
            u, v = int(f[k]), int(f[(k + 1) % 3])
            w = np.linalg.norm(points[u] - points[v]) * (1 + 8 * (1 - 0.5 * (d[u] + d[v])))
            neighbours[u].append((v, w))
            neighbours[v].append((u, w))
    dist = {a: 0.0}
    prev = {}
    heap = [(0.0, a)]
    while heap:
        du, u = heapq.heappop(heap)
        if u == b:
            break
        if du > dist[u]:
            continue
        for v, w in neighbours[u]:
            if du + w < dist.get(v, np.inf):
                dist[v] = du + w
                prev[v] = u
                heapq.heappush(heap, (du + w, v))
    path = [b]
    while path[-1] != a:
        path.append(prev[path[-1]])
    return path[::-1]


def pick(hemi):
    sign = 1 if hemi == "left" else -1
    points, faces = (a.astype(float) if i == 0 else a.astype(int)
                     for i, a in enumerate(load(f"white_{hemi}.gii.gz")))
    sulc = load(f"sulc_{hemi}.gii.gz")[0].astype(float)
    cortex = load(f"thick_{hemi}.gii.gz")[0] > 0
    deep = np.flatnonzero(cortex & (sulc > np.percentile(sulc[cortex], 70)))
    def nearest(candidates, x, y, z):
        target = np.array([sign * x, y, z], dtype=float)
        return int(candidates[np.argmin(np.linalg.norm(points[candidates] - target, axis=1))])

    curves = {}
    for name, seeds in SEEDS.items():
        ends = [nearest(deep, *seed) for seed in seeds]
        curves[name] = (ends, fundus_path(points, faces, sulc, *ends))
    inside = np.flatnonzero(cortex)
    anchors = (nearest(inside, *CENTRE), nearest(inside, *AXIS))
    return curves, anchors


def draw(curves_by_hemi, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from nilearn import plotting

    from matplotlib.colors import ListedColormap

    names = list(SEEDS)
    colours = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd"]
    fig, axes = plt.subplots(2, 2, figsize=(12, 9), subplot_kw={"projection": "3d"})
    for row, hemi in enumerate(["left", "right"]):
        inflated = load(f"infl_{hemi}.gii.gz")
        mesh = (inflated[0], inflated[1])
        sulc = load(f"sulc_{hemi}.gii.gz")[0]
        roi = np.zeros(len(inflated[0]))
        neighbours = [set() for _ in range(len(roi))]
        for f in inflated[1]:
            for u in f:
                neighbours[u].update(int(v) for v in f)
        for k, name in enumerate(names):
            fundus = curves_by_hemi[hemi][name][1]
            # The path and its one-ring, so that the curve shows as a band.
            roi[sorted({v for u in fundus for v in neighbours[u]})] = k + 1
        for col, view in enumerate(["lateral", "medial"]):
            ax = axes[row][col]
            plotting.plot_surf_roi(mesh, roi, hemi=hemi, view=view, bg_map=sulc,
                                   cmap=ListedColormap(colours), vmin=1, vmax=len(names),
                                   threshold=0.5, axes=ax, figure=fig, colorbar=False)
            ax.set_title(f"{hemi} hemisphere, {view}", fontsize=11)
    handles = [plt.Line2D([], [], color=c, lw=4) for c in colours]
    fig.legend(handles, names, loc="lower center", ncol=5, fontsize=11)
    fig.suptitle("Named landmark curves of data/fsaverage5/landmarks.toml on the inflated surface "
                 "(grey: sulcal depth, dark = deep)", fontsize=12)
    fig.savefig(path, dpi=80)


def main():
    picked = {h: pick(h) for h in ["left", "right"]}
    curves_by_hemi = {h: p[0] for h, p in picked.items()}
    (lc, la), (rc, ra) = picked["left"][1], picked["right"][1]
    lines = ["# Five named sulcal landmark curves on fsaverage5, for every subject registered to it",
             "# (FreeSurfer's sphere.reg). Each curve is given by its two end points, fsaverage5",
             "# vertex ids per hemisphere; bhf traces it along each subject's own fundus.",
             "# Picked by tests/pick_named_sulci.py (its docstring gives the procedure); drawn",
             "# in landmarks.png.",
             'template = "fsaverage5"',
             "# The template's spheres (relative to this file).",
             'spheres = { lh = "sphere_left.gii.gz", rh = "sphere_right.gii.gz" }',
             f"# Sent to the disk's centre and onto its positive real axis (near {CENTRE} and {AXIS}).",
             f"centre = {{ lh = {lc}, rh = {rc} }}",
             f"axis = {{ lh = {la}, rh = {ra} }}",
             ""]
    for name in SEEDS:
        (la, lb), lpath = curves_by_hemi["left"][name]
        (ra, rb), rpath = curves_by_hemi["right"][name]
        lines += ["[[curves]]", f'name = "{name}"', f"lh = [{la}, {lb}]  # {len(lpath)} vertices",
                  f"rh = [{ra}, {rb}]  # {len(rpath)} vertices", ""]
    (DATA / "landmarks.toml").write_text("\n".join(lines))
    draw(curves_by_hemi, DATA / "landmarks.png")
    print("wrote data/fsaverage5/landmarks.toml and landmarks.png")


if __name__ == "__main__":
    main()
