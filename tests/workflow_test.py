"""The Snakemake workflow, tested end to end on the shipped hemispheres (run from the repository
root, after `cargo build --release`, with Snakemake installed):

    python3 tests/workflow_test.py local     # --cores 2; a second run does nothing; resume
    python3 tests/workflow_test.py slurm     # --profile workflows/profiles/slurm (a running cluster)

Each run's outputs must be the same bytes as `bhf run` writes for the same configs (the
summaries equal but for their timings). `local` also kills a run during its solves and checks
that the rerun runs only the jobs that were missing. Everything goes under target/workflow-test.
"""

import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
TEST = ROOT / "target" / "workflow-test"
BHF = ROOT / "target" / "release" / "bhf"
SNAKEMAKE = Path(os.environ.get("SNAKEMAKE", ROOT / "target" / "workflow-venv" / "bin" / "snakemake"))
CONFIGS = ["configs/cortex_fsaverage5.toml", "configs/cortex_fsaverage5_right.toml"]
OUTPUTS = ["surface.vtp", "flat.vtp", "landmarks.vtp", "landmarks_3d.vtp", "flat.surf.gii", "flat.func.gii",
           "flat.png", "qa.png", "summary.json"]
SLURM = [
    "--profile", "workflows/profiles/slurm", "--cores", "2",
    "--slurm-status-command", "squeue",
    "--slurm-init-seconds-before-status-checks", "2",
    "--seconds-between-status-checks", "2",
]


def fail(message):
    sys.exit(f"workflow test: {message}")


def copy_configs(folder, configs, edit=lambda text: text):
    """The configs with their output_dir moved under `folder`; returns their paths."""
    folder.mkdir(parents=True, exist_ok=True)
    paths = []
    for config in configs:
        name = Path(config).stem
        text = (ROOT / config).read_text()
        text = re.sub(r'^output_dir = .*$', f'output_dir = "{folder.relative_to(ROOT)}/out/{name}"',
                      text, flags=re.M)
        path = folder / f"{name}.toml"
        path.write_text(edit(text))
        paths.append(path)
    return paths


def workflow_config(folder, configs):
    path = folder / "config.yaml"
    lines = ["configs:"] + [f"  - {p.relative_to(ROOT)}" for p in configs]
    lines += [f"bhf: {BHF.relative_to(ROOT)}", f"work: {(folder / 'work').relative_to(ROOT)}",
              f"table: {(folder / 'summaries').relative_to(ROOT)}"]
    path.write_text("\n".join(lines) + "\n")
    return path


def snakemake(config, *args):
    command = [str(SNAKEMAKE), "-s", "workflows/Snakefile", "--configfile", str(config), *args]
    return subprocess.run(command, cwd=ROOT, capture_output=True, text=True, check=False)


def reference(configs, folder):
    """`bhf run` of each config (the same files the workflow runs, so the same plan id), its
    outputs moved to `folder`/name."""
    folder.mkdir(parents=True, exist_ok=True)
    for config in configs:
        run = subprocess.run([str(BHF), "--threads", "1", "run", str(config)], cwd=ROOT,
                             capture_output=True, text=True, check=False)
        if run.returncode != 0:
            fail(f"bhf run {config}: {run.stderr.strip()}")
        out = config.parent / "out" / config.stem
        shutil.move(str(out), str(folder / config.stem))


def timeless(summary):
    """A summary without its timings and output paths."""
    s = json.loads(summary.read_text())
    s.pop("stages")
    s.pop("outputs")
    for sub in s["subproblems"]:
        sub.pop("seconds")
    return s


def same_outputs(out, ref, names):
    for name in names:
        for f in OUTPUTS:
            a, b = out / name / f, ref / name / f
            if not a.exists():
                fail(f"{a} was not written")
            if f == "summary.json":
                if timeless(a) != timeless(b):
                    fail(f"{a} differs from {b} beyond its timings")
            elif a.read_bytes() != b.read_bytes():
                fail(f"{a} differs from {b}")
    print(f"  outputs of {len(names)} hemispheres are the bytes of bhf run's")


def jobs_run(log, rule):
    """How many jobs of `rule` a Snakemake log says it started."""
    return len(re.findall(rf"^\s*(local)?rule {rule}:", log, flags=re.M))


def local():
    folder = TEST / "local"
    shutil.rmtree(folder, ignore_errors=True)
    configs = copy_configs(folder, CONFIGS)
    config = workflow_config(folder, configs)
    reference(configs, folder / "reference")
    start = time.time()
    first = snakemake(config, "--cores", "2")
    if first.returncode != 0:
        fail(f"the local run failed:\n{first.stderr[-3000:]}")
    print(f"  local run: {time.time() - start:.1f} s")
    same_outputs(folder / "out", folder / "reference", [c.stem for c in configs])
    if not (folder / "summaries.csv").exists() or not (folder / "summaries.json").exists():
        fail("the summary table was not written")
    again = snakemake(config, "--cores", "2")
    if "Nothing to be done" not in again.stderr + again.stdout:
        fail(f"a second run did something:\n{again.stderr[-2000:]}")
    print("  a second run does nothing")
    resume()


def solving(group):
    """Whether a `bhf solve` of the process group `group` is running."""
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            command = (entry / "cmdline").read_bytes().split(b"\0")
            is_solve = command[0].endswith(b"bhf") and b"solve" in command
            if is_solve and os.getpgid(int(entry.name)) == group:
                return True
        except (OSError, ProcessLookupError):
            continue
    return False


def resume():
    """Kills a run during its solves; the rerun must run only the missing jobs."""
    folder = TEST / "resume"
    shutil.rmtree(folder, ignore_errors=True)
    # Slower solves, to be caught in the middle: the many-curve hemisphere, subdivided once.
    many = copy_configs(folder, ["configs/cortex_fsaverage5_many.toml"],
                        lambda t: t.replace('mode = "stitched"', 'mode = "stitched"\nsubdivide = 1'))
    config = workflow_config(folder, many)
    work = folder / "work" / many[0].stem
    command = [str(SNAKEMAKE), "-s", "workflows/Snakefile", "--configfile", str(config), "--cores", "1"]
    # The log goes to a file: a pipe nobody reads would fill and block Snakemake.
    log = open(folder / "interrupted.log", "w")
    process = subprocess.Popen(command, cwd=ROOT, stdout=log, stderr=subprocess.STDOUT,
                               start_new_session=True)
    # Interrupted while a solve runs, after one has finished: Snakemake, signalled between two
    # jobs (while it schedules), may never exit.
    deadline = time.time() + 300
    while time.time() < deadline:
        solved = list((work / "solutions").glob("*.bin")) if (work / "solutions").exists() else []
        if solved and solving(process.pid):
            break
        if process.poll() is not None:
            fail("the run ended before it could be interrupted")
        time.sleep(0.01)
    os.killpg(process.pid, signal.SIGTERM)
    process.wait(timeout=120)
    log.close()
    units = json.loads((work / "manifest.json").read_text())["units"]
    done = sorted(p.name for p in (work / "solutions").glob("*.bin"))
    if not 0 < len(done) < len(units):
        fail(f"interrupted with {len(done)} of {len(units)} solutions; expected some but not all")
    rerun = snakemake(config, "--cores", "1")
    if rerun.returncode != 0:
        fail(f"the rerun failed:\n{rerun.stderr[-3000:]}")
    log = rerun.stderr + rerun.stdout
    solves, plans = jobs_run(log, "solve"), jobs_run(log, "plan")
    if solves != len(units) - len(done) or plans != 0:
        fail(f"the rerun ran {solves} solves and {plans} plans; {len(units) - len(done)} solves "
             f"were missing and the plan was done")
    print(f"  killed with {len(done)} of {len(units)} units solved; the rerun ran the other "
          f"{solves} solves and nothing else")


def slurm():
    folder = TEST / "slurm"
    shutil.rmtree(folder, ignore_errors=True)
    configs = copy_configs(folder, CONFIGS)
    config = workflow_config(folder, configs)
    reference(configs, folder / "reference")
    start = time.time()
    run = snakemake(config, *SLURM)
    if run.returncode != 0:
        fail(f"the SLURM run failed:\n{run.stderr[-3000:]}")
    print(f"  SLURM run: {time.time() - start:.1f} s")
    same_outputs(folder / "out", folder / "reference", [c.stem for c in configs])


if __name__ == "__main__":
    if len(sys.argv) != 2 or sys.argv[1] not in ("local", "slurm"):
        sys.exit(__doc__)
    if not BHF.exists():
        fail(f"{BHF} is missing: cargo build --release first")
    {"local": local, "slurm": slurm}[sys.argv[1]]()
    print(f"workflow test ({sys.argv[1]}): passed")
