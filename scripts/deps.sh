#!/usr/bin/env bash
# The one list of Debian packages dhik needs to build, test, benchmark and fuzz.
# Used by the README's two commands and by .ci/run. Run as root on Debian 12.
set -euo pipefail
packages=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev libyaml-cpp-dev libcli11-dev nlohmann-json3-dev libfmt-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  liborocos-kdl-dev
  libtinyxml2-dev
  clang-14 libclang-rt-14-dev clang-format
  librsvg2-bin chromium  # the README's pictures (rsvg-convert); the browser tests of dhik view
  time  # bench/bench_batch.py measures peak RSS with /usr/bin/time
  time  # bench/bench_batch.py: peak RSS by /usr/bin/time
  python3-dev python3-numpy python3-pytest pybind11-dev python3-dask python3-distributed python3-pykdl
)
# Node.js and npm bundle dhik view's page (esbuild, three.js) and drive the browser tests; Debian's
# only where the commands are missing, so that a Node.js installed otherwise is left alone.
command -v node >/dev/null || packages+=(nodejs)
command -v npm >/dev/null || packages+=(npm)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# web/node_modules from the committed lock file, when it is missing or older than the lock file.
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
if [ ! -f "$root/web/node_modules/.package-lock.json" ] ||
   [ "$root/web/package-lock.json" -nt "$root/web/node_modules/.package-lock.json" ]; then
  npm ci --prefix "$root/web" --no-audit --no-fund
fi
