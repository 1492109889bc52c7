# Sourced by the PBS templates: SIGUSR1 to the launcher MARGIN seconds before the job's
# walltime, which PBS (unlike SLURM's --signal) does not send. pulph then finishes its
# step, writes a checkpoint and exits with status 4 (jobs/README.md).
#
#   signal_before_limit PID MARGIN
#
# The walltime is $PULPH_WALLTIME (HH:MM:SS, or seconds) if set, else the job's
# Resource_List.walltime from `qstat -f $PBS_JOBID` (PBS Pro and Torque). The time since
# the job started is $SECONDS of the calling script, so source this at its top. Without a
# walltime it does nothing: the run then stops only on SIGTERM at the limit, which pulph
# also answers with a checkpoint if PBS's kill_delay gives it the time.

walltime_seconds() {  # HH:MM:SS, MM:SS or SS -> seconds
  local IFS=: parts total=0 p
  read -r -a parts <<< "$1"
  for p in "${parts[@]}"; do total=$((total * 60 + 10#$p)); done
  echo "$total"
}

job_walltime() {
  if [ -n "${PULPH_WALLTIME:-}" ]; then
    echo "$PULPH_WALLTIME"
  elif [ -n "${PBS_JOBID:-}" ] && command -v qstat > /dev/null; then
    qstat -f "$PBS_JOBID" 2> /dev/null | sed -n 's/^ *Resource_List.walltime = *//p' | head -n 1
  fi
}

signal_before_limit() {
  local pid=$1 margin=$2 wall left
  wall=$(job_walltime)
  if [ -z "$wall" ]; then
    echo "pbs_signal.sh: no walltime known (PULPH_WALLTIME or qstat): no early signal" >&2
    return 0
  fi
  left=$(( $(walltime_seconds "$wall") - margin - SECONDS ))
  (( left < 1 )) && left=1
  ( sleep "$left" && kill -USR1 "$pid" 2> /dev/null ) &
  WATCHDOG=$!
  echo "pbs_signal.sh: SIGUSR1 to $pid in ${left} s (${margin} s before the walltime $wall)" >&2
}
