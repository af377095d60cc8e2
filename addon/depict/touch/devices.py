# SPDX-License-Identifier: GPL-3.0-or-later
"""Touch devices as the preferences and the operator see them: the last
scan of /dev/input (native ``touch.scan_devices``), the device to open, and
one status line for the panel and the preferences.

The scan opens every event node, so it runs on demand (Refresh, or when a
touch session starts), not on every redraw.
"""

from .. import native

INPUT_DIRECTORY = "/dev/input"
AUTO = 'AUTO'
NO_TOUCH_MODULE = ("Depict's native core is older than this add-on: it has no multi-touch module "
                   "(depict_native.touch); rebuild it with 'cmake --build build'. The mouse keeps working.")

_scan = None          # {"devices": [...], "message": str} of the last scan
_items = []           # EnumProperty items; Blender needs the strings kept alive
_status = ""          # the running or last touch session's state, for display


def scan(directory=INPUT_DIRECTORY):
    """Scan now; returns the scan dict (devices, message). Without the native
    core: no devices and its problem as the message."""
    global _scan
    core = native.load()
    if core is None:
        _scan = {"devices": [], "message": native.problem() or "The native core is not loaded"}
    elif not hasattr(core, "touch"):
        _scan = {"devices": [], "message": NO_TOUCH_MODULE}
    else:
        _scan = core.touch.scan_devices(directory)
    return _scan


def last_scan():
    """The last scan, scanning now if there was none."""
    return _scan if _scan is not None else scan()


def scanned():
    """The last scan, or None (no scan on a redraw)."""
    return _scan


def usable(scan_result=None):
    """Devices that opened (status 'ok'), touchscreens first."""
    devices = [d for d in (scan_result or last_scan())["devices"] if d["status"] == 'ok']
    return sorted(devices, key=lambda d: (not d.get("direct", False), d["path"]))


def choose(preference, scan_result=None):
    """(device dict, None) for the preference (AUTO or a path), or (None, why not)."""
    result = scan_result or last_scan()
    devices = usable(result)
    if preference in (None, "", AUTO):
        if devices:
            return devices[0], None
        return None, result["message"] or "No multi-touch device found; the mouse keeps working."
    for d in result["devices"]:
        if d["path"] == preference:
            if d["status"] == 'ok':
                return d, None
            return None, d["message"]
    return None, (f"The touch device {preference} is not connected (auto-detect finds: "
                  f"{', '.join(d['path'] for d in devices) or 'nothing'}); the mouse keeps working.")


def describe(device):
    kind = "touchscreen" if device.get("direct") else "touchpad"
    extras = [f"{device['slots']} fingers"]
    if device.get("pressure") is not None:
        extras.append("pressure")
    return f"{device.get('name', '?')} ({kind}, {', '.join(extras)})"


def enum_items(_self=None, _context=None):
    """Items of the device picker: Auto-detect, then every usable device of the last scan."""
    items = [(AUTO, "Auto-detect", "The first touchscreen found, else the first touchpad", 'AUTOMERGE_ON', 0)]
    for n, d in enumerate(usable(_scan or {"devices": []}), start=1):
        items.append((d["path"], f"{d['path']}: {d.get('name', '?')}", describe(d), 'NONE', n))
    _items[:] = items
    return _items


def set_status(text):
    global _status
    _status = text


def status():
    """One line: the session's state, else what the last scan found."""
    if _status:
        return _status
    result = _scan
    if result is None:
        return "Not scanned yet (Refresh)"
    devices = usable(result)
    if devices:
        return f"Ready: {describe(devices[0])} at {devices[0]['path']}"
    return result["message"]


def forget():
    """Drop the scan (unregister)."""
    global _scan, _status
    _scan = None
    _status = ""
    _items.clear()
