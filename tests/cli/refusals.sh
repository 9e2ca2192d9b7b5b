#!/usr/bin/env bash
# What the CLI refuses, and how: exit status 2 and the reason for bad input (options, a refused
# target, a directory, a name that is not UTF-8), and output files written through symbolic links
# and pipes, keeping their mode.
#   tests/cli/refusals.sh DHIK WORKDIR
set -uo pipefail
dhik=$1 work=$2
data="$(cd "$(dirname "$0")/../data" && pwd)"
rm -rf "$work" && mkdir -p "$work" && cd "$work" || exit 1
fail() { echo "FAIL: $*" >&2; exit 1; }
# expect STATUS REGEX COMMAND...: the exit status, and the regex in stdout + stderr.
expect() {
  local want=$1 regex=$2
  shift 2
  local out rc
  out=$("$@" 2>&1)
  rc=$?
  [ "$rc" = "$want" ] || fail "exit $rc, not $want: $* -> $out"
  grep -Eq -- "$regex" <<< "$out" || fail "no /$regex/ in the output of $*: $out"
}
pose=(--pose 500 100 300 0 90 0)

# Options out of range were replaced by the defaults (--tol -1 converged at 1e-6).
for option in "--tol -1" "--tol nan" "--tol 0" "--angle-tol -1" "--budget-ms -5" "--budget-ms nan" \
  "--max-iterations -3" "--hold-value nan" "--arm-angle inf"; do
  read -r -a words <<< "$option"
  expect 2 "^dhik: error: ${words[0]}: " "$dhik" ik iiwa7 "${pose[@]}" "${words[@]}"
done
expect 0 "status: +converged" "$dhik" ik puma560 "${pose[@]}" --tol 1e-3
# Smoothing kept every step within the limit: no note that rows step further (audit).
"$dhik" path iiwa7 --start -68 -18 -37 28 -66 -15 -104 --line -118 -162 1202 51 -19 31 --steps 8 2> iiwa_note.txt > /dev/null
grep -q "path followed: 8 waypoints" iiwa_note.txt && ! grep -q "steps were subdivided" iiwa_note.txt ||
  fail "the subdivision note where no row steps beyond the limit: $(cat iiwa_note.txt)"
# A misspelled command is named, with the commands (CLI11 said "A subcommand is required").
expect 2 "^dhik: error: 'shwo' is no command \(the commands: robots, show, fk, ik, paper, path" "$dhik" shwo puma560
# A value CLI11 cannot read says so as the other errors do.
expect 2 "^dhik: error: Could not convert: --pose = 1,2,x,0,0,0$" "$dhik" ik puma560 --pose 1 2 x 0 0 0
# An integer option given a fraction says that it wants an integer (CLI11's Range said "Value 1.5
# not in range 1 to 256"); a signed one in range is taken.
expect 2 "^dhik: error: --threads: must be an integer in \[1, 256\], got 1.5$" "$dhik" ik puma560 "${pose[@]}" --threads 1.5
expect 2 "^dhik: error: --steps: must be an integer in \[1, 10000000\], got 0$" "$dhik" path puma560 --line 500 100 300 0 90 0 --steps 0
expect 0 "status: +converged" "$dhik" ik puma560 "${pose[@]}" --threads +2
# A leading zero is decimal (CLI11 alone read --steps 010 as octal 8 and refused 08).
expect 0 "path followed: 10 waypoints" "$dhik" path puma560 --start 10 -40 30 0 45 0 --line 500 100 300 0 90 0 --steps 010
expect 0 "path followed: 9 waypoints" "$dhik" path puma560 --start 10 -40 30 0 45 0 --line 500 100 300 0 90 0 --steps 09
expect 2 "^dhik: error: --threads: must be an integer in \[1, 256\], got nothing$" "$dhik" ik puma560 "${pose[@]}" --threads ""
# --threads where one pose runs on one thread (it was ignored).
expect 2 "field '--threads': --solver jacobian runs on one thread" "$dhik" ik puma560 "${pose[@]}" --solver jacobian --threads 2
expect 2 "field '--threads': --threads with one pose is for lm" "$dhik" ik puma560 "${pose[@]}" --all --threads 2
# More components asked for than the arm has joints: a note says so, once; none where the weights
# ask for what the arm sets.
expect 1 "^dhik: note: scara has 4 joints and the target sets 6 of the pose's 6 components" \
  "$dhik" ik scara --pose 500 300 -150 0 10 180
[ "$("$dhik" ik scara --pose 500 300 -150 -85 0 180 --weights 1 1 1 0 0 1 2>&1 >/dev/null)" = "" ] ||
  fail "a note where the weights ask for 4 components of a 4-joint arm"
# A path's miss is said in the robot's units (it said "0.0105 m and 6.07e-05 rad" of an mm-deg arm).
expect 1 "outside the workspace: the closed form has no solution within the limits \(the closest is [0-9.e+-]+ mm and [0-9.e+-]+ deg away\)" \
  "$dhik" path puma560 --start 10 -40 30 0 45 0 --line 2000 100 300 0 90 0 --steps 20

# Options the request would not use (--out with one pose wrote no file and exited 0).
for option in "--out x.csv" "--format json" "--keep-going" "--first-index 3" "--batch-threads 2"; do
  read -r -a words <<< "$option"
  expect 2 "field '${words[0]}': ${words[0]} is for a targets file: give --targets" \
    "$dhik" ik puma560 "${pose[@]}" "${words[@]}"
done
[ -e x.csv ] && fail "--out with one pose wrote x.csv"
expect 2 "field '--trace': --trace records the iterations of one solve" "$dhik" ik puma560 "${pose[@]}" --all --trace t.csv
expect 2 "field '--solver': --all and --nearest use the closed form" "$dhik" ik puma560 "${pose[@]}" --nearest --solver jacobian
expect 0 "status: +converged" "$dhik" ik puma560 "${pose[@]}" --solver lm --trace t.csv
[ "$(wc -l < t.csv)" -gt 1 ] || fail "--trace wrote no rows"
# The closed form answers in 0 iterations: its trace is that answer's row 0 (was a header alone,
# which dhik plot refused).
expect 0 "status: +converged" "$dhik" ik puma560 "${pose[@]}" --trace auto.csv
[ "$(wc -l < auto.csv)" = 2 ] && grep -q "^0," auto.csv || fail "auto's trace: $(cat auto.csv)"
"$dhik" plot auto.csv -o auto.svg && [ -s auto.svg ] || fail "dhik plot refused auto's trace"

# A refused target: the reason, no made-up errors, exit 2 (was 1, with "position error: 1e+20 mm").
expect 2 "status: +invalid_input"$'\n'"error: +the target is more than 1e9 m away" \
  "$dhik" ik puma560 --pose 1e20 100 300 0 90 0
out=$("$dhik" ik puma560 --pose 1e20 100 300 0 90 0 --nearest 2>&1)
grep -q "position error" <<< "$out" && fail "--nearest printed errors for a refused target: $out"
"$dhik" ik puma560 --pose 1e20 100 300 0 90 0 --json > refused.json
[ $? = 2 ] || fail "ik --json on a refused target did not exit 2"
/usr/bin/python3 - <<'PY' || exit 1
import json
d = json.load(open("refused.json"))
assert d["status"] == "invalid_input" and d["input_error"] == "target_too_far", d
assert d["position_error"] is None and d["orientation_error"] is None, d
PY
expect 2 "error: +the target is more than 1e9 m away" "$dhik" ik puma560 --pose 1e20 100 300 0 90 0 --all

# --units m-rad on a robot file was ignored (mm-deg was refused).
expect 2 "field 'units': the units option is for URDF robots" "$dhik" fk ur5 --units m-rad 0 0 0 0 0 0

# Files: a directory, XML under another name, a name that is not UTF-8, a BOM, header columns.
mkdir -p adir.csv
expect 2 "adir.csv: is a directory, not a target file" "$dhik" ik puma560 --targets adir.csv
expect 2 ": is a directory, not a robot file" "$dhik" show "$work"
printf '<?xml version="1.0"?>\n<robot name="r"/>\n' > arm.xml
expect 2 "arm.xml:1: this is XML, not a robot file .YAML.: a URDF file's path must end in .urdf" "$dhik" show arm.xml
printf 'units: {length: mm, angle: deg}\nname: "\xff\xfe x"\njoints:\n  - {type: revolute, a: 1, alpha: 0, d: 0, theta: 0}\n' > bad_name.yaml
expect 2 "bad_name.yaml:2: field 'name': is not valid UTF-8 .value: .xff.xfe x." "$dhik" ik bad_name.yaml --pose 1 0 0 0 0 0 --all --json
printf 'units: {length: mm, angle: deg}\njoints:\n  - {type: revolute, a: 0, alpha: 0, d: 0, theta: 0, limits: [-1e5, 1e5]}\n' > far.yaml
expect 2 "far.yaml:3: joint 1: field 'limits': is beyond 57295.8 deg .1000 rad. in absolute value.*value: -1e5" "$dhik" show far.yaml
printf '\xef\xbb\xbfx,y,z,A,B,C\n500,100,300,0,90,0\n' > bom.csv
expect 0 "1 target, 1 converged" "$dhik" ik puma560 --targets bom.csv
printf 'x,y,z,A,B,C,\n500,100,300,0,90,0,\n' > comma.csv
expect 2 "comma.csv:1: field 'header': column 7 has no name" "$dhik" ik puma560 --targets comma.csv
printf 'x,y,z,A,B,C,label\n500,100,300,0,90,0,a\n' > label.csv
expect 2 "unknown column 'label'" "$dhik" ik puma560 --targets label.csv

# Output files: through a symbolic link (the link kept), the mode kept, a pipe written through.
printf 'x,y,z,A,B,C\n500,100,300,0,90,0\n' > one.csv
echo old > real.csv && ln -s real.csv link.csv && chmod 600 real.csv
"$dhik" ik puma560 --targets one.csv --out link.csv 2> /dev/null || fail "ik --out link.csv failed"
[ -L link.csv ] || fail "--out replaced the symbolic link by a file"
grep -q "^2,converged" real.csv || fail "--out did not write the file the link leads to"
[ "$(stat -c %a real.csv)" = 600 ] || fail "--out changed the mode 600 to $(stat -c %a real.csv)"
mkfifo pipe
cat pipe > from_pipe.csv &
reader=$!
"$dhik" ik puma560 --targets one.csv --out pipe 2> /dev/null || fail "ik --out pipe failed"
wait $reader
[ -p pipe ] || fail "--out replaced the pipe by a file"
grep -q "^2,converged" from_pipe.csv || fail "nothing came through the pipe"
expect 2 "adir.csv: cannot write the output file: it is a directory" "$dhik" ik puma560 --targets one.csv --out adir.csv
# dhik path: the options it would not use, a start outside the limits named, waypoints files.
start=(--start 10 -40 30 0 45 0)
expect 2 "field '--start': start: joint 3 at 2000 mm lies outside its limits .304.8, 1270. mm" \
  "$dhik" path stanford --start 0 0 2000 0 30 0 --line 500 100 300 0 90 0 --steps 3
expect 2 "field '--secondary': --secondary picks a redundant arm's null-space goal; puma560 has 6 joints" \
  "$dhik" path puma560 "${start[@]}" --line 500 100 300 0 90 0 --steps 3 --secondary mid-limits
expect 2 "field '--no-smooth': --no-smooth is for redundant arms" \
  "$dhik" path puma560 "${start[@]}" --line 500 100 300 0 90 0 --steps 3 --no-smooth
expect 2 "field '--keep-branch': --keep-branch follows the closed form's branches: panda has none" \
  "$dhik" path panda --start 0 0 0 -90 0 90 0 --line 300 0 500 0 180 0 --keep-branch
expect 2 "field '--line': the target is more than 1e9 m away" "$dhik" path puma560 "${start[@]}" --line 1e20 100 300 0 90 0
printf 'x,y,z,A,B,C\n500,100,300,0,90,0\n0,0,-2e12,0,0,0\n' > far_waypoints.csv
expect 2 "far_waypoints.csv:3: the pose is more than 1e9 m away" "$dhik" path puma560 "${start[@]}" --waypoints far_waypoints.csv
expect 2 "field '--steps': --steps divides --line" "$dhik" path puma560 "${start[@]}" --waypoints one.csv --steps 4
printf 'x,y,z,A,B,C\n' > header_only.csv
expect 2 "header_only.csv: field 'rows': the waypoints file has a header but no poses" \
  "$dhik" path puma560 "${start[@]}" --waypoints header_only.csv
printf 'x,y,z,A,B,C,q1,q2,q3,q4,q5,q6\n500,100,300,0,90,0,1,2,3,4,5,6\n' > seeded.csv
expect 2 "seeded.csv:1: field 'q1': a waypoints file holds poses only" "$dhik" path puma560 "${start[@]}" --waypoints seeded.csv
expect 0 "path followed: 1 waypoints" "$dhik" path puma560 "${start[@]}" --waypoints one.csv
# A joint limit in the robot's units (was "-6.28319", the limit in rad, on a deg robot).
expect 1 "joint 4 is at its limit .-360 deg." "$dhik" path ur5 --start 0 -90 90 -350 90 0 \
  --line -501.9589092564548 -109.15 453.3653512383164 -90 0 70 --steps 10
# The largest step of a prismatic joint against a revolute one: each against its own allowance
# (stanford's 5.13 mm step was named below a 4.54 deg one).
"$dhik" path stanford --start 0 0 500 0 45 0 --line 161.10446852168488 -30.654224904529485 1066.1626546558662 \
  -66.64279780162516 57.264920886240866 -2.6843440617672734 --steps 4 > stanford_path.csv 2> /dev/null ||
  fail "the stanford path failed"
grep -q "^1,1,1,converged,[^,]*,[^,]*,5.13[0-9]*,3," stanford_path.csv || fail "stanford's waypoint 1: $(sed -n 3p stanford_path.csv)"
# A step larger than allowed with no subdivision left: step_too_large (was a singularity, "for a tiny
# motion of the tool"), in the text and the JSON.
expect 1 "path discontinuous at waypoint 0 of 1 .step_too_large, joint 2.: waypoint 0: joint 2 would move by [0-9.]+ times the largest step allowed .5 deg., and no subdivision is allowed" \
  "$dhik" path puma560 "${start[@]}" --line 500 100 300 0 90 0 --steps 1 --max-depth 0
"$dhik" path puma560 "${start[@]}" --line 500 100 300 0 90 0 --steps 1 --max-depth 0 --json > too_large.json 2> /dev/null
[ $? = 1 ] || fail "path --max-depth 0 --json did not exit 1"
/usr/bin/python3 - <<'PY' || exit 1
import json
d = json.load(open("too_large.json"))
assert d["status"] == "discontinuous" and d["issue"] == "step_too_large" and d["joint"] == 2, d
assert d["failed_index"] == 0 and d["points"] == [], d
PY
# More subdivisions than --max-subdivisions allows (the step above needs 16): subdivision_limit, exit
# 1; a negative cap is refused.
expect 1 "path discontinuous at waypoint 0 of 1 .subdivision_limit.: waypoint 0: the path needs more than 15 subdivisions" \
  "$dhik" path puma560 "${start[@]}" --line 500 100 300 0 90 0 --steps 1 --max-subdivisions 15
expect 0 "path followed: 1 waypoints" "$dhik" path puma560 "${start[@]}" --line 500 100 300 0 90 0 --steps 1 --max-subdivisions 16
expect 2 "^dhik: error: --max-subdivisions: must be an integer in \[0, 1000000000\], got -1$" \
  "$dhik" path puma560 "${start[@]}" --line 500 100 300 0 90 0 --steps 1 --max-subdivisions -1

# dhik view: a path whose times go back is refused naming the file, line, column and value (it was
# animated as given), before the check for the viewer, so in any build.
printf 'time,q1,q2,q3,q4,q5,q6\n0,0,0,0,0,0,0\n0.5,10,0,0,0,0,0\n0.25,20,0,0,0,0,0\n' > back.csv
expect 2 "back.csv:4: field 'time': the path goes back in time: the row above .line 3. is at 0.5; a path's times must not decrease .value: 0.25." \
  "$dhik" view puma560 --path back.csv -o back.html
[ -e back.html ] && fail "view wrote a page for a path going back in time"

# The default step is 5 deg and 5 mm in any units: on a robot in m and rad it was 5 rad (this
# path's 1.7 rad step went unsubdivided, where Python's robot.path subdivided it 36 times).
ur5="$data/urdf/ur5.urdf" line=(--start 0.3 -1.2 1.1 -0.4 0.9 0.2 --line 0.4 0.2 0.3 0 3.14 0 --steps 1)
default=$("$dhik" path "$ur5" "${line[@]}" 2> /dev/null | sed -n 2p | cut -d, -f9)
five_deg=$("$dhik" path "$ur5" "${line[@]}" --max-joint-step 0.0872664626 2> /dev/null | sed -n 2p | cut -d, -f9)
[ -n "$default" ] && [ "$default" -gt 0 ] && [ "$default" = "$five_deg" ] ||
  fail "the default step on an m-rad robot: $default subdivisions, $five_deg at 5 deg"
# --json is for one pose; a targets file's format is --format (--json printed CSV and exited 0).
printf 'x,y,z,A,B,C\n500,100,300,0,90,0\n' > one_target.csv
expect 2 "field '--json': --json is for one pose" "$dhik" ik puma560 --targets one_target.csv --json
# --start with a targets file (its rows' seeds are q1..qn columns) was ignored; --first-index -1
# and --seed 2^64 wrapped or clamped silently; "+-533" read as -533, 1e400 as "not a number".
expect 2 "field '--start': --start is for one pose" "$dhik" ik puma560 --targets one_target.csv --start 0 0 0 0 0 0
expect 2 "^dhik: error: --first-index: must be an integer in .0, 18446744073709551615., got -1" \
  "$dhik" ik puma560 --targets one_target.csv --first-index -1
expect 2 "^dhik: error: --seed: must be an integer in .0, 18446744073709551615., got 18446744073709551616" \
  "$dhik" ik puma560 "${pose[@]}" --seed 18446744073709551616
expect 0 "status: +converged" "$dhik" ik puma560 "${pose[@]}" --seed 18446744073709551615
printf 'x,y,z,A,B,C\n+-533,0,0,0,0,0\n' > sign.csv
expect 2 "sign.csv:2: field 'x': not a number .value: \+-533." "$dhik" ik puma560 --targets sign.csv
printf 'x,y,z,A,B,C\n1e400,0,0,0,0,0\n' > huge.csv
expect 2 "huge.csv:2: field 'x': is out of the range of a double" "$dhik" ik puma560 --targets huge.csv
# A target the solver refuses, in a batch: its row says invalid_input with no errors (they read as
# measured: 1e+20 and 90), the reason on stderr, exit 2 (was 1, counted as not converged).
printf 'x,y,z,A,B,C\n500,100,300,0,90,0\n1e20,0,0,0,0,0\n' > far.csv
expect 2 "refused: far.csv:3: the target is more than 1e9 m away" "$dhik" ik puma560 --targets far.csv --out far_out.csv
grep -q "^3,invalid_input,0,,,[0-9.]*," far_out.csv || fail "the refused row: $(sed -n 3p far_out.csv)"
expect 2 "1 converged, 0 not converged, 0 unreadable, 1 refused" "$dhik" ik puma560 --targets far.csv --out far.json
/usr/bin/python3 - <<'PY' || exit 1
import json
r = json.load(open("far.json"))["results"][1]
assert r["status"] == "invalid_input" and r["position_error"] is None and r["orientation_error"] is None, r
assert r["input_error"] == "target_too_far", r
PY
# Waypoints from standard input, as --targets - (was "-: cannot open the target file"); a column
# error names the header's line (after comments), and its column (was 'redundancy', at line 1).
printf 'x,y,z,A,B,C\n500,100,300,0,90,0\n' | "$dhik" path puma560 "${start[@]}" --waypoints - > stdin_path.csv 2> /dev/null ||
  fail "path --waypoints - failed"
grep -q "^0,0,1,converged," stdin_path.csv || fail "path --waypoints -: $(cat stdin_path.csv)"
printf '# a comment\n\nx,y,z,A,B,C,arm_angle\n500,100,300,0,90,0,3\n' > commented.csv
expect 2 "commented.csv:3: field 'arm_angle': a waypoints file holds poses only" \
  "$dhik" path iiwa7 --start 0 30 0 -60 0 90 0 --waypoints commented.csv
expect 2 "commented.csv:3: field 'arm_angle': the arm_angle column holds a redundancy per target" \
  "$dhik" ik iiwa7 --targets commented.csv --solver lm
# Degrees in a file in rad load (they are valid), with a note, said once though path loads twice.
printf 'units: {length: m, angle: rad}\njoints:\n  - {type: revolute, a: 0.4, alpha: 0, d: 0, theta: 0, limits: [-170, 170]}\n' > turns.yaml
expect 0 "^dhik: note: turns.yaml: joint 1 \(j1\): limits \[-170, 170\] rad reach 27.1 turns: if they are in degrees" \
  "$dhik" show turns.yaml
[ "$("$dhik" path turns.yaml --start 0 --line 0.4 0 0 0 0 0 --steps 1 2>&1 | grep -c "dhik: note: turns.yaml")" = 1 ] ||
  fail "the note is not said once"
echo "refusals: ok"
