#!/usr/bin/env bash
# The test command of README: installs dependencies (the batch tool's and vio_mavlink's venvs too), builds,
# runs every
# test suite with ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install_deps.sh
scripts/install_batch_deps.sh
scripts/install_mavlink_deps.sh
scripts/build.sh
ctest --test-dir build --output-on-failure --parallel "$(nproc)" --timeout 600
