#!/usr/bin/env bash
# Checks that every git-tracked C and C++ source (*.cc, *.h, *.c) is formatted as the tree's
# .clang-format asks (clang-format --dry-run -Werror); lists the files that are not.
#
#   scripts/check_format.sh [CHECKOUT]        (default: the checkout holding this script)
#
# The ctest format_check runs it. .clang-format is written for clang-format 14 (Debian 12's;
# scripts/install_deps.sh installs it): other major versions format some constructs differently,
# so with another version, no clang-format, no git or no git checkout it prints "VIO_SKIP: ..."
# (the test's SKIP_REGULAR_EXPRESSION) and exits 0, unless VIO_REQUIRE_CLANG_FORMAT=1 (as .ci/run
# sets), where each of those is an error. VIO_CLANG_FORMAT names the binary to use.
# Exit status: 0 formatted (or skipped), 1 some file is not, 2 a setup error.
set -euo pipefail
root=$(cd "${1:-$(dirname "$0")/..}" && pwd)
expected_major=14

skip() {
  if [[ "${VIO_REQUIRE_CLANG_FORMAT:-}" == "1" ]]; then
    echo "check_format.sh: $1 (VIO_REQUIRE_CLANG_FORMAT=1)" >&2
    exit 2
  fi
  echo "VIO_SKIP: $1"
  exit 0
}

clang_format=${VIO_CLANG_FORMAT:-}
if [[ -z "$clang_format" ]]; then
  for candidate in clang-format-$expected_major clang-format; do
    if command -v "$candidate" > /dev/null; then clang_format=$candidate && break; fi
  done
fi
[[ -n "$clang_format" ]] && command -v "$clang_format" > /dev/null ||
  skip "clang-format not found (Debian: clang-format)"
version=$("$clang_format" --version | sed -nE 's/.*version ([0-9]+)\..*/\1/p')
[[ "$version" == "$expected_major" ]] ||
  skip "$clang_format is version ${version:-unknown}, .clang-format is checked with $expected_major"
command -v git > /dev/null || skip "git not found"
git -C "$root" rev-parse --is-inside-work-tree > /dev/null 2>&1 || skip "$root is not a git checkout"

mapfile -d '' files < <(git -C "$root" ls-files -z -- '*.cc' '*.h' '*.c')
[[ ${#files[@]} -gt 0 ]] || { echo "check_format.sh: no tracked sources in $root" >&2; exit 2; }
log=$(mktemp "${TMPDIR:-/tmp}/check_format.XXXXXX")
trap 'rm -f "$log"' EXIT
# Files deleted in the work tree but still tracked are not a formatting question.
existing=()
for f in "${files[@]}"; do [[ -f "$root/$f" ]] && existing+=("$f"); done
if (cd "$root" && "$clang_format" --dry-run -Werror "${existing[@]}") > "$log" 2>&1; then
  echo "check_format.sh: ${#existing[@]} files formatted as .clang-format asks ($clang_format, version $version)"
  exit 0
fi
cat "$log"
echo
echo "check_format.sh: not formatted (fix with: clang-format -i FILE):"
grep -oE '^[^:]+:[0-9]+:[0-9]+: error:' "$log" | cut -d: -f1 | sort -u | sed 's/^/  /' || true
exit 1
