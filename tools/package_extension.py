#!/usr/bin/env python3
"""Build Depict's Blender 4.2+ extension package: the native wheel plus the add-on.

    package_extension.py --build-dir build [--output build/dist/depict-0.1.0.zip]
                         [--native-from build/python/depict_native]

1. builds the native wheel into <build-dir>/wheels:
   - by default with scikit-build-core through pip (no dependencies, no
     build isolation: the venv has the build requirements), reusing
     <build-dir>/wheel-build between runs; this compiles the native core
     once more;
   - with --native-from, by packing the module the CMake build already
     made (the same sources, compiler and flags) into a wheel of the same
     name and layout, in well under a second; CTest does this;
2. checks that the wheel's file name is the one blender_manifest.toml lists;
3. copies addon/depict (without _vendor/ and caches) and the wheel into
   <build-dir>/extension/depict/wheels/;
4. builds and validates the zip with Blender's own extension tool
   (bl_pkg/cli/blender_ext.py, shipped inside the bpy module).

Run it with the project venv's Python (.venv/bin/python), which has bpy.
"""

import argparse
import base64
import hashlib
import importlib.util
import shutil
import subprocess
import sys
import sysconfig
import tomllib
import zipfile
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


def pack_wheel(build_dir, native):
    """A wheel of the already built package folder ``native`` (depict_native/)."""
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    name, version = project["name"].replace("-", "_"), project["version"]
    python = "cp{}{}".format(*sys.version_info[:2])
    platform = sysconfig.get_platform().replace("-", "_").replace(".", "_")
    tag = f"{python}-{python}-{platform}"
    dist_info = f"{name}-{version}.dist-info"
    files = {}
    for path in sorted(Path(native).rglob("*")):
        if path.is_file() and "__pycache__" not in path.parts and path.suffix not in (".cpp", ".h"):
            files[f"depict_native/{path.relative_to(native).as_posix()}"] = path.read_bytes()
    if not any(key.startswith("depict_native/_core") for key in files):
        sys.exit(f"package_extension: no built _core module in {native}")
    requires = "".join(f"Requires-Dist: {d}\n" for d in project.get("dependencies", []))
    files[f"{dist_info}/METADATA"] = (
        f"Metadata-Version: 2.1\nName: {project['name']}\nVersion: {version}\n"
        f"Summary: {project['description']}\nRequires-Python: {project['requires-python']}\n{requires}"
    ).encode()
    files[f"{dist_info}/WHEEL"] = (
        f"Wheel-Version: 1.0\nGenerator: depict package_extension.py\n"
        f"Root-Is-Purelib: false\nTag: {tag}\n"
    ).encode()
    record = []
    for key, data in files.items():
        digest = base64.urlsafe_b64encode(hashlib.sha256(data).digest()).rstrip(b"=").decode()
        record.append(f"{key},sha256={digest},{len(data)}")
    record.append(f"{dist_info}/RECORD,,")
    files[f"{dist_info}/RECORD"] = ("\n".join(record) + "\n").encode()

    wheels = build_dir / "wheels"
    shutil.rmtree(wheels, ignore_errors=True)
    wheels.mkdir(parents=True)
    wheel = wheels / f"{name}-{version}-{tag}.whl"
    with zipfile.ZipFile(wheel, "w", zipfile.ZIP_DEFLATED) as archive:
        for key, data in files.items():
            info = zipfile.ZipInfo(key, date_time=(2020, 1, 1, 0, 0, 0))
            info.external_attr = (0o755 if key.endswith(".so") else 0o644) << 16
            info.compress_type = zipfile.ZIP_DEFLATED
            archive.writestr(info, data)
    print(f"package_extension: packed {native} into {wheel.name}")
    return wheel


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--build-dir", required=True, type=Path)
    parser.add_argument("--output", type=Path, help="the zip to write (default <build-dir>/dist/depict-<version>.zip)")
    parser.add_argument("--native-from", type=Path,
                        help="pack this already built depict_native folder instead of building with pip")
    args = parser.parse_args()
    build_dir = args.build_dir.resolve()

    manifest = tomllib.loads((ADDON / "blender_manifest.toml").read_text())
    output = (args.output or build_dir / "dist" / f"depict-{manifest['version']}.zip").resolve()

    wheel = pack_wheel(build_dir, args.native_from) if args.native_from else build_wheel(build_dir)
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
