#!/usr/bin/env bash
# The seed's figures on many seeds, through ilmr-run exactly as a user runs
# them (issue 28's measure; the figures go into examples/README.md):
#   bash scripts/figures.sh [SEEDS] [FIGURE...]
# SEEDS (default 60) runs seeds 1..SEEDS of each FIGURE: fig20 (boxroom, the
# wide world), fig20seed (boxroom_seed, the seed's proportions), fig27,
# fig56, fig58 (default: all five). For each it prints
# how many completed and how many had a contact (a collision of the robot
# or a person walking into it), then the seeds that did not complete or
# touched something with why, so each can be replayed with
# `ilmr-run --seed N [--world W] TASK`. Exit status 1 when any seed failed to complete
# or touched anything. Runs niced on one core per run; uses build/.
set -euo pipefail
cd "$(dirname "$0")/.."
seeds=${1:-60}
if ! [[ "$seeds" =~ ^[1-9][0-9]*$ ]]; then
  echo "usage: bash scripts/figures.sh [SEEDS] [fig20|fig20seed|fig27|fig56|fig58 ...]" >&2
  exit 2
fi
shift || true
figures=("$@")
[ ${#figures[@]} -eq 0 ] && figures=(fig20 fig20seed fig27 fig56 fig58)
run=${ILMR_RUN:-./build/tools/run/ilmr-run}  # ILMR_RUN: another binary (a copy, while build/ is rebuilt)
[ -x "$run" ] || { echo "ilmr: build first (bash scripts/build.sh)" >&2; exit 2; }
out=$(mktemp -d "${TMPDIR:-/tmp}/ilmr-figures-XXXXXX")
trap 'rm -rf "$out"' EXIT
status=0
for fig in "${figures[@]}"; do
  world=()  # the task's own `// world:` unless named here
  case $fig in
    fig20) task=examples/fig20_bring_two_boxes.ilmr ;;
    fig20seed) task=examples/fig20_bring_two_boxes.ilmr world=(--world boxroom_seed) ;;
    fig27) task=examples/fig27_concurrent_doors.ilmr ;;
    fig56) task=examples/fig56_loop_test.ilmr ;;
    fig58) task=examples/fig58_abstract_task.ilmr ;;
    *) echo "ilmr: no figure '$fig' (fig20, fig20seed, fig27, fig56, fig58)" >&2; exit 2 ;;
  esac
  completed=0 touched=0 bad=""
  for s in $(seq 1 "$seeds"); do
    nice -n 10 "$run" -q --seed "$s" "${world[@]}" --report "$out/r.json" "$task" >/dev/null 2>&1 || true
    line=$(python3 - "$out/r.json" <<'PY'
import json, sys
try:
    d = json.load(open(sys.argv[1]))
except Exception as e:
    print(f"0 0 no report ({e})"); sys.exit()
c = d.get("collisions", 0) + len(d.get("contacts", []) if isinstance(d.get("contacts"), list) else [])
print(int(bool(d.get("completed"))), int(c), d.get("why", "").replace("\n", " "))
PY
)
    ok=${line%% *}; rest=${line#* }; contacts=${rest%% *}; why=${rest#* }
    [ "$ok" = 1 ] && completed=$((completed + 1))
    [ "$contacts" != 0 ] && touched=$((touched + 1))
    if [ "$ok" != 1 ] || [ "$contacts" != 0 ]; then bad+="    seed $s: ${why:-completed} (contacts $contacts)"$'\n'; fi
    rm -f "$out/r.json"
  done
  echo "$fig ($task${world:+ ${world[*]}}): $completed of $seeds seeds completed, $touched with a contact"
  [ -n "$bad" ] && printf '%s' "$bad"
  if [ "$completed" != "$seeds" ] || [ "$touched" != 0 ]; then status=1; fi
done
exit $status
