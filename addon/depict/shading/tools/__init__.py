# SPDX-License-Identifier: GPL-3.0-or-later
"""The shading system's interactive tools in the 3D viewport (thesis ch. 2 §2.4).

  brush      depict.shading_draw: the modal brush (mouse or pen), live preview, its overlay
  workspace  the Shading Stroke toolbar tool
"""

from . import brush, workspace

classes = (*brush.classes,)


def register():
    """Register the toolbar tool (after ``classes``)."""
    workspace.register()


def unregister():
    """Undo ``register()`` (before ``classes`` are unregistered)."""
    workspace.unregister()
