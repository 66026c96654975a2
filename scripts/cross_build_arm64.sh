#!/usr/bin/env bash
# cross_build_arm64.sh [TARGET] : cross-builds the libraries and the test suite for aarch64 into
# ./build-arm64 and runs the tests under qemu-aarch64-static. TARGET (a build target, default all)
# narrows the build, e.g. sanitize_subset; then only the tests it built run (ctest -L sanitize).
# Under qemu a test runs 10-50x slower than natively, so the whole suite takes hours on 2 cores.
# VIO_ARM64_SKIP_NATIVE_S=S leaves out the tests that took S seconds or more in the native build's
# last ctest run (build/Testing/Temporary/CTestCostData.txt; run ctest in build/ first) and names them.
#
# Debian's multiarch route (dpkg --add-architecture arm64; apt-get install libceres-dev:arm64 ...)
# conflicts on bookworm: apt wants to remove the amd64 libopencv-dev, libceres-dev, glog and gflags
# development packages (their headers are not Multi-Arch: same), which would break the native build.
# So the arm64 packages are unpacked, not installed, into a sysroot of their own (mmdebstrap
# --variant=extract, about 1.2 GB; VIO_ARM64_SYSROOT, default /opt/vio-sysroot-arm64), and the
# cross compiler and qemu are pointed at it. Too slow for CI (README, "Sanitizers, fuzzing and the
# ARM cross-build"); ccache is used when installed (CCACHE_DIR / CCACHE_BASEDIR from the caller).
# The gtest executables run through qemu (CMAKE_CROSSCOMPILING_EMULATOR). Not run, by name:
#   - the tests driven by a shell, Python or CMake script that executes our aarch64 programs
#     itself (vio_run_end_to_end, vio_run_determinism, vio_faults_end_to_end, vio_batch_end_to_end,
#     vio_mavlink_loopback, vio_eval_cli_reference_rmse): without binfmt_misc (absent in this
#     container) the host cannot exec an aarch64 ELF, and the scripts do not go through qemu;
#   - install_and_find_package: it builds a native consumer, which does not apply to a cross build.
set -euo pipefail
cd "$(dirname "$0")/.."
target="${1:-all}"
sysroot="${VIO_ARM64_SYSROOT:-/opt/vio-sysroot-arm64}"
scripts/install_debian_packages.sh crossbuild-essential-arm64 qemu-user-static mmdebstrap ninja-build cmake
if [ ! -f "$sysroot/usr/lib/aarch64-linux-gnu/libceres.so" ]; then
  mmdebstrap --variant=extract --architectures=arm64 \
    --include=libc6-dev,libstdc++-12-dev,libceres-dev,libeigen3-dev,libopencv-dev,libgflags-dev,libgoogle-glog-dev,libyaml-cpp-dev,libgtest-dev,libgmock-dev \
    bookworm "$sysroot" "deb http://deb.debian.org/debian bookworm main"
fi
# Unpacked, not installed: no maintainer scripts ran, so make the links update-alternatives would.
lib="$sysroot/usr/lib/aarch64-linux-gnu"
for so in libblas.so.3 libblas.so liblapack.so.3 liblapack.so; do
  [ -e "$lib/$so" ] || ln -sf "atlas/$so" "$lib/$so"
done
# Ceres' exported target names BLAS and LAPACK by absolute paths, which CMake does not re-root
# into CMAKE_SYSROOT: point them into the sysroot (idempotent: a patched path no longer matches).
sed -i "/INTERFACE_LINK_LIBRARIES/s|;/usr/lib/aarch64-linux-gnu/|;$lib/|g" "$lib/cmake/Ceres/CeresTargets.cmake"
launcher=()
if command -v ccache > /dev/null; then
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
fi
cmake -S . -B build-arm64 -G Ninja -DCMAKE_BUILD_TYPE=Release "${launcher[@]}" \
  -DCMAKE_TOOLCHAIN_FILE="$PWD/cmake/toolchain-aarch64-linux-gnu.cmake" -DCMAKE_SYSROOT="$sysroot"
cmake --build build-arm64 --parallel "${VIO_ARM64_JOBS:-$(nproc)}" --target "$target"
labels=()
[ "$target" = all ] || labels=(-L sanitize)
not_under_qemu='^(vio_run_end_to_end|vio_run_determinism|vio_faults_end_to_end|vio_batch_end_to_end|vio_mavlink_loopback|vio_eval_cli_reference_rmse|install_and_find_package)$'
skip_native_s="${VIO_ARM64_SKIP_NATIVE_S:-}"
if [ -n "$skip_native_s" ]; then
  costs=build/Testing/Temporary/CTestCostData.txt
  [ -f "$costs" ] || { echo "cross_build_arm64: VIO_ARM64_SKIP_NATIVE_S needs $costs (run ctest in build/)" >&2; exit 2; }
  slow=$(awk -v s="$skip_native_s" 'NF == 3 && $3 + 0 >= s { print $1 }' "$costs" | sort -u)
  echo "cross_build_arm64: left out, >= ${skip_native_s} s natively ($(echo "$slow" | grep -c .) tests):" $slow
  # ctest -E takes one regex: the script-driven tests and the slow ones, names escaped.
  not_under_qemu="${not_under_qemu%)\$}|$(echo "$slow" | sed 's/[][\.*^$()+?{}|/]/\\&/g' | paste -sd '|'))\$"
fi
start=$(date +%s)
ctest --test-dir build-arm64 "${labels[@]}" -E "$not_under_qemu" --output-on-failure --parallel "$(nproc)" \
  --timeout 1800 || status=$?
echo "cross_build_arm64: ctest under qemu took $(( $(date +%s) - start )) s"
exit "${status:-0}"
