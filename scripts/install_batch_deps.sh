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

# The stamp holds the requirements the venv was made from; a changed pin rebuilds it.
stamp=$venv/requirements.installed
if [ -x "$venv/bin/python" ] && cmp -s "$requirements" "$stamp"; then
  echo "install_batch_deps: $venv up to date"
  exit 0
fi
rm -rf "$venv"
python3 -m venv "$venv"
"$venv/bin/pip" install --quiet --disable-pip-version-check --no-deps -r "$requirements"
"$venv/bin/pip" check
cp "$requirements" "$stamp"
echo "install_batch_deps: $venv ready ($("$venv/bin/snakemake" --version | head -n 1) Snakemake)"
