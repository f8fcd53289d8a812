"""The Snakemake workflow, tested end to end on a small FreeSurfer cohort (run from the
repository root, after `cargo build --release`, with Snakemake installed):

    python3 tests/workflow_test.py local     # --cores 2: isolation, reruns, resume
    python3 tests/workflow_test.py slurm     # --profile workflows/profiles/slurm (a running cluster)

The cohort is tests/make_cohort.py's (fsaverage5 written as FreeSurfer subjects with nibabel):
sub-01, sub-02 (moved by up to 0.3 mm), sub-03 (left hemisphere only: its right one cannot be
set up), sub-04 (its lh.white cut short: its left plan fails) and sub-S1 (pycortex's S1, its own
mesh and curve labels). The workflow's outputs must
be the bytes `bhf cohort SUBJECTS_DIR OUTPUT_DIR participant` writes for the same subjects
(summaries equal but for their timings and creation time), and the cohort table must name the
two broken hemispheres. `local` also checks what each later run reruns (nothing; only a fixed
subject; only an added subject; only the hemisphere whose lh.sulc changed; each with the group
step) and kills a run during its solves, after which the rerun must run only the jobs that
had not finished. Snakemake runs from the test's folder, not the repository, with bhf found on
PATH and the config's paths relative. Everything goes under target/workflow-test. BHF=PATH
(a file named bhf) tests another build than target/release/bhf.
"""

import csv
import json
import os
import re
import shlex
import shutil
import signal
import struct
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
TEST = ROOT / "target" / "workflow-test"
BHF = Path(os.environ.get("BHF", ROOT / "target" / "release" / "bhf"))
SNAKEFILE = ROOT / "workflows" / "Snakefile"
SNAKEMAKE = Path(os.environ.get("SNAKEMAKE", ROOT / "target" / "workflow-venv" / "bin" / "snakemake"))
SLURM = [
    "--profile", str(ROOT / "workflows" / "profiles" / "slurm"), "--cores", "2",
    "--slurm-status-command", "squeue",
    "--slurm-init-seconds-before-status-checks", "2",
    "--seconds-between-status-checks", "2",
]
# The hemispheres tests/make_cohort.py's cohort can run, and the two it cannot.
GOOD = ["sub-01_hemi-L", "sub-01_hemi-R", "sub-02_hemi-L", "sub-02_hemi-R", "sub-03_hemi-L",
        "sub-04_hemi-R", "sub-S1_hemi-L", "sub-S1_hemi-R"]
BROKEN = {"sub-03_hemi-R": "missing", "sub-04_hemi-L": "truncated"}
STAGES = ["plan", "solve", "assemble"]


def fail(message):
    sys.exit(f"workflow test: {message}")


def with_nibabel():
    """A Python that has nibabel (tests/make_cohort.py needs it): this one, else Snakemake's
    venv, else CI's VTK venv."""
    venvs = [ROOT / "target" / venv / "bin" / "python" for venv in ("workflow-venv", "ci-venv")]
    for python in [Path(sys.executable), *venvs]:
        if python.exists() and subprocess.run([str(python), "-c", "import nibabel"],
                                               capture_output=True, check=False).returncode == 0:
            return str(python)
    fail(f"nibabel is missing: {sys.executable} -m pip install nibabel")


def make_cohort(subjects):
    made = subprocess.run([with_nibabel(), str(ROOT / "tests" / "make_cohort.py"), str(subjects)],
                          capture_output=True, text=True, check=False)
    if made.returncode != 0:
        fail(f"tests/make_cohort.py: {made.stderr.strip()}")


def copy_files(source, target, pattern="*"):
    """The files of subject folder `source` matching `pattern` (surf/ and label/) into `target`."""
    for path in sorted(source.rglob(pattern)):
        if path.is_file():
            dest = target / path.relative_to(source)
            dest.parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(path, dest)


def deeper(path):
    """A FreeSurfer curvature file (3-byte magic, 3 big-endian int32, float32 values) with its
    values 1 % larger. (A file only touched would rerun nothing: Snakemake compares the checksum
    it recorded of an input under 1 MB; a larger one reruns on its time alone.)"""
    data = bytearray(path.read_bytes())
    count = struct.unpack(">i", data[3:7])[0]
    values = struct.unpack(f">{count}f", data[15:15 + 4 * count])
    data[15:15 + 4 * count] = struct.pack(f">{count}f", *(1.01 * v for v in values))
    path.write_bytes(bytes(data))


def environment():
    """PATH with target/release first: the workflow finds `bhf` there, as after `cargo install`."""
    env = dict(os.environ)
    env["PATH"] = f"{BHF.parent}{os.pathsep}{env.get('PATH', '')}"
    return env


def snakemake(folder, *args, config=()):
    """Snakemake on the cohort of `folder`, run from `folder` (paths relative to it)."""
    command = [str(SNAKEMAKE), "-s", str(SNAKEFILE), *args, "--config", "subjects_dir=subjects",
               "output_dir=out", *config]
    run = subprocess.run(command, cwd=folder, capture_output=True, text=True, check=False,
                         env=environment())
    run.log = run.stderr + run.stdout
    return run


def jobs(log):
    """The jobs a Snakemake log says it started: {jobid: (rule, subject-hemisphere or None)}
    (a job's block is its `rule NAME:` line and the lines indented deeper below it)."""
    started = {}
    lines = log.splitlines()
    for i, line in enumerate(lines):
        head = re.match(r"^(\s*)(?:local)?(?:rule|checkpoint) (\w+):$", line)
        if not head or head[2] == "all":
            continue
        indent, body = len(head[1]), []
        for below in lines[i + 1:]:
            if len(below) - len(below.lstrip()) <= indent:
                break
            body.append(below)
        body = "\n".join(body)
        jobid = re.search(r"^\s*jobid: (\d+)$", body, flags=re.M)
        wildcards = re.search(r"^\s*wildcards: subject=([^,\s]+), hemi=([LR])$", body, flags=re.M)
        # The first block of a job is its start (an error report later repeats it, in short).
        if jobid and int(jobid[1]) not in started:
            started[int(jobid[1])] = (head[2], f"sub-{wildcards[1]}_hemi-{wildcards[2]}"
                                      if wildcards else None)
    return started


def finished(log):
    return {int(j) for j in re.findall(r"^Finished jobid: (\d+)", log, flags=re.M)}


def stages_of(*names):
    return {(stage, name) for name in names for stage in STAGES}


def expect_jobs(run, expected, what):
    ran = set(jobs(run.log).values())
    if ran != expected:
        fail(f"{what}: ran {sorted(ran, key=str)}, expected {sorted(expected, key=str)}\n"
             f"{run.log[-3000:]}")


def reference(subjects, out, folder):
    """`bhf cohort SUBJECTS out participant`, the outputs moved to `folder`/sub-<label>/: the
    workflow then writes into the same output folder, from the same configs."""
    run = subprocess.run([str(BHF), "cohort", str(subjects), str(out), "participant"],
                         capture_output=True, text=True, check=False)
    if run.returncode == 0:
        fail("bhf cohort participant succeeded on a cohort with two broken hemispheres")
    for name in GOOD:
        subject = name.split("_")[0]
        for f in (out / subject / "anat").glob(f"{name}_*"):
            (folder / subject).mkdir(parents=True, exist_ok=True)
            f.rename(folder / subject / f.name)
    for f in out.glob("sub-*/log/*_error.txt"):
        f.unlink()


def timeless(summary):
    """A summary without its timings, its output list and its creation time."""
    s = json.loads(summary.read_text())
    s.pop("stages")
    s.pop("outputs")
    for sub in s["subproblems"]:
        sub.pop("seconds")
    s.get("provenance", {}).pop("created", None)
    return s


def same_outputs(out, ref, names):
    count = 0
    for name in names:
        subject = name.split("_")[0]
        expected = sorted((ref / subject).glob(f"{name}_*"))
        # Every output the job's summary lists, and nothing else.
        listed = json.loads((ref / subject / f"{name}_summary.json").read_text())["outputs"]
        if sorted(Path(o).name for o in listed) != [b.name for b in expected]:
            fail(f"the reference has {[b.name for b in expected]} of {name}, its summary lists {listed}")
        for b in expected:
            a = out / subject / "anat" / b.name
            if not a.exists():
                fail(f"{a} was not written")
            if b.name.endswith("_summary.json"):
                if timeless(a) != timeless(b):
                    fail(f"{a} differs from {b} beyond its timings")
            elif a.read_bytes() != b.read_bytes():
                fail(f"{a} differs from {b}")
            count += 1
    print(f"  {count} outputs of {len(names)} hemispheres are the bytes of bhf cohort participant's")


def table(out):
    """The cohort table: {subject-hemisphere: status}."""
    path = out / "cohort.tsv"
    if not path.exists():
        fail(f"{path} was not written")
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f, delimiter="\t"))
    return {f"sub-{r['subject']}_hemi-{r['hemi'][0].upper()}": r["status"] for r in rows}


def check_failed_run(run, out, what):
    if run.returncode == 0:
        fail(f"{what}: exited 0 with two broken hemispheres")
    statuses = table(out)
    expected = {**{name: "ok" for name in GOOD}, **{name: "failed" for name in BROKEN}}
    if statuses != expected:
        fail(f"{what}: the cohort table says {statuses}, expected {expected}")
    for name, word in BROKEN.items():
        error = out / name.split("_")[0] / "log" / f"{name}_error.txt"
        if not error.exists() or word not in error.read_text():
            fail(f"{what}: {error} does not say '{word}'")


def local():
    folder = TEST / "local"
    shutil.rmtree(folder, ignore_errors=True)
    subjects, out = folder / "subjects", folder / "out"
    make_cohort(subjects)
    reference(subjects, out, folder / "reference")

    start = time.time()
    first = snakemake(folder, "--cores", "2", "--keep-going")
    print(f"  first run: {time.time() - start:.1f} s")
    check_failed_run(first, out, "the first run")
    same_outputs(out, folder / "reference", GOOD)
    expect_jobs(first, stages_of(*GOOD) | {("plan", "sub-04_hemi-L")},
                "the first run (--keep-going)")
    print("  the broken hemispheres failed alone (their errors in the table); exit status "
          f"{first.returncode}")

    again = snakemake(folder, "--cores", "2", "--keep-going")
    check_failed_run(again, out, "the second run")
    expect_jobs(again, {("plan", "sub-04_hemi-L")}, "the second run")
    print("  a second run reruns only the failed plan")

    # Mended: sub-04's left white surface and sub-03's right hemisphere (fsaverage5's, as sub-01's).
    copy_files(subjects / "sub-01", subjects / "sub-04", "lh.white")
    copy_files(subjects / "sub-01", subjects / "sub-03", "rh.*")
    mended = snakemake(folder, "--cores", "2")
    if mended.returncode != 0:
        fail(f"the run after mending failed:\n{mended.log[-3000:]}")
    expect_jobs(mended, stages_of(*BROKEN) | {("group", None)}, "the run after mending")
    if set(table(out).values()) != {"ok"}:
        fail(f"after mending, the cohort table says {table(out)}")
    print("  mended, a run runs only the two mended hemispheres and the group step")

    nothing = snakemake(folder, "--cores", "2")
    if nothing.returncode != 0 or "Nothing to be done" not in nothing.log or jobs(nothing.log):
        fail(f"a run after a complete one did something:\n{nothing.log[-2000:]}")
    print("  a run after a complete one does nothing")

    copy_files(subjects / "sub-02", subjects / "sub-05")
    added = snakemake(folder, "--cores", "2")
    if added.returncode != 0:
        fail(f"the run with sub-05 failed:\n{added.log[-3000:]}")
    expect_jobs(added, stages_of("sub-05_hemi-L", "sub-05_hemi-R") | {("group", None)},
                "the run with a new subject")
    print("  a new subject runs only its own jobs and the group step")

    deeper(subjects / "sub-02" / "surf" / "lh.sulc")
    changed = snakemake(folder, "--cores", "2")
    if changed.returncode != 0:
        fail(f"the run after changing lh.sulc failed:\n{changed.log[-3000:]}")
    expect_jobs(changed, stages_of("sub-02_hemi-L") | {("group", None)},
                "the run after changing sub-02's lh.sulc")
    print("  a changed lh.sulc of sub-02 reruns that hemisphere only (and the group step)")
    resume(subjects)


def solving(session):
    """Whether a `bhf solve` (or the wrapper's wait before one) of the session `session` runs."""
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            command = (entry / "cmdline").read_bytes().split(b"\0")
            ours = os.getsid(int(entry.name)) == session
            if ours and b"solve" in command and b"--output" in command:
                return True
        except (OSError, ProcessLookupError):
            continue
    return False


def resume(cohort):
    """Kills a run during its solves; the rerun must run only the jobs that had not finished."""
    folder = TEST / "resume"
    shutil.rmtree(folder, ignore_errors=True)
    for subject in ["sub-01", "sub-02"]:
        copy_files(cohort / subject, folder / "subjects" / subject)
    # Slower solves, to be caught in the middle: bhf behind a wrapper that waits before each
    # unit (the same bytes out; only the timing changes).
    slow = folder / "slow-bhf"
    slow.write_text(f'#!/bin/sh\ncase " $* " in *" solve "*) sleep 0.5 ;; esac\n'
                    f'exec {shlex.quote(str(BHF))} "$@"\n')
    slow.chmod(0o755)
    command = [str(SNAKEMAKE), "-s", str(SNAKEFILE), "--cores", "1", "--config",
               "subjects_dir=subjects", "output_dir=out", f"bhf={slow}"]
    # The log goes to a file: a pipe nobody reads would fill and block Snakemake.
    with open(folder / "interrupted.log", "w") as log:
        process = subprocess.Popen(command, cwd=folder, stdout=log, stderr=subprocess.STDOUT,
                                   start_new_session=True)
        # Interrupted while a solve job runs, after one has finished: Snakemake, signalled
        # between two jobs (while it schedules), may never exit.
        deadline = time.time() + 300
        while time.time() < deadline:
            text = (folder / "interrupted.log").read_text()
            done = [jobs(text).get(j) for j in finished(text)]
            if any(job and job[0] == "solve" for job in done) and solving(process.pid):
                break
            if process.poll() is not None:
                fail("the run ended before it could be interrupted")
            time.sleep(0.02)
        os.killpg(process.pid, signal.SIGTERM)
        process.wait(timeout=120)
    text = (folder / "interrupted.log").read_text()
    started, done = jobs(text), finished(text)
    solves = [j for j, (rule, _) in started.items() if rule == "solve"]
    killed = [started[j] for j in solves if j not in done]
    if not killed or len(killed) == len(solves):
        fail(f"interrupted with {len(solves) - len(killed)} of {len(solves)} solve jobs finished")
    names = [f"sub-0{s}_hemi-{h}" for s in (1, 2) for h in "LR"]
    missing = stages_of(*names) - {started[j] for j in done if j in started}
    rerun = subprocess.run(command, cwd=folder, capture_output=True, text=True, check=False)
    rerun.log = rerun.stderr + rerun.stdout
    if rerun.returncode != 0:
        fail(f"the rerun failed:\n{rerun.log[-3000:]}")
    expect_jobs(rerun, missing | {("group", None)}, "the rerun after the kill")
    if set(table(folder / "out").values()) != {"ok"}:
        fail(f"after the rerun, the cohort table says {table(folder / 'out')}")
    print(f"  killed during {killed[0][1]}'s solves ({len(solves) - len(killed)} solve job(s) "
          f"done); the rerun ran only the {len(missing)} unfinished jobs and the group step")


def slurm():
    folder = TEST / "slurm"
    shutil.rmtree(folder, ignore_errors=True)
    subjects, out = folder / "subjects", folder / "out"
    make_cohort(subjects)
    reference(subjects, out, folder / "reference")
    start = time.time()
    # The test cluster's partition given as the workflow's config, as a user would.
    run = snakemake(folder, *SLURM, config=["slurm_partition=main"])
    print(f"  SLURM run: {time.time() - start:.1f} s")
    check_failed_run(run, out, "the SLURM run")
    same_outputs(out, folder / "reference", GOOD)
    # One SLURM job per subject-hemisphere (the profile's group): sub-04_hemi-L's group starts
    # its three jobs, of which the plan fails.
    expect_jobs(run, stages_of(*GOOD, "sub-04_hemi-L"), "the SLURM run")
    submitted = len(re.findall(r"has been submitted with SLURM jobid", run.log))
    if submitted != len(GOOD) + 1:
        fail(f"the SLURM run submitted {submitted} SLURM jobs, not one per hemisphere")
    print(f"  {submitted} SLURM jobs, one per hemisphere; the broken hemispheres failed alone, "
          "their errors in the cohort table")


if __name__ == "__main__":
    if len(sys.argv) != 2 or sys.argv[1] not in ("local", "slurm"):
        sys.exit(__doc__)
    if not BHF.exists():
        fail(f"{BHF} is missing: cargo build --release first")
    if not SNAKEMAKE.exists():
        fail(f"{SNAKEMAKE} is missing: pip install snakemake snakemake-executor-plugin-slurm")
    start = time.time()
    {"local": local, "slurm": slurm}[sys.argv[1]]()
    print(f"workflow test ({sys.argv[1]}): passed in {time.time() - start:.0f} s")
