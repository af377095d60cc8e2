#!/usr/bin/env bash
# Installs everything Depict's build, tests and main job need. Idempotent:
# a second run only checks. Debian packages via apt, Python packages into
# the project venv .venv (pinned in tools/requirements-dev.txt).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"

debian_packages=(
  blender                      # Blender 3.4 binary for headless + GUI tests
  build-essential cmake ninja-build pkg-config
  libeigen3-dev libopenmesh-dev libsuitesparse-dev libevdev-dev
  libopenblas0-pthread         # optimized BLAS behind CHOLMOD (netlib's is 2-5x slower)
  pybind11-dev                 # headers only; the build prefers PyPI's newer pybind11
  libgtest-dev libgmock-dev libbenchmark-dev
  libcgal-demo                 # real scanned and sculpted meshes for the tests (tests/real_data.py)
  xvfb xauth x11-utils imagemagick
  python3-numpy python3-pytest # Blender 3.4 runs on Debian's python3
  python3-venv python3-dev
)

missing=()
for pkg in "${debian_packages[@]}"; do
  dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || missing+=("$pkg")
done
if ((${#missing[@]})); then
  echo "install_deps: apt installing ${missing[*]}"
  sudo_cmd=""
  [[ $(id -u) -ne 0 ]] && sudo_cmd="sudo"
  export DEBIAN_FRONTEND=noninteractive
  $sudo_cmd apt-get update -qq
  $sudo_cmd apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

python="${DEPICT_PYTHON:-python3}"
venv="$root/.venv"
if [[ ! -x "$venv/bin/python" ]]; then
  echo "install_deps: creating $venv"
  "$python" -m venv "$venv"
fi
stamp="$venv/.depict-requirements"
requirements="$(cat "$root/tools/requirements-dev.txt" "$root/tools/requirements-test.txt")"
if ! cmp -s <(echo "$requirements") "$stamp"; then
  "$venv/bin/python" -m pip install -q --upgrade pip
  "$venv/bin/python" -m pip install -q -r "$root/tools/requirements-dev.txt"
  echo "$requirements" >"$stamp"
fi
# Blender releases tested through PyPI's bpy module, each in its own venv
# .venv-bpy/<release> on the CPython that release embeds: the newest runs
# the whole headless suite, the others install the extension zip and run
# one operation of each system (tests/packages/). The project venv's bpy
# (requirements-dev.txt) is Blender 5.0.
bpy_releases=(
  # release  CPython  bpy (the tests' own tools: requirements-test.txt)
  "4.2       3.11     4.2.23"
  "4.5       3.11     4.5.18"
  "5.3       3.13     5.3.1"
)

# A CPython of the given minor version: on PATH, else one of pyenv's.
find_python() {
  local version="$1" candidate
  for candidate in "$(command -v "python$version" 2>/dev/null)" \
      $(ls -d "${PYENV_ROOT:-$HOME/.pyenv}/versions/$version".*/bin/"python$version" 2>/dev/null | sort -V -r); do
    [[ -n "$candidate" ]] && "$candidate" -c "import sys; sys.exit(sys.version_info[:2] != tuple(map(int, '$version'.split('.'))))" \
      2>/dev/null && { echo "$candidate"; return 0; }
  done
  return 1
}

for entry in "${bpy_releases[@]}"; do
  read -r release cpython bpy_version <<<"$entry"
  release_venv="$root/.venv-bpy/$release"
  release_stamp="$release_venv/.depict-requirements"
  requirements="bpy==$bpy_version $(cat "$root/tools/requirements-test.txt")"
  cmp -s <(echo "$requirements") "$release_stamp" 2>/dev/null && continue
  interpreter="$(find_python "$cpython")" || {
    echo "install_deps: Blender $release needs CPython $cpython (python$cpython on PATH or in pyenv); none found" >&2
    exit 1
  }
  echo "install_deps: Blender $release (bpy, CPython $cpython) into $release_venv"
  rm -rf "$release_venv"
  "$interpreter" -m venv "$release_venv"
  "$release_venv/bin/python" -m pip install -q "bpy==$bpy_version" -r "$root/tools/requirements-test.txt"
  echo "$requirements" >"$release_stamp"
done
echo "install_deps: ok"
