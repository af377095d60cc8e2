# SPDX-License-Identifier: GPL-3.0-or-later
"""The add-on's drawing API in a real Blender 3.4 window, where the GPU module works.

Run through tests/gui/run_gui_test.sh. The bpy module's background mode
before 5.1 has no GPU, so this is where Blender 3.4 shows that every
built-in shader the add-on asks for exists (tests/blender/blender_api.py:
the names taken for this version, compiled), every Blender name it uses
resolves, and the Shading Edit display's own shader compiles and draws
rho = <n, l> on a sphere offscreen (tests/blender/test_blender_api.py).
"""

import importlib
import os
import sys

import bpy

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(os.path.dirname(HERE), "blender"))
import blender_api  # noqa: E402
from gui_harness import check, enable_addon, phase, run  # noqa: E402
from test_blender_api import check_rho_sphere, draw_rho_sphere  # noqa: E402


def scenario():
    enable_addon()
    addon = importlib.import_module("depict")
    yield 0.2
    phase("Blender names and built-in shaders the add-on uses")
    uses = blender_api.scan(os.path.dirname(addon.__file__))
    check(len(uses) > 300, f"{len(uses)} uses read from the add-on")
    missing = blender_api.missing_names(uses)
    check(not missing, "every Blender name resolves: " + "; ".join(map(str, missing)))
    shaders, how = blender_api.missing_shaders(uses)
    check(how == "compiled", f"shaders checked by compiling them ({how})")
    names = sorted({u.name for u in uses if u.shader})
    check(not shaders, f"every built-in shader compiles ({', '.join(names)}): " + "; ".join(map(str, shaders)))
    phase("the Shading Edit display's shader draws rho = <n, l> on a sphere offscreen")
    check_rho_sphere(draw_rho_sphere(addon))  # raises on a wrong grey


run(scenario(), "blender_api", 120)
