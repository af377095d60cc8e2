# SPDX-License-Identifier: GPL-3.0-or-later
"""Where a finger is in Blender: normalized device coordinates -> window
pixels -> the 3D viewport region under the finger (pure Python, no bpy).

Conventions
-----------
* Device: a TouchContact's x, y in [0, 1], (0, 0) at the device's top-left
  corner (evdev y grows downwards).
* Screen and window: Blender's, y upwards. ``window.x``/``window.y`` are
  the window's bottom-left corner on the screen (Blender computes
  posy = screen height - top - height), ``window.width``/``height`` its size,
  all in pixels.
* Region: ``region.x``/``region.y`` are its bottom-left corner in window
  pixels; region pixels (what ``LiveSession.pick`` takes) start there.

Touchscreens (direct devices) cover a monitor: a finger is where it
touches, so the window's position on the screen is part of the mapping.
Touchpads (indirect) have no place on the screen: the whole pad maps
absolutely onto one viewport region, the one under the mouse.
"""

from dataclasses import dataclass

# Touchscreen modes (preferences.touch_screen_mapping)
SCREEN = 'SCREEN'   # the touchscreen is the whole screen; the window sits somewhere on it
WINDOW = 'WINDOW'   # the touchscreen covers exactly the Blender window (a full-screen window)
# Touchpad modes (preferences.touchpad_mapping)
STRETCH = 'STRETCH'  # the pad's rectangle onto the region's rectangle
ASPECT = 'ASPECT'    # the pad keeps its proportions, centred in the region (needs the pad's size)


@dataclass(frozen=True)
class Rect:
    """x, y: bottom-left corner; width, height: size (pixels)."""

    x: float
    y: float
    width: float
    height: float

    def contains(self, point):
        px, py = point
        return self.x <= px < self.x + self.width and self.y <= py < self.y + self.height

    @classmethod
    def of(cls, thing):
        """From anything with x, y, width, height (a wmWindow, a Region)."""
        return cls(float(thing.x), float(thing.y), float(thing.width), float(thing.height))


def device_to_screen(x, y, screen_size):
    """Screen pixels (y up) of a normalized touchscreen point."""
    width, height = screen_size
    return x * width, (1.0 - y) * height


def screen_to_window(point, window):
    return point[0] - window.x, point[1] - window.y


def touchscreen_to_window(x, y, window, screen_size=None, mode=SCREEN):
    """Window pixels of a touchscreen point. ``screen_size`` (w, h) of the
    monitor the touchscreen covers; None or a zero size means the window
    covers it (as does mode WINDOW)."""
    if mode == WINDOW or not screen_size or screen_size[0] <= 0 or screen_size[1] <= 0:
        return x * window.width, (1.0 - y) * window.height
    return screen_to_window(device_to_screen(x, y, screen_size), window)


def region_at(window_point, regions):
    """(index, region-pixel point) of the first region containing a window
    point, or None. ``regions``: Rects in window pixels (the 3D viewports'
    WINDOW regions)."""
    for index, region in enumerate(regions):
        if region.contains(window_point):
            return index, (window_point[0] - region.x, window_point[1] - region.y)
    return None


def touchpad_to_region(x, y, region, mode=STRETCH, pad_size=None):
    """Region pixels of a touchpad point, mapped absolutely onto ``region``
    (Rect or (width, height)). ASPECT keeps the pad's proportions
    (pad_size (w, h) in any unit), fitting it inside the region, centred."""
    width, height = (region.width, region.height) if isinstance(region, Rect) else region
    if mode == ASPECT and pad_size and pad_size[0] > 0 and pad_size[1] > 0:
        scale = min(width / pad_size[0], height / pad_size[1])
        w, h = pad_size[0] * scale, pad_size[1] * scale
        return (width - w) / 2.0 + x * w, (height - h) / 2.0 + (1.0 - y) * h
    return x * width, (1.0 - y) * height


class Mapper:
    """Device point -> (region index, region pixels) for one device and layout.

    direct: touchscreen (True) or touchpad (False). window: Rect of the
    Blender window on the screen. regions: Rects of the candidate viewport
    regions in window pixels. active: index of the region a touchpad maps to
    (the one under the mouse). A touchscreen point outside every region maps
    to None (the finger is on another part of the screen)."""

    def __init__(self, direct, window, regions, active=0, screen_size=None, screen_mode=SCREEN,
                 pad_mode=STRETCH, pad_size=None):
        self.direct = bool(direct)
        self.window = window
        self.regions = list(regions)
        self.active = active
        self.screen_size = screen_size
        self.screen_mode = screen_mode
        self.pad_mode = pad_mode
        self.pad_size = pad_size

    def __call__(self, x, y):
        if self.direct:
            point = touchscreen_to_window(x, y, self.window, self.screen_size, self.screen_mode)
            return region_at(point, self.regions)
        if not 0 <= self.active < len(self.regions):
            return None
        return self.active, touchpad_to_region(x, y, self.regions[self.active], self.pad_mode, self.pad_size)

    def isotropic_size(self):
        """(w, h) that makes normalized device points isotropic in region
        pixels, for TwoFingerPlacement."""
        if self.direct:
            if self.screen_mode == WINDOW or not self.screen_size or min(self.screen_size) <= 0:
                return self.window.width, self.window.height
            return tuple(map(float, self.screen_size))
        region = self.regions[self.active] if 0 <= self.active < len(self.regions) else self.window
        if self.pad_mode == ASPECT and self.pad_size and min(self.pad_size) > 0:
            scale = min(region.width / self.pad_size[0], region.height / self.pad_size[1])
            return self.pad_size[0] * scale, self.pad_size[1] * scale
        return region.width, region.height
