"""Build Depict's Blender 4.2+ extension package: the add-on and one native wheel per Blender Python.

    package_extension.py --build-dir build [--output build/dist/depict-0.1.0.zip]
                         [--native-from build/python/depict_native build/python-cp313/depict_native]
                         [--pythons .venv/bin/python python3.13]

1. makes the native wheels, one per CPython (3.11 for Blender 4.2-5.0,
   3.13 for 5.1 on):
   - with --native-from, by packing the modules the CMake build already
     made (the same sources, compiler and flags; DEPICT_EXTRA_PYTHONS builds
     the others) in seconds; CTest does this;
   - otherwise with scikit-build-core through ``pip wheel`` in each of
     --pythons (default: this Python), reusing <build-dir>/wheel-build-<tag>
     between runs; this compiles the native core once per Python;
2. makes each wheel self-contained (tools/native_wheels.py: auditwheel
   grafts the libraries a user's Linux does not have, with their licences,
   and tags it manylinux);
3. copies addon/depict (without _vendor/ and caches) and the wheels into
   <build-dir>/extension/depict/wheels/, listing them in its
   blender_manifest.toml (Blender installs the one for its Python), with
   the build identifier of the native sources (tools/build_id.py);
4. builds and validates the zip with Blender's own extension tool
   (bl_pkg/cli/blender_ext.py, shipped inside the bpy module).

Run it with the project venv's Python (.venv/bin/python), which has bpy and auditwheel.
"""

import argparse
import importlib.util
import re
import shutil
import subprocess
import sys
import tomllib
import zipfile
from pathlib import Path

import build_id
import native_wheels

ROOT = Path(__file__).resolve().parent.parent
ADDON = ROOT / "addon" / "depict"
IGNORE = shutil.ignore_patterns("__pycache__", "*.pyc", "_vendor")
# The CPython of every Blender the extension supports: the package carries a wheel for each.
BLENDER_PYTHONS = {"cp311": "Blender 4.2 to 5.0", "cp313": "Blender 5.1 and later"}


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


def build_native(build_dir, python):
    """The depict_native folder scikit-build-core builds for ``python``
    (a wheel through pip, unpacked)."""
    tag = subprocess.run([python, "-c", "import sys; print('cp%d%d' % sys.version_info[:2])"],
                         check=True, capture_output=True, text=True).stdout.strip()
    wheels = build_dir / f"wheel-{tag}"
    shutil.rmtree(wheels, ignore_errors=True)
    run(python, "-m", "pip", "wheel", ROOT, "--no-deps", "--quiet", "-w", wheels,
        "-C", f"build-dir={build_dir / f'wheel-build-{tag}'}")
    built = sorted(wheels.glob("depict_native-*.whl"))
    if len(built) != 1:
        sys.exit(f"package_extension: expected one depict_native wheel in {wheels}, found {built}")
    unpacked = wheels / "unpacked"
    with zipfile.ZipFile(built[0]) as archive:
        archive.extractall(unpacked)
    return unpacked / "depict_native"


def with_wheels(manifest_text, names):
    """The manifest's text with its wheels entry set to ``names``."""
    entry = "wheels = [\n" + "".join(f'  "./wheels/{name}",\n' for name in names) + "]\n"
    text = re.sub(r"(?ms)^wheels = \[.*?\]\n", "", manifest_text)
    platforms = re.search(r"(?m)^platforms = .*\n", text)
    if platforms is None:
        sys.exit("package_extension: blender_manifest.toml has no platforms line")
    return text[:platforms.end()] + entry + text[platforms.end():]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--build-dir", required=True, type=Path)
    parser.add_argument("--output", type=Path, help="the zip to write (default <build-dir>/dist/depict-<version>.zip)")
    parser.add_argument("--native-from", type=Path, nargs="+",
                        help="pack these already built depict_native folders instead of building with pip")
    parser.add_argument("--pythons", nargs="+",
                        help="without --native-from: the interpreters to build a wheel for (default: this one)")
    args = parser.parse_args()
    build_dir = args.build_dir.resolve()

    manifest = tomllib.loads((ADDON / "blender_manifest.toml").read_text())
    output = (args.output or build_dir / "dist" / f"depict-{manifest['version']}.zip").resolve()

    if args.native_from:
        natives = args.native_from
    else:
        natives = [build_native(build_dir, python) for python in args.pythons or [sys.executable]]
    tags = {native_wheels.python_tag(native_wheels.core_module(n)) for n in natives}
    missing = [f"{tag} ({BLENDER_PYTHONS[tag]})" for tag in sorted(BLENDER_PYTHONS.keys() - tags)]
    if missing:
        sys.exit(f"package_extension: no native module for {', '.join(missing)}; build one "
                 "(DEPICT_EXTRA_PYTHONS, see tools/configure_build.sh) and pass it")
    wheels = native_wheels.self_contained_wheels(natives, build_dir / "wheels")

    source = build_dir / "extension" / "depict"
    shutil.rmtree(source, ignore_errors=True)
    shutil.copytree(ADDON, source, ignore=IGNORE)
    shutil.copy2(native_wheels.GPL_TEXT, source / "LICENSE")
    (source / build_id.NATIVE_BUILD_FILE).write_text(build_id.compute(ROOT / "native") + "\n")
    (source / "wheels").mkdir()
    for wheel in wheels:
        shutil.copy2(wheel, source / "wheels" / wheel.name)
    manifest_file = source / "blender_manifest.toml"
    manifest_file.write_text(with_wheels(manifest_file.read_text(), [w.name for w in wheels]))
    tomllib.loads(manifest_file.read_text())  # still TOML

    output.parent.mkdir(parents=True, exist_ok=True)
    output.unlink(missing_ok=True)
    tool = blender_ext_tool()
    run(sys.executable, tool, "build", "--source-dir", source, "--output-filepath", output)
    run(sys.executable, tool, "validate", output)
    print(f"package_extension: wrote {output}")


if __name__ == "__main__":
    main()
