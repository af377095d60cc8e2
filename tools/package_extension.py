#!/usr/bin/env python3
"""Build Depict's Blender 4.2+ extension package: the native wheel plus the add-on.

    package_extension.py --build-dir build [--output build/dist/depict-0.1.0.zip]

1. builds the native wheel with scikit-build-core through pip (no
   dependencies, no build isolation: the venv has the build requirements),
   into <build-dir>/wheels, reusing <build-dir>/wheel-build between runs;
2. checks that the wheel's file name is the one blender_manifest.toml lists;
3. copies addon/depict (without _vendor/ and caches) and the wheel into
   <build-dir>/extension/depict/wheels/;
4. builds and validates the zip with Blender's own extension tool
   (bl_pkg/cli/blender_ext.py, shipped inside the bpy module).

Run it with the project venv's Python (.venv/bin/python), which has bpy.
"""

import argparse
import importlib.util
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
ADDON = ROOT / "addon" / "depict"
IGNORE = shutil.ignore_patterns("__pycache__", "*.pyc", "_vendor")


def run(*command):
    print("package_extension:", " ".join(str(c) for c in command), flush=True)
    subprocess.run([str(c) for c in command], check=True)


def blender_ext_tool():
    """Blender's extension command line tool, from the installed bpy module."""
    spec = importlib.util.find_spec("bpy")
    if spec is None or not spec.submodule_search_locations:
        sys.exit("package_extension: the bpy module is not installed in this Python")
    bpy_dir = Path(next(iter(spec.submodule_search_locations)))
    tools = sorted(bpy_dir.glob("*/scripts/addons_core/bl_pkg/cli/blender_ext.py"))
    if not tools:
        sys.exit(f"package_extension: no bl_pkg/cli/blender_ext.py under {bpy_dir}")
    return tools[-1]


def build_wheel(build_dir):
    wheels = build_dir / "wheels"
    shutil.rmtree(wheels, ignore_errors=True)
    run(sys.executable, "-m", "pip", "wheel", ROOT, "--no-deps", "--no-build-isolation",
        "--quiet", "-w", wheels, "-C", f"build-dir={build_dir / 'wheel-build'}")
    built = sorted(wheels.glob("depict_native-*.whl"))
    if len(built) != 1:
        sys.exit(f"package_extension: expected one depict_native wheel in {wheels}, found {built}")
    return built[0]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--build-dir", required=True, type=Path)
    parser.add_argument("--output", type=Path, help="the zip to write (default <build-dir>/dist/depict-<version>.zip)")
    args = parser.parse_args()
    build_dir = args.build_dir.resolve()

    manifest = tomllib.loads((ADDON / "blender_manifest.toml").read_text())
    output = (args.output or build_dir / "dist" / f"depict-{manifest['version']}.zip").resolve()

    wheel = build_wheel(build_dir)
    listed = [Path(w).name for w in manifest["wheels"]]
    if wheel.name not in listed:
        sys.exit(
            f"package_extension: built {wheel.name}, but blender_manifest.toml lists {listed}; "
            "update the manifest's wheels entry"
        )

    source = build_dir / "extension" / "depict"
    shutil.rmtree(source, ignore_errors=True)
    shutil.copytree(ADDON, source, ignore=IGNORE)
    (source / "wheels").mkdir()
    shutil.copy2(wheel, source / "wheels" / wheel.name)

    output.parent.mkdir(parents=True, exist_ok=True)
    output.unlink(missing_ok=True)
    tool = blender_ext_tool()
    run(sys.executable, tool, "build", "--source-dir", source, "--output-filepath", output)
    run(sys.executable, tool, "validate", output)
    print(f"package_extension: wrote {output}")


if __name__ == "__main__":
    main()
