# SPDX-License-Identifier: GPL-3.0-or-later
"""Toolbar tools (bpy.utils.register_tool) that also survive a background start.

When Blender starts in background mode with Depict enabled in the user's
preferences, add-ons register before any key configuration exists, and
register_tool fails on the missing add-on keyconfig. There is no toolbar
then either, so the tools are skipped; the operators they start stay
available to scripts. unregister() only removes what register() added.
"""

import bpy

_registered = []


def can_register():
    wm = bpy.context.window_manager
    return wm is not None and wm.keyconfigs.addon is not None


def register(tool, **options):
    """bpy.utils.register_tool(tool, **options) when there are key configurations; True if it was."""
    if not can_register():
        return False
    bpy.utils.register_tool(tool, **options)
    _registered.append(tool)
    return True


def unregister(tool):
    if tool in _registered:
        _registered.remove(tool)
        bpy.utils.unregister_tool(tool)
