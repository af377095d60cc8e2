# SPDX-License-Identifier: GPL-3.0-or-later
"""What every GUI test shares: checks, screenshots, a simulated mouse, and the
timer that steps a scenario inside Blender's event loop.

A GUI test script (tests/gui/test_<name>.py, run by run_gui_test.sh in a
fresh Blender 3.4 window under Xvfb with --enable-event-simulate) imports
this module from its own folder:

    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    from gui_harness import check, phase, screenshot, Mouse, run

and ends with ``run(scenario(), "name", watchdog_seconds)``. ``scenario()``
is a generator: each ``yield seconds`` hands control back to Blender for
that long, so the simulated events are handled and the viewport redraws
before the next step looks at the scene. The process exits 0 when the
scenario ends, 1 on the first failed check or exception (``os._exit``: an
exception inside a timer does not end Blender), 2 when the watchdog fires.
"""

import os
import sys
import threading
import time
import traceback

import bpy
import numpy as np
from mathutils import Vector

STEP = 0.05     # seconds between simulated mouse events
SETTLE = 0.4    # seconds to let the viewport redraw before looking at it


def _out_dir():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    out = os.environ.get("DEPICT_GUI_OUT", os.path.join(os.getcwd(), "build", "gui"))
    if "--out" in argv:
        out = argv[argv.index("--out") + 1]
    os.makedirs(out, exist_ok=True)
    return out


OUT = _out_dir()
_START = time.monotonic()


class CheckFailed(Exception):
    pass


def check(condition, message):
    if not condition:
        raise CheckFailed(message)
    print(f"  ok: {message}", flush=True)


def phase(message):
    print(f"[{time.monotonic() - _START:5.1f} s] {message}", flush=True)


def finish(code, message):
    print(message, flush=True)
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code)


def window():
    return bpy.context.window_manager.windows[0]


def views():
    """The window's 3D viewports, left to right."""
    return sorted((a for a in window().screen.areas if a.type == 'VIEW_3D'), key=lambda a: a.x)


def last_operator():
    """The bl_idname of the redo stack's last operator, or None."""
    operators = bpy.context.window_manager.operators
    return operators[-1].bl_idname if len(operators) else None


def settings():
    """The scene's annotate settings (read again after every undo: undo replaces the data)."""
    return bpy.context.scene.depict_annotate


def parts():
    from depict.annotate import model
    return model.part_objects(bpy.context.scene)


def part(name):
    return next(o for o in parts().values() if o.name == name)


def largest_view3d():
    """(area, main region, RegionView3D) of the window's largest 3D viewport."""
    areas = [a for a in window().screen.areas if a.type == 'VIEW_3D']
    area = max(areas, key=lambda a: a.width * a.height)
    region = next(r for r in area.regions if r.type == 'WINDOW')
    return area, region, area.spaces.active.region_3d


def override(view=largest_view3d):
    area, region, _ = view()
    return bpy.context.temp_override(window=window(), area=area, region=region)


def enable_addon():
    """Viewport settings for quick, deterministic redraws, then the add-on
    enabled with its native core loaded; returns the native module wrapper."""
    import addon_utils
    prefs = bpy.context.preferences
    prefs.view.smooth_view = 0  # view changes happen at once, not animated
    # No progressive anti-aliasing: on Xvfb's software GL each redraw would
    # be followed by several more sample passes.
    prefs.system.viewport_aa = 'OFF'
    addon_utils.enable("depict", default_set=True, handle_error=None)
    from depict import native
    check(native.problem() is None, f"native core loads in Blender ({native.problem()})")
    return native


def bind_key(idname, key):
    """Bind ``key`` to operator ``idname`` in the add-on keymap of the 3D View."""
    keymap = bpy.context.window_manager.keyconfigs.addon.keymaps.new(name="3D View", space_type='VIEW_3D')
    keymap.keymap_items.new(idname, key, 'PRESS')


def set_tool(idname, view=largest_view3d):
    with override(view):
        bpy.ops.wm.tool_set_by_id(name=idname)
    tool = bpy.context.workspace.tools.from_space_view3d_mode('OBJECT', create=False)
    check(tool is not None and tool.idname == idname, f"the active tool is {idname}")


def uv_at_point(mesh, uv_map, polygon, p):
    """UV map ``uv_map`` of ``mesh`` interpolated at the object-space point p on polygon ``polygon``
    (a ray-cast hit): barycentric weights in the loop triangle of that polygon that holds p."""
    mesh.calc_loop_triangles()
    uv_layer = mesh.uv_layers[uv_map]
    for tri in mesh.loop_triangles:
        if tri.polygon_index != polygon:
            continue
        a, b, c = (mesh.vertices[v].co for v in tri.vertices)
        n = (b - a).cross(c - a)
        w = np.array([(c - b).cross(p - b).dot(n), (a - c).cross(p - c).dot(n), (b - a).cross(p - a).dot(n)])
        w /= n.dot(n)
        if w.min() >= -1e-6:
            return w @ np.array([uv_layer.data[loop].uv[:] for loop in tri.loops])
    raise CheckFailed(f"no triangle of polygon {polygon} holds the hit point")


def check_framed(area, objects, what, least=0.35):
    """Check that the bounding box of ``objects`` seen in ``area``'s main region fills at least
    ``least`` of the region's visible part (left of an overlapping sidebar) on its fuller side,
    lies inside that part and is about centred in it (the region's matrices are the last
    redraw's: yield before calling)."""
    from bpy_extras import view3d_utils
    region = next(r for r in area.regions if r.type == 'WINDOW')
    rv3d = area.spaces.active.region_3d
    corners = [obj.matrix_world @ Vector(c) for obj in objects for c in obj.bound_box]
    P = np.array([tuple(view3d_utils.location_3d_to_region_2d(region, rv3d, c) or (np.nan, np.nan))
                  for c in corners])
    sidebar = next((r.width for r in area.regions if r.type == 'UI'), 0) \
        if area.spaces.active.show_region_ui and bpy.context.preferences.system.use_region_overlap else 0
    size = np.array([region.width - sidebar, region.height], dtype=np.float64)
    lo, hi = P.min(axis=0) / size, P.max(axis=0) / size
    fill = float(np.max(hi - lo))
    centre = 0.5 * (lo + hi)
    check(np.all(np.isfinite(P)) and least <= fill and lo.min() > -0.02 and hi.max() < 1.02
          and np.all(np.abs(centre - 0.5) < 0.15),
          f"{what} frames the model: its box spans {lo.round(2)}..{hi.round(2)} of the region, "
          f"{fill:.2f} on its fuller side")
    return fill


def screenshot(name, view=largest_view3d):
    """The whole window as OUT/name; returns the path."""
    path = os.path.join(OUT, name)
    with override(view):
        bpy.ops.wm.redraw_timer(type='DRAW_WIN_SWAP', iterations=1)
        bpy.ops.screen.screenshot(filepath=path)
    check(os.path.getsize(path) > 0, f"screenshot {path}")
    return path


def save_crop(path, name, box, scale=1.0):
    """OUT/name: the window box (x0, y0, x1, y1) of the screenshot at ``path``, scaled by
    ``scale``, through Blender's image API (the docs' panel pictures)."""
    image = bpy.data.images.load(path)
    try:
        w, h = image.size
        pixels = np.empty(w * h * 4, dtype=np.float32)
        image.pixels.foreach_get(pixels)
        x0, y0, x1, y1 = box
        crop = np.ascontiguousarray(pixels.reshape(h, w, 4)[y0:y1, x0:x1])
        crop[..., 3] = 1.0
        out = bpy.data.images.new("crop", x1 - x0, y1 - y0, alpha=False)
        try:
            out.pixels.foreach_set(crop.ravel())
            if scale != 1.0:
                out.scale(int((x1 - x0) * scale), int((y1 - y0) * scale))
            out.filepath_raw = os.path.join(OUT, name)
            out.file_format = 'PNG'
            out.save()
        finally:
            bpy.data.images.remove(out)
    finally:
        bpy.data.images.remove(image)


class Mouse:
    """A simulated mouse in the region coordinates of ``view()``'s main
    region; moves in several steps, so modal tools see real motion."""

    def __init__(self, view=largest_view3d, start=(10.0, 10.0), step=STEP, settle=SETTLE, move_steps=4):
        self.view = view
        self.co = Vector(start)
        self.step, self.settle, self.move_steps = step, settle, move_steps

    def window_xy(self, co=None):
        _, region, _ = self.view()
        co = self.co if co is None else co
        return region.x + int(round(co[0])), region.y + int(round(co[1]))

    def move_to(self, target, steps=None):
        start, target = self.co.copy(), Vector(target)
        steps = steps or self.move_steps
        for i in range(1, steps + 1):
            self.co = start.lerp(target, i / steps)
            x, y = self.window_xy()
            window().event_simulate('MOUSEMOVE', 'NOTHING', x=x, y=y)
            yield self.step

    def event(self, event_type, value, **modifiers):
        x, y = self.window_xy()
        window().event_simulate(event_type, value, x=x, y=y, **modifiers)
        yield self.step

    def press(self, event_type, **modifiers):
        """Press and release; both are queued, and handled in that order."""
        yield from self.event(event_type, 'PRESS', **modifiers)
        yield from self.event(event_type, 'RELEASE', **modifiers)

    def stroke(self, points, steps=2):
        """Left button down at the first point, through the others, up."""
        yield from self.move_to(points[0])
        yield from self.event('LEFTMOUSE', 'PRESS')
        for p in points[1:]:
            yield from self.move_to(p, steps)
        yield from self.event('LEFTMOUSE', 'RELEASE')
        yield self.settle


def wait_for(condition, seconds, step=0.1):
    """Yield (for a scenario's ``yield from``) until ``condition()`` holds or ``seconds`` pass;
    returns whether it held. For what a busy machine makes slow: windows opening, long work."""
    end = time.monotonic() + seconds
    while not condition():
        if time.monotonic() > end:
            return False
        yield step
    return True


def run(scenario, name, watchdog_seconds):
    """Step the generator ``scenario`` on a timer until it ends; exit with the verdict."""

    def tick():
        try:
            return next(scenario)
        except StopIteration:
            phase("done")
            finish(0, f"PASS: {name} GUI test (screenshots in {OUT})")
        except CheckFailed as failure:
            finish(1, f"FAIL: {failure}")
        except Exception:
            traceback.print_exc()
            finish(1, "FAIL: exception in the GUI scenario")
        return None

    def stalled():
        finish(2, f"FAIL: {name} GUI scenario still running after {watchdog_seconds} s")

    bpy.context.preferences.view.show_splash = False
    watchdog = threading.Timer(watchdog_seconds, stalled)
    watchdog.daemon = True
    watchdog.start()
    # persistent: a step that loads a file would drop a normal timer.
    bpy.app.timers.register(tick, first_interval=0.5, persistent=True)
