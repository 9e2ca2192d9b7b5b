#!/usr/bin/env bash
# Installs the Debian packages (scripts/deps.sh) and builds dhik in Release into build/.
#   scripts/build.sh [extra cmake arguments]
# The Python package is built with Debian's interpreter (DHIK_PYTHON, default /usr/bin/python3): a
# python3 earlier on PATH may lack numpy.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/scripts/deps.sh"
build="${DHIK_BUILD_DIR:-$root/build}"
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DPython3_EXECUTABLE="${DHIK_PYTHON:-/usr/bin/python3}" \
  "$@" >/dev/null
# DHIK_BUILD_TARGETS: build only these targets (CI's ThreadSanitizer step), else everything.
cmake --build "$build" -j "$(nproc)" ${DHIK_BUILD_TARGETS:+--target $DHIK_BUILD_TARGETS}
