#!/bin/bash
# SLURM job: the seed paper's study (python -m study paper), every run on 2 ranks
# one after the other inside this allocation. Submit from the repository root:
#     sbatch jobs/slurm_paper.sh [--part fig3 ...] [--force]
# Results (figures, tables, per-run summaries) go to study/results/paper/; run folders to
# runs/bench/paper/. The budget is off (--budget 0): the allocation's time limit rules.
#SBATCH --job-name=pulph-paper
#SBATCH --nodes=1
#SBATCH --ntasks=2
#SBATCH --cpus-per-task=1
#SBATCH --time=04:00:00
#SBATCH --output=pulph-paper-%j.out
set -euo pipefail

module load openmpi hdf5/parallel 2>/dev/null || true
bash scripts/setup.sh

export NUMBA_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}
export OMP_NUM_THREADS=1 MKL_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1
export NUMBA_CACHE_DIR=${TMPDIR:-/tmp}/pulph-numba-$SLURM_JOB_ID
# each run is a job step of this allocation (the runner adds -n RANKS)
export PULPH_BENCH_LAUNCHER="srun --exclusive"

.venv/bin/python -m study paper --budget 0 "$@"
