#!/usr/bin/env bash
# Configures the Release tree build/ as every script needs it: the project
# venv's Python, and the native module built once more for the CPython of
# each bpy venv (tools/install_deps.sh) that differs from it, so that the
# packages carry one wheel per Blender Python.
#
#   tools/configure_build.sh [extra cmake arguments...]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
python="$root/.venv/bin/python"

cpython() { "$1" -c 'import sys; print("%d.%d" % sys.version_info[:2])'; }
extra_pythons=() seen=" $(cpython "$python") "
for interpreter in "$root"/.venv-bpy/*/bin/python; do
  [[ -x "$interpreter" ]] || continue
  version="$(cpython "$interpreter")"
  [[ "$seen" == *" $version "* ]] && continue
  seen+="$version " extra_pythons+=("$interpreter")
done
extra="$(IFS=';'; echo "${extra_pythons[*]}")"

cmake -S "$root" -B "$root/build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DPython_EXECUTABLE="$python" \
  -DDEPICT_EXTRA_PYTHONS="$extra" "$@"
