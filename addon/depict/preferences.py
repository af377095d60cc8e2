# SPDX-License-Identifier: GPL-3.0-or-later
"""Add-on preferences: native core status and options shared by the tools."""

from types import SimpleNamespace

import bpy

from . import native
from .interface import draw_native_status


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

    def draw(self, context):
        layout = self.layout
        if native.available():
            module = native.load()
            layout.label(
                text=f"Native core {module.__version__} loaded from {module.__file__}",
                icon='CHECKMARK',
            )
        else:
            draw_native_status(layout)
        layout.prop(self, "color_percentile")
        layout.prop(self, "report_timings")


def get(context):
    """This add-on's preferences, or their defaults when it was enabled without a
    preferences entry (``addon_utils.enable(..., default_set=False)``)."""
    addon = context.preferences.addons.get(__package__)
    if addon is not None and addon.preferences is not None:
        return addon.preferences
    return SimpleNamespace(**{
        name: prop.keywords["default"] for name, prop in DepictPreferences.__annotations__.items()
    })
