#!/usr/bin/env bash
# Runs every benchmark program and leaves their outputs in bench-results/ (for BENCHMARKS.md).
#   scripts/benchmarks.sh [N, default 10000]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
n="${1:-10000}"
bash "$root/scripts/build.sh" >&2
b="${DHIK_BUILD_DIR:-$root/build}"
out="$root/bench-results"
mkdir -p "$out"
{ date -u; grep -m1 "model name" /proc/cpuinfo; nproc; uptime; } > "$out/machine.txt"
"$b/bench/bench_kinematics" --benchmark_repetitions=5 --benchmark_report_aggregates_only=true \
  --benchmark_filter='fk' > "$out/kinematics.txt" 2>&1
"$b/bench/bench_ik" --n "$n" > "$out/ik.txt"
"$b/bench/bench_ik" --n "$n" --solver auto > "$out/ik_auto.txt"
"$b/bench/bench_solve_all" --n "$n" > "$out/solve_all.txt"
"$b/bench/bench_path" --paths 100 --lines 100 > "$out/path.txt"
"$b/bench/bench_kdl_compare" --n "$n" > "$out/kdl.md"
"$b/bench/bench_paper" --trials 30 > "$out/paper_methods.txt"
"$b/dhik" paper --threads 2 > "$out/paper.txt"
"$b/dhik" paper --threads 1 > "$out/paper_1thread.txt"
if [ -d "$b/python/dhik" ]; then  # the Python package against the C++ library, and PyKDL
  PYTHONPATH="$b/python" "${DHIK_PYTHON:-/usr/bin/python3}" "$root/bench/python/bench_python.py" \
    --out "$out/python.md" > /dev/null
fi
echo "results in $out" >&2
