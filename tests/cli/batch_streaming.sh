#!/usr/bin/env bash
# End-to-end checks of `dhik ik --targets` streaming: stdin and stdout in a pipe, JSON and JSON Lines,
# a bad row leaving --out as it was, and shards with --first-index giving the results of the whole.
#   tests/cli/batch_streaming.sh DHIK MAKE_TARGETS WORKDIR
set -euo pipefail
# Iteration budgets only (--budget-ms 0): the outcome must not depend on the machine's load.
trap 'echo "FAIL: line $LINENO exited $?" >&2' ERR
dhik=$1 make_targets=$2 work=$3
rm -rf "$work" && mkdir -p "$work" && cd "$work"
fail() { echo "FAIL: $*" >&2; exit 1; }

"$make_targets" puma560 300 --seed 5 > all.csv
# 1. A pipe: targets from stdin, CSV to stdout, in input order.
"$dhik" ik puma560 --targets - --seed 9 --budget-ms 0 < all.csv > piped.csv 2> /dev/null
[ "$(wc -l < piped.csv)" -eq 301 ] || fail "piped CSV has $(wc -l < piped.csv) lines, expected 301"
[ "$(cut -d, -f1 piped.csv | tail -n +2 | paste -sd, -)" = "$(seq -s, 2 301)" ] || fail "rows out of order"

# 2. JSON Lines: one object per line; JSON: one document (checked by a JSON parser: node or python3).
"$dhik" ik puma560 --targets all.csv --format jsonl --seed 9 --budget-ms 0 > out.jsonl 2> /dev/null
[ "$(wc -l < out.jsonl)" -eq 300 ] || fail "jsonl has $(wc -l < out.jsonl) lines"
"$dhik" ik puma560 --targets all.csv --out out.json --seed 9 --budget-ms 0 2> /dev/null
if command -v node > /dev/null; then
  node -e 'const d=JSON.parse(require("fs").readFileSync("out.json"));if(d.results.length!==300)process.exit(1);
           for(const l of require("fs").readFileSync("out.jsonl","utf8").trim().split("\n"))JSON.parse(l);' ||
    fail "JSON output does not parse"
fi

# 3. Shards: the two halves with --first-index give the whole's rows (line numbers aside).
head -n 151 all.csv > a.csv
{ head -n 1 all.csv; tail -n +152 all.csv; } > b.csv
"$dhik" ik puma560 --targets a.csv --seed 9 --budget-ms 0 > a.out 2> /dev/null
"$dhik" ik puma560 --targets b.csv --seed 9 --budget-ms 0 --first-index 150 > b.out 2> /dev/null
"$dhik" ik puma560 --targets all.csv --seed 9 --budget-ms 0 > whole.out 2> /dev/null
strip() { tail -n +2 "$1" | cut -d, -f2-5,7-; }  # drop line and time_us
diff <(strip whole.out) <(strip a.out; strip b.out) > /dev/null || fail "shards differ from the whole"
"$dhik" ik puma560 --targets b.csv --seed 9 --budget-ms 0 > b0.out 2> /dev/null
! diff -q <(strip b.out) <(strip b0.out) > /dev/null || echo "note: shard b gives the same rows without --first-index"

# 4. A bad row without --keep-going: exit 2, --out untouched, no temporary file left.
echo "previous results" > kept.csv
{ cat a.csv; echo "1,2,abc,0,0,0"; } > bad.csv
rc=0
"$dhik" ik puma560 --targets bad.csv --out kept.csv 2> err.txt || rc=$?
[ "$rc" -eq 2 ] || fail "bad row: exit $rc, expected 2"
grep -q "bad.csv:152: field 'z': not a number (value: abc)" err.txt || fail "bad row: message $(cat err.txt)"
[ "$(cat kept.csv)" = "previous results" ] || fail "--out was touched"
ls kept.csv.tmp* 2> /dev/null && fail "temporary file left behind"
# 5. A signal while the targets are read from a pipe that stalls: exit 128 + signal, --out
# untouched, no temporary file. Before, standard input read as ended (the rows so far committed
# over --out, exit 0), and a FIFO's read never returned until its writer closed.
# One chunk's rows (8192), solved and written before the read that stalls: that read found no
# row and ended the file (exit 0, the chunk committed over --out).
{ head -n 1 all.csv; for _ in $(seq 28); do tail -n +2 all.csv; done; } > many.csv
head -n 8193 many.csv > chunk.csv
for source in pipe fifo; do
  echo "previous results" > kept.csv
  rm -f targets.fifo
  if [ "$source" = fifo ]; then
    mkfifo targets.fifo
    { cat chunk.csv; sleep 5; } > targets.fifo &
    "$dhik" ik puma560 --targets targets.fifo --out kept.csv 2> err.txt &
  else
    { cat chunk.csv; sleep 5; } | "$dhik" ik puma560 --targets - --out kept.csv 2> err.txt &
  fi
  pid=$!
  sleep 2
  kill -TERM "$pid"
  rc=0
  wait "$pid" || rc=$?
  [ "$rc" -eq 143 ] || fail "$source: SIGTERM while reading: exit $rc, expected 143 ($(cat err.txt))"
  grep -q "interrupted while reading the targets" err.txt || fail "$source: message $(cat err.txt)"
  [ "$(cat kept.csv)" = "previous results" ] || fail "$source: --out was touched: $(head -c 200 kept.csv)"
  ls kept.csv.tmp* 2> /dev/null && fail "$source: temporary file left behind"
  wait
done
echo "batch streaming: ok"
