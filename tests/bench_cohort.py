"""Benchmark of `bhf cohort` on a cohort of copies, against `bhf run` alone; prints a table
(run from the repository root, after `cargo build --release`, with nibabel):

    python3 tests/bench_cohort.py [--subjects 50] [--jobs 1,2] [--runs 3]

The cohort is tests/make_cohort.py's four subjects plus copies of sub-01, both hemispheres of
each (sub-03's right one and sub-04's left one fail, as they should). Each row is one
`bhf cohort … participant` (threads = jobs: one thread per job) and its `group` level;
`bhf run` alone is the mean of the fastest of `--runs` runs of sub-01's left and right configs
on one thread (most of the cohort are copies of sub-01). The overhead per hemisphere is the
cohort's wall time × jobs / hemispheres − that.
"""

import argparse
import json
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
BHF = ROOT / "target" / "release" / "bhf"


def timed(command):
    start = time.perf_counter()
    done = subprocess.run(command, capture_output=True, text=True, check=False)
    return time.perf_counter() - start, done


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--subjects", type=int, default=50)
    ap.add_argument("--jobs", default="1,2")
    ap.add_argument("--runs", type=int, default=3)
    args = ap.parse_args()
    work = Path(tempfile.mkdtemp(prefix="bhf-bench-cohort-"))
    try:
        subjects = work / "subjects"
        subprocess.run([sys.executable, str(ROOT / "tests" / "make_cohort.py"), str(subjects),
                        "--copies", str(max(args.subjects - 4, 0)), "--templates-only"], check=True, capture_output=True)
        rows = []
        for jobs in [int(j) for j in args.jobs.split(",")]:
            out = work / f"out-{jobs}"
            seconds, run = timed([str(BHF), "--json", "--threads", str(jobs), "cohort", str(subjects), str(out),
                                  "participant", "--jobs", str(jobs)])
            report = json.loads(run.stdout)
            group_seconds, _ = timed([str(BHF), "cohort", str(subjects), str(out), "group"])
            ok = sum(r["ok"] for r in report["runs"])
            rows.append((jobs, len(report["runs"]), ok, seconds, group_seconds))
        best = {}
        for side in "LR":
            config = work / "out-1" / "sub-01" / "log" / f"sub-01_hemi-{side}_config.toml"
            best[side] = min(timed([str(BHF), "--threads", "1", "run", str(config)])[0]
                             for _ in range(args.runs))
        alone = (best["L"] + best["R"]) / 2
        print(f"bhf run alone, 1 thread, best of {args.runs}: sub-01 left {best['L']:.2f} s, "
              f"right {best['R']:.2f} s (mirrored, to the left targets), mean {alone:.2f} s")
        print("| jobs | hemispheres | ok | participant s | s per hemisphere | overhead per hemisphere | group s |")
        print("|---|---|---|---|---|---|---|")
        for jobs, count, ok, seconds, group_seconds in rows:
            per = seconds * jobs / count
            print(f"| {jobs} | {count} | {ok} | {seconds:.1f} | {per:.2f} | {per - alone:+.2f} | {group_seconds:.1f} |")
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
