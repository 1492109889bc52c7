#!/bin/bash
# PBS Pro / Torque job: the standing wave with pulph. Submit from the repository root:
#     qsub -v PULPH_ARGS="--set re=2500" jobs/pbs_standing_wave.sh
#     qsub -v OUT=runs/my-wave jobs/pbs_standing_wave.sh          # continues that run
#PBS -N pulph-standing-wave
#PBS -l select=1:ncpus=4:mpiprocs=4
#PBS -l walltime=01:00:00
#PBS -j oe
# (Torque: #PBS -l nodes=1:ppn=4 instead of the select line)
set -uo pipefail
cd "${PBS_O_WORKDIR:-.}"
source jobs/pbs_signal.sh

# Site MPI and parallel HDF5 (names differ per site; see jobs/README.md)
module load openmpi hdf5/parallel 2> /dev/null || true
bash scripts/setup.sh || exit 1

RANKS=${RANKS:-$(wc -l < "${PBS_NODEFILE:-/dev/null}" 2> /dev/null || echo 0)}
[ "${RANKS:-0}" -gt 0 ] 2> /dev/null || RANKS=4
export NUMBA_NUM_THREADS=${NUMBA_NUM_THREADS:-1}
export OMP_NUM_THREADS=1 MKL_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1
JOB=${PBS_JOBID:-local}
JOB=${JOB%%.*}
# node-local Numba cache: compiled once by rank 0 (pulph does this), read by the others
export NUMBA_CACHE_DIR=${NUMBA_CACHE_DIR:-${TMPDIR:-/tmp}/pulph-numba-$JOB}
OUT=${OUT:-runs/standing_wave-$JOB}
LAUNCH=${MPIEXEC:-mpiexec}

# Submitted again with the same OUT, the job continues the run there from its newest
# checkpoint or snapshot.
if [ -e "$OUT/checkpoint.h5" ] || [ -e "$OUT/snapshot_00000.h5" ]; then
  $LAUNCH -n "$RANKS" .venv/bin/python -m pulph --resume "$OUT" &
else
  # shellcheck disable=SC2086  # PULPH_ARGS is a list of words
  $LAUNCH -n "$RANKS" .venv/bin/python -m pulph standing_wave --out "$OUT" --checkpoint 30 \
    ${PULPH_ARGS:-} &
fi
run=$!
# 2 min before the walltime: pulph checkpoints and exits 4 (mpiexec forwards SIGUSR1)
signal_before_limit "$run" "${PULPH_SIGNAL_MARGIN:-120}"
wait "$run"
status=$?
kill "${WATCHDOG:-}" 2> /dev/null
exit $status
