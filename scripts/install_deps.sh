#!/usr/bin/env bash
# Installs the build and test dependencies from Debian packages. Idempotent: does nothing when
# everything is present. Needs root (or sudo). clang-format (14 on Debian 12) is for the format_check
# test (scripts/check_format.sh).
set -euo pipefail
"$(dirname "$0")/install_debian_packages.sh" build-essential cmake ninja-build pkg-config \
  libceres-dev libeigen3-dev libopencv-dev libgflags-dev libgoogle-glog-dev \
  libyaml-cpp-dev libgtest-dev libgmock-dev python3 clang-format
