#!/bin/bash
# PBS Pro / Torque job: the seed paper's study (python -m study paper), every run on 2
# ranks one after the other inside this job. Submit from the repository root:
#     qsub jobs/pbs_paper.sh                       (qsub -v PULPH_ARGS="--part fig3" ...)
# Results go to study/results/paper/, run folders to runs/bench/paper/. The budget is off
# (--budget 0): the walltime rules; resubmitted, the study goes on where it stopped.
#PBS -N pulph-paper
#PBS -l select=1:ncpus=2:mpiprocs=2
#PBS -l walltime=04:00:00
#PBS -j oe
set -uo pipefail
cd "${PBS_O_WORKDIR:-.}"

module load openmpi hdf5/parallel 2> /dev/null || true
bash scripts/setup.sh || exit 1

export NUMBA_NUM_THREADS=1 OMP_NUM_THREADS=1 MKL_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1
JOB=${PBS_JOBID:-local}
export NUMBA_CACHE_DIR=${NUMBA_CACHE_DIR:-${TMPDIR:-/tmp}/pulph-numba-${JOB%%.*}}
# each run is launched inside this job (the runner adds -n RANKS)
export PULPH_BENCH_LAUNCHER="${MPIEXEC:-mpiexec}"

# shellcheck disable=SC2086  # PULPH_ARGS is a list of words
.venv/bin/python -m study paper --budget 0 ${PULPH_ARGS:-}
