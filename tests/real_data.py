"""Real meshes that no one here made, taken from a Debian package at test time.

The meshes come from libcgal-demo's data.tar.gz (scans and sculpts: a human,
a bunny, an elephant, a head); tools/install_deps.sh installs the package and
nothing of it is committed.
Extracted files are cached under DEPICT_TEST_CACHE (default: the system's
temporary folder), so each is read from the archive once per machine.

Usable from every test Python: pytest in the build's venv, Blender 3.4's own
Python and the bpy venvs (standard library + NumPy only).
"""

import os
import tarfile
import tempfile
from pathlib import Path

import numpy as np

CGAL_DATA = Path("/usr/share/doc/libcgal-dev/data.tar.gz")

# Name -> (member in data.tar.gz, vertices, triangles): the counts are checked
# on load, so a changed package fails loudly rather than testing another mesh.
CGAL_MESHES = {
    "human": ("data/meshes/man.off", 17495, 34986),
    "bunny": ("data/meshes/bunny00.off", 37706, 75408),
    "elephant": ("data/meshes/elephant.off", 2775, 5558),
    "head": ("data/meshes/head.off", 1487, 2918),
    "cow": ("data/meshes/cow.off", 2904, 5804),
    "mannequin": ("data/meshes/mannequin-devil.off", 12977, 25888),
}


class MissingRealData(RuntimeError):
    """The Debian package that carries a real input is not installed."""


def _cache_dir():
    root = Path(os.environ.get("DEPICT_TEST_CACHE", tempfile.gettempdir())) / "depict-real-data"
    root.mkdir(parents=True, exist_ok=True)
    return root


def available():
    """True when the real meshes can be loaded on this machine."""
    return CGAL_DATA.is_file()


def _extract(member):
    target = _cache_dir() / Path(member).name
    if target.is_file():
        return target
    if not CGAL_DATA.is_file():
        raise MissingRealData(f"{CGAL_DATA} is missing: run tools/install_deps.sh (Debian package libcgal-demo)")
    with tarfile.open(CGAL_DATA) as archive:
        source = archive.extractfile(member)
        if source is None:
            raise MissingRealData(f"{member} is not a file in {CGAL_DATA}")
        partial = target.with_suffix(f".{os.getpid()}.part")
        partial.write_bytes(source.read())
        partial.replace(target)
    return target


def read_off(path):
    """Vertices (n, 3) float64 and triangles (m, 3) int32 of an OFF file.

    Polygons with more than three corners are fanned into triangles."""
    tokens = []
    for line in Path(path).read_text().splitlines():
        line = line.split("#", 1)[0].strip()
        if line:
            tokens.extend(line.split())
    if not tokens or not tokens[0].endswith("OFF"):
        raise ValueError(f"{path} is not an OFF file")
    n_vertices, n_faces = int(tokens[1]), int(tokens[2])
    at = 4
    vertices = np.array(tokens[at:at + 3 * n_vertices], dtype=np.float64).reshape(n_vertices, 3)
    at += 3 * n_vertices
    triangles = []
    for _ in range(n_faces):
        corners = int(tokens[at])
        face = [int(t) for t in tokens[at + 1:at + 1 + corners]]
        at += 1 + corners
        triangles.extend((face[0], face[k], face[k + 1]) for k in range(1, corners - 1))
    return vertices, np.array(triangles, dtype=np.int32).reshape(-1, 3)


def mesh(name):
    """(vertices, triangles) of one of CGAL_MESHES, e.g. mesh("human")."""
    member, n_vertices, n_triangles = CGAL_MESHES[name]
    vertices, triangles = read_off(_extract(member))
    if vertices.shape[0] != n_vertices or triangles.shape[0] != n_triangles:
        raise MissingRealData(
            f"{member}: {vertices.shape[0]} vertices and {triangles.shape[0]} triangles, "
            f"expected {n_vertices} and {n_triangles}")
    return vertices, triangles

