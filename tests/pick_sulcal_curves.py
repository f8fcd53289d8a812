"""Picks landmark curves along the sulcal fundi of a hemisphere, reproducibly, and prints them
as [[curves]] tables of a cortex config (end points, traced by bhf along the fundus).

    python3 tests/pick_sulcal_curves.py WHITE SULC THICKNESS [--count N] [--prefix NAME]

The procedure (all distances along the white surface's edges, in mm):
1. deep vertices: sulc above the 70th percentile of the cortex (thickness > 0), at least
   6 mm from the medial wall;
2. the deep vertices' connected pieces (fundus regions), largest first;
3. in each piece, the fundus path between the two vertices farthest apart in the piece;
   a path longer than 40 mm is cut into stretches of at most 40 mm with 8 mm gaps;
4. stretches of at least 12 mm are kept, longest first, each at least 8 mm from every
   stretch already kept, until COUNT are kept (default 24).
Needs numpy, scipy and nibabel (pip install numpy scipy nibabel).
"""

import argparse
import numpy as np
import nibabel as nib
import scipy.sparse as sp
import scipy.sparse.csgraph as cg


def load(path):
    g = nib.load(path)
    return [d.data for d in g.darrays]


def graph(points, faces, keep=None):
    e = np.vstack([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
    if keep is not None:
        e = e[keep[e[:, 0]] & keep[e[:, 1]]]
    w = np.linalg.norm(points[e[:, 0]] - points[e[:, 1]], axis=1)
    n = len(points)
    return sp.coo_matrix((w, (e[:, 0], e[:, 1])), shape=(n, n)).tocsr()


def path_between(pred, a, b):
    path = [b]
    while path[-1] != a:
        path.append(pred[path[-1]])
    return path[::-1]


def stretches(path, points, longest=40.0, gap=8.0):
    step = np.r_[0, np.cumsum(np.linalg.norm(np.diff(points[path], axis=0), axis=1))]
    out, start = [], 0.0
    while start < step[-1]:
        end = min(start + longest, step[-1])
        piece = [v for v, s in zip(path, step) if start <= s <= end]
        if len(piece) >= 2:
            out.append((step[path.index(piece[-1])] - step[path.index(piece[0])], piece))
        start = end + gap
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("white")
    ap.add_argument("sulc")
    ap.add_argument("thickness")
    ap.add_argument("--count", type=int, default=24)
    ap.add_argument("--prefix", default="fundus")
    args = ap.parse_args()
    points, faces = load(args.white)
    points, faces = points.astype(float), faces.astype(int)
    sulc = load(args.sulc)[0].astype(float)
    cortex = load(args.thickness)[0] > 0
    full = graph(points, faces)
    wall_distance = cg.dijkstra(full, indices=np.flatnonzero(~cortex), min_only=True)
    deep = cortex & (wall_distance >= 6.0) & (sulc > np.percentile(sulc[cortex], 70))
    inside = graph(points, faces, deep)
    count, label = cg.connected_components(inside, directed=False)
    sizes = np.bincount(label[deep], minlength=count)
    candidates = []
    for piece in np.argsort(-sizes):
        members = np.flatnonzero(deep & (label == piece))
        if len(members) < 4:
            break
        far = cg.dijkstra(inside, indices=members[0])
        a = members[np.argmax(np.where(np.isfinite(far[members]), far[members], -1))]
        dist, pred = cg.dijkstra(inside, indices=a, return_predecessors=True)
        b = members[np.argmax(np.where(np.isfinite(dist[members]), dist[members], -1))]
        candidates += stretches(path_between(pred, a, b), points)
    candidates.sort(key=lambda c: -c[0])
    kept = []
    for length, piece in candidates:
        if length < 12.0 or len(kept) == args.count:
            continue
        if kept:
            near = cg.dijkstra(full, indices=[v for _, p in kept for v in p], min_only=True, limit=8.0)
            if np.isfinite(near[piece]).any():
                continue
        kept.append((length, piece))
    for k, (length, piece) in enumerate(kept):
        print(f"[[curves]]\nname = \"{args.prefix}_{k:02d}\"  # {length:.0f} mm along the fundus\n"
              f"trace = [{piece[0]}, {piece[-1]}]\n")
    print(f"# {len(kept)} curves")


if __name__ == "__main__":
    main()
