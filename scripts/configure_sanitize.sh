#!/usr/bin/env bash
# Configures ./build-asan, the one sanitizer build that scripts/test_sanitize.sh and scripts/fuzz.sh
# share: clang with AddressSanitizer + UndefinedBehaviorSanitizer (-fno-sanitize-recover) and
# libFuzzer's coverage instrumentation on every target (VIO_FUZZ=ON), so that the tests and the
# fuzz harnesses use the same objects. -O1 -g without NDEBUG: Eigen's and our asserts stay on,
# stacks stay readable. Extra arguments go to cmake's configure step.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install_fuzz_deps.sh
cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" \
  -DCMAKE_CXX_COMPILER=clang++-14 -DVIO_SANITIZE=address,undefined -DVIO_FUZZ=ON "$@"
