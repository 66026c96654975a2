#!/usr/bin/env bash
# generate_mavlink_headers.sh PYTHON OUT_DIR
# Writes the MAVLink 2 C headers of the common dialect into OUT_DIR with pymavlink's mavgen (the
# PYTHON of .venv/mavlink, pinned in tools/mavlink/requirements.txt), from the common.xml that
# pymavlink ships; OUT_DIR/generator.txt records the generator's version.
set -euo pipefail
python=$1 out=$2
rm -rf "$out"
mkdir -p "$out"
xml=$("$python" -c 'import os, pymavlink; print(os.path.join(os.path.dirname(pymavlink.__file__), "dialects", "v20", "common.xml"))')
"$python" -m pymavlink.tools.mavgen --lang=C --wire-protocol=2.0 --output="$out" "$xml" > "$out/mavgen.log"
"$python" -c 'import importlib.metadata as m; print("pymavlink", m.version("pymavlink"), "mavgen --lang=C --wire-protocol=2.0 common.xml")' \
  > "$out/generator.txt"
