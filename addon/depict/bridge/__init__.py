# SPDX-License-Identifier: GPL-3.0-or-later
"""Bridge between Blender meshes and the native core's arrays.

``triangles`` is pure NumPy (no bpy); ``mesh`` does the Blender side.
"""

from . import mesh, triangles  # noqa: F401
