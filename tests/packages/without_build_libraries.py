#!/usr/bin/env python3
"""Run a command where the libraries the development build links cannot be loaded.

    without_build_libraries.py --modules build/python/depict_native [build/python-cp313/depict_native ...] \
        [--host BINARY ...] -- command [arguments...]

A user's Linux has none of the shared libraries Depict's build links from
Debian's development packages (CHOLMOD, METIS, OpenBLAS, OpenMesh, libgomp,
libevdev, ...). This makes one: in a private mount namespace
(``unshare --mount``, as root or in a user namespace) it bind-mounts
/dev/null over the file of every library that the given modules load and
that is not on the manylinux allow-list, so a package that still needs one
of them fails to import. Libraries that a --host (the program the command
runs and the modules it loads first, default the command itself) loads
stay, and are listed: Debian's Blender binary links OpenBLAS and libgomp
itself, bpy 4.2's module libgomp.

Before the command runs, it checks that the hiding works: the development
module of the first folder (built for this script's Python) must now fail
to import.
Exits with the command's exit code.
"""

import argparse
import os
import shutil
import subprocess
import sys
from pathlib import Path

INSIDE = "DEPICT_WITHOUT_BUILD_LIBRARIES"
sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "tools"))
from native_wheels import linked_libraries  # noqa: E402  (the packages' own list of what travels)


def arguments():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--modules", nargs="+", required=True, type=Path,
                        help="the development build's depict_native folders whose libraries to hide")
    parser.add_argument("--host", type=Path, action="append", default=[],
                        help="a program or module whose own libraries stay (repeatable)")
    parser.add_argument("command", nargs=argparse.REMAINDER)
    args = parser.parse_args()
    if args.command[:1] == ["--"]:
        args.command = args.command[1:]
    if not args.command:
        parser.error("no command to run")
    return args


def enter_namespace():
    """Re-run this script in a private mount namespace."""
    unshare = shutil.which("unshare")
    if unshare is None:
        sys.exit("without_build_libraries: needs unshare (util-linux)")
    options = ["--mount"] if os.geteuid() == 0 else ["--map-root-user", "--mount"]
    os.environ[INSIDE] = "1"
    os.execv(unshare, [unshare, *options, sys.executable, *sys.argv])


def hide(libraries):
    for name, path in sorted(libraries.items()):
        subprocess.run(["mount", "--bind", "/dev/null", str(path)], check=True)
        print(f"without_build_libraries: hidden {name} ({path})", flush=True)


def check_hidden(folder):
    """The development module must no longer import."""
    probe = subprocess.run(
        [sys.executable, "-c", "import sys; sys.path.insert(0, sys.argv[1]); import depict_native",
         str(folder.parent)], capture_output=True, text=True)
    if probe.returncode == 0:
        sys.exit(f"without_build_libraries: {folder} still imports: the build's libraries are not hidden")
    reason = (probe.stderr.strip().splitlines() or ["?"])[-1]
    print(f"without_build_libraries: the development module no longer imports ({reason})", flush=True)


def main():
    args = arguments()
    if os.environ.get(INSIDE) != "1":
        enter_namespace()
    folders = [folder.resolve() for folder in args.modules]
    build = {}
    for folder in folders:
        modules = sorted(folder.glob("_core*.so"))
        if not modules:
            sys.exit(f"without_build_libraries: no built module in {folder}")
        for module in modules:
            build.update(linked_libraries(module))
    hosts = args.host or [Path(shutil.which(args.command[0]) or args.command[0])]
    host = {path: binary for binary in hosts for path in linked_libraries(binary.resolve()).values()}
    kept = {name: path for name, path in build.items() if path in host}
    for name, path in sorted(kept.items()):
        print(f"without_build_libraries: kept {name} ({path}): {host[path]} loads it itself", flush=True)
    hide({name: path for name, path in build.items() if name not in kept})
    if not (kept.keys() >= build.keys()):
        check_hidden(folders[0])
    del os.environ[INSIDE]
    sys.stdout.flush()
    os.execvp(args.command[0], args.command)


main()
