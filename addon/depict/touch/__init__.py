# SPDX-License-Identifier: GPL-3.0-or-later
"""Multi-touch input for the texture tools (thesis ch. 1 §1.2, §1.3).

Modules:
  api          the Python API: the session's frame source, its viewports and finger mapping
  operators/   depict.touch_refresh_devices
  tools/       depict.touch_texture, the modal touch session, and its overlay
  panel        the preferences' touch section and the Texture panel's touch line
  mapping      device -> window -> viewport region (pure Python)
  gestures     pressure and the radius widget (pure Python)
  devices      device scan and status
  dispatch     touch frames -> texture session calls

No properties on Blender's types: the add-on preferences hold the touch settings.
"""

from . import devices, operators, panel, tools

classes = (
    *operators.classes,
    *tools.classes,
)


def register():
    """Nothing on Blender's types: the preferences hold the touch settings."""


def unregister():
    devices.forget()


def draw_panel(layout, context):
    panel.draw_panel(layout, context)
