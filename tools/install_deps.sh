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
if ! cmp -s "$root/tools/requirements-dev.txt" "$stamp"; then
  "$venv/bin/python" -m pip install -q --upgrade pip
  "$venv/bin/python" -m pip install -q -r "$root/tools/requirements-dev.txt"
  cp "$root/tools/requirements-dev.txt" "$stamp"
fi
echo "install_deps: ok"
