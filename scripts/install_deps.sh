#!/usr/bin/env bash
# Installs the build and test dependencies from Debian packages. Idempotent: does nothing when
# everything is present. Needs root (or sudo).
set -euo pipefail

packages=(build-essential cmake ninja-build pkg-config
          libceres-dev libeigen3-dev libopencv-dev libgflags-dev libgoogle-glog-dev
          libyaml-cpp-dev libgtest-dev libgmock-dev python3)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install_deps: all ${#packages[@]} packages present"
  exit 0
fi

sudo_cmd=()
[ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
echo "install_deps: installing ${missing[*]}"
"${sudo_cmd[@]}" apt-get update -q
DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
