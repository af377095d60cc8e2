# SPDX-License-Identifier: GPL-3.0-or-later
"""Add-on preferences: native core status, options shared by the tools, and
the multi-touch device and its mapping (touch/)."""

from types import SimpleNamespace

import bpy

from . import native
from .utils.ui import draw_native_status
from .touch import api as touch
from .touch import panel as touch_panel


class DepictPreferences(bpy.types.AddonPreferences):
    # The package name: "depict" as a legacy add-on, "bl_ext.<repo>.depict"
    # as an extension.
    bl_idname = __package__

    color_percentile: bpy.props.FloatProperty(
        name="Colour Range Percentile",
        description=(
            "Analysis colours saturate at this percentile of the absolute values, "
            "so a few extreme vertices do not wash out the rest"
        ),
        default=80.0,
        min=50.0,
        max=100.0,
        subtype='PERCENTAGE',
    )
    report_timings: bpy.props.BoolProperty(
        name="Report Timings",
        description="Add the time spent in the native core to operator reports",
        default=False,
    )

    touch_device: bpy.props.EnumProperty(
        name="Touch Device",
        description="The multi-touch device the Touch Texture session reads (Refresh scans /dev/input again)",
        items=touch.device_items,
    )
    touch_screen_mapping: bpy.props.EnumProperty(
        name="Touchscreen Mapping",
        description="Where a touchscreen's surface is on the screen",
        items=(
            (touch.SCREEN, "Whole Screen",
             "The touchscreen is the monitor: the Blender window's position on it places the fingers"),
            (touch.WINDOW, "Blender Window",
             "The touchscreen covers exactly the Blender window (a full-screen window)"),
        ),
        default=touch.SCREEN,
    )
    touch_screen_size: bpy.props.IntVectorProperty(
        name="Screen Size",
        description="The monitor's size in pixels under the touchscreen (0, 0: the window fills it)",
        size=2,
        default=(0, 0),
        min=0,
        subtype='NONE',
    )
    touchpad_mapping: bpy.props.EnumProperty(
        name="Touchpad Mapping",
        description="How a touchpad maps onto the 3D viewport region under the mouse (absolute)",
        items=(
            (touch.STRETCH, "Whole Region", "The pad's rectangle onto the region's rectangle"),
            (touch.ASPECT, "Keep Proportions",
             "The pad keeps its proportions, centred in the region (needs the pad's size in mm)"),
        ),
        default=touch.STRETCH,
    )

    def draw(self, context):
        layout = self.layout
        if native.available():
            module = native.load()
            layout.label(
                text=f"Native core {module.__version__} (build {getattr(module, '__build_id__', '?')}) "
                     f"loaded from {module.__file__}",
                icon='CHECKMARK',
            )
        else:
            draw_native_status(layout)
        layout.prop(self, "color_percentile")
        layout.prop(self, "report_timings")
        touch_panel.draw_preferences(layout, self)


def get(context):
    """This add-on's preferences, or their defaults when it was enabled without a
    preferences entry (``addon_utils.enable(..., default_set=False)``)."""
    addon = context.preferences.addons.get(__package__)
    if addon is not None and addon.preferences is not None:
        return addon.preferences
    defaults = {name: prop.keywords.get("default") for name, prop in DepictPreferences.__annotations__.items()}
    defaults["touch_device"] = touch.AUTO_DEVICE  # items from a callback: no static default
    return SimpleNamespace(**defaults)
