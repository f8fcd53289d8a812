# Snakemake profile for a SLURM cluster (snakemake-executor-plugin-slurm):
#   snakemake -s workflows/Snakefile --profile workflows/profiles/slurm \
#       --config subjects_dir=SUBJECTS_DIR output_dir=OUTPUT_DIR [slurm_account=A] [slurm_partition=P]
# The account and partition come from the workflow's config (the rules' slurm_account and
# slurm_partition resources), not from here. On a cluster without accounting (no slurmdbd), add
# `--slurm-status-command squeue`.
executor: slurm
jobs: 100
# A failing subject-hemisphere stops only its own jobs; the run ends with an error once the
# others are done, and the cohort table says which ones failed and why.
keep-going: true
# A job's outputs, written on a node, must show on the submitting host's (shared) file system.
latency-wait: 30
# One SLURM job per subject-hemisphere: its plan, solve and assemble jobs run one after the
# other in it (a group is a connected part of the DAG, so hemispheres never share a job; the
# group step runs on the submitting host). On the test cohort (8 hemispheres, one-node test
# cluster) this submits 7 SLURM jobs instead of 19 and takes 56 s instead of 81 s.
groups:
  - plan=hemisphere
  - solve=hemisphere
  - assemble=hemisphere
default-resources:
  mem_mb: 400
  runtime: 10
