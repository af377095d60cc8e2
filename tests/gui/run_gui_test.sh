#!/usr/bin/env bash
# Runs one GUI test script in a fresh Blender window under Xvfb.
#
#   run_gui_test.sh <blender> <user scripts dir> <screenshot dir> <test script>
#
# Each run gets its own empty BLENDER_USER_RESOURCES (no preferences, no
# add-ons but the staged ones, nothing saved back), the staged add-on as
# BLENDER_USER_SCRIPTS, and its own X display (xvfb-run -a). Blender ignores
# real input (--enable-event-simulate); the script drives it and exits with
# its verdict, which this script passes on.
set -euo pipefail
if (($# != 4)); then
  echo "usage: $0 <blender> <user scripts dir> <screenshot dir> <test script>" >&2
  exit 2
fi
blender="$1" scripts="$2" out="$3" script="$4"
[[ -d "$scripts/addons/depict" ]] || { echo "no staged add-on in $scripts/addons/depict" >&2; exit 2; }

resources="$(mktemp -d -t depict_gui_resources.XXXXXX)"
trap 'rm -rf "$resources"' EXIT
mkdir -p "$out"

# Debian's Blender finds its Python prefix through the first python3.11 on
# PATH; keep that the system one (with Debian's NumPy), not a pyenv/venv one.
PATH="/usr/bin:$PATH" BLENDER_USER_RESOURCES="$resources" BLENDER_USER_SCRIPTS="$scripts" \
  xvfb-run -a -s "-screen 0 1280x800x24" \
  "$blender" --factory-startup --enable-event-simulate --python-exit-code 1 \
  --python "$script" -- --out "$out"
