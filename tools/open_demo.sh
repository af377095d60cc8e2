#!/usr/bin/env bash
# Opens Blender's window on the main job's scene, with the Depict add-on
# enabled, ready to continue by hand: the annotated drawing, the shaded and
# textured model, every tool's state editable. The file opens in the
# drawing's camera view (left) beside the model framed from the front left
# (right), bones hidden, Shading's light the tutorial's Direction.
#
#   ./tools/open_demo.sh [output folder, default out]
#
# Runs ./tools/main_job.sh first if that folder has no demo scene yet (it
# installs the add-on into Blender's user add-on folder).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
output="$(realpath -m "${1:-$root/out}")"
[[ -f "$output/depict_demo.blend" ]] || "$root/tools/main_job.sh" "$output"
# Debian's Blender finds its Python prefix through the first python3.11 on PATH.
PATH="/usr/bin:$PATH" exec blender "$output/depict_demo.blend"
