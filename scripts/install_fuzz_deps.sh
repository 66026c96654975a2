#!/usr/bin/env bash
# Installs what scripts/fuzz.sh needs besides scripts/install_deps.sh: clang with libFuzzer and the
# sanitizer runtimes (Debian's clang-14 and libclang-rt-14-dev).
set -euo pipefail
"$(dirname "$0")/install_debian_packages.sh" clang-14 libclang-rt-14-dev
