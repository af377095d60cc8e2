# SPDX-License-Identifier: GPL-3.0-or-later
"""The touch system's buttons: devices (depict.touch_refresh_devices)."""

from . import devices

classes = (*devices.classes,)
