# Snakemake profile for a SLURM cluster (snakemake-executor-plugin-slurm):
#   snakemake -s workflows/Snakefile --profile workflows/profiles/slurm
# The tiny solve jobs of a hemisphere run grouped, 64 to a SLURM job, so that thousands of
# hemispheres do not flood the scheduler. Set your account/partition in default-resources
# (slurm_account, slurm_partition) or drop slurm-no-account.
executor: slurm
jobs: 100
latency-wait: 30
group-components:
  - solves=64
default-resources:
  mem_mb: 400
  runtime: 10
slurm-no-account: true
