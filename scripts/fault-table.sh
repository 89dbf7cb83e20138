#!/bin/bash
# scripts/fault-table.sh: the measured columns of docs/RELIABILITY.md's fault
# table. One row per fault: ilmr-run with the fault, its exit status, and
# from the per-tick trace the time the commanded speed began to fall for
# good and when the robot came to rest, the final x and collisions, and why
# the run ended. Usage: bash scripts/fault-table.sh (after a build).
ROOT=$(cd "$(dirname "$0")/.." && pwd)
R=${ILMR_RUN:-$ROOT/build/tools/run/ilmr-run}
D=$(mktemp -d)
trap 'rm -rf "$D"' EXIT
cd $D
printf 'name w\nstart 0 0 0\nwall 4 -3 4 3\n' > wall.world
printf 'obsavoid(on)\nspeed(0.5)\ng = goahead(10)\nwait(g)\n' > avoid.ilmr
printf 'speed(0.5)\ng = goahead(20)\nwait(g)\n' > drive.ilmr
printf 'speed(0.4)\ng = gotoxy(3,3)\nwait(g)\n' > curve.ilmr
printf 'a = actuator(brake,on)\nwait(a)\n' > req.ilmr
printf 'wait(3)\nb = sensor(battery)\nwait(b)\n' > bat.ilmr
printf 'speed(0.4)\nlocmode(odo)\ng = goahead(8)\nwait(g)\n' > slip.ilmr
printf 'g = followtarget(user,1)\nwait(g)\n' > cam.ilmr
printf 'start 0 0 0\ntarget user yellow 5 1 0.25 path 0.2 15 1\n' > user.world
printf 'obsavoid(on)\nwait(2)\nspeed(0.5)\ng = goahead(10)\nwait(g)\n' > late.ilmr
printf 'name c\nstart 0 0 0\nwall -1 -1.5 12 -1.5\nwall -1 1.5 12 1.5\n' > corr.world
printf 'speed(0.5)\ng = gotoxy(6,1)\nwait(g)\n' > corr.ilmr
run() { # fault task world at [robot]
  local f=$1 t=$2 w=$3 at=$4 robot=${5:-moro}
  $R -q --max-time 60 --robot $robot --world $w --fault $f --trace tr.csv --report rep.json $t > out.txt 2>&1
  local rc=$?
  local why=$(python3 -c "import json;r=json.load(open('rep.json'));print(r['why'] or 'completed')" 2>/dev/null)
  local stop=$(awk -F, -v at=$at 'NR>1 && $1>=at {v=$11+0; if (v<last-1e-9 && began=="") began=$1; if (v>last+1e-9) began=""; last=v} NR>1 && $1<at {last=$11+0} END{print (began==""?"-":began)}' tr.csv)
  local rest=$(awk -F, -v at=$at 'NR>1 && $1>=at {v=($5<0?-$5:$5); if (v<1e-3 && s=="") s=$1; if (v>=1e-3) s=""} END{print (s==""?"-":s)}' tr.csv)
  local x=$(python3 -c "import json;r=json.load(open('rep.json'));print('%.2f'%r['final_pose']['x'], r['collisions'])" 2>/dev/null)
  local notes=$(python3 -c "import json;r=json.load(open('rep.json'));print('; '.join(n for n in r['notes'] if 'fixes lost' in n))" 2>/dev/null)
  echo "| $f | $t/$w/$robot | $rc | $stop | $rest | $x | $why | $notes |"
}
run scanner-frozen@1 avoid.ilmr wall.world 1
run scanner-nan@1 avoid.ilmr wall.world 1
run scanner-stale@1:2 avoid.ilmr wall.world 1
run scanner-stuck@1 avoid.ilmr wall.world 1
run scanner-range@1 avoid.ilmr wall.world 1
run odometry-frozen@3 drive.ilmr open 3
run odometry-nan@3 drive.ilmr open 3
run odometry-stale@3:1 drive.ilmr open 3
run odometry-jump@3:1.5 drive.ilmr open 3
run fix-frozen@5 drive.ilmr open 5
run fix-nan@5 drive.ilmr open 5
run camera-frozen@3 cam.ilmr user.world 3 workpartner
run camera-nan@3 cam.ilmr user.world 3 workpartner
run battery-nan@1 bat.ilmr open 1
run battery-range@1 bat.ilmr open 1
run battery-drop@2:1 drive.ilmr open 2
run drive-stuck@3 drive.ilmr open 3
run steering-stuck@1 curve.ilmr open 1
run wheel-slip@0:1.1 slip.ilmr open 0
run wheel-slip@0:1.1 drive.ilmr open 0
run battery-drop@2:0.5 $ROOT/examples/find_door.ilmr office 2
run request-lost@0 req.ilmr open 0
run estop@3,until=4 drive.ilmr open 3
# No motion before sensing (issue 27, item 6): sources that never give a
# valid reading from start-up, a scanner stuck while standing, a steering
# stuck on a curve toward a wall.
run scanner-frozen@0 avoid.ilmr wall.world 0
run scanner-nan@0 avoid.ilmr wall.world 0
run scanner-range@0 avoid.ilmr wall.world 0
run scanner-frozen@0 drive.ilmr wall.world 0
run odometry-frozen@0 drive.ilmr open 0
run scanner-stuck@0 late.ilmr wall.world 0
run steering-stuck@1.5 corr.ilmr corr.world 1.5
