#!/usr/bin/env bash
# The first README command: install everything, build, install the Depict
# add-on into Blender 3.4's user add-on folder and enable it, then run the
# main job headless on the bundled sample.
#
#   tools/main_job.sh [OUTPUT_DIR]      (default: out/)
#
# Writes OUTPUT_DIR/depict_demo.{blend,glb} and OUTPUT_DIR/depict_demo_*.png.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
output="$(realpath -m "${1:-$root/out}")"

"$root/tools/install_deps.sh"

# Debian's Blender takes its Python prefix from the first python3.11 on
# PATH; keep it on the system Python (with Debian's NumPy) even when a
# pyenv or venv python3.11 comes first.
blender() { PATH="/usr/bin:$PATH" command blender "$@"; }

jobs="${DEPICT_JOBS:-$(nproc)}"
"$root/tools/configure_build.sh"
# The native module and the staged add-on (build/addon/depict) are all the
# main job needs; tests and benchmarks are built by tools/run_tests.sh.
cmake --build build -j "$jobs" --target depict_addon

# Blender's own answer for its user add-on folder (it honours
# BLENDER_USER_SCRIPTS), e.g. ~/.config/blender/3.4/scripts/addons.
addons="$(blender --background --factory-startup --python-expr \
  "import bpy; print('DEPICT_ADDONS=' + bpy.utils.user_resource('SCRIPTS', path='addons', create=True))" \
  2>/dev/null | sed -n 's/^DEPICT_ADDONS=//p')"
[[ -n "$addons" ]] || { echo "main_job: could not ask Blender for its add-on folder" >&2; exit 1; }
echo "main_job: installing the add-on into $addons/depict"
rm -rf "$addons/depict"
cp -rL build/addon/depict "$addons/depict"

# Enable it in the user preferences (loaded, not factory, so other
# preferences are kept) and save them.
blender --background --python-exit-code 1 --python-expr "
import addon_utils, bpy, sys
errors = []
addon_utils.enable('depict', default_set=True, handle_error=errors.append)
if errors or 'depict' not in bpy.context.preferences.addons:
    sys.exit('main_job: enabling the add-on failed: %s' % errors)
import depict
if not depict.native.available():
    sys.exit('main_job: ' + depict.native.problem())
bpy.ops.wm.save_userpref()
print('main_job: add-on enabled, native core', depict.native.load().__version__)
"

blender --background --python-exit-code 1 --python "$root/blender_scripts/main_job.py" -- --output "$output"

echo "main_job: done; outputs in $output:"
ls -l "$output"/depict_demo*
