#!/usr/bin/env bash
# make_pinned_venv.sh VENV REQUIREMENTS
# A Python venv at VENV holding exactly the pins of REQUIREMENTS (installed with --no-deps, then
# `pip check`). The stamp VENV/requirements.installed holds the requirements it was made from: an
# unchanged file does nothing, a changed pin rebuilds the venv. Exit status 0 when up to date or made.
set -euo pipefail
venv=$1 requirements=$2
stamp=$venv/requirements.installed
if [ -x "$venv/bin/python" ] && cmp -s "$requirements" "$stamp"; then
  echo "$venv up to date"
  exit 0
fi
rm -rf "$venv"
python3 -m venv "$venv"
"$venv/bin/pip" install --quiet --disable-pip-version-check --no-deps -r "$requirements"
"$venv/bin/pip" check
cp "$requirements" "$stamp"
echo "$venv made from $requirements"
