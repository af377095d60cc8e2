"""blender_scripts/off_format.py: the bundled sample reads as a valid closed mesh."""

import importlib.util
from pathlib import Path

import numpy as np
import pytest

SCRIPTS = Path(__file__).resolve().parents[2] / "blender_scripts"


@pytest.fixture(scope="module")
def off_format():
    spec = importlib.util.spec_from_file_location("off_format", SCRIPTS / "off_format.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_bundled_elephant(off_format):
    V, F = off_format.read_off(SCRIPTS / "data" / "elephant.off")
    assert V.shape == (2775, 3) and V.dtype == np.float64 and V.flags.c_contiguous
    assert F.shape == (5558, 3) and F.dtype == np.int32 and F.flags.c_contiguous
    assert F.min() == 0 and F.max() == 2774
    # Closed and consistently oriented: every directed edge appears once, reversed once.
    edges = np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]])
    assert np.unique(edges, axis=0).shape[0] == edges.shape[0]
    assert set(map(tuple, edges)) == set(map(tuple, edges[:, ::-1]))


def test_comments_and_header_on_its_own_line(off_format, tmp_path):
    path = tmp_path / "tri.off"
    path.write_text("OFF\n# a comment\n3 1 0\n0 0 0\n1 0 0  # trailing\n0 1 0\n3 0 1 2\n")
    V, F = off_format.read_off(path)
    assert V.tolist() == [[0, 0, 0], [1, 0, 0], [0, 1, 0]]
    assert F.tolist() == [[0, 1, 2]]


def test_rejects_other_formats(off_format, tmp_path):
    (tmp_path / "quad.off").write_text("OFF\n4 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n")
    with pytest.raises(ValueError, match="only triangle"):
        off_format.read_off(tmp_path / "quad.off")
    (tmp_path / "x.obj").write_text("v 0 0 0\n")
    with pytest.raises(ValueError, match="not an OFF file"):
        off_format.read_off(tmp_path / "x.obj")
