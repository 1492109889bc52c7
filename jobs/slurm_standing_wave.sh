#!/bin/bash
# SLURM job: the standing wave with pulph. Submit from the repository root:
#     sbatch jobs/slurm_standing_wave.sh [--set re=2500 ...]
#SBATCH --job-name=pulph-standing-wave
#SBATCH --nodes=1
#SBATCH --ntasks=4                 # MPI ranks (slabs along x)
#SBATCH --cpus-per-task=2          # Numba threads per rank
#SBATCH --time=01:00:00
#SBATCH --output=pulph-%j.out
#SBATCH --signal=USR1@120          # 2 min before the limit: pulph checkpoints, exits 4
set -euo pipefail

# Site MPI and parallel HDF5 (names differ per site; see jobs/README.md)
module load openmpi hdf5/parallel 2>/dev/null || true

# One-time set-up: finds mpicc on PATH and builds mpi4py/h5py against the site's modules
bash scripts/setup.sh

export NUMBA_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}
export OMP_NUM_THREADS=1 MKL_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1
# node-local Numba cache: compiled once by rank 0 (pulph does this), read by the others
export NUMBA_CACHE_DIR=${TMPDIR:-/tmp}/pulph-numba-$SLURM_JOB_ID
OUT=${OUT:-runs/standing_wave-$SLURM_JOB_ID}

# Submitted again with the same OUT (OUT=runs/my-wave sbatch jobs/slurm_standing_wave.sh),
# the job continues the run there from its newest checkpoint or snapshot.
if [ -e "$OUT/checkpoint.h5" ] || [ -e "$OUT/snapshot_00000.h5" ]; then
  srun .venv/bin/python -m pulph --resume "$OUT"
else
  srun .venv/bin/python -m pulph standing_wave --out "$OUT" --checkpoint 30 "$@"
fi
