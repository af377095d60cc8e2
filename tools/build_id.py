#!/usr/bin/env python3
"""The native core's build identifier: a hash of its sources.

    build_id.py --native native --header build/.../depict_build_id.h

CMake runs it on every build of depict_native._core and compiles the result
in as ``__build_id__``; tools/stage_addon.py and tools/package_extension.py
record it in the add-on (NATIVE_BUILD_FILE) from the same sources, and
addon/depict/native.py refuses a module whose identifier differs: a module
not rebuilt after the sources changed, or an older install left on the path.
The header is rewritten only when the identifier changes.
"""

import argparse
import hashlib
from pathlib import Path

# What the module is built from, under native/.
SOURCES = ("include", "src", "python", "CMakeLists.txt")
NATIVE_BUILD_FILE = "native_build.txt"


def compute(native):
    """16 hex digits of a SHA-256 over the paths and bytes of the native sources."""
    native = Path(native)
    digest = hashlib.sha256()
    for top in SOURCES:
        path = native / top
        files = [path] if path.is_file() else sorted(p for p in path.rglob("*") if p.is_file())
        for file in files:
            if "__pycache__" in file.parts or file.suffix == ".pyc":
                continue
            digest.update(file.relative_to(native).as_posix().encode() + b"\0")
            digest.update(file.read_bytes() + b"\0")
    return digest.hexdigest()[:16]


def write_header(native, header):
    text = f'#define DEPICT_BUILD_ID "{compute(native)}"\n'
    header = Path(header)
    if not header.is_file() or header.read_text() != text:
        header.parent.mkdir(parents=True, exist_ok=True)
        header.write_text(text)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--native", required=True, help="the native/ folder of the sources")
    parser.add_argument("--header", required=True, help="the C header to write")
    args = parser.parse_args()
    write_header(args.native, args.header)


if __name__ == "__main__":
    main()
