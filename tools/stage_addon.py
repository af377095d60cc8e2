#!/usr/bin/env python3
"""Stage the Depict add-on for Blender from the source tree and a built native module.

    stage_addon.py --source addon/depict --native build/python/depict_native \
                   --output build/addon/depict [--user-scripts build/blender_user/scripts]

Writes --output as a complete legacy add-on: a copy of the sources with the
native package vendored in _vendor/depict_native/ (native.py imports it from
there first) and the build identifier of the native sources
(tools/build_id.py), which the vendored module must carry. With --user-scripts, also makes <dir>/addons/depict a symlink
to the staged add-on, so BLENDER_USER_SCRIPTS=<dir> loads it.

Called by the CMake target depict_addon; tools/main_job.sh copies the result
into Blender's user add-on folder.
"""

import argparse
import os
import shutil
import sys
from pathlib import Path

import build_id

IGNORE = shutil.ignore_patterns("__pycache__", "*.pyc", "_vendor")
NATIVE_SOURCES = Path(__file__).resolve().parent.parent / "native"


def stage(source, native, output):
    source, native, output = Path(source), Path(native), Path(output)
    if not (source / "__init__.py").is_file():
        sys.exit(f"stage_addon: {source} is not the add-on package")
    if not (native / "__init__.py").is_file() or not list(native.glob("_core*.so")):
        sys.exit(f"stage_addon: no built native module in {native} (build target _core first)")
    # Replace the whole folder so files deleted from the sources disappear too.
    tmp = output.with_name(output.name + ".tmp")
    shutil.rmtree(tmp, ignore_errors=True)
    shutil.copytree(source, tmp, ignore=IGNORE)
    vendor = tmp / "_vendor"
    vendor.mkdir()
    (vendor / "__init__.py").write_text(
        "# Native modules vendored by tools/stage_addon.py; not in the sources.\n"
    )
    shutil.copytree(native, vendor / "depict_native", ignore=IGNORE)
    (tmp / build_id.NATIVE_BUILD_FILE).write_text(build_id.compute(NATIVE_SOURCES) + "\n")
    shutil.rmtree(output, ignore_errors=True)
    tmp.rename(output)


def link_user_scripts(output, user_scripts):
    addons = Path(user_scripts) / "addons"
    addons.mkdir(parents=True, exist_ok=True)
    link = addons / Path(output).name
    if link.is_symlink() or link.is_file():
        link.unlink()
    elif link.is_dir():
        shutil.rmtree(link)
    link.symlink_to(os.path.relpath(Path(output).resolve(), addons.resolve()), target_is_directory=True)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--source", required=True, help="addon/depict in the sources")
    parser.add_argument("--native", required=True, help="the built depict_native package folder")
    parser.add_argument("--output", required=True, help="where to write the staged add-on")
    parser.add_argument("--user-scripts", help="a BLENDER_USER_SCRIPTS folder to link it into")
    parser.add_argument("--stamp", help="file to touch when done (for build systems)")
    args = parser.parse_args()
    stage(args.source, args.native, args.output)
    if args.user_scripts:
        link_user_scripts(args.output, args.user_scripts)
    if args.stamp:
        Path(args.stamp).touch()


if __name__ == "__main__":
    main()
