#!/usr/bin/env bash
# The test command of the README: installs the Debian packages, builds in Release with warnings as
# errors, and runs every test (unit, CLI, examples, find_package consumer) with CTest.
#   scripts/test.sh            # build/ , Release
#   DHIK_BUILD_DIR=build-asan scripts/test.sh -DDHIK_SANITIZE=address,undefined
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/scripts/build.sh" "$@"
build="${DHIK_BUILD_DIR:-$root/build}"
ctest --test-dir "$build" --output-on-failure -j "$(nproc)" ${DHIK_CTEST_ARGS:-}
