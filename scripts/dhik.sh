#!/usr/bin/env bash
# Builds dhik if needed (Debian packages included) and runs it: scripts/dhik.sh paper
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/scripts/build.sh" >&2
exec "${DHIK_BUILD_DIR:-$root/build}/dhik" "$@"
