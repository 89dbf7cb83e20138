#!/usr/bin/env bash
# The README's first command: install, build, and run the main job on the
# built-in defaults — check every bundled example task against the default
# robot (moro), then drive the seed's Test 5 task (examples/short_task.ilmr)
# on the simulated MoRo in the default world (open) and plot the run.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
echo
echo "ilmr: checking the bundled example tasks against the default robot (moro)"
./build/tools/ilmrc check examples/*.ilmr
echo
echo "ilmr: running examples/short_task.ilmr on the simulated moro in the world 'open'"
mkdir -p build/out
./build/tools/run/ilmr-run --plot build/out/short_task.svg --report build/out/short_task.json \
  --trace build/out/short_task.csv examples/short_task.ilmr
echo "ilmr: plot of the run: build/out/short_task.svg (report: build/out/short_task.json, per-tick trace: build/out/short_task.csv)"
