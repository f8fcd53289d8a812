#!/usr/bin/env python3
"""Side by side: our fast BHF direction against Flatiron's fmm2d (`cfmm2d`, the Cauchy kernel
over point dipoles), with the same numbers of targets and sources, the same tolerance and the
same number of threads, in one run.

    python3 tests/peer_fmm2d.py [--size 513] [--threads 2] [--tolerances 1e-10,1e-6]

The peer gets the grid's vertices as targets and one point per triangle (its centroid) as a
source with a random complex strength: the same counts as one direction of `bhf bench` on the
same grid, which sums the closed-form Cauchy integral of every triangle at every vertex. The
first run makes a virtual environment under target/peer-venv with `fmm2dpy` and `numpy<2`
(fmm2dpy's wheels are built against NumPy 1) and builds `bhf` in release mode. Prints a table,
then one JSON object per row with the fields of `bhf bench --json`.
"""

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
VENV = ROOT / "target" / "peer-venv"


def ensure_peer_environment():
    """Re-runs this script inside a venv that has fmm2dpy, creating it the first time."""
    try:
        import fmm2dpy  # noqa: F401
        import numpy  # noqa: F401
        return
    except ImportError:
        pass
    python = VENV / "bin" / "python"
    if Path(sys.prefix).resolve() == VENV.resolve():
        sys.exit("fmm2dpy is still missing inside target/peer-venv: delete it and retry")
    if not python.exists():
        subprocess.run([sys.executable, "-m", "venv", str(VENV)], check=True)
        subprocess.run(
            [str(python), "-m", "pip", "install", "-q", "numpy<2", "fmm2dpy"], check=True
        )
    os.execv(str(python), [str(python), __file__, *sys.argv[1:]])


def grid_points(size):
    """Vertices of bhf's `grid(size - 1)` on [-1, 1]² and the centroids of its triangles."""
    import numpy as np

    n = size - 1
    h = 2.0 / n
    x = np.linspace(-1.0, 1.0, n + 1)
    vx, vy = np.meshgrid(x, x)
    targets = np.vstack([vx.ravel(), vy.ravel()])
    c = -1.0 + h * (np.arange(n) + 0.5)
    cx, cy = np.meshgrid(c, c)
    # Each cell [v00, v10, v11] and [v00, v11, v01]: centroids at ±h/6 off the cell centre.
    lower = np.vstack([cx.ravel() + h / 6, cy.ravel() - h / 6])
    upper = np.vstack([cx.ravel() - h / 6, cy.ravel() + h / 6])
    return targets, np.hstack([lower, upper])


def time_cfmm2d(size, tolerance, repeats):
    import fmm2dpy
    import numpy as np

    targets, sources = grid_points(size)
    rng = np.random.default_rng(1)
    strengths = rng.standard_normal(sources.shape[1]) + 1j * rng.standard_normal(sources.shape[1])
    best = float("inf")
    for _ in range(repeats):
        clock = time.perf_counter()
        fmm2dpy.cfmm2d(eps=tolerance, sources=sources, dipstr=strengths, targets=targets, pgt=1)
        best = min(best, time.perf_counter() - clock)
    return {
        "case": f"direction {size}x{size}",
        "vertices": targets.shape[1],
        "faces": sources.shape[1],
        "method": "cfmm2d",
        "threads": int(os.environ["OMP_NUM_THREADS"]),
        "seconds": best,
        "max_rel_diff": None,
        "compared": 0,
        "tolerance": tolerance,
    }


def time_bhf(size, tolerance, threads, repeats):
    subprocess.run(
        ["cargo", "build", "--release", "-q", "-p", "bhf-cli"], cwd=ROOT, check=True
    )
    command = [
        str(ROOT / "target" / "release" / "bhf"),
        "bench",
        "--json",
        "--sizes", str(size),
        "--refine", "",
        "--dense-max", "0",
        "--sample", "1000",
        "--thread-counts", str(threads),
        "--tolerance", str(tolerance),
        # Best of `repeats` runs of about 2 s each.
        "--min-seconds", str(2.0 * (repeats - 1)),
    ]
    out = subprocess.run(command, cwd=ROOT, check=True, capture_output=True, text=True).stdout
    rows = [json.loads(line) for line in out.splitlines() if line.startswith("{")]
    return next(r for r in rows if r["method"] == "fast")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=513, help="grid points per side")
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--tolerances", default="1e-10,1e-6")
    parser.add_argument("--repeats", type=int, default=2, help="best of this many runs")
    args = parser.parse_args()
    os.environ["OMP_NUM_THREADS"] = str(args.threads)
    ensure_peer_environment()
    rows = []
    for tolerance in [float(t) for t in args.tolerances.split(",")]:
        peer = time_cfmm2d(args.size, tolerance, args.repeats)
        ours = time_bhf(args.size, tolerance, args.threads, args.repeats)
        rows += [peer, ours]
        print(
            f"tol {tolerance:.0e}: cfmm2d {peer['seconds']:.3f} s, bhf fast {ours['seconds']:.3f} s "
            f"(max rel. diff {ours['max_rel_diff']:.2e} on {ours['compared']} vertices), "
            f"cfmm2d / bhf = {peer['seconds'] / ours['seconds']:.2f}, "
            f"{peer['vertices']} targets, {peer['faces']} sources, {args.threads} threads"
        )
    for row in rows:
        print(json.dumps(row))


if __name__ == "__main__":
    main()
