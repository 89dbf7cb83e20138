#!/usr/bin/env bash
# Writes every output of the bundled examples and of a few fault runs, for
# comparing two builds of ilmr-run byte for byte (issue 26: a refactor of
# the host must leave them identical, or say why not):
#   bash scripts/outputs.sh OLD/build/tools/run/ilmr-run out-old
#   bash scripts/outputs.sh build/tools/run/ilmr-run out-new
#   diff -r out-old out-new
# Each run writes NAME.txt (the summary and the exit status), NAME.csv
# (--trace), NAME.jsonl (--events), NAME.json (--report) and NAME.svg
# (--plot). Paths inside them name the checkout and OUTDIR: compare two
# checkouts at the same path, or filter those with sed.
set -uo pipefail
[ $# -eq 2 ] || { echo "usage: bash scripts/outputs.sh ILMR_RUN OUTDIR" >&2; exit 2; }
bin=$(realpath "$1")
mkdir -p "$2"
out=$(realpath "$2")
cd "$(dirname "$0")/.."

run() {  # run NAME ARGS... (the last is the task)
  local n=$1
  shift
  "$bin" -q --max-time 600 --trace "$out/$n.csv" --events "$out/$n.jsonl" \
    --report "$out/$n.json" --plot "$out/$n.svg" "$@" >"$out/$n.txt" 2>&1
  echo "exit $?" >>"$out/$n.txt"
}

for f in examples/*.ilmr; do run "$(basename "$f" .ilmr)" "$f"; done
printf 'speed(0.5)\ngoahead(20)\n' >"$out/ahead.ilmr"
run fault_drive_stuck --fault drive-stuck@3 examples/short_task.ilmr
run fault_estop --fault estop@5 examples/short_task.ilmr
run fault_scanner_nan --fault scanner-nan@5 examples/test4_obsavoid.ilmr
run collision --world lab "$out/ahead.ilmr"
run corridor --world corridor "$out/ahead.ilmr"
