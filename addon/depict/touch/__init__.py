# SPDX-License-Identifier: GPL-3.0-or-later
"""Multi-touch input for the texture tools (thesis ch. 1 §1.2, §1.3).

Modules: mapping and gestures (pure Python), devices (scan and status),
dispatch (touch frames -> texture session calls), operator
(depict.touch_texture, the modal touch session), panel (preferences
section and the Texture panel's touch line).
"""

from . import devices, operator, panel

classes = (
    panel.DEPICT_OT_touch_refresh_devices,
    *operator.classes,
)


def register():
    """Nothing on Blender's types: the preferences hold the touch settings."""


def unregister():
    devices.forget()


def draw_panel(layout, context):
    panel.draw_panel(layout, context)
