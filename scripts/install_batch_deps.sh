#!/usr/bin/env bash
# Installs what tools/batch/vio_batch needs: Debian's python3-venv and chromium (the report's
# screenshot check), and a Python venv in .venv/batch (ignored by git) with the versions pinned in
# tools/batch/requirements.txt (Snakemake, its Slurm executor plugin, matplotlib, numpy, PyYAML and
# their dependencies). Debian 12's system pip refuses installs, hence the venv. Idempotent: does
# nothing when the venv already holds the pinned versions. Needs root (or sudo) for the Debian part.
set -euo pipefail
cd "$(dirname "$0")/.."
venv=.venv/batch
requirements=tools/batch/requirements.txt

scripts/install_debian_packages.sh python3-venv chromium

scripts/make_pinned_venv.sh "$venv" "$requirements"
echo "install_batch_deps: $venv ready ($("$venv/bin/snakemake" --version | head -n 1) Snakemake)"
