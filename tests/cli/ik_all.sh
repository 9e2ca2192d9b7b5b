#!/usr/bin/env bash
# End-to-end checks of `dhik ik --all` and `--nearest`: every solution printed reaches the target by
# `dhik fk` (an independent path through the CLI), the counts agree between the single pose, the
# targets file and the view, and --nearest is the first solution within the limits of --all.
#   tests/cli/ik_all.sh DHIK WORKDIR
set -euo pipefail
trap 'echo "FAIL: line $LINENO exited $?" >&2' ERR
dhik=$1 work=$2
py=/usr/bin/python3
rm -rf "$work" && mkdir -p "$work" && cd "$work"
fail() { echo "FAIL: $*" >&2; exit 1; }

# 1. puma560 (spherical wrist): a generic target, from a configuration within the limits.
q0="10 -30 20 40 50 60"
"$dhik" fk puma560 $q0 --json > fk0.json
read -r -a pose < <($py -c 'import json;d=json.load(open("fk0.json"));print(*d["position"],*d["abc"])')
"$dhik" ik puma560 --pose "${pose[@]}" --all --json > all.json
$py - "$dhik" <<'PY'
import json, subprocess, sys
d = json.load(open("all.json")); t = json.load(open("fk0.json"))
assert d["method"] == "closed_form" and d["complete"] is True, d
assert d["count"] == len(d["solutions"]) == 8, d["count"]
found = False
for s in d["solutions"]:
    f = json.loads(subprocess.check_output([sys.argv[1], "fk", "puma560", *map(str, s["q"]), "--json"]))
    err = max(abs(a - b) for a, b in zip(sum(f["matrix"], []), sum(t["matrix"], [])))
    assert err < 1e-8, (s["q"], err)   # mm and rotation entries
    assert s["branch"]["shoulder"] in ("left", "right") and s["branch"]["elbow"] in ("up", "down"), s["branch"]
    found |= max(abs(a - b) for a, b in zip(s["q"], [10, -30, 20, 40, 50, 60])) < 1e-7
assert found, "the generating configuration is not among the solutions"
labels = {(s["branch"]["shoulder"], s["branch"]["elbow"], s["branch"]["wrist"]) for s in d["solutions"]}
assert len(labels) == 8, labels
PY

# 2. A targets file: one row per solution, as many as the single pose gives, the time shared.
printf 'x,y,z,A,B,C\n%s,%s,%s,%s,%s,%s\n5000,0,0,0,0,0\n' "${pose[@]}" > t.csv
"$dhik" ik puma560 --targets t.csv --all > rows.csv 2> /dev/null || true
[ "$(grep -c '^2,' rows.csv)" -eq 8 ] || fail "line 2 has $(grep -c '^2,' rows.csv) rows, expected 8"
[ "$(grep '^3,' rows.csv | cut -d, -f2,3,5)" = "0,0,unreachable" ] || fail "an unreachable target: $(grep '^3,' rows.csv)"
[ "$(grep '^2,' rows.csv | cut -d, -f4 | sort -u | wc -l)" -eq 1 ] || fail "time_us differs within a target"
[ "$(awk -F, '{print NF}' rows.csv | sort -u)" = "19" ] || fail "ragged CSV"

# 3. --nearest with a start: the first solution within the limits of --all with the same start.
start="0 -20 10 30 40 50"
"$dhik" ik puma560 --pose "${pose[@]}" --start $start --all --json > all_start.json
"$dhik" ik puma560 --pose "${pose[@]}" --start $start --nearest --json > nearest.json
$py - <<'PY'
import json
a = json.load(open("all_start.json")); n = json.load(open("nearest.json"))
first = next(s for s in a["solutions"] if s["within_limits"])
assert n["status"] == "converged" and max(abs(x - y) for x, y in zip(first["q"], n["q"])) < 1e-9, (first, n)
d = [s["distance"] for s in a["solutions"]]
assert d == sorted(d), d
PY

# 4. A robot with no closed form (panda: offsets at the wrist): what seeded restarts find, not complete.
"$dhik" ik panda --pose 400 100 500 0 180 0 --all --json --budget-ms 0 --max-iterations 4000 > panda.json
$py -c 'import json;d=json.load(open("panda.json"));assert d["method"]=="numerical" and d["complete"] is False and d["count"]>=1,d' ||
  fail "panda --all: $(head -c 300 panda.json)"

# 5. ur5, limits of +-360 deg: the 2-pi copies count, --no-copies gives one of each.
"$dhik" ik ur5 --pose 400 200 300 0 180 0 --all --json > ur5.json
"$dhik" ik ur5 --pose 400 200 300 0 180 0 --all --no-copies --json > ur5_one.json
$py -c '
import json
a=json.load(open("ur5.json"));b=json.load(open("ur5_one.json"))
assert b["count"]==8 and a["count"]==512, (a["count"], b["count"])' || fail "ur5 copies"
# 6. iiwa7 at an arm angle: the generating configuration's (from its D-H frames, worked out here) gives
#    a complete set of at most 8 that holds it, and auto's answer is its nearest.
q7="20 35 -40 -70 25 60 10"
"$dhik" fk iiwa7 $q7 --json > fk7.json
read -r -a pose7 < <($py -c 'import json;d=json.load(open("fk7.json"));print(*d["position"],*d["abc"])')
psi=$($py - $q7 <<'PY'
import sys
import numpy as np
def dh(d, alpha, theta):
    ct, st, ca, sa = np.cos(theta), np.sin(theta), np.cos(alpha), np.sin(alpha)
    return np.array([[ct, -st * ca, st * sa, 0], [st, ct * ca, -ct * sa, 0], [0, sa, ca, d], [0, 0, 0, 1]])
q = np.radians([float(v) for v in sys.argv[1:]])
d, alpha = [340, 0, 400, 0, 400, 0, 126], np.radians([-90, 90, -90, 90, -90, 90, 0])
frames = [np.eye(4)]
for i in range(7):
    frames.append(frames[-1] @ dh(d[i], alpha[i], q[i]))
s, e, w = (frames[k][:3, 3] for k in (1, 3, 5))
n = (w - s) / np.linalg.norm(w - s)
u = np.array([0, 0, 1.0]) - n[2] * n
u /= np.linalg.norm(u)
print(np.degrees(np.arctan2((e - s).dot(np.cross(n, u)), (e - s).dot(u))))
PY
)
"$dhik" ik iiwa7 --pose "${pose7[@]}" --all --arm-angle "$psi" --json > arm.json
"$dhik" ik iiwa7 --pose "${pose7[@]}" --arm-angle "$psi" --json > arm_auto.json
$py - "$dhik" $q7 <<'PY'
import json, subprocess, sys
d = json.load(open("arm.json")); t = json.load(open("fk7.json")); a = json.load(open("arm_auto.json"))
assert d["method"] == "closed_form" and d["complete"] is True and 1 <= d["distinct"] <= 8, d
found = False
for s in d["solutions"]:
    f = json.loads(subprocess.check_output([sys.argv[1], "fk", "iiwa7", *map(str, s["q"]), "--json"]))
    err = max(abs(x - y) for x, y in zip(sum(f["matrix"], []), sum(t["matrix"], [])))
    assert err < 1e-8, (s["q"], err)
    found |= max(abs(x - float(y)) for x, y in zip(s["q"], sys.argv[2:])) < 1e-7
assert found, "the generating configuration is not among the arm angle's solutions"
first = next(s for s in d["solutions"] if s["within_limits"])
assert a["status"] == "converged" and max(abs(x - y) for x, y in zip(first["q"], a["q"])) < 1e-9, (first, a)
PY
# An arm angle at which no solution lies within the limits: auto says unreachable (exit 1), as
# --all does (its set, every solution at that arm angle, has none within them), instead of lm's
# answer at another arm angle.
if "$dhik" ik iiwa7 --pose 400 100 600 10 170 20 --arm-angle 90 --json > arm_none.json; then fail "--arm-angle 90: exit 0"; fi
if "$dhik" ik iiwa7 --pose 400 100 600 10 170 20 --arm-angle 90 --all --json > arm_none_all.json; then fail "--all: exit 0"; fi
$py - <<'PY'
import json
a = json.load(open("arm_none.json")); d = json.load(open("arm_none_all.json"))
assert a["status"] == "unreachable" and a["iterations"] == 0, a
assert d["status"] == "unreachable" and d["complete"] is True and d["count"] > 0 and not any(s["within_limits"] for s in d["solutions"]), d
PY
if "$dhik" ik puma560 --pose "${pose[@]}" --all --arm-angle 30 2> arm_err.txt; then fail "--arm-angle on puma560"; fi
grep -q "field '--arm-angle'.*has no arm angle" arm_err.txt || fail "--arm-angle on puma560: $(cat arm_err.txt)"
# A targets file whose last column is each target's arm angle (degrees): each row's solutions are
# those of --pose ... --arm-angle for that row; a hold_value column holds joint 2 per row.
psi_a=12.5 psi_b=-40
{
  echo "x,y,z,A,B,C,arm_angle"
  echo "${pose7[*]} $psi_a" | tr ' ' ','
  echo "${pose7[*]} $psi_b" | tr ' ' ','
  echo "${pose7[*]} $psi" | tr ' ' ','
} > arm_targets.csv
"$dhik" ik iiwa7 --targets arm_targets.csv --all --format jsonl --out arm_rows.jsonl
for k in 1 2 3; do
  angle=$psi_a
  [ $k = 2 ] && angle=$psi_b
  [ $k = 3 ] && angle=$psi
  "$dhik" ik iiwa7 --pose "${pose7[@]}" --all --arm-angle "$angle" --json > "arm_one_$k.json"
done
$py <<'PY'
import json
rows = [json.loads(line) for line in open("arm_rows.jsonl")]
assert len(rows) == 3, len(rows)
for k, row in enumerate(rows, 1):
    one = json.load(open(f"arm_one_{k}.json"))
    assert row["count"] == one["count"] >= 1 and row["status"] == one["status"], (k, row["count"], one["count"])
    for a, b in zip(row["solutions"], one["solutions"]):
        assert max(abs(x - y) for x, y in zip(a["q"], b["q"])) < 1e-9, (k, a["q"], b["q"])
assert rows[0]["solutions"][0]["q"] != rows[1]["solutions"][0]["q"], "the rows' arm angles were not each their own"
PY
{
  echo "x,y,z,A,B,C,hold_value"
  echo "${pose7[*]} 25" | tr ' ' ','
  echo "${pose7[*]} -15" | tr ' ' ','
} > hold_targets.csv
"$dhik" ik iiwa7 --targets hold_targets.csv --all --no-copies --hold-joint 2 --out hold_rows.csv
$py <<'PY'
import csv
rows = list(csv.DictReader(open("hold_rows.csv")))
held = {line: {round(float(r["q2"]), 9) for r in rows if r["line"] == line} for line in ("2", "3")}
assert held == {"2": {25.0}, "3": {-15.0}}, held
PY
# Without --all, auto (the default) solves each row at its own arm angle: the nearest of that row's
# --all set (no copies) within the limits; lm has no arm angle and refuses the column.
"$dhik" ik iiwa7 --targets arm_targets.csv --format jsonl --out arm_auto_rows.jsonl
"$dhik" ik iiwa7 --targets arm_targets.csv --nearest --format jsonl --out arm_nearest_rows.jsonl
$py <<'PY'
import json
auto = [json.loads(line) for line in open("arm_auto_rows.jsonl")]
near = [json.loads(line) for line in open("arm_nearest_rows.jsonl")]
assert len(auto) == len(near) == 3
for a, b in zip(auto, near):
    assert a["status"] == b["status"] == "converged" and a["iterations"] == 0, (a, b)
    assert max(abs(x - y) for x, y in zip(a["q"], b["q"])) < 1e-9, (a["q"], b["q"])
assert auto[0]["q"] != auto[1]["q"], "the rows' arm angles were not each their own"
PY
if "$dhik" ik iiwa7 --targets arm_targets.csv --solver lm 2> col_err.txt; then fail "an arm_angle column with lm"; fi
grep -q "arm_targets.csv:1: field 'arm_angle'.*needs --solver auto (the default), --all or --nearest" col_err.txt || fail "$(cat col_err.txt)"
if "$dhik" ik iiwa7 --targets arm_targets.csv --all --arm-angle 5 2> col_err.txt; then fail "column and flag"; fi
grep -q "leave out --arm-angle" col_err.txt || fail "column and flag: $(cat col_err.txt)"
if "$dhik" ik puma560 --targets arm_targets.csv --all 2> col_err.txt; then fail "an arm_angle column on puma560"; fi
grep -q "field 'arm_angle'.*has no arm angle" col_err.txt || fail "arm_angle column on puma560: $(cat col_err.txt)"
# A hold_value column without --hold-joint where no joint is held by default (puma560: only a 7-DoF
# arm with a spherical shoulder and wrist holds joint 3 unless told) is refused, as --hold-value is.
if "$dhik" ik puma560 --targets hold_targets.csv 2> col_err.txt; then fail "a hold_value column on puma560"; fi
grep -q "hold_targets.csv:1: field 'hold_value'.*robot 'puma560' holds no joint by default" col_err.txt ||
  fail "hold_value column on puma560: $(cat col_err.txt)"

# 6. A held joint on a robot with no closed form (the panda): LM's restarts hold it. Every solution
# has joint 7 at the value and reaches the target by `dhik fk`; the generating configuration is
# among them; auto (one solution) and a hold_value column with --nearest hold it too.
qp="10 -30 20 -100 50 90 40"
"$dhik" fk panda $qp --json > fkp.json
read -r -a posep < <($py -c 'import json;d=json.load(open("fkp.json"));print(*d["position"],*d["abc"])')
"$dhik" ik panda --pose "${posep[@]}" --all --no-copies --hold-joint 7 --hold-value 40 --json > panda_all.json
"$dhik" ik panda --pose "${posep[@]}" --hold-joint 7 --hold-value 40 --json > panda_auto.json
{
  echo "x,y,z,A,B,C,hold_value"
  echo "${posep[*]} 40" | tr ' ' ','
} > panda_targets.csv
"$dhik" ik panda --targets panda_targets.csv --nearest --hold-joint 7 --format jsonl --out panda_rows.jsonl
$py - "$dhik" <<'PY'
import json, subprocess, sys
d = json.load(open("panda_all.json")); t = json.load(open("fkp.json"))
assert d["method"] == "numerical" and d["complete"] is False and d["count"] >= 1, d
found = False
for s in d["solutions"]:
    assert abs(s["q"][6] - 40) < 1e-9, s["q"]
    f = json.loads(subprocess.check_output([sys.argv[1], "fk", "panda", *map(str, s["q"]), "--json"]))
    err = max(abs(a - b) for a, b in zip(sum(f["matrix"], []), sum(t["matrix"], [])))
    assert err < 1e-8, (s["q"], err)
    found |= max(abs(a - b) for a, b in zip(s["q"], [10, -30, 20, -100, 50, 90, 40])) < 1e-7
assert found, "the generating configuration is not among the solutions"
for r in (json.load(open("panda_auto.json")), json.loads(open("panda_rows.jsonl").readline())):
    assert r["status"] == "converged" and abs(r["q"][6] - 40) < 1e-9, r
PY

# --nearest on an unreachable row: the start (the middle of the limits) and its errors, as the
# other solvers report their closest configuration (was q = 0 with NaN errors).
printf 'x,y,z,A,B,C\n5000,100,300,0,90,0\n' > far.csv
"$dhik" ik puma560 --targets far.csv --nearest --format jsonl > far.jsonl 2> /dev/null || true
"$dhik" show puma560 --json > puma560.json
$py - <<'PY'
import json
row = json.loads(open("far.jsonl").readline())
robot = json.load(open("puma560.json"))
mid = [(j["limits"][0] + j["limits"][1]) / 2 if j.get("limits") else 0 for j in robot["joints"]]
assert row["status"] == "unreachable", row
assert max(abs(a - b) for a, b in zip(row["q"], mid)) < 1e-9, (row["q"], mid)
assert row["position_error"] > 4000, row
PY
echo "ik --all: ok"
