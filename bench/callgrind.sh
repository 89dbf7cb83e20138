#!/usr/bin/env bash
# Instruction counts per unit of work under callgrind (issue 15): figures that
# do not move with the machine's load, ours beside Lua's, so ratios can be
# compared across runs. Usage: bench/callgrind.sh [BUILD_DIR [ROW...]]
# (default build, every row); with ROWs, only their counts are printed.
# Needs valgrind (scripts/install-deps.sh) and the ilmr_icount target:
#   cmake --build build -j2 --target ilmr_icount && bash bench/callgrind.sh build
set -euo pipefail
build=${1:-build}
bin="$build/bench/ilmr_icount"
[ -x "$bin" ] || { echo "callgrind.sh: $bin not built (cmake --build $build --target ilmr_icount)" >&2; exit 2; }
command -v valgrind >/dev/null || { echo "callgrind.sh: valgrind is not installed" >&2; exit 2; }
# ILMR_CALLGRIND_KEEP=DIR keeps the callgrind files there (DIR/ROW.out) for
# callgrind_annotate --auto=yes.
if [ -n "${ILMR_CALLGRIND_KEEP:-}" ]; then
  tmp=$ILMR_CALLGRIND_KEEP
  mkdir -p "$tmp"
else
  tmp=$(mktemp -d)
  trap 'rm -rf "$tmp"' EXIT
fi
declare -A ir
count() {  # row -> instructions per unit
  local row=$1 out="$tmp/$1.out"
  local units
  units=$(valgrind --tool=callgrind --collect-atstart=no --callgrind-out-file="$out" \
            "$bin" "$row" 2>/dev/null | awk '/^units /{print $2}')
  [ -n "$units" ] || { echo "callgrind.sh: row $row failed" >&2; exit 1; }
  local total
  total=$(awk '/^(summary|totals):/{print $2; exit}' "$out")
  ir[$row]=$(awk -v t="$total" -v u="$units" 'BEGIN{printf "%.2f", t/u}')
}
if [ $# -gt 1 ]; then
  shift
  for row in "$@"; do
    count "$row"
    printf '%-34s %14s\n' "$row" "${ir[$row]}"
  done
  exit 0
fi
printf '%-34s %14s\n' "row" "instructions"
for row in tick floor loop loop_checked lua_global lua_local feed lua_line scan sim; do
  count "$row"
done
printf '%-34s %14s\n' "per command-tick, 10,000 commands" "${ir[tick]}"
printf '%-34s %14s\n' "per virtual call (the floor)" "${ir[floor]}"
printf '%-34s %14s\n' "per loop iteration (compiled)" "${ir[loop]}"
printf '%-34s %14s\n' "per loop iteration, unverified" "${ir[loop_checked]}"
printf '%-34s %14s\n' "per loop iteration, Lua global" "${ir[lua_global]}"
printf '%-34s %14s\n' "per loop iteration, Lua local" "${ir[lua_local]}"
printf '%-34s %14s\n' "per fed line (1,000 active)" "${ir[feed]}"
printf '%-34s %14s\n' "per line, Lua loadstring + call" "${ir[lua_line]}"
printf '%-34s %14s\n' "per 361-beam scan, office world" "${ir[scan]}"
printf '%-34s %14s\n' "per simulated second, office" "${ir[sim]}"
ratio() { awk -v a="$1" -v b="$2" 'BEGIN{printf "%.2fx", a/b}'; }
echo
echo "ratios (instructions, ours / peer):"
printf '  tick / floor             %s\n' "$(ratio "${ir[tick]}" "${ir[floor]}")"
printf '  loop / Lua global        %s\n' "$(ratio "${ir[loop]}" "${ir[lua_global]}")"
printf '  loop / Lua local         %s\n' "$(ratio "${ir[loop]}" "${ir[lua_local]}")"
printf '  feed / Lua line          %s\n' "$(ratio "${ir[feed]}" "${ir[lua_line]}")"
printf '  loop verified / checked  %s\n' "$(ratio "${ir[loop]}" "${ir[loop_checked]}")"
