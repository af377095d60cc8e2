#!/usr/bin/env python3
"""Build Depict's legacy add-on zip for Blender 3.x: the add-on with its self-contained native module.

    package_legacy_addon.py --staged build/addon/depict [--output build/dist/depict-0.1.0-legacy-cp311-manylinux_2_36_x86_64.zip]

Zips the staged add-on (tools/stage_addon.py: the sources plus the built
native module in _vendor/depict_native) as a top-level ``depict/`` folder,
which is what Blender's Preferences > Add-ons > Install expects. The native
module goes in as the self-contained wheel of tools/native_wheels.py
unpacked into _vendor/ (depict_native/ with depict_native.libs/ beside it,
which its RPATH names), so it loads on a Linux without the build's
libraries. The extension manifest stays out: Blender 4.2+ installs the
extension zip (tools/package_extension.py) instead. The module is built for
the Python that built it (Debian's Blender 3.4: 3.11), so the file name
carries its Python and platform tags.
"""

import argparse
import sys
import tempfile
import tomllib
import zipfile
from pathlib import Path

import native_wheels

ROOT = Path(__file__).resolve().parent.parent
LEFT_OUT = ("blender_manifest.toml",)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--staged", required=True, type=Path, help="the staged add-on folder (build/addon/depict)")
    parser.add_argument("--output", type=Path, help="the zip to write")
    args = parser.parse_args()
    staged = args.staged.resolve()
    if not (staged / "__init__.py").is_file():
        sys.exit(f"package_legacy_addon: {staged} is not a staged add-on")
    version = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["version"]

    with tempfile.TemporaryDirectory(prefix="depict_legacy_") as scratch:
        wheel, = native_wheels.self_contained_wheels([staged / "_vendor" / "depict_native"], Path(scratch))
        tags = wheel.name.removesuffix(".whl").split("-")
        python, platform = tags[2], tags[4]
        output = (args.output or staged.parent.parent / "dist"
                  / f"depict-{version}-legacy-{python}-{platform}.zip").resolve()
        output.parent.mkdir(parents=True, exist_ok=True)
        output.unlink(missing_ok=True)
        count = 0
        with zipfile.ZipFile(output, "w", zipfile.ZIP_DEFLATED) as archive, zipfile.ZipFile(wheel) as native:
            for path in sorted(staged.rglob("*")):
                relative = path.relative_to(staged)
                if path.is_dir() or "__pycache__" in relative.parts or path.suffix == ".pyc":
                    continue
                if relative.as_posix() in LEFT_OUT or relative.parts[:2] == ("_vendor", "depict_native"):
                    continue
                archive.write(path, (Path("depict") / relative).as_posix())
                count += 1
            archive.write(native_wheels.GPL_TEXT, "depict/LICENSE")
            for member in native.infolist():  # the dist-info's WHEEL names the module's tags
                if member.is_dir() or (".dist-info/" in member.filename and not member.filename.endswith("/WHEEL")):
                    continue
                info = zipfile.ZipInfo(f"depict/_vendor/{member.filename}", date_time=member.date_time)
                info.external_attr = member.external_attr
                info.compress_type = zipfile.ZIP_DEFLATED
                archive.writestr(info, native.read(member))
                count += 1
    print(f"package_legacy_addon: wrote {output} ({count + 1} files, native module {python}-{platform}, "
          f"{output.stat().st_size / 2**20:.1f} MiB)")


if __name__ == "__main__":
    main()
