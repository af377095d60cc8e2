# SPDX-License-Identifier: GPL-3.0-or-later
"""The texture system's interactive tools in the 3D viewport (thesis ch. 1 §1.3).

Registered by the add-on as a system of its own (after ``texture``, whose
properties and API they use).
"""

classes = ()


def register():
    """Register the workspace tools and keymaps (after ``classes``)."""


def unregister():
    """Undo ``register()`` (before ``classes`` are unregistered)."""
