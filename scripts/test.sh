#!/usr/bin/env bash
# The README's second command: install, build and run the whole test suite.
#   bash scripts/test.sh              build/ and ctest, as CI runs it
#   bash scripts/test.sh --sanitize   the same suite built with AddressSanitizer
#                                     + UBSan (+ float-divide-by-zero), no
#                                     recovery, in its own folder build-sanitize/
# A sanitizer report aborts the test that triggered it, so the run is green
# only when no test had undefined behaviour, a memory error or a leak.
set -euo pipefail
cd "$(dirname "$0")/.."
case "${1:-}" in
  "")
    bash scripts/build.sh
    ctest --test-dir build --output-on-failure -j2
    ;;
  --sanitize)
    bash scripts/install-deps.sh
    cmake -S . -B build-sanitize -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DILMR_SANITIZE=ON \
      -DILMR_BUILD_BENCH=OFF >/dev/null
    cmake --build build-sanitize -j2
    export ASAN_OPTIONS="abort_on_error=1:detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1"
    export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
    ctest --test-dir build-sanitize --output-on-failure -j2
    ;;
  *)
    echo "usage: bash scripts/test.sh [--sanitize]" >&2
    exit 2
    ;;
esac
