#!/usr/bin/env bash
# Runs a command with a fresh, empty Blender user profile, then deletes it.
#
#   run_clean_profile.sh <command> [arguments...]
#
# BLENDER_USER_RESOURCES points at a new empty folder (no preferences, no
# add-ons, no extensions); BLENDER_USER_SCRIPTS and the other per-folder
# overrides are unset so that nothing but the package under test is found.
set -euo pipefail
profile="$(mktemp -d -t depict_clean_profile.XXXXXX)"
trap 'rm -rf "$profile"' EXIT
unset BLENDER_USER_SCRIPTS BLENDER_USER_CONFIG BLENDER_USER_DATAFILES BLENDER_USER_EXTENSIONS
# Debian's Blender finds its Python prefix through the first python3.11 on PATH.
PATH="/usr/bin:$PATH" BLENDER_USER_RESOURCES="$profile" "$@"
