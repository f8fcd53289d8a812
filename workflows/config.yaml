# The workflow's settings, with their defaults (workflows/Snakefile reads this file first; give
# yours with --configfile mine.yaml or key by key with --config key=value). The inputs are those
# of `bhf cohort SUBJECTS_DIR OUTPUT_DIR participant`, whose outputs the workflow writes.
# Relative paths are taken from the folder Snakemake is started in (its --directory if given),
# where Snakemake keeps its own records (.snakemake/): run a cohort from the same folder.

# A folder of FreeSurfer subjects (sub-<label>/ or <label>/, each with surf/). Required.
subjects_dir: null
# Where the outputs go (a BIDS derivatives folder: sub-<label>/anat/, cohort.tsv, report.html).
# Required.
output_dir: null
# The subjects' labels (`--config participants=[01,02]`; quote them in a file: ["01", "02"]);
# none: every subject found (fsaverage* folders skipped).
participants: []
# The hemispheres of each subject.
hemis: [lh, rh]
# A cortex config whose options every subject takes (no file keys; `bhf cohort --config`);
# none: the shipped fsaverage5 landmark set and its shared targets.
template: null
# The bhf program the jobs run; none: the `bhf` on PATH.
bhf: null
# Work folders (plan, units, solutions; deletable after a run: the outputs stay up to date, and
# a changed input still reruns its hemisphere); none: a sibling of output_dir, <output_dir>_work.
work: null
# SLURM account and partition of every job (the rules' slurm_account and slurm_partition
# resources); none: the cluster's defaults.
slurm_account: null
slurm_partition: null
