#!/usr/bin/env bash
# The README's first command: install, build, and run the main job on the
# built-in default — check every bundled example task against the default
# robot (moro) and print the verdict.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
echo
echo "ilmr: checking the bundled example tasks against the default robot (moro)"
./build/tools/ilmrc check examples/*.ilmr
echo "ilmr: all example tasks pass the static checks"
