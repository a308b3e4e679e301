#!/usr/bin/env bash
# Slurm batch script for textile-index (docs/indexing.md).
#   sbatch deploy/slurm/textile-index.sbatch /shared/catalogue/manifest.jsonl /shared/store
# The catalogue and the store must be on a file system every node sees; only rank 0 opens the
# store (RocksDB allows one writer process), the others read samples and send results to it.
# Resubmitting the same job resumes: samples whose content hash is stored are skipped.
#SBATCH --job-name=textile-index
#SBATCH --nodes=4
#SBATCH --ntasks-per-node=16          # one rank per core: each rank is single-threaded
#SBATCH --cpus-per-task=1
#SBATCH --mem-per-cpu=2G              # a 512 x 512 sample needs ~100 MB per rank
#SBATCH --time=02:00:00
#SBATCH --output=textile-index-%j.log # progress lines (stderr) and the JSON summary (stdout)
#SBATCH --requeue                     # a preempted job restarts and resumes from the store
set -euo pipefail

MANIFEST=${1:?usage: sbatch textile-index.sbatch MANIFEST DB [textile-index options]}
DB=${2:?usage: sbatch textile-index.sbatch MANIFEST DB [textile-index options]}
shift 2
TEXTILE_BIN=${TEXTILE_BIN:-$SLURM_SUBMIT_DIR/build/bin}

# srun starts the ranks with Slurm's PMI (Open MPI built with Slurm support, as Debian's is);
# `mpirun` without a hostfile also works inside an allocation and reads it from Slurm.
srun --kill-on-bad-exit=1 "$TEXTILE_BIN/textile-index" \
  --catalogue "$MANIFEST" --db "$DB" \
  --summary "textile-index-$SLURM_JOB_ID.json" \
  --mpi-fft-threshold $((2048 * 2048)) \
  "$@"
