#!/bin/bash
# A study as a Slurm job array (issue #9): one array task per shard, then one merge job.
# Nothing here talks to other nodes: each task runs `opspace study run --shard K/N` into the
# shared notebooks-data/, and the merge job joins the shards into one run folder whose
# samples.csv is byte-identical to a single run. A killed or preempted task resumes from its
# checkpoints when it is requeued (the same command finds its own folder).
#
#   sbatch --array=1-8 studies/slurm/study_array.sh panda_lambda_eigenvalues
#   # after the array:   (or chain it: sbatch --dependency=afterok:<array job id> ...)
#   opspace study merge --out notebooks-data/panda_lambda_eigenvalues/merged \
#       notebooks-data/panda_lambda_eigenvalues/*-shard*of8
#
#SBATCH --job-name=opspace-study
#SBATCH --cpus-per-task=4
#SBATCH --time=02:00:00
#SBATCH --requeue
#SBATCH --output=opspace-study-%A_%a.log
set -euo pipefail
study=${1:?usage: sbatch --array=1-N study_array.sh STUDY [extra opspace study run options]}
shift
: "${SLURM_ARRAY_TASK_ID:?run this through sbatch --array}"
: "${SLURM_ARRAY_TASK_COUNT:?run this through sbatch --array}"
opspace=${OPSPACE:-./build/studies/opspace}
exec "$opspace" study run "$study" --shard "${SLURM_ARRAY_TASK_ID}/${SLURM_ARRAY_TASK_COUNT}" \
  --threads "${SLURM_CPUS_PER_TASK:-1}" --no-plots "$@"
