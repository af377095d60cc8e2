# SPDX-License-Identifier: GPL-3.0-or-later
"""depict.touch_refresh_devices: scan /dev/input again (the preferences' and the Texture panel's button)."""

import bpy

from .. import devices


class DEPICT_OT_touch_refresh_devices(bpy.types.Operator):
    """Scan /dev/input again for multi-touch devices"""

    bl_idname = "depict.touch_refresh_devices"
    bl_label = "Refresh Touch Devices"
    bl_options = {'REGISTER', 'INTERNAL'}

    def execute(self, context):
        result = devices.scan()
        found = devices.usable(result)
        if found:
            self.report({'INFO'}, f"{len(found)} touch device(s): " + ", ".join(d["path"] for d in found))
        else:
            self.report({'WARNING'}, result["message"])
        return {'FINISHED'}


classes = (DEPICT_OT_touch_refresh_devices,)
