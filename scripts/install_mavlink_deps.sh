#!/usr/bin/env bash
# Installs what vio_mavlink needs at build and test time: Debian's python3-venv and a Python venv
# in .venv/mavlink (ignored by git) with the versions pinned in tools/mavlink/requirements.txt
# (pymavlink, whose mavgen generates the MAVLink C headers into the build tree, and its
# dependencies). Without it CMake skips vio_mavlink and its tests. Idempotent: does nothing when
# the venv already holds the pinned versions. Needs root (or sudo) for the Debian part.
set -euo pipefail
cd "$(dirname "$0")/.."
venv=.venv/mavlink
requirements=tools/mavlink/requirements.txt

scripts/install_debian_packages.sh python3-venv

scripts/make_pinned_venv.sh "$venv" "$requirements"
echo "install_mavlink_deps: $venv ready (pymavlink $("$venv/bin/python" -c 'import importlib.metadata as m; print(m.version("pymavlink"))'))"
