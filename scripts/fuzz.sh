#!/usr/bin/env bash
# Builds the libFuzzer targets with clang-14 (ASan + UBSan + coverage) in build-fuzz/ and runs each
# for a while on a copy of its seed corpus. Exits non-zero when any target finds a crash, a sanitizer
# report, a leak, a timeout or an out-of-memory. Installs nothing: run scripts/deps.sh first.
#
#   scripts/fuzz.sh [seconds-per-target]       (default 60)
#
# Environment: DHIK_FUZZ_BUILD_DIR (default build-fuzz), DHIK_FUZZ_TARGETS (default all seven),
# DHIK_FUZZ_JOBS (parallel build jobs, default 1), DHIK_FUZZ_PARALLEL (targets run at once, default 1),
# DHIK_FUZZ_SEED (libFuzzer's -seed: the same mutations each run; default its own, from the clock),
# DHIK_FUZZ_MASK_KNOWN_BUGS=ON|OFF (default OFF, the bugs being fixed; ON:
# steer around the library bugs already reported in FUZZING.md; OFF reproduces them).
# Findings and logs: <build>/findings/<target>/, <build>/logs/<target>.log. The corpus run happens in
# <build>/corpus-run/<target>/, so the repository's fuzz/corpus/ is never modified.
#
# The configure step, as run:
#   CC=clang-14 CXX=clang++-14 cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
#     -DDHIK_BUILD_FUZZERS=ON -DDHIK_SANITIZE=address,undefined -DDHIK_WARNINGS_AS_ERRORS=OFF \
#     -DDHIK_BUILD_TESTS=OFF -DDHIK_BUILD_CLI=OFF -DDHIK_BUILD_BENCHMARKS=OFF \
#     -DDHIK_BUILD_KDL_COMPARISON=OFF -DDHIK_BUILD_EXAMPLES=OFF -DDHIK_FUZZ_MASK_KNOWN_BUGS=OFF
# (fuzz/CMakeLists.txt adds -fsanitize=fuzzer-no-link to the dhik library, -fsanitize=fuzzer to the targets.)
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
root=$(pwd)

seconds=${1:-60}
case "$seconds" in '' | *[!0-9]*) echo "usage: $0 [seconds-per-target]" >&2; exit 2 ;; esac
build=${DHIK_FUZZ_BUILD_DIR:-build-fuzz}
case "$build" in /*) ;; *) build="$root/$build" ;; esac
targets=${DHIK_FUZZ_TARGETS:-"fuzz_robot_file fuzz_kinematics fuzz_ik fuzz_targets_csv fuzz_urdf fuzz_analytic fuzz_path"}
jobs=${DHIK_FUZZ_JOBS:-1}
mask=${DHIK_FUZZ_MASK_KNOWN_BUGS:-OFF}
seed=${DHIK_FUZZ_SEED:-}
case "$seed" in *[!0-9]*) echo "fuzz.sh: DHIK_FUZZ_SEED must be a number, got '$seed'" >&2; exit 2 ;; esac

for tool in clang-14 clang++-14 cmake ninja; do
  command -v "$tool" >/dev/null || { echo "fuzz.sh: $tool not found (run scripts/deps.sh)" >&2; exit 2; }
done

echo "== configure $build"
CC=clang-14 CXX=clang++-14 cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DDHIK_BUILD_FUZZERS=ON -DDHIK_SANITIZE=address,undefined -DDHIK_WARNINGS_AS_ERRORS=OFF \
  -DDHIK_BUILD_TESTS=OFF -DDHIK_BUILD_CLI=OFF -DDHIK_BUILD_BENCHMARKS=OFF \
  -DDHIK_BUILD_KDL_COMPARISON=OFF -DDHIK_BUILD_EXAMPLES=OFF -DDHIK_FUZZ_MASK_KNOWN_BUGS="$mask" >/dev/null
echo "== build ($jobs jobs)"
# shellcheck disable=SC2086
ninja -C "$build" -j "$jobs" $targets

# Longest input per target: text files need room, the binary layouts need ~9 bytes per joint number.
max_len() {
  case "$1" in
    fuzz_robot_file) echo 4096 ;;
    fuzz_urdf) echo 8192 ;;
    fuzz_targets_csv) echo 2048 ;;
    *) echo 2048 ;;
  esac
}

# One target's run: its report on stdout, its last line "summary: ..."; status 1 on a finding.
run_target() {
  local t=$1
  local run="$build/corpus-run/$t" findings="$build/findings/$t" log="$build/logs/$t.log"
  rm -rf "$run" "$findings"
  mkdir -p "$run" "$findings" "$(dirname "$log")"
  cp -R "$root/fuzz/corpus/$t/." "$run/"
  local extra=()
  [ -f "$root/fuzz/$t.dict" ] && extra=("-dict=$root/fuzz/$t.dict")
  [ -n "$seed" ] && extra+=("-seed=$seed")
  echo "== $t: ${seconds}s"
  local rc=0
  # -print_final_stats gives stat::number_of_executed_units; ASan/UBSan abort on the first report.
  ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:symbolize=1} \
  UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1} \
    "$build/fuzz/$t" "$run" "${extra[@]}" -max_total_time="$seconds" -max_len="$(max_len "$t")" \
    -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$findings/" \
    </dev/null >"$log" 2>&1 || rc=$?
  local last execs artifacts
  last=$(grep -E '^#[0-9]+' "$log" | tail -n 1 || true)
  execs=$(grep -E 'stat::number_of_executed_units' "$log" | awk '{print $2}' || true)
  artifacts=$(find "$findings" -type f | wc -l)
  echo "   rc=$rc executions=${execs:-?} $last"
  if [ "$rc" -ne 0 ] || [ "$artifacts" -ne 0 ]; then
    echo "   FINDING in $t (log: $log):"
    find "$findings" -type f -printf '     %p\n'
    grep -E 'ERROR|runtime error|dhik fuzz finding|deadly signal|timeout|out-of-memory' "$log" | head -n 5 | sed 's/^/     /' || true
    echo "summary: $t: FINDING"
    return 1
  fi
  echo "summary: $t: ok (${execs:-?} runs)"
}

# DHIK_FUZZ_PARALLEL targets at a time (each libFuzzer run is one process on one core); the reports
# are printed in the targets' order once all have run.
parallel=${DHIK_FUZZ_PARALLEL:-1}
case "$parallel" in '' | *[!0-9]* | 0) echo "fuzz.sh: DHIK_FUZZ_PARALLEL must be a positive integer" >&2; exit 2 ;; esac
mkdir -p "$build/logs"
for t in $targets; do
  if [ "$parallel" -eq 1 ]; then
    run_target "$t" >"$build/logs/$t.report" 2>&1 || true
    sed '$d' "$build/logs/$t.report"
  else
    while [ "$(jobs -rp | wc -l)" -ge "$parallel" ]; do wait -n || true; done
    run_target "$t" >"$build/logs/$t.report" 2>&1 &
  fi
done
wait
status=0
summary=()
for t in $targets; do
  [ "$parallel" -eq 1 ] || sed '$d' "$build/logs/$t.report"
  line=$(tail -n 1 "$build/logs/$t.report")
  case "$line" in "summary: $t: ok"*) ;; *) status=1 ;; esac
  summary+=("${line#summary: }")
done

echo "== summary"
printf '   %s\n' "${summary[@]}"
exit "$status"
