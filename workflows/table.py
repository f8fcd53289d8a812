"""One table (CSV and JSON) of the main job's summaries, a row per hemisphere.

    python3 workflows/table.py --csv OUT.csv --json OUT.json NAME=SUMMARY.json CONFIG ...

(the Snakefile's `table` rule runs it: each summary with its subject name and config).
"""

import argparse
import csv
import json
from pathlib import Path


def row(name, summary, config):
    s = json.loads(Path(summary).read_text())
    r = {
        "subject": name,
        "config": config,
        "plan_id": s["plan_id"],
        "mode": s["mode"],
        "patch_vertices": s["patch_vertices"],
        "curves": len(s["curves"]),
        "subproblems": len(s["subproblems"]),
        "landmark_max_error": s["map"]["landmark_max_error"],
        "flattened_surface": s["flattened_surface"],
    }
    for part in ["flattening", "map"]:
        for surface, q in s[part]["distortion"].items():
            for key in ["mean_abs_mu", "max_abs_mu", "flipped_faces"]:
                r[f"{part}_{surface}_{key}"] = q[key]
    return r


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--csv", required=True)
    ap.add_argument("--json", required=True)
    ap.add_argument("entries", nargs="+", help="NAME=SUMMARY CONFIG pairs")
    args = ap.parse_args()
    pairs = zip(args.entries[::2], args.entries[1::2])
    rows = [row(*entry.split("=", 1), config) for entry, config in pairs]
    columns = list(rows[0]) + sorted({k for r in rows for k in r} - set(rows[0]))
    with open(args.csv, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=columns)
        writer.writeheader()
        writer.writerows(rows)
    Path(args.json).write_text(json.dumps(rows, indent=2) + "\n")
    print(f"{len(rows)} summaries tabled")


if __name__ == "__main__":
    main()
