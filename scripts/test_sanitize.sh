#!/usr/bin/env bash
# test_sanitize.sh [--ci] [CMAKE_ARGS...] : builds and runs a ctest label in the ASan + UBSan build
# (scripts/configure_sanitize.sh). Without --ci: ctest -L sanitize, i.e. the labels "sanitize" and
# "sanitize_ci" (VIO_SANITIZE_SUBSET in test/CMakeLists.txt and every fuzz replay; about 140 -O1
# compiles, by hand). With --ci: -L sanitize_ci only (VIO_SANITIZE_CI_SUBSET: core, I/O, JSON and
# trajectory suites and the I/O fuzz replays), the part that fits CI's time (.ci/run). Any ASan, UBSan or LeakSanitizer report fails
# the test that triggered it. Other arguments go to cmake's configure step.
set -euo pipefail
cd "$(dirname "$0")/.."
label=sanitize target=sanitize_subset
if [[ "${1:-}" == --ci ]]; then
  label=sanitize_ci target=sanitize_ci_subset
  shift
fi
scripts/configure_sanitize.sh "$@"
cmake --build build-asan --parallel "$(nproc)" --target "$target"
export ASAN_OPTIONS="${ASAN_OPTIONS:-halt_on_error=1:detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}"
export LSAN_OPTIONS="${LSAN_OPTIONS:-suppressions=$PWD/test/sanitize/lsan.supp}"
# The Monte-Carlo covariance check (10 s in Release) did not finish in 12 min under ASan on a
# loaded machine; it exercises the same preintegration code as the rest of preintegration_test.
ctest --test-dir build-asan -L "$label" -E 'ImuPreintegration.CovarianceMatchesMonteCarlo' --output-on-failure \
  --parallel "$(nproc)" --timeout 900
