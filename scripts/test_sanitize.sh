#!/usr/bin/env bash
# CI's sanitizer step: builds the ctest label "sanitize" (test/CMakeLists.txt, VIO_SANITIZE_SUBSET,
# and the fuzz regression replays) in the ASan + UBSan build (scripts/configure_sanitize.sh) and runs
# it. Any ASan, UBSan or LeakSanitizer report fails the test that triggered it. Extra arguments go to
# cmake's configure step.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/configure_sanitize.sh "$@"
cmake --build build-asan --parallel "$(nproc)" --target sanitize_subset
export ASAN_OPTIONS="${ASAN_OPTIONS:-halt_on_error=1:detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}"
export LSAN_OPTIONS="${LSAN_OPTIONS:-suppressions=$PWD/test/sanitize/lsan.supp}"
# The Monte-Carlo covariance check (10 s in Release) did not finish in 12 min under ASan on a
# loaded machine; it exercises the same preintegration code as the rest of preintegration_test.
ctest --test-dir build-asan -L sanitize -E 'ImuPreintegration.CovarianceMatchesMonteCarlo' --output-on-failure \
  --parallel "$(nproc)" --timeout 900
