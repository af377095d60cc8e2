# SPDX-License-Identifier: GPL-3.0-or-later
"""The touch section of the add-on preferences and the touch line of the
Texture panel: device picker, mapping, status, and the Touch Texture buttons."""

from ..utils.ui import draw_message, draw_wrapped
from . import devices


REFRESH = "depict.touch_refresh_devices"  # operators/devices.py


def _status_icon(text):
    return 'CHECKMARK' if text.startswith(("Ready", "In use")) else 'ERROR'


def draw_preferences(layout, prefs):
    """The Touch box of the preferences (prefs: DepictPreferences)."""
    box = layout.box()
    box.label(text="Multi-Touch", icon='HAND')
    row = box.row(align=True)
    row.prop(prefs, "touch_device", text="Device")
    row.operator(REFRESH, text="", icon='FILE_REFRESH')
    column = box.column()
    column.prop(prefs, "touch_screen_mapping", text="Touchscreen")
    sub = column.row()
    sub.enabled = getattr(prefs, "touch_screen_mapping", 'SCREEN') == 'SCREEN'  # draw() may get a stand-in
    sub.prop(prefs, "touch_screen_size", text="Screen Size")
    column.prop(prefs, "touchpad_mapping", text="Touchpad")
    draw_status(box)
    scan = devices.scanned()
    if scan is not None:
        for d in scan["devices"]:
            line = devices.describe(d) if d["status"] == 'ok' else d["message"]
            box.label(text=f"{d['path']}: {line}", icon='CHECKMARK' if d["status"] == 'ok' else 'ERROR')


def draw_status(layout):
    text = devices.status()
    if _status_icon(text) == 'CHECKMARK':
        layout.label(text=text, icon='CHECKMARK')
    else:
        draw_message(layout, text, icon='INFO')


def draw_panel(layout, context):
    """The Texture panel's touch line: the session button and the device status."""
    column = layout.column(align=True)
    row = column.row(align=True)
    row.operator("depict.touch_texture", text="Touch", icon='HAND').mode = 'AUTO'
    row.operator("depict.touch_texture", text="Blend", icon='BRUSH_DATA').mode = 'BLEND'
    row.operator(REFRESH, text="", icon='FILE_REFRESH')
    text = devices.status()
    if _status_icon(text) == 'CHECKMARK':
        draw_wrapped(column, context, text, icon='CHECKMARK')
    else:
        draw_message(column, text, icon='INFO')
