"""depict.touch_texture when touch is unavailable (no device, no permission,
device gone), the preferences' touch section, and the whole path through
/dev/uinput where the kernel offers it."""

import fcntl
import importlib
import os
import struct
import time
from types import SimpleNamespace

import bpy
import numpy as np
import pytest

from test_registration import LayoutRecorder
from test_texture_support import layer_state, point_above, textured_grid

PERMISSION = ("Permission denied reading /dev/input/event7. Touch devices belong to the 'input' group: run "
              "`sudo usermod -aG input $USER`, then log out and back in (or reboot). The mouse keeps working "
              "meanwhile.")


def mod(addon, name):
    return importlib.import_module(addon.__name__ + name)


@pytest.fixture
def textured(addon, tmp_path):
    return textured_grid(tmp_path, 12, image_size=(32, 16))


def view3d_override():
    window = bpy.context.window_manager.windows[0]
    area = next(a for a in window.screen.areas if a.type == 'VIEW_3D')
    region = next(r for r in area.regions if r.type == 'WINDOW')
    return bpy.context.temp_override(window=window, screen=window.screen, area=area, region=region)


class RefusingSource:
    """A frame source whose device cannot be opened (like TouchReader.start() on an EACCES node)."""

    device = {"path": "/dev/input/event7", "direct": True, "slots": 10}

    def __init__(self, state, message):
        self.state, self.message, self.stopped = state, message, False

    def start(self):
        return {"state": self.state, "message": self.message}

    def status(self):
        return self.start()

    def poll_frames(self):
        return []

    def stop(self):
        self.stopped = True


@pytest.fixture
def operator_module(addon):
    """The touch API the operator runs on (its frame source hook, viewports and mapping)."""
    api = mod(addon, ".touch.api")
    yield api
    api.frame_source_factory = None
    mod(addon, ".touch.devices").set_status("")


def test_no_input_devices_is_a_warning_and_the_mouse_keeps_working(addon, textured, operator_module):
    devices = mod(addon, ".touch.devices")
    state = layer_state(textured)
    with view3d_override():
        assert bpy.ops.depict.touch_texture('INVOKE_DEFAULT') == {'CANCELLED'}  # a warning: no exception
    if os.path.isdir("/dev/input"):
        pytest.skip("this machine has /dev/input; the no-device message is checked where it has none")
    assert devices.status().startswith("Unavailable: No input devices: cannot list /dev/input")
    assert "mouse keeps working" in devices.status()
    assert layer_state(textured)["token"] == state["token"]
    # The mouse operators work as before.
    a, b = point_above(textured, 0.0, 0.0), point_above(textured, 0.1, 0.05)
    assert bpy.ops.depict.drag_texture(face=a[0], barycentric=a[1], face_to=b[0], barycentric_to=b[1]) == {'FINISHED'}
    # The panel line says why, too.
    recorder = LayoutRecorder()
    addon.touch.draw_panel(recorder, bpy.context)
    assert "cannot list /dev/input" in recorder.text()
    assert ("operator", "depict.touch_texture") in recorder.log


@pytest.mark.parametrize("state, message", [("permission_denied", PERMISSION),
                                            ("not_found", "No input device at /dev/input/event7 (unplugged?).")])
def test_a_device_that_does_not_open_is_reported_with_its_fix(addon, textured, operator_module, state, message):
    devices = mod(addon, ".touch.devices")
    sources = []

    def factory(_context):
        sources.append(RefusingSource(state, message))
        return sources[-1]

    operator_module.frame_source_factory = factory
    with view3d_override():
        assert bpy.ops.depict.touch_texture('INVOKE_DEFAULT') == {'CANCELLED'}
    assert sources and sources[0].stopped
    assert devices.status() == "Unavailable: " + message
    recorder = LayoutRecorder()
    addon.touch.draw_panel(recorder, bpy.context)
    text = recorder.text()
    if state == "permission_denied":
        assert "usermod -aG input" in text


def test_choosing_a_device(addon):
    devices = mod(addon, ".touch.devices")
    pad = {"path": "/dev/input/event3", "status": "ok", "direct": False, "name": "Pad", "slots": 5,
           "pressure": None}
    screen = {"path": "/dev/input/event9", "status": "ok", "direct": True, "name": "Screen", "slots": 10,
              "pressure": {"min": 0, "max": 255}}
    denied = {"path": "/dev/input/event7", "status": "permission_denied", "message": PERMISSION}
    scan = {"devices": [pad, denied, screen], "message": ""}
    assert devices.choose('AUTO', scan) == (screen, None)  # touchscreens first
    assert devices.choose("/dev/input/event3", scan) == (pad, None)
    assert devices.choose("/dev/input/event7", scan) == (None, PERMISSION)
    device, why = devices.choose("/dev/input/event1", scan)
    assert device is None and "not connected" in why and "/dev/input/event9" in why
    assert devices.choose('AUTO', {"devices": [denied], "message": PERMISSION}) == (None, PERMISSION)
    assert devices.describe(screen) == "Screen (touchscreen, 10 fingers, pressure)"


def test_preferences_touch_section(addon, addon_name):
    devices = mod(addon, ".touch.devices")
    prefs = bpy.context.preferences.addons[addon_name].preferences
    assert prefs.touch_device == 'AUTO'
    assert prefs.touch_screen_mapping == 'SCREEN' and prefs.touchpad_mapping == 'STRETCH'
    assert tuple(prefs.touch_screen_size) == (0, 0)
    prefs.touch_screen_mapping = 'WINDOW'
    assert addon.preferences.get(bpy.context).touch_screen_mapping == 'WINDOW'
    prefs.touch_screen_mapping = 'SCREEN'
    assert bpy.ops.depict.touch_refresh_devices() == {'FINISHED'}
    recorder = LayoutRecorder()
    type(prefs).draw(SimpleNamespace(layout=recorder, **{k: getattr(prefs, k) for k in (
        "touch_screen_mapping",)}), bpy.context)
    assert ("prop", "touch_device") in recorder.log and ("prop", "touchpad_mapping") in recorder.log
    assert devices.status() in recorder.text() or devices.status()[:40] in recorder.text()
    # Defaults without a preferences entry (the get() fallback).
    defaults = addon.preferences.DepictPreferences.__annotations__
    assert "touch_device" in defaults


def test_the_operator_maps_fingers_through_the_window_and_its_viewports(addon, operator_module):
    regions = operator_module.view_regions(bpy.context.window_manager.windows[0])
    assert regions, "the factory screen has a 3D viewport"
    _area, region, _rv3d = regions[0]
    # Background mode has no window on a screen (its size is 0): place one, holding the screen's areas.
    areas = bpy.context.window_manager.windows[0].screen.areas
    window = SimpleNamespace(x=150, y=60, width=max(a.x + a.width for a in areas),
                             height=max(a.y + a.height for a in areas))
    # A touchscreen: a monitor larger than the window, the window somewhere on it.
    W, H = window.x + window.width + 100, window.y + window.height + 50
    prefs = SimpleNamespace(touch_screen_size=(W, H), touch_screen_mapping='SCREEN', touchpad_mapping='STRETCH')
    m = operator_module.make_mapper(prefs, {"direct": True}, window, regions)
    sx, sy = window.x + region.x + 10, window.y + region.y + 20  # region pixel (10, 20) on the screen
    index, xy = m(sx / W, 1.0 - sy / H)
    assert index == 0 and xy == pytest.approx((10.0, 20.0), abs=1e-9)
    # Full-window touchscreen (no screen size).
    prefs.touch_screen_size = (0, 0)
    m = operator_module.make_mapper(prefs, {"direct": True}, window, regions)
    index, xy = m((region.x + 10) / window.width, 1.0 - (region.y + 20) / window.height)
    assert index == 0 and xy == pytest.approx((10.0, 20.0), abs=1e-9)
    # A touchpad: absolute onto the viewport under the mouse, keeping its 2:1 shape if asked.
    mouse = (region.x + region.width // 2, region.y + region.height // 2)
    pad = {"direct": False, "width_mm": 100.0, "height_mm": 50.0}
    m = operator_module.make_mapper(prefs, pad, window, regions, mouse)
    assert m(0.5, 0.5) == (0, (region.width / 2, region.height / 2))
    assert m(1.0, 0.0) == (0, (float(region.width), float(region.height)))
    prefs.touchpad_mapping = 'ASPECT'
    m = operator_module.make_mapper(prefs, pad, window, regions, mouse)
    w, h = m.isotropic_size()
    assert w / h == pytest.approx(2.0) and (w == pytest.approx(region.width) or h == pytest.approx(region.height))


# ---------------------------------------------------------------- /dev/uinput, end to end

UI_SET_EVBIT, UI_SET_KEYBIT, UI_SET_ABSBIT, UI_SET_PROPBIT = 0x40045564, 0x40045565, 0x40045567, 0x4004556E
UI_DEV_CREATE, UI_DEV_DESTROY = 0x5501, 0x5502
ABS_CNT = 64


def _uinput_touchscreen(touch, name):
    """A virtual protocol-B touchscreen through the legacy uinput interface (struct uinput_user_dev)."""
    fd = os.open("/dev/uinput", os.O_WRONLY | os.O_NONBLOCK)
    for ev in (touch.EV_SYN, touch.EV_KEY, touch.EV_ABS):
        fcntl.ioctl(fd, UI_SET_EVBIT, ev)
    fcntl.ioctl(fd, UI_SET_KEYBIT, 0x14A)  # BTN_TOUCH
    fcntl.ioctl(fd, UI_SET_PROPBIT, 0x01)  # INPUT_PROP_DIRECT
    ranges = {touch.ABS_X: 4000, touch.ABS_Y: 2000, touch.ABS_MT_SLOT: 9, touch.ABS_MT_POSITION_X: 4000,
              touch.ABS_MT_POSITION_Y: 2000, touch.ABS_MT_TRACKING_ID: 65535, touch.ABS_MT_PRESSURE: 255}
    absmax, absmin = [0] * ABS_CNT, [0] * ABS_CNT
    for code, top in ranges.items():
        fcntl.ioctl(fd, UI_SET_ABSBIT, code)
        absmax[code] = top
    setup = struct.pack("80sHHHHi", name.encode(), 0x06, 0x1234, 0x5678, 1, 0)
    setup += struct.pack(f"{ABS_CNT}i", *absmax) + struct.pack(f"{ABS_CNT}i", *absmin)
    setup += struct.pack(f"{2 * ABS_CNT}i", *([0] * (2 * ABS_CNT)))
    os.write(fd, setup)
    fcntl.ioctl(fd, UI_DEV_CREATE)
    return fd


@pytest.mark.skipif(not os.path.exists("/dev/uinput"), reason="no /dev/uinput here: the whole path through the "
                    "kernel's evdev needs it (the pipe tests in test_touch_dispatch.py cover the reader thread)")
def test_uinput_touchscreen_end_to_end(addon, textured):
    core = addon.native.load()
    touch = core.touch
    dispatch = mod(addon, ".touch.dispatch")
    mapping = mod(addon, ".touch.mapping")
    common = mod(addon, ".texture.operators.common")
    name = f"Depict test touchscreen {os.getpid()}"
    fd = _uinput_touchscreen(touch, name)
    reader = None
    try:
        node = None
        for _ in range(50):  # udev creates the node shortly after UI_DEV_CREATE
            node = next((d for d in touch.list_devices() if d.get("name") == name), None)
            if node is not None:
                break
            time.sleep(0.05)
        assert node is not None and node["status"] == 'ok', node
        reader = touch.TouchReader(node["path"])
        assert reader.start()["state"] == 'running'
        region, rv3d = common.find_view(bpy.context)
        rect = mapping.Rect(0, 0, region.width, region.height)
        mapper = mapping.Mapper(True, rect, [rect], screen_mode=mapping.WINDOW)
        d = dispatch.TouchDispatcher(core, textured, mapper, [(region, rv3d)], mode='DEFORM')
        session = mod(addon, ".texture.api").get_session(textured)
        px = session.project(region, rv3d, session.geometry.positions(
            [mod(addon, ".texture.picking").SurfacePoint.of(*point_above(textured, 0.0, 0.0))]))[0]
        x, y = int(px[0] / region.width * 4000), int((1 - px[1] / region.height) * 2000)
        t = touch
        events = [(t.EV_ABS, t.ABS_MT_SLOT, 0), (t.EV_ABS, t.ABS_MT_TRACKING_ID, 1),
                  (t.EV_ABS, t.ABS_MT_POSITION_X, x), (t.EV_ABS, t.ABS_MT_POSITION_Y, y),
                  (t.EV_SYN, t.SYN_REPORT, 0), (t.EV_ABS, t.ABS_MT_POSITION_X, x + 200),
                  (t.EV_SYN, t.SYN_REPORT, 0), (t.EV_ABS, t.ABS_MT_TRACKING_ID, -1), (t.EV_SYN, t.SYN_REPORT, 0)]
        os.write(fd, touch.encode_events(events))
        frames = []
        deadline = time.monotonic() + 5.0
        while len(frames) < 3 and time.monotonic() < deadline:
            reader.wait_for_frames(0.1)
            frames += reader.poll_frames()
        for f in frames:
            d.feed(f)
        assert [c.phase for f in frames for c in f.contacts] == ['down', 'move', 'up']
        assert d.commits == 1 and len(textured.data.depict_texture.layers[0].pins) == 1
        assert np.abs(session.uv - session.rest_uv).max() > 1e-4
    finally:
        if reader is not None:
            reader.stop()
        fcntl.ioctl(fd, UI_DEV_DESTROY)
        os.close(fd)


def test_poll_needs_a_textured_mesh_in_object_mode(addon, tmp_path):
    obj = bpy.data.objects["Cube"]
    bpy.context.view_layer.objects.active = obj
    assert not bpy.ops.depict.touch_texture.poll()  # a mesh without a texture
    obj = textured_grid(tmp_path, 8)
    assert bpy.ops.depict.touch_texture.poll()
    bpy.ops.object.mode_set(mode='EDIT')
    try:
        # The texture's UV maps are written to the mesh, which Edit Mode would overwrite.
        assert not bpy.ops.depict.touch_texture.poll()
    finally:
        bpy.ops.object.mode_set(mode='OBJECT')
