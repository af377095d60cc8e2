#!/usr/bin/env python3
"""Build Depict's legacy add-on zip for Blender 3.x: the add-on with its native module.

    package_legacy_addon.py --staged build/addon/depict [--output build/dist/depict-0.1.0-legacy-linux_x86_64.zip]

Zips the staged add-on (tools/stage_addon.py: the sources plus the built
native module in _vendor/depict_native) as a top-level ``depict/`` folder,
which is what Blender's Preferences > Add-ons > Install expects. The
extension manifest stays out: Blender 4.2+ installs the extension zip
(tools/package_extension.py) instead. The native module is built for this
platform and for the Python that built it (Blender 3.4 to 4.x: 3.10/3.11),
so the file name carries the platform and the module's Python tag.
"""

import argparse
import sys
import sysconfig
import tomllib
import zipfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
LEFT_OUT = ("blender_manifest.toml",)


def native_python_tag(staged):
    modules = sorted((staged / "_vendor" / "depict_native").glob("_core.cpython-*.so"))
    if len(modules) != 1:
        sys.exit(f"package_legacy_addon: expected one built _core module in {staged}/_vendor/depict_native, "
                 f"found {[m.name for m in modules]} (run the depict_addon build target)")
    return "cp" + modules[0].name.split("cpython-")[1].split("-")[0]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--staged", required=True, type=Path, help="the staged add-on folder (build/addon/depict)")
    parser.add_argument("--output", type=Path, help="the zip to write")
    args = parser.parse_args()
    staged = args.staged.resolve()
    if not (staged / "__init__.py").is_file():
        sys.exit(f"package_legacy_addon: {staged} is not a staged add-on")
    version = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["version"]
    platform = sysconfig.get_platform().replace("-", "_").replace(".", "_")
    tag = native_python_tag(staged)
    output = (args.output or staged.parent.parent / "dist" / f"depict-{version}-legacy-{tag}-{platform}.zip").resolve()
    output.parent.mkdir(parents=True, exist_ok=True)
    output.unlink(missing_ok=True)
    count = 0
    with zipfile.ZipFile(output, "w", zipfile.ZIP_DEFLATED) as archive:
        for path in sorted(staged.rglob("*")):
            relative = path.relative_to(staged)
            if path.is_dir() or "__pycache__" in relative.parts or path.suffix == ".pyc":
                continue
            if relative.as_posix() in LEFT_OUT:
                continue
            archive.write(path, (Path("depict") / relative).as_posix())
            count += 1
    print(f"package_legacy_addon: wrote {output} ({count} files, native module {tag}-{platform})")


if __name__ == "__main__":
    main()
