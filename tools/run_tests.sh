#!/usr/bin/env bash
# Runs every Depict test: native GoogleTest cases, pytest on the bindings,
# pytest inside Blender 3.4 and inside the newest bpy module, the packages
# installed into every tested Blender on a system without the build's
# libraries, the Xvfb GUI tests, and the native tests once more under
# ASan + UBSan. One CTest run per tree.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"

"$root/tools/install_deps.sh"

jobs="${DEPICT_JOBS:-$(nproc)}"

"$root/tools/configure_build.sh"
cmake --build build -j "$jobs"
cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DDEPICT_SANITIZE=ON -DDEPICT_BUILD_PYTHON=OFF -DDEPICT_BUILD_BENCHMARKS=OFF
cmake --build build-asan -j "$jobs"

status=0
ctest --test-dir build -j "$jobs" --output-on-failure --timeout 600 || status=1
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --test-dir build-asan -j "$jobs" --output-on-failure --timeout 600 || status=1
exit "$status"
