#!/usr/bin/env bash
# Runs clang-tidy with the tree's .clang-tidy over the project's own translation units.
#
#   scripts/clang_tidy.sh [BUILD_DIR] [PATH_REGEX]
#
# BUILD_DIR (default build/) must hold compile_commands.json (the top CMakeLists.txt exports it;
# configure as in README / scripts/build.sh first). PATH_REGEX (default: every source folder of
# the tree) selects translation units by their path relative to the checkout, e.g.
# 'backend/pipeline/|tools/run/'. Headers are reported through the TUs that include them (the
# .clang-tidy HeaderFilterRegex), each finding once. It is slow (Eigen, Ceres, OpenCV in every
# TU): JOBS parallel runs (default 2) at nice 10. Prints the findings and a count per check;
# exit status 1 when there is any finding, 2 on a setup error.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=$(cd "${1:-$root/build}" 2>/dev/null && pwd) || { echo "clang_tidy.sh: no build folder ${1:-build}" >&2; exit 2; }
filter=${2:-'vio_core/|frontend/|initializer/|backend/|tools/|test/'}
jobs=${JOBS:-2}
[[ -f "$build/compile_commands.json" ]] || { echo "clang_tidy.sh: $build/compile_commands.json missing" >&2; exit 2; }
command -v run-clang-tidy > /dev/null || { echo "clang_tidy.sh: run-clang-tidy not found (Debian: clang-tidy)" >&2; exit 2; }

log=$(mktemp "${TMPDIR:-/tmp}/clang_tidy.XXXXXX")
trap 'rm -f "$log"' EXIT
# Only the checkout's sources, never a build folder's generated files. GCC-only warning flags in
# the database are unknown to clang: not a finding.
nice -n 10 run-clang-tidy -quiet -p "$build" -j "$jobs" -extra-arg=-Wno-unknown-warning-option \
  "^$root/($filter).*\.cc$" > "$log" 2>&1 || true

# run-clang-tidy 14 always passes --use-color: strip the escape sequences, or no line would match.
sed -i 's/\x1b\[[0-9;]*m//g' "$log"
# A finding: "path:line:col: warning|error: text [check]", once even when several TUs include it.
findings=$(grep -E '^/[^ ]+:[0-9]+:[0-9]+: (warning|error): .*\[[a-z0-9.,-]+\]$' "$log" | grep -v "^$build/" |
  sed "s|^$root/||" | sort -u || true)
if [[ -z "$findings" ]]; then
  if grep -qE 'error: |Error while processing' "$log"; then
    grep -E 'error: |Error while processing' "$log" | sort -u | head -n 20 >&2
    echo "clang_tidy.sh: clang-tidy failed on some files (above)" >&2
    exit 2
  fi
  echo "clang_tidy.sh: no findings"
  exit 0
fi
echo "$findings"
echo
echo "findings per check:"
echo "$findings" | sed -E 's/.*\[([a-z0-9.,-]+)\]$/\1/' | sort | uniq -c | sort -rn
exit 1
