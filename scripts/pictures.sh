#!/usr/bin/env bash
# Makes the README's pictures in docs/images from a build (build/, or DHIK_BUILD_DIR):
#   convergence.svg, convergence.png  the paper's figure for Table II-a, row 3 (puma260): the single
#                                     method against the parallel one, from `dhik ik --trace`
#   view.png                          `dhik view` in headless Chromium (tests/browser/view.test.mjs)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${DHIK_BUILD_DIR:-$root/build}"
dhik="$build/dhik"
images="$root/docs/images"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$images"
pose=(-170 100 55 -25 35 10)  # tests/data/paper_cases.tsv, Table II-a, row 3
"$dhik" ik puma260 --pose "${pose[@]}" --solver jacobian --paper-tol 1 --trace "$tmp/single.csv" >/dev/null
"$dhik" ik puma260 --pose "${pose[@]}" --solver parallel --paper-tol 1 --trace "$tmp/parallel.csv" >/dev/null
"$dhik" plot "$tmp/single.csv" "$tmp/parallel.csv" --paper-case II-a 3 -o "$images/convergence.svg"
rsvg-convert "$images/convergence.svg" -o "$images/convergence.png"
DHIK="$dhik" DHIK_SCREENSHOT="$images/view.png" node --test --test-name-pattern="README screenshot" \
  "$root/tests/browser/view.test.mjs" >/dev/null
ls -l "$images"
