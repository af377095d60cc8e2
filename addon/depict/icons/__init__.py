# SPDX-License-Identifier: GPL-3.0-or-later
"""Depict's toolbar icons: Blender tool-icon files (.dat) beside this module.

`WorkSpaceTool.bl_icon` takes a name of Blender's own icons or a path
without ".dat"; `tool_icon(name)` gives that path for one of ours. The
files are made by tools/make_tool_icons.py.
"""

from pathlib import Path

HERE = Path(__file__).resolve().parent


def tool_icon(name):
    """The bl_icon value of icon `name` (e.g. "depict.shading")."""
    path = HERE / f"{name}.dat"
    if not path.is_file():
        raise FileNotFoundError(f"no tool icon {path}")
    return str(path.with_suffix(""))
