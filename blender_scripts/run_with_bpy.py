"""Run a blender_scripts/ script under PyPI's bpy module (Blender 4.2+ as a Python module), with a
fresh temporary user folder, so the extension it installs leaves the real configuration alone.

    DEPICT_EXTENSION_ZIP=build/dist/depict-0.1.0.zip .venv-bpy/5.3/bin/python \\
        blender_scripts/run_with_bpy.py blender_scripts/bench_large_mesh.py -- --pins 10

The script sees the arguments after "--" as under `blender --python`; bench_support.ensure_addon
installs and enables the extension package DEPICT_EXTENSION_ZIP names.
"""

import os
import runpy
import shutil
import sys
import tempfile

if len(sys.argv) < 2:
    sys.exit(__doc__)
script = sys.argv[1]
user = tempfile.mkdtemp(prefix="depict-bpy-user-")
os.environ["BLENDER_USER_RESOURCES"] = user
os.environ["BLENDER_USER_SCRIPTS"] = os.path.join(user, "scripts")
sys.argv = [script] + sys.argv[2:]
import bpy  # noqa: E402,F401  (after the environment: bpy reads it on import)

try:
    runpy.run_path(script, run_name="__main__")
finally:
    shutil.rmtree(user, ignore_errors=True)
