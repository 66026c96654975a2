#!/usr/bin/env bash
# fuzz.sh [SECONDS_PER_HARNESS | -runs=N] [LIBFUZZER_FLAG...] : builds the libFuzzer harnesses of test/fuzz in the
# ASan + UBSan build ./build-asan (scripts/configure_sanitize.sh), generates the seed corpora from the
# real files in ../shared/data (scripts/fuzz_seed_corpus.sh, into build-asan/fuzz/corpus; never into
# the repository) and runs each harness once, bounded: by default -runs=2000 each, or for the
# given number of seconds each (-max_total_time); further flags go to every harness (.ci/run:
# -runs=2000 -seed=1, the same inputs on every run). A crash leaves its input in
# build-asan/fuzz/crashes/<harness>/ and fails the script; once fixed, copy it to
# test/fuzz/regressions/<harness>/, where ctest replays it (fuzz_replay_<harness>).
set -euo pipefail
cd "$(dirname "$0")/.."
bound="${1:--runs=2000}"
[[ "$bound" =~ ^[0-9]+$ ]] && bound="-max_total_time=$bound"
shift || true
extra=("$@")  # more libFuzzer flags for every harness, e.g. -seed=1
scripts/configure_sanitize.sh
cmake --build build-asan --parallel "$(nproc)" --target fuzz_harnesses
work=build-asan/fuzz
scripts/fuzz_seed_corpus.sh "$work/corpus"
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1}"
status=0
for h in $(sed -n "s/^set(VIO_FUZZ_HARNESSES \\(.*\\))\$/\\1/p" test/fuzz/CMakeLists.txt); do
  mkdir -p "$work/crashes/$h" "$work/corpus/$h"
  echo "fuzz.sh: $h $bound"
  # -max_len 12288: the longest seed (configs/euroc_mono.yaml) fits; -timeout 10: a slow input is a finding too.
  if ! "build-asan/test/fuzz/${h}_fuzz" "$bound" "${extra[@]}" -max_len=12288 -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
      -artifact_prefix="$work/crashes/$h/" "$work/corpus/$h" "test/fuzz/seeds/$h" \
      > "$work/$h.log" 2>&1; then
    echo "fuzz.sh: $h FAILED (log $work/$h.log, input in $work/crashes/$h/):"
    grep -a -m 20 -E "ERROR|SUMMARY|runtime error|#[0-9]+ 0x" "$work/$h.log" || tail -20 "$work/$h.log"
    status=1
  else
    grep -a -E "^stat::number_of_executed_units|^Done" "$work/$h.log" | tr '\n' ' '; echo
  fi
done
exit $status
