#!/usr/bin/env bash
# End-to-end tests of the ROS 2 bus, run by ctest inside a private network
# namespace (netns.sh): ilmr-run --robot-bus ros2 drives ilmr-sim-node in
# another process over real DDS on loopback. Every process is started here,
# bounded by `timeout`, and killed on exit.
#   e2e.sh CASE ILMR_RUN ILMR_SIM_NODE ILMR_ROS2_PROBE OUTDIR
# Cases: drive (Test 5's task to completion, compared with the in-process
# simulator; wire topics and types; cmd_vel rate; zero at the end), kill (the
# sim node killed mid-run), nan (NaN scan beams), jump (odometry jump),
# foreign (a second /cmd_vel publisher), sigint (ilmr-run interrupted),
# harmful (a 5 m/s cmd_vel from another tool refused by the sim node's Hal),
# estop (the robot's e-stop pressed and released: /emergency_stop).
set -uo pipefail
case_="$1" RUN="$2" NODE="$3" PROBE="$4" OUT="$5"
rm -rf "$OUT" && mkdir -p "$OUT"
pids=()
cleanup() { for p in "${pids[@]}"; do kill -9 "$p" 2>/dev/null; done; }
trap cleanup EXIT
fail() { echo "FAIL [$case_]: $*"; exit 1; }
num() { grep -o "\"$1\": *[-0-9.e]*" "$2" | head -1 | sed 's/.*: *//'; }
# awk as the calculator: `check EXPR MESSAGE` fails unless EXPR is true.
check() { awk "BEGIN { exit !($1) }" || fail "$2 ($1)"; }

# Both sides of the bus run with real-time scheduling where allowed, as a
# robot's computer would run them: the machine running the tests is shared
# and loaded, and a control loop starved of CPU tracks worse.
RT=()
if chrt -r 10 true 2>/dev/null; then RT=(chrt -r 10); fi

TIMEOUT=0.5  # moro's sensor_timeout
TICK=0.1     # the runtime's control period
SLACK=0.1    # DDS delivery and scheduling on a loaded 2-core machine

start_node() {
  "${RT[@]}" "$NODE" -q --report "$OUT/node.json" --trace "$OUT/node.csv" --duration 140 "$@" \
    2>"$OUT/node.err" &
  node_pid=$!
  pids+=("$node_pid")
}
start_watch() {
  "${RT[@]}" "$PROBE" watch-cmd 130 >"$OUT/cmd.txt" &
  pids+=($!)
}
stop_node() {
  kill -TERM "$node_pid" 2>/dev/null
  wait "$node_pid" 2>/dev/null
}
# ilmr-run in the background: run_pid, output in run.out, status in run.rc.
start_run() {
  (timeout 120 "${RT[@]}" "$RUN" -q --robot-bus ros2 --report "$OUT/bus.json" --events "$OUT/bus.jsonl" \
     "$@" >"$OUT/run.out" 2>"$OUT/run.err"; echo $? >"$OUT/run.rc") &
  run_pid=$!
  pids+=("$run_pid")
}
wait_run() {
  wait "$run_pid"
  cat "$OUT/run.out"
  rc=$(cat "$OUT/run.rc")
}
# The wall-clock time of the first command at or below `v` after time `t`.
first_cmd_after() {
  awk -v t="$1" -v v="$2" '$1 > t && $2 <= v { print $1; exit }' "$OUT/cmd.txt"
}
expect_failure_note() {
  [ "$rc" = 1 ] || fail "ilmr-run exited $rc, expected 1 (failed)"
  grep -q '"completed": false' "$OUT/bus.json" || fail "report says completed"
  grep -q -- "$1" "$OUT/bus.json" || fail "no \`$1\` in the report: $(grep why "$OUT/bus.json")"
  grep -q '"collisions"' "$OUT/bus.json" && fail "the report invents collisions"
  last=$(tail -1 "$OUT/cmd.txt" | awk '{print $2}')
  check "$last == 0" "the last cmd_vel is not zero"
}

case "$case_" in
drive)
  task=examples/short_task.ilmr
  "$RUN" -q --report "$OUT/sim.json" "$task" >/dev/null || fail "in-process run failed"
  start_node
  "$PROBE" topics 6 >"$OUT/topics.txt" &
  pids+=($!)
  start_watch
  sleep 0.5
  start_run --trace "$OUT/bus.csv" "$task"
  wait_run
  stop_node
  [ "$rc" = 0 ] || fail "ilmr-run exited $rc: $(cat "$OUT/run.err")"
  grep -q '"completed": true' "$OUT/bus.json" || fail "not completed"
  grep -q '"robot_bus": "ros2"' "$OUT/bus.json" || fail "no robot_bus in the report"
  grep -q '"collisions"' "$OUT/bus.json" && fail "the report invents collisions"
  grep -q '"final_pose"' "$OUT/bus.json" && fail "the report invents a true pose"
  dev_sim=$(num max_deviation_m "$OUT/sim.json")
  dev_bus=$(num max_deviation_m "$OUT/bus.json")
  t_sim=$(num sim_time_s "$OUT/sim.json")
  t_bus=$(num time_s "$OUT/bus.json")
  # The truth of both runs: the in-process report's final pose, the node's.
  sx=$(grep -o '"final_pose": {"x": [-0-9.]*, "y": [-0-9.]*' "$OUT/sim.json" | grep -o '[-0-9.]*' | tail -2 | tr '\n' ' ')
  nx=$(grep -o '"true_pose": {"x": [-0-9.]*, "y": [-0-9.]*' "$OUT/node.json" | grep -o '[-0-9.]*' | tail -2 | tr '\n' ' ')
  read -r sxx sxy <<<"$sx"
  read -r nxx nxy <<<"$nx"
  end_gap=$(awk -v a="$sxx" -v b="$sxy" -v c="$nxx" -v d="$nxy" 'BEGIN { printf "%.4f", sqrt((a-c)^2 + (b-d)^2) }')
  collisions=$(num collisions "$OUT/node.json")
  echo "in-process: max deviation $dev_sim m, $t_sim s; over DDS: max deviation $dev_bus m, $t_bus s;"
  echo "true final poses ($sxx, $sxy) and ($nxx, $nxy): $end_gap m apart; node collisions $collisions"
  check "$dev_bus - $dev_sim <= 0.04 && $dev_sim - $dev_bus <= 0.04" "tracking error differs by more than 0.04 m"
  check "$end_gap <= 0.15" "true final poses more than 0.15 m apart"
  check "$t_bus - $t_sim <= 3 && $t_sim - $t_bus <= 3" "durations differ by more than 3 s"
  check "$collisions == 0" "the node saw a collision"
  # On the wire, as Cyclone's discovery data names them.
  for want in "pub rt/odom nav_msgs::msg::dds_::Odometry_ reliable" \
              "pub rt/scan sensor_msgs::msg::dds_::LaserScan_ best_effort" \
              "pub rt/tf tf2_msgs::msg::dds_::TFMessage_ reliable" \
              "pub rt/tf_static tf2_msgs::msg::dds_::TFMessage_ reliable" \
              "pub rt/battery_state sensor_msgs::msg::dds_::BatteryState_ best_effort" \
              "pub rt/cmd_vel geometry_msgs::msg::dds_::Twist_ reliable" \
              "sub rt/cmd_vel geometry_msgs::msg::dds_::Twist_ reliable" \
              "sub rt/odom nav_msgs::msg::dds_::Odometry_ best_effort" \
              "sub rt/scan sensor_msgs::msg::dds_::LaserScan_ best_effort"; do
    grep -qx "$want" "$OUT/topics.txt" || fail "not on the wire: $want"
  done
  # cmd_vel while moving (by the writer's timestamps): the rate, the share
  # of gaps within two periods of 20 Hz, the largest gap; the base never
  # timed out (its --cmd-timeout is 0.5 s); zero as the last word.
  read -r moving rate within gap <<<"$(awk '$2 != 0 { if (p) { g = $1 - p; n++; if (g <= 0.1) w++; if (g > m) m = g } else f = $1; p = $1 }
      END { printf "%d %.1f %.3f %.3f", n + 1, n / (p - f), w / n, m }' "$OUT/cmd.txt")"
  timeouts=$(num cmd_timeouts "$OUT/node.json")
  echo "cmd_vel: $moving non-zero commands at $rate Hz, $within of the gaps <= 0.1 s, largest gap $gap s; base timeouts $timeouts"
  check "$rate >= 18" "cmd_vel not republished at 20 Hz while moving"
  check "$within >= 0.95" "too many gaps in cmd_vel"
  check "$timeouts == 0" "the base timed out waiting for cmd_vel"
  last=$(tail -1 "$OUT/cmd.txt" | awk '{print $2}')
  check "$last == 0" "the last cmd_vel is not zero"
  ;;
kill)
  start_node
  start_watch
  start_run tests/ros2/straight.ilmr
  sleep 4
  t_kill=$(date +%s.%N)
  kill -9 "$node_pid"
  wait_run
  expect_failure_note "odometry"
  t_slow=$(first_cmd_after "$t_kill" 0.29)
  t_zero=$(first_cmd_after "$t_kill" 0)
  [ -n "$t_slow" ] && [ -n "$t_zero" ] || fail "no stopping command after the kill"
  react=$(awk -v a="$t_slow" -v b="$t_kill" 'BEGIN { printf "%.3f", a - b }')
  stop=$(awk -v a="$t_zero" -v b="$t_kill" 'BEGIN { printf "%.3f", a - b }')
  echo "sim node killed: the stop began after $react s (bound $TIMEOUT + $TICK + $SLACK), zero after $stop s"
  check "$react <= $TIMEOUT + $TICK + $SLACK" "the stop began too late"
  # The ramp from 0.3 m/s at max_accel 0.5 m/s² takes 0.6 s.
  check "$stop <= $TIMEOUT + $TICK + 0.6 + $SLACK" "zero came too late"
  ;;
nan)
  start_node --fault scanner-nan@3
  start_watch
  start_run tests/ros2/straight.ilmr
  wait_run
  stop_node
  expect_failure_note "non-finite"
  grep -q "scanner" "$OUT/bus.json" || fail "the note does not name the scanner"
  ;;
jump)
  start_node --fault odometry-jump@4:1
  start_watch
  start_run tests/ros2/straight.ilmr
  wait_run
  stop_node
  expect_failure_note "RosOdometryJump"
  ;;
estop)
  # Pressed 4 s into the drive, released 2 s later: ilmr-run latches it,
  # halts the task and stops the robot; the release restarts nothing.
  start_node --fault estop@4:until=6
  start_watch
  start_run tests/ros2/straight.ilmr
  wait_run
  sleep 3
  stop_node
  expect_failure_note "RunEStop"
  grep -q "the emergency stop is pressed" "$OUT/bus.json" || fail "the report does not say why"
  # The node's own base latches the e-stop too: at rest at the end.
  v=$(num true_speed "$OUT/node.json")
  check "${v#-} < 0.001" "the robot is not at rest at the end (v = $v)"
  ;;
foreign)
  start_node
  start_watch
  start_run tests/ros2/straight.ilmr
  sleep 3
  "$PROBE" publish-cmd 2 0 0 &
  pids+=($!)
  wait_run
  stop_node
  expect_failure_note "RosForeignCommand"
  ;;
sigint)
  start_node
  start_watch
  start_run tests/ros2/straight.ilmr
  sleep 3
  # timeout(1) runs ilmr-run as its child: signal ilmr-run itself.
  run=$(pgrep -P "$(pgrep -P "$run_pid" -x timeout)" 2>/dev/null || true)
  [ -n "$run" ] || fail "cannot find ilmr-run's pid"
  t_int=$(date +%s.%N)
  kill -INT "$run"
  wait_run
  sleep 1
  stop_node
  expect_failure_note "interrupted by SIGINT"
  t_zero=$(first_cmd_after "$t_int" 0)
  stop=$(awk -v a="$t_zero" -v b="$t_int" 'BEGIN { printf "%.3f", a - b }')
  speed=$(num true_speed "$OUT/node.json")
  echo "SIGINT: zero command after $stop s; the simulated robot's final speed $speed m/s"
  check "$stop <= 0.6 + 0.1 + $SLACK" "zero came too late after SIGINT"
  check "$speed == 0" "the robot still moves"
  ;;
harmful)
  # Someone's tool asks the sim node for 5 m/s (moro: max 0.8): the same Hal
  # checks as ilmr-run's refuse it and the robot does not move.
  start_node
  sleep 0.5
  "$PROBE" publish-cmd 1.5 5.0 0
  sleep 0.3
  stop_node
  refused=$(num refused "$OUT/node.json")
  dist=$(num true_distance_m "$OUT/node.json")
  grep -q "RunSpeedAboveMax\|beyond\|refused" "$OUT/node.err" || fail "no refusal reported: $(cat "$OUT/node.err")"
  echo "harmful cmd_vel: $refused refused, true distance $dist m"
  check "$refused >= 5" "the harmful commands were not refused"
  check "$dist < 0.001" "the robot moved"
  ;;
*)
  fail "unknown case"
  ;;
esac
echo "ok [$case_]"
