"""Plain pytest (no bpy) on the add-on's pure modules, loaded straight from their files.

The add-on package itself imports bpy, so these tests load single modules
by path; the modules they test import nothing from the add-on.
"""

import importlib.util
from pathlib import Path

import pytest

ADDON = Path(__file__).resolve().parents[2] / "addon" / "depict"


def load(relative):
    path = ADDON / relative
    spec = importlib.util.spec_from_file_location("depict_pure_" + path.stem, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="session")
def triangles():
    return load("bridge/triangles.py")


@pytest.fixture(scope="session")
def curvature():
    return load("utils/curvature.py")
