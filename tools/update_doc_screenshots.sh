#!/usr/bin/env bash
# Copies the GUI tests' screenshots over the ones the docs show: every
# docs/images/*.png that a GUI test wrote under the same name.
#
#   tools/update_doc_screenshots.sh [screenshot dir, default build/gui]
#
# Run the GUI tests first (ctest -L gui, or tests/gui/run_gui_test.sh).
# Whole-window screenshots are 1280 x 800 (tests/gui/run_gui_test.sh's
# screen); crops made by a test (the sidebar, the redo popup) keep their size.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
shots="$(realpath -m "${1:-$root/build/gui}")"
copied=0
for image in "$root"/docs/images/*.png; do
  name="$(basename "$image")"
  if [[ -f "$shots/$name" ]]; then
    cp "$shots/$name" "$image"
    copied=$((copied + 1))
  fi
done
echo "update_doc_screenshots: $copied screenshots from $shots"
