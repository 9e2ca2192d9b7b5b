#!/usr/bin/env bash
# Before and after a solver change, in one run: the two builds' bench_ik (auto and lm) and
# bench_solve_all take turns, each pinned to one core, and bench/ab_ratios.py prints each row's
# fastest pass and the median of the per-pass ratios (after / before, each "after" divided by the
# "before" run just before it: on a shared machine whose speed drifts, that cancels the drift).
#   scripts/ab_bench.sh BEFORE_BUILD_DIR AFTER_BUILD_DIR [PASSES, default 5] [N, default 10000]
# e.g. git worktree add /tmp/before HEAD~1 && cmake -S /tmp/before -B /tmp/before/build -G Ninja \
#   -DCMAKE_BUILD_TYPE=Release && ninja -C /tmp/before/build bench_ik bench_solve_all
#   scripts/ab_bench.sh /tmp/before/build build
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
if [ $# -lt 2 ]; then
  sed -n '2,9p' "$0" >&2
  exit 2
fi
before="$1" after="$2" passes="${3:-5}" n="${4:-10000}"
for b in "$before" "$after"; do
  for p in bench_ik bench_solve_all; do
    [ -x "$b/bench/$p" ] || { echo "ab_bench: $b/bench/$p is missing (build it first)" >&2; exit 2; }
  done
done
pin=()
if command -v taskset > /dev/null && [ "$(nproc)" -gt 1 ]; then pin=(taskset -c 1); fi
out="$(mktemp -d)"
robots=puma560,puma260,kuka,stanford,ur5,ur10,iiwa7,panda
{ date -u; grep -m1 "model name" /proc/cpuinfo; uptime; } | tee "$out/machine.txt"
for ((k = 1; k <= passes; ++k)); do
  for side in before after; do
    b="$before"
    [ "$side" = after ] && b="$after"
    for s in auto lm; do
      "${pin[@]}" "$b/bench/bench_ik" --n "$n" --no-batch --solver "$s" --robots "$robots" > "$out/ik_${s}_${side}_$k.txt"
    done
    "${pin[@]}" "$b/bench/bench_solve_all" --n "$n" > "$out/solve_all_${side}_$k.txt"
  done
done
"${DHIK_PYTHON:-/usr/bin/python3}" "$root/bench/ab_ratios.py" "$out" "$passes"
echo "the runs' outputs are in $out" >&2
