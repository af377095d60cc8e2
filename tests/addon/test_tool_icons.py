"""The six tools' toolbar icons: valid Blender tool-icon files, made by
tools/make_tool_icons.py, and none a copy of Blender's own icons."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
ICONS = ROOT / "addon" / "depict" / "icons"
NAMES = ["depict.annotate", "depict.shading", "depict.texture_place",
         "depict.texture_deform", "depict.texture_glue", "depict.texture_blend"]


def triangles(path):
    """(n, 3, 2) corner coordinates and (n, 3, 4) colours of a tool-icon file."""
    data = path.read_bytes()
    assert data[:4] == b"VCO\0", f"{path.name}: not a tool icon"
    body = data[8:]
    assert len(body) % 18 == 0, f"{path.name}: {len(body)} bytes is not a whole number of triangles"
    n = len(body) // 18
    coords = np.frombuffer(body[:6 * n], np.uint8).reshape(n, 3, 2).astype(float)
    colours = np.frombuffer(body[6 * n:], np.uint8).reshape(n, 3, 4)
    return coords, colours


def coverage(coords, size=64):
    """Fraction of a size x size raster covered by the triangles."""
    ys, xs = np.mgrid[0:size, 0:size]
    px, py = (xs + 0.5) * 256 / size, (ys + 0.5) * 256 / size
    covered = np.zeros((size, size), bool)
    for a, b, c in coords:
        d = (b[1] - c[1]) * (a[0] - c[0]) + (c[0] - b[0]) * (a[1] - c[1])
        if abs(d) < 1e-9:
            continue
        l1 = ((b[1] - c[1]) * (px - c[0]) + (c[0] - b[0]) * (py - c[1])) / d
        l2 = ((c[1] - a[1]) * (px - c[0]) + (a[0] - c[0]) * (py - c[1])) / d
        covered |= (l1 >= 0) & (l2 >= 0) & (1 - l1 - l2 >= 0)
    return covered.mean()


@pytest.mark.parametrize("name", NAMES)
def test_icon_is_a_drawn_tool_icon(name):
    coords, colours = triangles(ICONS / f"{name}.dat")
    assert len(coords) >= 20
    assert 0.1 < coverage(coords) < 0.9, "an icon fills part of its square, not none or all of it"
    assert (colours[..., 3] > 0).any()


def test_icons_differ_from_each_other_and_from_blenders():
    ours = {name: (ICONS / f"{name}.dat").read_bytes() for name in NAMES}
    assert len(set(ours.values())) == len(NAMES)
    builtin = list(Path("/usr/share/blender/datafiles/icons").glob("*.dat"))
    if not builtin:
        pytest.skip("Blender's own icons are not installed")
    theirs = {path.read_bytes() for path in builtin}
    assert not theirs & set(ours.values())


def test_generator_makes_the_committed_files(tmp_path):
    subprocess.run([sys.executable, str(ROOT / "tools" / "make_tool_icons.py"), "--output", str(tmp_path)],
                   check=True, capture_output=True)
    for name in NAMES:
        assert (tmp_path / f"{name}.dat").read_bytes() == (ICONS / f"{name}.dat").read_bytes(), name
    assert sorted(p.stem for p in tmp_path.glob("*.dat")) == sorted(NAMES)
