# The cortex configs the workflow runs, relative to the repository root: one hemisphere each
# (add a subject by adding its config). Each config's outputs go to its own output_dir.
configs:
  - configs/cortex_fsaverage5.toml
  - configs/cortex_fsaverage5_right.toml
# The bhf program the jobs run.
bhf: target/release/bhf
# Work folders (plan, units, solutions, logs) and the per-run table of every summary.
work: out/workflow/work
table: out/workflow/summaries
