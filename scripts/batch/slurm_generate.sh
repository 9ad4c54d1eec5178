#!/usr/bin/env bash
# Slurm job array: one shard per array task, all writing into the same directory.
#   sbatch --array=0-63 scripts/batch/slurm_generate.sh configs/generate.yaml /data/bml/train 64
# The shard with the last missing sequence writes manifest.json; rerunning a failed
# task (or the whole array) with the same arguments resumes, and yields the same bytes.
#SBATCH --job-name=bmlicap-generate
#SBATCH --cpus-per-task=4
#SBATCH --mem=4G
#SBATCH --time=04:00:00
set -euo pipefail
config="$1"; out="$2"; shards="$3"
exec bmlicap --threads "${SLURM_CPUS_PER_TASK:-4}" generate --config "$config" --out "$out" \
  --shard "${SLURM_ARRAY_TASK_ID}/${shards}" --resume
