"""Depict's native geometry core (C++), exposed through pybind11.

Arrays go in and out as NumPy: vertices float64 (n, 3), faces int32 (m, 3).
"""
from ._core import *  # noqa: F401,F403
from ._core import __build_id__, __version__  # noqa: F401
