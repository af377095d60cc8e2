# SPDX-License-Identifier: GPL-3.0-or-later
"""The touch system's Python API: where the Touch Texture session takes its frames
and how it maps fingers onto the window's 3D viewports.

    frame_source_factory      None, or callable(context) -> a frame source (tests, recordings)
    open_frame_source(...)    the session's frame source: the factory's, or the chosen device's
    view_regions(window)      the window's 3D viewport regions
    make_mapper(...)          mapping.Mapper for a device on those regions
    device_items, AUTO_DEVICE the preferences' device choices (devices.py)
    SCREEN, WINDOW            where a touchscreen's surface is (mapping.py)
    STRETCH, ASPECT           how a touchpad maps onto a region (mapping.py)

A frame source is an object with start() -> status dict, poll_frames(),
status(), stop() and a ``device`` dict, like depict_native.touch.TouchReader.
Without an event loop, scripts drive dispatch.TouchDispatcher with frames of
their own (docs/touch.md, "Scripting").
"""

from . import devices, mapping
from .devices import AUTO as AUTO_DEVICE
from .devices import enum_items as device_items
from .mapping import ASPECT, SCREEN, STRETCH, WINDOW

# Tests (and replayed recordings) set this to a callable(context) -> frame source.
# None: the device chosen in the preferences.
frame_source_factory = None


def open_frame_source(context, core, prefs):
    """(started source, device dict), or (None, why not): the factory's source if one is set,
    else a native TouchReader on the preferences' device."""
    if frame_source_factory is not None:
        source = frame_source_factory(context)
        device = dict(source.device)
    else:
        devices.scan()
        device, why = devices.choose(prefs.touch_device)
        if device is None:
            return None, why
        source = core.touch.TouchReader(device["path"])
    status = source.start()
    if status["state"] != 'running':
        source.stop()
        return None, status["message"] or f"The touch device did not start ({status['state']})"
    return source, device


def view_regions(window):
    """[(area, region, rv3d)] of the window's 3D viewports (WINDOW regions)."""
    out = []
    for area in window.screen.areas:
        if area.type != 'VIEW_3D':
            continue
        for region in area.regions:
            if region.type == 'WINDOW':
                out.append((area, region, area.spaces.active.region_3d))
    return out


def make_mapper(prefs, device, window, regions, mouse=None):
    """mapping.Mapper for a device dict on ``window`` with its view regions; a touchpad maps onto
    the region under ``mouse`` (window pixels), or the first."""
    rects = [mapping.Rect.of(region) for _area, region, _rv3d in regions]
    active = 0
    if mouse is not None:
        hit = mapping.region_at(mouse, rects)
        active = hit[0] if hit is not None else 0
    size = tuple(prefs.touch_screen_size)
    pad = None
    if device.get("width_mm") and device.get("height_mm"):
        pad = (device["width_mm"], device["height_mm"])
    return mapping.Mapper(device.get("direct", True), mapping.Rect.of(window), rects, active=active,
                          screen_size=size if min(size) > 0 else None, screen_mode=prefs.touch_screen_mapping,
                          pad_mode=prefs.touchpad_mapping, pad_size=pad)
