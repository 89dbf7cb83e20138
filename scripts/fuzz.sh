#!/usr/bin/env bash
# Runs one fuzz target of tests/fuzz for SECONDS of wall time:
#   bash scripts/fuzz.sh TARGET SECONDS [libFuzzer options...]
# TARGET is compile, image, model, world, run, link (the planner link of
# `ilmr-run --listen`), lsp (ilmr-lsp's messages), mcp (ilmr-mcp's) or journal (the file of
# `ilmr-run --journal`). The targets are built with
# clang (libFuzzer, ASan, UBSan) into build-fuzz/; clang comes from Debian's
# `clang` package, which the default build does not need, so this script
# asks for it when it is missing. The working corpus build-fuzz/corpus/TARGET
# starts from the committed seeds (tests/fuzz/corpus/TARGET) plus the
# repository's own inputs (grammar examples, examples, skills, robot models,
# worlds, compiled images) and grows across runs; crashes land in
# build-fuzz/crashes/TARGET/. Exit status: libFuzzer's (0 = no crash).
# Runs niced (ILMR_FUZZ_NICE, default 19): the machine is shared. The build
# uses ILMR_FUZZ_JOBS jobs (default 2; 1 keeps it to one core).
set -euo pipefail
cd "$(dirname "$0")/.."
targets="compile image model world run link lsp mcp journal"
if [ $# -lt 2 ] || ! [[ " $targets " == *" $1 "* ]] || ! [[ "$2" =~ ^[0-9]+$ ]]; then
  echo "usage: bash scripts/fuzz.sh TARGET SECONDS [libFuzzer options]; TARGET: $targets" >&2
  exit 2
fi
target=$1
seconds=$2
jobs=${ILMR_FUZZ_JOBS:-2}
if ! [[ "$jobs" =~ ^[1-9][0-9]*$ ]]; then
  echo "ilmr: ILMR_FUZZ_JOBS must be a positive number of build jobs, not '$jobs'" >&2
  exit 2
fi
shift 2
if ! command -v clang++ >/dev/null; then
  echo "ilmr: fuzzing needs clang (apt-get install clang)" >&2
  exit 2
fi
if [ ! -f build-fuzz/build.ninja ]; then
  CC=clang CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DILMR_FUZZ=ON -DILMR_BUILD_TESTS=OFF -DILMR_BUILD_BENCH=OFF >/dev/null
fi
nice -n 15 cmake --build build-fuzz -j"$jobs" --target "fuzz_$target" ilmrc

corpus=build-fuzz/corpus/$target
crashes=build-fuzz/crashes/$target
mkdir -p "$corpus" "$crashes"
if [ -d "tests/fuzz/corpus/$target" ]; then cp -n tests/fuzz/corpus/"$target"/* "$corpus"/ 2>/dev/null || true; fi
seed_text() {  # seed_text PREFIX_BYTE FILE...: copies files, source targets get a robot byte
  local prefix=$1
  shift
  for f in "$@"; do
    local name
    name=$corpus/seed_$(basename "$(dirname "$f")")_$(basename "$f")
    [ -e "$name" ] && continue
    if [ -n "$prefix" ]; then { printf '%s' "$prefix"; cat "$f"; } >"$name"; else cp "$f" "$name"; fi
  done
}
case $target in
  compile | run)
    seed_text "0" grammar/examples/valid/*.ilmr grammar/examples/invalid/*.ilmr examples/*.ilmr \
      stdlib_skills/*.ilmr
    ;;
  model) seed_text "" model/models/*.ini ;;
  world) seed_text "" simulator/worlds/*.world ;;
  image)
    for f in grammar/examples/valid/*.ilmr examples/*.ilmr; do
      out=$corpus/seed_$(basename "$f" .ilmr).ilmrb
      [ -e "$out" ] || build-fuzz/tools/ilmrc compile "$f" -o "$out" >/dev/null 2>&1 || true
    done
    ;;
esac
echo "ilmr: fuzzing $target for $seconds s from $(ls "$corpus" | wc -l) inputs"
# The CPU time the fuzzer got (the machine is shared: wall time is not CPU).
ASAN_OPTIONS=${ASAN_OPTIONS:-abort_on_error=1:detect_leaks=1} \
  /usr/bin/time -f "ilmr: fuzz $target: %U s user + %S s system CPU in %e s wall, max RSS %M KiB" \
  nice -n "${ILMR_FUZZ_NICE:-19}" "build-fuzz/tests/fuzz/fuzz_$target" "$corpus" -dict=tests/fuzz/ilmr.dict \
  -max_total_time="$seconds" -max_len=8192 -timeout=10 -rss_limit_mb=2048 \
  -artifact_prefix="$crashes/" -print_final_stats=1 "$@"
