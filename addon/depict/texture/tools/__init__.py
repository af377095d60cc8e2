# SPDX-License-Identifier: GPL-3.0-or-later
"""The texture system's interactive tools in the 3D viewport (thesis ch. 1 §1.3).

Registered by the add-on as a system of its own (after ``texture``, whose
properties and API they use). Modules: motion (pure logic: G/R/S, radius
control, screen brush), operators (the modal operators), workspace (the
toolbar tools, their settings, spare keys, the pin/glue overlay), draw
(gpu drawing). User guide: docs/texture_tools.md.
"""

from . import operators, workspace

classes = (
    workspace.DepictTextureToolSettings,
    *operators.classes,
)


def register():
    """Register the workspace tools and keymaps (after ``classes``)."""
    workspace.register()


def unregister():
    """Undo ``register()`` (before ``classes`` are unregistered)."""
    workspace.unregister()
