"""Self-contained wheels of the native core, for the Depict packages.

A built ``depict_native`` folder (the CMake build's build/python*/depict_native)
becomes a wheel in three steps:

1. ``pack_wheel``: the folder as a wheel named for the module's CPython
   (cp311, cp313, ...), with the licences of every library it links that a
   user's Linux does not have (Debian's copyright files, found through dpkg)
   in ``depict_native/licenses/``;
2. ``repair``: auditwheel grafts those libraries into the wheel
   (``depict_native.libs/``, hashed names, RPATH set with patchelf) and names
   it with the oldest manylinux tag that every file in it satisfies;
3. ``show``: what auditwheel says of the repaired wheel (platform tag and
   libraries still external, which must be the manylinux allow-list only).

Used by package_extension.py (one wheel per Blender Python) and
package_legacy_addon.py (the same files vendored in the add-on).
"""

import base64
import hashlib
import os
import re
import shutil
import subprocess
import sys
import tomllib
import zipfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
# The add-on's own licence (GPL-3.0-or-later), shipped as LICENSE in both packages.
GPL_TEXT = Path("/usr/share/common-licenses/GPL-3")

# The newest glibc a wheel may need: RHEL/Rocky/Alma 9's (README, "Installing Depict").
NEWEST_GLIBC = (2, 34)

# The manylinux allow-list (PEP 600): libraries every Linux has. Anything
# else the module needs travels in the wheel.
SYSTEM_LIBRARIES = re.compile(
    r"^(linux-vdso|ld-linux[-\w]*|libc|libm|libdl|librt|libpthread|libstdc\+\+|libgcc_s|libutil|libresolv)"
    r"\.so(\.\d+)*$")


def run(*command, capture=False):
    print("native_wheels:", " ".join(str(c) for c in command), flush=True)
    # auditwheel finds patchelf (PyPI's, beside it in the venv) on PATH.
    path = os.pathsep.join([str(Path(sys.executable).parent), os.environ.get("PATH", "")])
    result = subprocess.run([str(c) for c in command], check=True, text=True,
                            stdout=subprocess.PIPE if capture else None, env={**os.environ, "PATH": path})
    return result.stdout


def core_module(native):
    """The one built _core module in a depict_native folder."""
    modules = sorted(Path(native).glob("_core.cpython-*.so"))
    if len(modules) != 1:
        sys.exit(f"native_wheels: expected one built _core module in {native}, found {[m.name for m in modules]}")
    return modules[0]


def python_tag(module):
    """cp311 for _core.cpython-311-x86_64-linux-gnu.so."""
    return "cp" + Path(module).name.split("cpython-")[1].split("-")[0]


def linked_libraries(module):
    """{file name: resolved path} of every shared library the module loads
    (ldd: the whole dependency tree) that is not on the allow-list; empty
    for a file that is no dynamic ELF object (a script)."""
    result = subprocess.run(["ldd", str(module)], capture_output=True, text=True)
    if result.returncode != 0:
        if "not a dynamic executable" in result.stdout + result.stderr:
            return {}
        sys.exit(f"native_wheels: ldd {module} failed: {result.stderr.strip()}")
    libraries = {}
    for line in result.stdout.splitlines():
        match = re.match(r"\s*(\S+) => (/\S+)", line)
        if match and not SYSTEM_LIBRARIES.match(match.group(1)):
            libraries[match.group(1)] = Path(match.group(2)).resolve()
        elif "not found" in line:
            sys.exit(f"native_wheels: {module} needs a library that is not installed: {line.strip()}")
    return libraries


def debian_package(path):
    """The Debian package that installed the file at `path`; dpkg may know it
    under /lib rather than /usr/lib (merged /usr)."""
    for candidate in dict.fromkeys((str(path), str(path).replace("/usr/lib/", "/lib/", 1))):
        result = subprocess.run(["dpkg", "-S", candidate], capture_output=True, text=True)
        if result.returncode == 0:
            return result.stdout.split(":")[0].strip()
    sys.exit(f"native_wheels: no Debian package owns {path}; its licence cannot be bundled")


def licence_files(module):
    """{archive name: bytes}: each bundled library's Debian copyright file
    and an index of library, package and licence file."""
    files, index = {}, []
    for name, path in sorted(linked_libraries(module).items()):
        package = debian_package(path)
        copyright_file = Path("/usr/share/doc") / package / "copyright"
        if not copyright_file.is_file():
            sys.exit(f"native_wheels: {package} (for {name}) has no {copyright_file}")
        files[f"depict_native/licenses/{package}.copyright"] = copyright_file.read_bytes()
        index.append(f"{name}\t{package}\tlicenses/{package}.copyright")
    files["depict_native/licenses/README"] = (
        "Depict's native core is GPL-3.0-or-later. Its wheel bundles these shared\n"
        "libraries (depict_native.libs/, renamed by auditwheel), built by Debian;\n"
        "each package's copyright file states its licence.\n\n"
        "library\tDebian package\tcopyright file\n" + "\n".join(index) + "\n"
    ).encode()
    return files


def write_wheel(wheel, files):
    with zipfile.ZipFile(wheel, "w", zipfile.ZIP_DEFLATED) as archive:
        for key, data in files.items():
            info = zipfile.ZipInfo(key, date_time=(2020, 1, 1, 0, 0, 0))
            info.external_attr = (0o755 if key.endswith(".so") else 0o644) << 16
            info.compress_type = zipfile.ZIP_DEFLATED
            archive.writestr(info, data)


def pack_wheel(native, wheels):
    """A linux_x86_64 wheel of the built package folder ``native`` in ``wheels``."""
    native = Path(native)
    module = core_module(native)
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    name, version = project["name"].replace("-", "_"), project["version"]
    python = python_tag(module)
    tag = f"{python}-{python}-linux_x86_64"
    dist_info = f"{name}-{version}.dist-info"
    files = {}
    for path in sorted(native.rglob("*")):
        if path.is_file() and "__pycache__" not in path.parts and path.suffix not in (".cpp", ".h", ".pyc"):
            files[f"depict_native/{path.relative_to(native).as_posix()}"] = path.read_bytes()
    files.update(licence_files(module))
    requires = "".join(f"Requires-Dist: {d}\n" for d in project.get("dependencies", []))
    files[f"{dist_info}/METADATA"] = (
        f"Metadata-Version: 2.1\nName: {project['name']}\nVersion: {version}\n"
        f"Summary: {project['description']}\nLicense: {project['license']['text']}\n"
        f"Requires-Python: {project['requires-python']}\n{requires}"
    ).encode()
    files[f"{dist_info}/WHEEL"] = (
        f"Wheel-Version: 1.0\nGenerator: depict tools/native_wheels.py\n"
        f"Root-Is-Purelib: false\nTag: {tag}\n"
    ).encode()
    record = []
    for key, data in files.items():
        digest = base64.urlsafe_b64encode(hashlib.sha256(data).digest()).rstrip(b"=").decode()
        record.append(f"{key},sha256={digest},{len(data)}")
    record.append(f"{dist_info}/RECORD,,")
    files[f"{dist_info}/RECORD"] = ("\n".join(record) + "\n").encode()

    wheels = Path(wheels)
    wheels.mkdir(parents=True, exist_ok=True)
    wheel = wheels / f"{name}-{version}-{tag}.whl"
    write_wheel(wheel, files)
    print(f"native_wheels: packed {native} into {wheel.name}")
    return wheel


def repair(wheel, wheels):
    """The wheel with its libraries grafted in, tagged manylinux, in ``wheels``."""
    wheels = Path(wheels)
    before = set(wheels.glob("*.whl")) if wheels.is_dir() else set()
    run(sys.executable, "-m", "auditwheel", "repair", "--wheel-dir", wheels, wheel)
    made = sorted(set(wheels.glob("*.whl")) - before)
    if len(made) != 1:
        sys.exit(f"native_wheels: auditwheel made {made} from {wheel}")
    repaired = made[0]
    glibc = re.search(r"manylinux_(\d+)_(\d+)_", repaired.name)
    if glibc is None or tuple(map(int, glibc.groups())) > NEWEST_GLIBC:
        sys.exit(f"native_wheels: {repaired.name} needs a glibc newer than {'.'.join(map(str, NEWEST_GLIBC))}, "
                 f"the oldest the README promises:\n{show(repaired)}")
    print(f"native_wheels: {repaired.name}, {repaired.stat().st_size / 2**20:.1f} MiB")
    return repaired


def show(wheel):
    """auditwheel's report on ``wheel`` (platform tag, external libraries)."""
    return run(sys.executable, "-m", "auditwheel", "show", wheel, capture=True)


def self_contained_wheels(natives, wheels):
    """Pack and repair one wheel per built depict_native folder; returns the
    repaired wheels (in ``wheels``), one per CPython."""
    tags = [python_tag(core_module(n)) for n in natives]
    if len(set(tags)) != len(tags):
        sys.exit(f"native_wheels: two modules for the same CPython among {natives}")
    wheels = Path(wheels)
    shutil.rmtree(wheels, ignore_errors=True)
    raw = wheels / "linux"
    repaired = [repair(pack_wheel(native, raw), wheels) for native in natives]
    shutil.rmtree(raw)
    return repaired
