#!/usr/bin/env bash
# Set up if needed, then the main job: the paper's method (ULPH-ESDT at h = 1.35dx) on the
# standing wave, on 2 ranks (RANKS=N for another count), ending with the summary table, a
# figure of Ek/E0 and Em/E0 against the linear reference (DIR/history.png) and a picture
# of the final state's particles coloured by vertical velocity (DIR/view_v_STEP.png).
# Extra arguments go to pulph: --set scheme=... or --set h_dx=... replace the defaults
# above, --out DIR names the output folder (default runs/standing_wave-TIMESTAMP).
set -uo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
bash "$ROOT/scripts/setup.sh" || exit 1
source "$ROOT/scripts/env.sh"
cd "$ROOT"
args=("$@")
given() {  # is KEY set in the arguments (as --set KEY=...)?
  local a
  for a in "${args[@]}"; do [[ $a == "$1="* ]] && return 0; done
  return 1
}
defaults=()
given scheme || defaults+=(--set scheme=ulph-esdt)
given h_dx || defaults+=(--set h_dx=1.35)
out=""
for ((i = 0; i < ${#args[@]}; i++)); do
  [[ ${args[i]} == --out ]] && out=${args[i + 1]:-}
done
if [ -z "$out" ]; then
  out="runs/standing_wave-$(date +%Y%m%d-%H%M%S)"
  defaults+=(--out "$out")
fi
"$MPIEXEC" $OVERSUB -n "${RANKS:-2}" "$PY" -m pulph standing_wave "${defaults[@]}" "$@"
status=$?
pictures=()
if [ -f "$out/diagnostics.h5" ]; then
  "$PY" -m pulph plot "$out" > /dev/null && pictures+=("$out/history.png") || status=${status/#0/1}
fi
if ls "$out"/snapshot_*.h5 > /dev/null 2>&1; then  # the last state's particles
  view=$("$PY" -m pulph view "$out" --field v) && pictures+=("${view#wrote }") \
    || status=${status/#0/1}
fi
if [ ${#pictures[@]} -gt 0 ]; then
  echo "energy history: ${pictures[0]}"
  [ ${#pictures[@]} -gt 1 ] && echo "final state (vertical velocity): ${pictures[1]}"
fi
exit $status
