#!/usr/bin/env bash
# ThreadSanitizer run of the tests that start threads (ctest label "threaded": the runtime's worker,
# the C API, vio_mavlink's loopback run and the image prefetcher) in ./build-tsan: clang-14, -O1 -g
# with asserts on, -DVIO_SANITIZE=thread on every target of the project (cmake/sanitizers.cmake).
# A data race, lock-order inversion or thread leak that TSan reports fails the test that triggered
# it (halt_on_error). Debian's libraries are not instrumented; suppressions, each with its reason,
# are in test/sanitize/tsan.supp. Extra arguments go to cmake's configure step.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install_mavlink_deps.sh  # vio_mavlink and its loopback test
cmake -S . -B build-tsan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" \
  -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g" -DCMAKE_CXX_COMPILER=clang++-14 -DCMAKE_C_COMPILER=clang-14 \
  -DVIO_SANITIZE=thread "$@"
cmake --build build-tsan --parallel "$(nproc)" --target threaded_subset
export TSAN_OPTIONS="${TSAN_OPTIONS:-halt_on_error=1:second_deadlock_stack=1:suppressions=$PWD/test/sanitize/tsan.supp}"
ctest --test-dir build-tsan -L threaded --output-on-failure --parallel "$(nproc)" --timeout 1200
