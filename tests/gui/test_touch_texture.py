# SPDX-License-Identifier: GPL-3.0-or-later
"""GUI test of depict.touch_texture (multi-touch texture session) in a real
Blender 3.4 window, with the touch device replaced by a pipe.

Run through tests/gui/run_gui_test.sh, with tests/gui/gui_harness.py (a timer
steps a generator; keys and the mouse come from Window.event_simulate). The fingers come from a real native
TouchReader reading struct input_event records from a pipe
(TouchReader.from_fd): the reader thread, the non-blocking poll on the
operator's timer and the dispatch are the ones a /dev/input touchscreen
uses; only the kernel hop is missing (this machine has no /dev/uinput).
The touchscreen is mapped onto the Blender window (preference
touch_screen_mapping = 'WINDOW').

Scenario (a flat grid seen from the top, a picture added at the centre;
every UV below is read from the mesh's UV map at the point Blender's own
ray cast through a pixel hits, independently of Depict's picking):
  1. F19 starts the session. Two fingers land together and turn and spread:
     two-finger placement. On lift, the UVs under the fingers' end pixels
     are the UVs that were under their start pixels; no pin.
  2. Alt+A (a mouse/keyboard operator) deselects the object while the
     session runs: events pass through.
  3. Three fingers land a third of a second apart (a deformation: too far
     apart in time for a placement), move, lift: three pins, each holding
     the UV that was under its finger's start pixel at its end pixel, its
     surface point where Blender's ray cast through that pixel lands.
  4. A finger lands and moves; Esc ends the session as if it lifted: a 4th pin.
  5. A new session; two fingers land and move; the pipe closes (the device
     is unplugged): the session ends with a warning, both fingers pinned.
  6. Ctrl+Z removes the pins of the last gesture only.
  7. A new session after the undo pins a finger on the restored data.

Screenshots in --out: touch_place.png, touch_deform.png, touch_unplugged.png.
"""

import os
import sys
import time

import bpy
import numpy as np
from mathutils.geometry import intersect_point_tri

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from gui_harness import (OUT, CheckFailed, bind_key, check, enable_addon, largest_view3d, override, phase,  # noqa: E402
                         run, window)
from gui_harness import screenshot as harness_screenshot  # noqa: E402

START_KEY = 'F19'
STEP = 0.05
SETTLE = 0.25
UV_TOLERANCE = 3e-3        # UV units: float32 UV maps, integer device and event pixels
PICK_TOLERANCE = 1e-4      # metres: a pin's surface point vs Blender's ray cast (float32 positions)
WATCHDOG_SECONDS = 200     # below the CTest timeout; ~45 s on an idle machine
MESH_NAME = "Canvas"
DEVICE = {"name": "pipe touchscreen", "kind": "touchscreen", "slots": 10,
          "x": {"min": 0, "max": 12800}, "y": {"min": 0, "max": 8000}, "pressure": {"min": 0, "max": 255}}


view3d = largest_view3d


def screenshot(name):
    """Material Preview for the picture (slow on Xvfb's software GL: only for screenshots)."""
    shading = view3d()[0].spaces.active.shading
    shading.type = 'MATERIAL'
    try:
        return harness_screenshot(name)
    finally:
        shading.type = 'SOLID'


def press(event_type, **modifiers):
    _, region, _ = view3d()
    x, y = region.x + region.width // 2, region.y + region.height // 2
    window().event_simulate('MOUSEMOVE', 'NOTHING', x=x, y=y)
    window().event_simulate(event_type, 'PRESS', x=x, y=y, **modifiers)
    window().event_simulate(event_type, 'RELEASE', x=x, y=y, **modifiers)
    yield STEP


def uv_under(pixel):
    """The canvas's Depict UV map at the surface point Blender's ray cast through a region pixel hits."""
    from bpy_extras import view3d_utils
    _, region, rv3d = view3d()
    origin = view3d_utils.region_2d_to_origin_3d(region, rv3d, pixel)
    direction = view3d_utils.region_2d_to_vector_3d(region, rv3d, pixel)
    obj = bpy.data.objects[MESH_NAME]
    hit, location, _n, polygon, hit_obj, _m = bpy.context.scene.ray_cast(
        bpy.context.evaluated_depsgraph_get(), origin, direction)
    check(hit and hit_obj.name == MESH_NAME, f"pixel {tuple(pixel)} is on {MESH_NAME}")
    mesh = obj.data
    local = obj.matrix_world.inverted() @ location
    uv_layer = mesh.uv_layers[mesh.depict_texture.layers[0].uv_map]
    mesh.calc_loop_triangles()
    for tri in mesh.loop_triangles:
        if tri.polygon_index != polygon:
            continue
        a, b, c = (mesh.vertices[v].co for v in tri.vertices)
        if intersect_point_tri(local, a, b, c) is None:
            continue
        T = np.array([[a.x - c.x, b.x - c.x], [a.y - c.y, b.y - c.y]])
        wa, wb = np.linalg.solve(T, [local.x - c.x, local.y - c.y])
        uvs = [np.array(uv_layer.data[loop].uv) for loop in tri.loops]
        return wa * uvs[0] + wb * uvs[1] + (1.0 - wa - wb) * uvs[2]
    raise CheckFailed(f"no triangle of polygon {polygon} holds the hit point")


def pins():
    return len(bpy.data.objects[MESH_NAME].data.depict_texture.layers[0].pins)


def pin_locations():
    """World positions of the first layer's pins: their triangle (a row of the mesh's loop
    triangles) and barycentric weights, evaluated on the mesh."""
    from depict.bridge import mesh as bridge_mesh
    obj = bpy.data.objects[MESH_NAME]
    tris = bridge_mesh.triangulate(obj.data)
    M = np.array(obj.matrix_world)
    local = [np.asarray(pin.barycentric) @ tris.V[tris.F[pin.face]] for pin in obj.data.depict_texture.layers[0].pins]
    return [M[:3, :3] @ p + M[:3, 3] for p in local]


def blender_hit(pixel):
    """World location where Blender's own scene ray cast through a region pixel (floats) lands."""
    from bpy_extras import view3d_utils
    _, region, rv3d = view3d()
    origin = view3d_utils.region_2d_to_origin_3d(region, rv3d, pixel)
    direction = view3d_utils.region_2d_to_vector_3d(region, rv3d, pixel)
    hit, location, _n, _polygon, hit_obj, _m = bpy.context.scene.ray_cast(
        bpy.context.evaluated_depsgraph_get(), origin, direction)
    check(hit and hit_obj.name == MESH_NAME, f"pixel {tuple(pixel)} is on {MESH_NAME}")
    return np.array(location)


class Pipe:
    """The 'device': a pipe the operator's TouchReader reads; fingers in region pixels."""

    def __init__(self, touch):
        self.t = touch
        self.r, self.w = os.pipe()
        self.next_id, self.current = 1, 0

    def reader(self, _context):
        reader = self.t.TouchReader.from_fd(self.r, DEVICE)
        os.close(self.r)
        return reader

    def finger_pixel(self, pixel):
        """The region pixel (floats) where the finger sent for ``pixel`` lands: its device
        units mapped back onto the window, as the touchscreen covers it."""
        x, y = self.raw(pixel)
        _, region, _ = view3d()
        win = window()
        return (x / 12800 * win.width - region.x, (1.0 - y / 8000) * win.height - region.y)

    def raw(self, pixel):
        _, region, _ = view3d()
        win = window()
        wx, wy = region.x + pixel[0], region.y + pixel[1]
        return int(round(wx / win.width * 12800)), int(round((1.0 - wy / win.height) * 8000))

    def send(self, fingers):
        """fingers: [(slot, pixel or None for up)] -> one frame."""
        t, events = self.t, []
        for slot, pixel in fingers:
            events.append((t.EV_ABS, t.ABS_MT_SLOT, slot))
            if pixel is None:
                events.append((t.EV_ABS, t.ABS_MT_TRACKING_ID, -1))
                continue
            if pixel[0] == 'down':
                events.append((t.EV_ABS, t.ABS_MT_TRACKING_ID, self.next_id))
                self.next_id += 1
                pixel = pixel[1]
            x, y = self.raw(pixel)
            events += [(t.EV_ABS, t.ABS_MT_POSITION_X, x), (t.EV_ABS, t.ABS_MT_POSITION_Y, y),
                       (t.EV_ABS, t.ABS_MT_PRESSURE, 128)]
        events.append((t.EV_SYN, t.SYN_REPORT, 0))
        now = time.monotonic()  # a device stamps CLOCK_MONOTONIC; the placement window reads frame times
        os.write(self.w, t.encode_events([e + (now,) for e in events]))

    def close(self):
        os.close(self.w)


def lerp(a, b, s):
    return (round(a[0] + (b[0] - a[0]) * s), round(a[1] + (b[1] - a[1]) * s))


def gesture(pipe, paths, steps=3, lift=True):
    """Move fingers along straight paths {slot: (start, end)} in steps (already down)."""
    for i in range(1, steps + 1):
        pipe.send([(slot, lerp(a, b, i / steps)) for slot, (a, b) in paths.items()])
        yield STEP
    if lift:
        pipe.send([(slot, None) for slot in paths])
        yield SETTLE


def setup_scene():
    enable_addon()
    import depict
    depict.preferences.get(bpy.context).touch_screen_mapping = 'WINDOW'
    bind_key("depict.touch_texture", START_KEY)
    for obj in list(bpy.data.objects):
        if obj.type == 'MESH':
            bpy.data.objects.remove(obj)
    with override():
        bpy.ops.mesh.primitive_grid_add(x_subdivisions=24, y_subdivisions=24, size=2.0)
    obj = bpy.context.active_object
    obj.name = MESH_NAME
    with override():
        bpy.ops.screen.screen_full_area()
    with override():
        bpy.ops.view3d.view_axis(type='TOP')
        bpy.ops.view3d.view_selected()
    image = bpy.data.images.new("touch_picture", 64, 32)
    pixels = np.zeros((32, 64, 4), dtype=np.float32)
    pixels[..., 3] = 1.0
    pixels[:, :, 0] = np.linspace(0, 1, 64)[None, :]
    pixels[:, :, 1] = np.linspace(0, 1, 32)[:, None]
    pixels[8:24, 28:36, 2] = 1.0
    image.pixels.foreach_set(pixels.ravel())
    path = os.path.join(OUT, "touch_picture.png")
    image.filepath_raw, image.file_format = path, 'PNG'
    image.save()
    with override():
        check(bpy.ops.depict.add_texture(filepath=path, height=1.0) == {'FINISHED'}, "texture added")
        bpy.ops.ed.undo_push(message="GUI test scene")


def scenario():
    phase("setting up")
    setup_scene()
    yield SETTLE
    shading = view3d()[0].spaces.active.shading  # compile the material's shaders once, for the screenshots
    shading.type = 'MATERIAL'
    for _ in range(6):
        with override():
            bpy.ops.wm.redraw_timer(type='DRAW_WIN_SWAP', iterations=1)
        yield 0.5
    shading.type = 'SOLID'
    from depict.touch import api as touch_api
    from depict.touch import devices
    from depict import native
    touch = native.load().touch
    _, region, _ = view3d()
    cx, cy = region.width / 2, region.height / 2
    s = min(region.width, region.height) / 2  # about the canvas's half size on screen

    def at(u, v):
        return (round(cx + u * s), round(cy + v * s))

    phase("1: two-finger placement")
    pipe = Pipe(touch)
    touch_api.frame_source_factory = pipe.reader
    yield from press(START_KEY)
    yield SETTLE
    check(devices.status().startswith("In use"), f"the session runs ({devices.status()})")
    a0, b0, a1, b1 = at(-0.2, 0.0), at(0.2, 0.0), at(-0.15, -0.12), at(0.28, 0.1)
    held = [uv_under(a0), uv_under(b0)]
    pipe.send([(0, ('down', a0)), (1, ('down', b0))])
    yield STEP
    yield from gesture(pipe, {0: (a0, a1), 1: (b0, b1)}, lift=False)
    yield SETTLE
    screenshot("touch_place.png")
    for pixel, uv in zip((a1, b1), held):
        check(np.abs(uv_under(pixel) - uv).max() < UV_TOLERANCE, f"while placing, the UV under {pixel} is {uv}")
    pipe.send([(0, None), (1, None)])
    yield SETTLE
    for pixel, uv in zip((a1, b1), held):
        got = uv_under(pixel)
        check(np.abs(got - uv).max() < UV_TOLERANCE, f"placed: the UV under {pixel} is {uv} (got {got})")
    check(pins() == 0, "a placement leaves no pin")

    phase("2: the keyboard and mouse still work")
    yield from press('A', alt=True)
    yield SETTLE
    check(not bpy.data.objects[MESH_NAME].select_get(), "Alt+A deselected the object during the touch session")
    check(devices.status().startswith("In use"), "the touch session still runs")

    phase("3: three fingers, one after the other: live constraints")
    starts = [at(-0.3, 0.2), at(0.0, -0.25), at(0.3, 0.15)]
    ends = [at(-0.36, 0.28), at(0.05, -0.3), at(0.36, 0.1)]
    held = [uv_under(p) for p in starts]
    for slot, p in enumerate(starts):
        pipe.send([(slot, ('down', p))])
        yield 0.35  # longer than the placement window
    yield from gesture(pipe, {i: (starts[i], ends[i]) for i in range(3)}, lift=False)
    yield SETTLE
    screenshot("touch_deform.png")
    pipe.send([(i, None) for i in range(3)])
    yield SETTLE
    check(pins() == 3, f"three pins after the lift (found {pins()})")
    for pixel, uv in zip(ends, held):
        got = uv_under(pixel)
        check(np.abs(got - uv).max() < UV_TOLERANCE, f"the pin at {pixel} holds {uv} (got {got})")
    # Depict's picking (the native BVH, as the texture tools pick) puts each pin's surface point
    # where Blender's own ray cast through its finger's last pixel lands.
    located = pin_locations()
    for pixel in ends:
        expected = blender_hit(pipe.finger_pixel(pixel))
        error = min(float(np.linalg.norm(p - expected)) for p in located)
        check(error < PICK_TOLERANCE, f"a pin lies where Blender's ray cast through {pixel} lands ({error:.2e})")

    phase("4: Esc mid-gesture")
    start, end = at(0.1, 0.3), at(0.15, 0.35)
    uv = uv_under(start)
    pipe.send([(4, ('down', start))])
    yield STEP
    yield from gesture(pipe, {4: (start, end)}, lift=False)
    yield SETTLE
    yield from press('ESC')
    yield SETTLE
    check(pins() == 4, f"Esc pinned the finger that was down (pins: {pins()})")
    check(np.abs(uv_under(end) - uv).max() < UV_TOLERANCE, "the Esc pin holds the UV under its finger")
    check(not devices.status().startswith("In use"), "the session ended")

    phase("5: unplugged mid-gesture")
    pipe2 = Pipe(touch)
    touch_api.frame_source_factory = pipe2.reader
    yield from press(START_KEY)
    yield SETTLE
    p0, p1 = at(-0.1, -0.4), at(0.3, -0.35)
    pipe2.send([(0, ('down', p0))])
    yield 0.35
    pipe2.send([(1, ('down', p1))])
    yield STEP
    yield from gesture(pipe2, {0: (p0, at(-0.12, -0.45)), 1: (p1, at(0.33, -0.4))}, lift=False)
    pipe2.close()
    yield SETTLE
    check(pins() == 6, f"both fingers pinned when the device went away (pins: {pins()})")
    check(devices.status().startswith("Unavailable") and "disconnected" in devices.status(),
          f"the status says the device went away ({devices.status()})")
    screenshot("touch_unplugged.png")

    phase("6: Ctrl+Z")
    yield from press('Z', ctrl=True)
    yield SETTLE
    check(pins() == 4, f"Ctrl+Z removes the last gesture's two pins (pins: {pins()})")

    phase("7: a session after the undo works on the restored data")
    pipe3 = Pipe(touch)
    touch_api.frame_source_factory = pipe3.reader
    yield from press(START_KEY)
    yield SETTLE
    start, end = at(-0.35, -0.1), at(-0.4, -0.15)
    uv = uv_under(start)
    pipe3.send([(0, ('down', start))])
    yield STEP
    yield from gesture(pipe3, {0: (start, end)})
    check(pins() == 5, f"one more pin (pins: {pins()})")
    check(np.abs(uv_under(end) - uv).max() < UV_TOLERANCE, "it holds the UV under its finger")
    yield from press('ESC')
    yield SETTLE
    touch_api.frame_source_factory = None


run(scenario(), "touch texture", WATCHDOG_SECONDS)
