# SPDX-License-Identifier: GPL-3.0-or-later
"""Direct texture placement (thesis ch. 1): textures that slide over the surface."""

classes = ()


def register():
    """Add this system's properties to Blender's types and its tools (after ``classes``)."""


def unregister():
    """Undo ``register()``, in reverse order (before ``classes`` are unregistered)."""


def draw_panel(layout, context):
    layout.label(text="Direct texture placement", icon='TEXTURE')
